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
//! When the triangulation cannot be used, [`Mesh::build`] says why ([`Unusable`]): all
//! generators on one line (the caller then takes the collinear route), two generators
//! closer than the coincidence tolerance or equal (the closest pair of points is a
//! Delaunay edge, so checking every edge finds such a pair; an exact duplicate is met
//! when it is inserted), and, as a safety net, a walk or a cavity that does not close,
//! or a triangle that is not certainly counter-clockwise (the caller then takes the
//! bucket-grid route).

mod exact;
mod hilbert;
mod insertion;
mod predicates;
mod removal;
#[cfg(test)]
pub(crate) mod tests;
mod update;

use crate::{ConvexPolygon, HalfPlane, Point, Vector};
use predicates::{circumcentre_checked, orient};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Below this many triangles, or outside the pool ([`crate::outside_pool`]), the passes run
/// on the calling thread (split, they pay from here with [`crate::on_pool_awake`]'s keepers).
const PARALLEL_MIN_TRIANGLES: usize = 1024;

/// Triangles per parallel task of the per-triangle passes (fixed, so that the work is
/// split the same way whatever the thread count). The passes take their tasks with
/// [`crate::for_each_dynamic`] (no thread waits inside a join, where rayon puts it to
/// sleep), and reduce order-independently (a minimum, a sum, an or, through atomics).
const TRIANGLES_PER_TASK: usize = 512;

/// Why the triangulation cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Unusable {
    /// Every generator lies on one line (exactly, by the exact orientation test).
    Collinear,
    /// These two generators (input indices) are equal or closer than the coincidence
    /// distance.
    Coincident(usize, usize),
    /// Fewer than three generators, or the safety net (a walk or a cavity that does not
    /// close, a triangle that is not certainly counter-clockwise).
    Other,
}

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
    /// The fan is that of an embedded triangulation: an interior site's link winds once
    /// around it, a hull site's fan spans at most a half-turn (see `update.rs`: the
    /// safety net of a carried triangulation; always true for a fresh one).
    pub(crate) embedded: bool,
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
    /// Projections on the principal axis of thin inputs, with their generator.
    keys: Vec<(f64, usize)>,
    /// Number of triangles in use (the arrays are sized for the final count).
    ntri: usize,
    // Insertion scratch: the cavity's triangles, its boundary edges, the search's work
    // list of (cavity triangle, edge) pairs, and each vertex's spoke halfedge.
    work: Vec<(u32, u8)>,
    cavity: Vec<u32>,
    boundary: Vec<(u32, u32, u32)>,
    spoke: Vec<u32>,
    /// The incremental update's state and scratch space.
    motion: update::Motion,
    /// Counts the builds: the ranks (`pos`/`robot`) change only when it does.
    pub(crate) epoch: u64,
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

    /// Triangulate `generators` and compute the circumcentres; `coincident` is the
    /// absolute coincidence distance. [`Mesh::set_region`] must have been called.
    ///
    /// # Errors
    /// Why the fast route cannot be used (see the module documentation).
    pub(crate) fn build(
        &mut self,
        region: &ConvexPolygon,
        generators: &[Point],
        coincident: f64,
    ) -> Result<(), Unusable> {
        let n = generators.len();
        if n < 3 || n >= (u32::MAX / 8) as usize {
            return Err(Unusable::Other);
        }
        self.motion.valid = false;
        self.epoch += 1;
        self.order_sites(generators);
        self.triangulate()?;
        self.finish(region, coincident)?;
        self.motion.valid = true;
        Ok(())
    }

    /// Circumcentres, validity and coincidence checks (in parallel over fixed runs of
    /// triangles: each centre depends on its triangle only).
    fn finish(&mut self, region: &ConvexPolygon, coincident: f64) -> Result<(), Unusable> {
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
        self.centres.resize(ntri, Centre::default());
        let (tris, pos, planes) = (&self.tris[..ntri], &self.pos, &self.planes);
        // The first triangle (by index) that fails a check, in a run starting at `t0`.
        let run = |t0: usize, tris: &[Tri], centres: &mut [Centre]| -> Option<usize> {
            let mut failed = None;
            for (dt, (tr, slot)) in tris.iter().zip(centres).enumerate() {
                let [ia, ib, ic] = tr.v;
                if ic == GHOST {
                    *slot = Centre::default();
                    continue;
                }
                let (a, b, c) = (pos[ia as usize], pos[ib as usize], pos[ic as usize]);
                let (point, shortest2, ccw) = circumcentre_checked(a, b, c);
                // Counter-clockwise by construction (exact predicates), checked as a
                // guard; every finite edge is an edge of a finite triangle, so the
                // shortest edges find every coincident pair.
                if (!ccw && orient(a, b, c) <= 0.0) || shortest2 <= coincident2 {
                    failed = failed.or(Some(t0 + dt));
                }
                let mut outside = 0u32;
                for (k, pl) in planes.iter().enumerate() {
                    outside |= u32::from(pl.value(point) >= -tol) << (k & 31);
                }
                if outside != 0 && planes.len() > 32 {
                    outside = u32::MAX;
                }
                let near = point.x >= lo.x && point.x <= hi.x && point.y >= lo.y && point.y <= hi.y;
                *slot = Centre {
                    point,
                    outside,
                    near,
                };
            }
            failed
        };
        let failed = if ntri < PARALLEL_MIN_TRIANGLES || crate::outside_pool() {
            run(0, tris, &mut self.centres)
        } else {
            let first = AtomicUsize::new(usize::MAX);
            crate::for_each_dynamic(
                tris.chunks(TRIANGLES_PER_TASK)
                    .zip(self.centres.chunks_mut(TRIANGLES_PER_TASK))
                    .enumerate(),
                |(c, (t, out))| {
                    if let Some(t) = run(c * TRIANGLES_PER_TASK, t, out) {
                        first.fetch_min(t, Ordering::Relaxed);
                    }
                },
            );
            Some(first.into_inner()).filter(|&t| t != usize::MAX)
        };
        if let Some(t) = failed {
            return Err(self.why_failed(t, coincident2));
        }
        // Every vertex has an outgoing halfedge (kept by every insertion, flip and
        // removal).
        if self.out.len() == n && self.out.iter().all(|&e| e != u32::MAX) {
            Ok(())
        } else {
            Err(Unusable::Other)
        }
    }

    /// Why finite triangle `t` failed the checks of [`Mesh::finish`].
    #[cold]
    fn why_failed(&self, t: usize, coincident2: f64) -> Unusable {
        let v = self.tris[t].v.map(|r| r as usize);
        for k in 0..3 {
            let (a, b) = (v[k], v[NEXT[k]]);
            if (self.pos[a] - self.pos[b]).norm_squared() <= coincident2 {
                return Unusable::Coincident(self.robot[a], self.robot[b]);
            }
        }
        Unusable::Other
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
            embedded: true,
        };
        // Link edges a -> b (counter-clockwise around r) crossing the horizontal through
        // r upwards: with counter-clockwise triangles, the winding number of the link.
        let y = self.pos[r].y;
        let mut winding = 0u32;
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
                let (ya, yb) = (self.pos[tr.v[NEXT[k]] as usize].y, self.pos[nb as usize].y);
                winding += u32::from((ya < y) & (y <= yb));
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
                fan.embedded = if fan.on_hull {
                    self.spans_half_turn(r, &ring[start..], fan.ghost_at)
                } else {
                    winding == 1
                };
                return Some(fan);
            }
        }
        None
    }

    /// Whether hull site r's neighbours, counter-clockwise from the next hull vertex w
    /// (the ghost entry of its ring) to the previous one, all lie left of or on the line
    /// from r to w: its fan spans at most a half-turn.
    #[cold]
    fn spans_half_turn(&self, r: usize, ring: &[(Point, usize)], ghost_at: usize) -> bool {
        let m = ring.len();
        if ghost_at >= m {
            return false;
        }
        let (p, w) = (self.pos[r], self.pos[ring[ghost_at].1]);
        (1..m).all(|i| orient(p, w, self.pos[ring[(ghost_at + i) % m].1]) >= 0.0)
    }
}
