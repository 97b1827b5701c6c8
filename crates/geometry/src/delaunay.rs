//! The Delaunay triangulation of the generators, with the circumcentre of every
//! triangle: the fast route of the global Voronoi partition.
//!
//! The Voronoi vertices of the unbounded diagram are the circumcentres of the Delaunay
//! triangles, and the Voronoi neighbours of a site (bounded to any convex Q or not) are
//! among its Delaunay neighbours. So a site that is not on the hull and whose
//! circumcentres all lie strictly inside Q has the fan of its circumcentres as its
//! bounded cell; every other site's cell follows from its fan or its Delaunay neighbours
//! (see `VoronoiPartition::compute_from_mesh`).
//!
//! The triangulation is Bowyer–Watson incremental insertion with exact predicates
//! (`robust`, Shewchuk's adaptive orientation and in-circle tests), in Hilbert-curve
//! order of a bucket grid: each point is located by a short visibility walk from the
//! previous one, and triangles that are near in the plane are near in memory, which is
//! what keeps the per-site passes in cache at n = 1e5. The hull is closed by a *ghost*
//! vertex: every hull edge has a ghost triangle `[u, v, GHOST]` on its outer side, so
//! every vertex's fan is a closed cycle. All buffers are reused: once warm, a rebuild
//! allocates nothing.
//!
//! Anything unexpected makes [`Mesh::build`] return `false` and the caller use the
//! bucket-grid route, which also produces the documented errors: fewer than three
//! points, all collinear, exact duplicates, two generators closer than the coincidence
//! tolerance (the closest pair of points is a Delaunay edge, so checking every edge
//! tells whether there is such a pair; the grid route then names the pair exactly as it
//! always has), and, as a safety net, a walk or a cavity that does not close, or a
//! triangle that is not certainly counter-clockwise.

use crate::{ConvexPolygon, HalfPlane, Point, Vector};
use robust::{Coord, incircle, orient2d};

/// The vertex at infinity that closes the hull.
pub(crate) const GHOST: u32 = u32::MAX;

/// A circumcentre; the edges of Q it is not inside of by more than the boundary
/// tolerance (bit k for edge k; all bits when Q has more than 32 edges and the centre
/// is not inside); and whether it lies within `scale` of Q's bounding box (near enough
/// to be accurate: far circumcentres belong to slivers along the hull). Ghost triangles
/// are neither inside nor near.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Centre {
    pub(crate) point: Point,
    pub(crate) outside: u32,
    pub(crate) near: bool,
}

impl Default for Centre {
    fn default() -> Self {
        Self {
            point: Point::origin(),
            outside: u32::MAX,
            near: false,
        }
    }
}

/// What a walk around a site found.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fan {
    /// The site is on the hull (its fan has ghost triangles).
    pub(crate) on_hull: bool,
    /// The edges of Q that some circumcentre is not inside of (see [`Centre`]); zero
    /// when every circumcentre is inside Q.
    pub(crate) outside: u32,
    /// Every circumcentre (of a finite triangle) is near Q.
    pub(crate) all_near: bool,
    /// The position in the ring of the lexicographically smallest centre (the first of
    /// equal ones), when the site is not on the hull.
    pub(crate) smallest: usize,
    /// For a hull site, the position in the ring of the one ghost entry: its neighbour
    /// is the next hull vertex w (counter-clockwise), the entry before it is the
    /// triangle on the previous hull edge (u -> site, labelled u), the entry after it the
    /// triangle on the next hull edge (site -> w). Walking from the entry after it to the
    /// entry before it visits the finite triangles counter-clockwise.
    pub(crate) ghost_at: usize,
}

/// A triangle: vertices counter-clockwise (ghost triangles have [`GHOST`] last) and the
/// opposite halfedge of each edge, in one record, so that a visit touches one cache line
/// and costs one bounds check.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Tri {
    pub(crate) v: [u32; 3],
    pub(crate) twin: [u32; 3],
}

const NEXT: [usize; 3] = [1, 2, 0];
const PREV: [usize; 3] = [2, 0, 1];

/// Halfedge `e = 4 t + k` as (triangle t, edge k within it). (Four, not three: a shift
/// and a mask are cheaper than a division.)
#[inline]
fn split(e: u32) -> (usize, usize) {
    ((e >> 2) as usize, (e & 3) as usize)
}

/// A Delaunay triangulation of the generators with its circumcentres, and the scratch
/// space to build it again.
#[derive(Debug, Default, Clone)]
pub(crate) struct Mesh {
    /// The sites by point index (rank, Hilbert order): position and generator index.
    pub(crate) pos: Vec<Point>,
    pub(crate) robot: Vec<usize>,
    /// The triangles; halfedge `e = 4 t + k` (k < 3) runs from `tris[t].v[k]` to
    /// `tris[t].v[(k + 1) % 3]`.
    pub(crate) tris: Vec<Tri>,
    /// One outgoing halfedge of every vertex.
    pub(crate) out: Vec<u32>,
    /// The circumcentre of every triangle.
    pub(crate) centres: Vec<Centre>,
    /// Q as half-planes (edge k's outward unit normal and start vertex).
    pub(crate) planes: Vec<HalfPlane>,
    // Hilbert order of the buckets, cached for the grid shape it was made for.
    curve_shape: (usize, usize),
    curve_rank: Vec<u32>,
    count: Vec<u32>,
    /// Number of triangles in use (the arrays are sized for the final count).
    ntri: usize,
    // Insertion scratch: the cavity's triangles, its boundary edges, the search's work
    // list of (cavity triangle, edge) pairs, and each vertex's spoke halfedge.
    work: Vec<(u32, u8)>,
    cavity: Vec<u32>,
    boundary: Vec<(u32, u32, u32)>,
    spoke: Vec<u32>,
}

#[inline]
fn coord(p: Point) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Exact orientation: positive if `c` is left of `a -> b`. Shewchuk's filter first
/// (tested on the magnitude, a predictable branch, not on the sign), then the exact
/// adaptive test.
#[inline]
fn orient(a: Point, b: Point, c: Point) -> f64 {
    const CCW_BOUND: f64 = (3.0 + 16.0 * f64::EPSILON * 0.5) * f64::EPSILON * 0.5;
    let left = (a.x - c.x) * (b.y - c.y);
    let right = (a.y - c.y) * (b.x - c.x);
    let det = left - right;
    if det.abs() > CCW_BOUND * (left.abs() + right.abs()) {
        det
    } else {
        orient2d(coord(a), coord(b), coord(c))
    }
}

/// Whether `d` is strictly inside the circle through the counter-clockwise `a, b, c`:
/// Shewchuk's floating-point filter (the bound of `robust::incircle`), and the exact
/// adaptive test only when the filter cannot decide.
#[inline]
fn in_circle(a: Point, b: Point, c: Point, d: Point) -> bool {
    const ICC_ERRBOUND_A: f64 = (10.0 + 96.0 * f64::EPSILON * 0.5) * f64::EPSILON * 0.5;
    let (adx, ady) = (a.x - d.x, a.y - d.y);
    let (bdx, bdy) = (b.x - d.x, b.y - d.y);
    let (cdx, cdy) = (c.x - d.x, c.y - d.y);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let alift = adx * adx + ady * ady;
    let blift = bdx * bdx + bdy * bdy;
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    if det.abs() > ICC_ERRBOUND_A * permanent {
        det > 0.0
    } else {
        incircle(coord(a), coord(b), coord(c), coord(d)) > 0.0
    }
}

/// Cell `(x, y)` at distance `d` along the Hilbert curve of a `side × side` grid
/// (`side` a power of two).
fn hilbert_cell(d: usize, side: usize) -> (usize, usize) {
    let (mut x, mut y, mut t) = (0, 0, d);
    let mut s = 1;
    while s < side {
        let rx = 1 & (t / 2);
        let ry = 1 & (t ^ rx);
        if ry == 0 {
            if rx == 1 {
                x = s - 1 - x;
                y = s - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        x += s * rx;
        y += s * ry;
        t /= 4;
        s *= 2;
    }
    (x, y)
}

impl Mesh {
    /// Q's edges as half-planes with unit outward normals, for [`Mesh::build`] and for
    /// the caller's quick inside test of the generators.
    pub(crate) fn set_region(&mut self, region: &ConvexPolygon) {
        let q = region.vertices();
        self.planes.clear();
        for k in 0..q.len() {
            let a = q[k];
            let d = q[if k + 1 == q.len() { 0 } else { k + 1 }] - a;
            let d = d / d.norm();
            self.planes.push(HalfPlane::new(Vector::new(d.y, -d.x), a));
        }
    }

    /// Put the generators in Hilbert-curve order of a bucket grid over Q (about one
    /// site per bucket; within a bucket in input order), as `pos`/`robot` by rank.
    fn order_sites(&mut self, region: &ConvexPolygon, generators: &[Point]) {
        let n = generators.len();
        let (lo, hi) = region.bounding_box();
        let (w, ht) = (hi.x - lo.x, hi.y - lo.y);
        let h = (w * ht / n as f64).sqrt().max(w.max(ht) * 1e-4);
        let nx = ((w / h).ceil() as usize).clamp(1, 1 << 12);
        let ny = ((ht / h).ceil() as usize).clamp(1, 1 << 12);
        let nb = nx * ny;
        if self.curve_shape != (nx, ny) || self.curve_rank.len() != nb {
            // Walk the Hilbert curve of the enclosing 2^bits square, numbering the
            // buckets it passes in order.
            let bits = usize::BITS - (nx.max(ny) - 1).leading_zeros();
            let side = 1usize << bits;
            self.curve_rank.clear();
            self.curve_rank.resize(nb, 0);
            if side * side <= 16 * nb {
                let mut rank = 0u32;
                for d in 0..side * side {
                    let (x, y) = hilbert_cell(d, side);
                    if x < nx && y < ny {
                        self.curve_rank[y * nx + x] = rank;
                        rank += 1;
                    }
                }
            } else {
                // A long thin region: the enclosing square would be mostly empty, and
                // rows back and forth (along the long side) are as local.
                let (long, short) = (nx.max(ny), nx.min(ny));
                for r in 0..short {
                    for c in 0..long {
                        let along = if r % 2 == 0 { c } else { long - 1 - c };
                        let b = if nx >= ny {
                            r * nx + along
                        } else {
                            along * nx + r
                        };
                        self.curve_rank[b] = (r * long + c) as u32;
                    }
                }
            }
            self.curve_shape = (nx, ny);
        }
        let inv_h = 1.0 / h;
        let bucket = |p: Point| {
            let bx = (((p.x - lo.x) * inv_h).max(0.0) as usize).min(nx - 1);
            let by = (((p.y - lo.y) * inv_h).max(0.0) as usize).min(ny - 1);
            by * nx + bx
        };
        self.count.clear();
        self.count.resize(nb + 1, 0);
        for &p in generators {
            self.count[self.curve_rank[bucket(p)] as usize + 1] += 1;
        }
        for b in 0..nb {
            self.count[b + 1] += self.count[b];
        }
        self.pos.clear();
        self.pos.resize(n, Point::origin());
        self.robot.clear();
        self.robot.resize(n, 0);
        for (i, &p) in generators.iter().enumerate() {
            let slot = &mut self.count[self.curve_rank[bucket(p)] as usize];
            self.pos[*slot as usize] = p;
            self.robot[*slot as usize] = i;
            *slot += 1;
        }
    }

    /// Triangulate `generators` and compute the circumcentres. Returns `false` when the
    /// fast route cannot be used (see the module documentation); `coincident` is the
    /// absolute coincidence distance. [`Mesh::set_region`] must have been called.
    pub(crate) fn build(
        &mut self,
        region: &ConvexPolygon,
        generators: &[Point],
        coincident: f64,
    ) -> bool {
        let n = generators.len();
        if n < 3 || n >= (u32::MAX / 8) as usize {
            return false;
        }
        self.order_sites(region, generators);
        if !self.triangulate() {
            return false;
        }
        self.finish(region, coincident)
    }

    fn triangulate(&mut self) -> bool {
        let n = self.pos.len();
        // A triangulated sphere with n + 1 vertices (the ghost included) has 2n - 2
        // triangles, and each insertion adds exactly two, so the final size is known.
        let cap = 2 * n - 2;
        self.tris.clear();
        self.tris.resize(cap, Tri::default());
        self.spoke.clear();
        self.spoke.resize(n + 1, 0);
        // Cavities are a handful of triangles; room for large ones, so that a new
        // largest cavity does not allocate.
        self.cavity.reserve(64);
        self.boundary.reserve(64);
        self.work.reserve(128);
        // The first triangle: points 0, 1 and the first point off their line.
        let (p0, p1) = (self.pos[0], self.pos[1]);
        let Some(k) = (2..n).find(|&k| orient(p0, p1, self.pos[k]) != 0.0) else {
            return false;
        };
        let (a, b) = if orient(p0, p1, self.pos[k]) > 0.0 {
            (0, 1)
        } else {
            (1, 0)
        };
        let c = k as u32;
        self.ntri = 4;
        // Finite [a, b, c]; ghosts [b, a, G], [c, b, G], [a, c, G].
        let tri = |v: [u32; 3], twin: [u32; 3]| Tri { v, twin };
        self.tris[0] = tri([a, b, c], [4, 8, 12]);
        self.tris[1] = tri([b, a, GHOST], [0, 14, 9]);
        self.tris[2] = tri([c, b, GHOST], [1, 6, 13]);
        self.tris[3] = tri([a, c, GHOST], [2, 10, 5]);
        let mut last = 0usize;
        for r in 2..n {
            if r == k {
                continue;
            }
            match self.insert(r as u32, last) {
                Some(t) => last = t,
                None => return false,
            }
        }
        self.ntri == cap
    }

    /// Whether triangle `t` is in conflict with `p`: `p` strictly inside its
    /// circumcircle (for a ghost triangle: strictly outside its hull edge, or on the
    /// edge's line strictly between its ends).
    #[inline(always)]
    fn conflict(&self, t: usize, p: Point) -> bool {
        let tr = &self.tris[t];
        let [u, v, w] = tr.v;
        let (pu, pv) = (self.pos[u as usize], self.pos[v as usize]);
        if w != GHOST {
            return in_circle(pu, pv, self.pos[w as usize], p);
        }
        let o = orient(pu, pv, p);
        if o != 0.0 {
            return o > 0.0;
        }
        // On the hull edge's line: in conflict iff inside the finite neighbour's circle.
        let (f, fk) = split(tr.twin[0]);
        let x = self.tris[f].v[PREV[fk]];
        incircle(coord(pv), coord(pu), coord(self.pos[x as usize]), coord(p)) > 0.0
    }

    /// Locate `p` by a visibility walk from finite triangle `start`: the finite
    /// triangle containing it (possibly on its boundary), or the ghost triangle of a
    /// hull edge it is strictly outside of, and whether it is certainly in conflict
    /// with it (strictly inside, or a ghost). `None` if the walk does not end.
    fn locate(&self, p: Point, start: usize) -> Option<(usize, bool)> {
        let mut t = start;
        for _ in 0..self.ntri + 8 {
            let tr = &self.tris[t];
            let [i0, i1, i2] = tr.v;
            if i2 == GHOST {
                return Some((t, true));
            }
            let (a, b, c) = (
                self.pos[i0 as usize],
                self.pos[i1 as usize],
                self.pos[i2 as usize],
            );
            let mut strict = true;
            let mut exit = usize::MAX;
            // (The edge walked in through, if any, has `p` strictly inside: testing it
            // again is cheaper than a mispredicted branch to skip it.)
            for (k, u, v) in [(0, a, b), (1, b, c), (2, c, a)] {
                let o = orient(u, v, p);
                if o < 0.0 {
                    exit = k;
                    break;
                }
                strict &= o > 0.0;
            }
            if exit == usize::MAX {
                return Some((t, strict));
            }
            t = split(tr.twin[exit]).0;
        }
        None
    }

    /// Insert point `r` by Bowyer–Watson, starting the walk at `last`. Returns a finite
    /// new triangle (the next walk's start), or `None` on a duplicate or a failed walk.
    fn insert(&mut self, r: u32, last: usize) -> Option<usize> {
        let p = self.pos[r as usize];
        let (seed, certain) = self.locate(p, last)?;
        if !certain && !self.conflict(seed, p) {
            // `p` is a vertex of the triangle that contains it: an exact duplicate.
            return None;
        }
        // The cavity (the triangles whose circumcircle contains `p`) is a triangulated
        // polygon without interior vertices, so its dual graph is a tree: a depth-first
        // search from the seed enters every cavity triangle through exactly one edge and
        // needs no visited marks. (A triangle outside the cavity that borders it along
        // two edges is tested twice, and gives two boundary edges, as it should.)
        self.cavity.clear();
        self.boundary.clear();
        self.work.clear();
        self.cavity.push(seed as u32);
        self.work
            .extend_from_slice(&[(seed as u32, 0), (seed as u32, 1), (seed as u32, 2)]);
        while let Some((t, k)) = self.work.pop() {
            let (t, k) = (t as usize, k as usize);
            let tr = &self.tris[t];
            let o = tr.twin[k];
            let (a, b) = (tr.v[k], tr.v[NEXT[k]]);
            let (u, ku) = split(o);
            if self.conflict(u, p) {
                if self.cavity.len() > self.ntri {
                    return None;
                }
                self.cavity.push(u as u32);
                self.work.push((u as u32, NEXT[ku] as u8));
                self.work.push((u as u32, PREV[ku] as u8));
            } else {
                self.boundary.push((a, b, o));
            }
        }
        // A disk of k triangles has k + 2 boundary edges.
        if self.boundary.len() != self.cavity.len() + 2 {
            return None;
        }
        let ghost_slot = self.pos.len();
        let key = |v: u32| if v == GHOST { ghost_slot } else { v as usize };
        let mut finite = None;
        // The cavity's slots, then two new ones.
        if self.ntri + 2 > self.tris.len() {
            return None;
        }
        self.cavity.push(self.ntri as u32);
        self.cavity.push(self.ntri as u32 + 1);
        self.ntri += 2;
        for m in 0..self.boundary.len() {
            let (a, b, o) = self.boundary[m];
            let t = self.cavity[m] as usize;
            // The new triangle (a, b, p), rotated so that a ghost vertex comes last, and
            // the positions of its edges a->b (outer), b->p and p->a.
            let (v, outer, bp, pa) = if b == GHOST {
                ([r, a, GHOST], 1, 2, 0)
            } else if a == GHOST {
                ([b, r, GHOST], 2, 0, 1)
            } else {
                finite = Some(t);
                ([a, b, r], 0, 1, 2)
            };
            let e = 4 * t as u32;
            let tr = &mut self.tris[t];
            tr.v = v;
            tr.twin[outer] = o;
            let (ot, ok) = split(o);
            self.tris[ot].twin[ok] = e + outer as u32;
            self.spoke[key(a)] = e + pa;
            // Keep (b, b->p) for the linking pass.
            self.boundary[m] = (b, e + bp, 0);
        }
        for m in 0..self.boundary.len() {
            let (b, bp, _) = self.boundary[m];
            let pb = self.spoke[key(b)];
            let ((t1, k1), (t2, k2)) = (split(bp), split(pb));
            self.tris[t1].twin[k1] = pb;
            self.tris[t2].twin[k2] = bp;
        }
        finite
    }

    /// Circumcentres, validity and coincidence checks, and each vertex's outgoing
    /// halfedge.
    fn finish(&mut self, region: &ConvexPolygon, coincident: f64) -> bool {
        let n = self.pos.len();
        let tol = region.boundary_tolerance();
        let (lo, hi) = region.bounding_box();
        let reach = region.scale();
        let (lo, hi) = (
            Point::new(lo.x - reach, lo.y - reach),
            Point::new(hi.x + reach, hi.y + reach),
        );
        let coincident2 = coincident * coincident;
        let ntri = self.ntri;
        self.centres.clear();
        self.out.clear();
        self.out.resize(n, u32::MAX);
        let (tris, pos, out, centres) = (&self.tris, &self.pos, &mut self.out, &mut self.centres);
        for (t, tr) in tris[..ntri].iter().enumerate() {
            let e = 4 * t as u32;
            let [ia, ib, ic] = tr.v;
            out[ia as usize] = e;
            out[ib as usize] = e + 1;
            if ic == GHOST {
                centres.push(Centre::default());
                continue;
            }
            out[ic as usize] = e + 2;
            let (a, b, c) = (pos[ia as usize], pos[ib as usize], pos[ic as usize]);
            let (point, shortest2, ccw) = circumcentre_checked(a, b, c);
            // Counter-clockwise by construction (exact predicates); checked as a guard.
            if !ccw && orient(a, b, c) <= 0.0 {
                return false;
            }
            // Every finite edge is an edge of a finite triangle.
            if shortest2 <= coincident2 {
                return false;
            }
            let mut outside = 0u32;
            for (k, pl) in self.planes.iter().enumerate() {
                outside |= u32::from(pl.value(point) >= -tol) << (k & 31);
            }
            if outside != 0 && self.planes.len() > 32 {
                outside = u32::MAX;
            }
            let near = point.x >= lo.x && point.x <= hi.x && point.y >= lo.y && point.y <= hi.y;
            centres.push(Centre {
                point,
                outside,
                near,
            });
        }
        self.out.iter().all(|&e| e != u32::MAX)
    }

    /// Walk the triangles around vertex `r` counter-clockwise from its outgoing
    /// halfedge, pushing each finite triangle's circumcentre and the neighbour (rank)
    /// across the edge to the next triangle. Of the two ghost triangles of a hull site,
    /// one pushes nothing and the other its finite neighbour with a placeholder point
    /// (see [`Fan::ghost_at`]). `None` if the walk takes more than `limit` steps.
    #[inline]
    pub(crate) fn fan(
        &self,
        r: usize,
        ring: &mut Vec<(Point, usize)>,
        limit: usize,
    ) -> Option<Fan> {
        let mut fan = Fan {
            on_hull: false,
            outside: 0,
            all_near: true,
            smallest: 0,
            ghost_at: usize::MAX,
        };
        let start = ring.len();
        let e0 = self.out[r];
        let mut e = e0;
        for _ in 0..limit {
            let (t, k) = split(e);
            let tr = &self.tris[t];
            let pk = PREV[k];
            let nb = tr.v[pk];
            if tr.v[2] == GHOST {
                fan.on_hull = true;
                fan.outside = u32::MAX;
                if nb != GHOST {
                    fan.ghost_at = ring.len() - start;
                    ring.push((Point::origin(), nb as usize));
                }
            } else {
                let c = self.centres[t];
                fan.outside |= c.outside;
                fan.all_near &= c.near;
                // The lexicographically smallest centre so far (branch-free: which one it
                // is is unpredictable).
                let k = ring.len() - start;
                let best = ring.get(start + fan.smallest).map_or(c.point, |b| b.0);
                let smaller = c
                    .point
                    .x
                    .total_cmp(&best.x)
                    .then(c.point.y.total_cmp(&best.y))
                    .is_lt();
                fan.smallest ^= (fan.smallest ^ k) & usize::from(smaller).wrapping_neg();
                ring.push((c.point, nb as usize));
            }
            e = tr.twin[pk];
            if e == e0 {
                return Some(fan);
            }
        }
        None
    }
}

/// The circumcentre of a triangle, computed relative to the vertex opposite its longest
/// edge (the largest angle: the two edges it spans are the shortest, which minimises the
/// rounding of the cross product). The result depends on the three positions only, not
/// on their order: squared edge lengths are symmetric, ties go to the lexicographically
/// smaller vertex, and swapping the other two vertices negates numerator and
/// denominator exactly.
#[cfg(test)]
pub(crate) fn circumcentre(p0: Point, p1: Point, p2: Point) -> Point {
    circumcentre_checked(p0, p1, p2).0
}

/// [`circumcentre`], with the squared length of the shortest edge and whether the
/// triangle is certainly counter-clockwise (the cross product it computes, relative to
/// a vertex of the cyclic order, is positive beyond its rounding bound).
#[inline]
fn circumcentre_checked(p0: Point, p1: Point, p2: Point) -> (Point, f64, bool) {
    const CCW_BOUND: f64 = 3.330_669_073_875_471_6e-16;
    let l0 = (p1 - p2).norm_squared();
    let l1 = (p2 - p0).norm_squared();
    let l2 = (p0 - p1).norm_squared();
    // The vertex opposite the longest edge; with tied lengths (rare: isoceles
    // triangles), the lexicographically smaller vertex. Indexing and selects rather than
    // branches: which edge is longest is unpredictable.
    let pts = [p0, p1, p2, p0, p1];
    let lens = [l0, l1, l2];
    let tied = (l0.to_bits() == l1.to_bits())
        | (l1.to_bits() == l2.to_bits())
        | (l0.to_bits() == l2.to_bits());
    let k = if tied {
        let before = |lx: f64, x: Point, ly: f64, y: Point| {
            lx.total_cmp(&ly)
                .then(y.x.total_cmp(&x.x))
                .then(y.y.total_cmp(&x.y))
                .is_gt()
        };
        let kf = usize::from(!before(l0, p0, l1, p1));
        if before(lens[kf], pts[kf], l2, p2) {
            kf
        } else {
            2
        }
    } else {
        let kf = usize::from(l1 > l0);
        if l2 > lens[kf] { 2 } else { kf }
    };
    // (a, b, c) is the cyclic rotation of (p0, p1, p2) that starts at vertex k, so the
    // orientation is kept.
    let (a, b, c) = (pts[k], pts[k + 1], pts[k + 2]);
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let bl = bx * bx + by * by;
    let cl = cx * cx + cy * cy;
    let (left, right) = (bx * cy, by * cx);
    let cross = left - right;
    let s = 0.5 / cross;
    let centre = Point::new(a.x + (cy * bl - by * cl) * s, a.y + (bx * cl - cx * bl) * s);
    (
        centre,
        l0.min(l1).min(l2),
        cross > CCW_BOUND * (left.abs() + right.abs()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcentre_is_equidistant_and_order_free() {
        let (a, b, c) = (
            Point::new(0.1, 0.2),
            Point::new(0.9, 0.3),
            Point::new(0.4, 0.8),
        );
        let o = circumcentre(a, b, c);
        let (ra, rb, rc) = ((o - a).norm(), (o - b).norm(), (o - c).norm());
        assert!((ra - rb).abs() < 1e-15 && (ra - rc).abs() < 1e-15);
        for (x, y, z) in [
            (a, b, c),
            (a, c, b),
            (b, a, c),
            (b, c, a),
            (c, a, b),
            (c, b, a),
        ] {
            let p = circumcentre(x, y, z);
            assert_eq!(
                (p.x.to_bits(), p.y.to_bits()),
                (o.x.to_bits(), o.y.to_bits())
            );
        }
        // Isoceles (tied edge lengths) too.
        let (a, b, c) = (
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(0.5, 0.7),
        );
        let o = circumcentre(a, b, c);
        for (x, y, z) in [
            (a, b, c),
            (a, c, b),
            (b, a, c),
            (b, c, a),
            (c, a, b),
            (c, b, a),
        ] {
            let p = circumcentre(x, y, z);
            assert_eq!(
                (p.x.to_bits(), p.y.to_bits()),
                (o.x.to_bits(), o.y.to_bits())
            );
        }
    }

    #[test]
    fn hilbert_curve_visits_every_cell_by_unit_steps() {
        let side = 16;
        let mut seen = vec![false; side * side];
        let mut last = hilbert_cell(0, side);
        for d in 0..side * side {
            let (x, y) = hilbert_cell(d, side);
            assert!(!seen[y * side + x]);
            seen[y * side + x] = true;
            assert!(d == 0 || x.abs_diff(last.0) + y.abs_diff(last.1) == 1);
            last = (x, y);
        }
    }

    fn pseudo_random(n: usize, mut s: u64) -> Vec<Point> {
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| Point::new(next(), next())).collect()
    }

    /// The mesh is a closed, consistent triangulation whose finite triangles are
    /// counter-clockwise and empty of other points (checked by brute force), with
    /// closed, counter-clockwise fans.
    fn check_mesh(pts: &[Point]) {
        let q = ConvexPolygon::unit_square();
        let mut mesh = Mesh::default();
        mesh.set_region(&q);
        assert!(mesh.build(&q, pts, 1e-12));
        let ntri = mesh.tris.len();
        // Euler: a triangulated sphere with n + 1 vertices has 2(n + 1) - 4 triangles.
        assert_eq!(ntri, 2 * (pts.len() + 1) - 4);
        let vert = |e: u32| {
            let (t, k) = split(e);
            mesh.tris[t].v[k]
        };
        let twin = |e: u32| {
            let (t, k) = split(e);
            mesh.tris[t].twin[k]
        };
        let next = |e: u32| {
            let (t, k) = split(e);
            4 * t as u32 + NEXT[k] as u32
        };
        for e in (0..4 * ntri as u32).filter(|e| e & 3 != 3) {
            let o = twin(e);
            assert_eq!(twin(o), e);
            assert_eq!(vert(o), vert(next(e)));
            assert_eq!(vert(next(o)), vert(e));
        }
        let mut used = vec![false; pts.len()];
        for t in 0..ntri {
            let v = &mesh.tris[t].v;
            if v[2] == GHOST {
                continue;
            }
            let (a, b, c) = (
                mesh.pos[v[0] as usize],
                mesh.pos[v[1] as usize],
                mesh.pos[v[2] as usize],
            );
            assert!(orient(a, b, c) > 0.0);
            for (k, &p) in mesh.pos.iter().enumerate() {
                if !v.contains(&(k as u32)) {
                    assert!(
                        incircle(coord(a), coord(b), coord(c), coord(p)) <= 0.0,
                        "triangle {t} not Delaunay"
                    );
                }
            }
            for &i in v {
                used[i as usize] = true;
            }
        }
        assert!(used.iter().all(|&u| u));
        for r in 0..pts.len() {
            let mut ring = Vec::new();
            let fan = mesh.fan(r, &mut ring, ntri).unwrap();
            if !fan.on_hull {
                let p = mesh.pos[r];
                let mut twice_area = 0.0;
                for k in 0..ring.len() {
                    let (u, v) = (ring[k].0 - p, ring[(k + 1) % ring.len()].0 - p);
                    twice_area += u.x * v.y - u.y * v.x;
                }
                assert!(twice_area > 0.0);
            }
        }
    }

    #[test]
    fn random_points_give_a_delaunay_mesh() {
        for (n, seed) in [(3, 1), (4, 2), (10, 3), (57, 4), (400, 5)] {
            check_mesh(&pseudo_random(n, seed));
        }
    }

    #[test]
    fn degenerate_points_give_a_delaunay_mesh() {
        // A lattice (cocircular quadruples, collinear rows) with points on Q's edges.
        let mut pts = Vec::new();
        for i in 0..9 {
            for j in 0..9 {
                pts.push(Point::new(i as f64 / 8.0, j as f64 / 8.0));
            }
        }
        check_mesh(&pts);
        // Collinear first points, then one off the line.
        let mut pts: Vec<Point> = (0..20).map(|k| Point::new(0.05 * k as f64, 0.5)).collect();
        pts.push(Point::new(0.3, 0.9));
        check_mesh(&pts);
        // All collinear, and exact duplicates: no mesh.
        let mut mesh = Mesh::default();
        mesh.set_region(&ConvexPolygon::unit_square());
        let line: Vec<Point> = (0..5)
            .map(|k| Point::new(0.1 * k as f64, 0.2 * k as f64))
            .collect();
        assert!(!mesh.build(&ConvexPolygon::unit_square(), &line, 1e-12));
        let mut dup = pseudo_random(30, 9);
        dup.push(dup[7]);
        assert!(!mesh.build(&ConvexPolygon::unit_square(), &dup, 1e-12));
    }
}
