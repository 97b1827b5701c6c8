//! Bounded Voronoi partitions: the global partition of a region for n generators, and
//! the per-robot cell from a candidate set with a certificate (Cortés et al.'s
//! distributed algorithm, which is how the paper's robots compute their own cells).
//!
//! Both are the same computation. Robot i's cell
//! `V_i = { q ∈ Q : |q - p_i| <= |q - p_j| ∀ j }` is Q clipped by the bisector
//! half-planes of the other robots, nearest first. Once the cell's farthest vertex is
//! at distance `R_i` from `p_i`, a robot j with `|p_j - p_i| >= 2 R_i` cannot cut it:
//! its bisector is at distance `|p_j - p_i| / 2 >= R_i` from `p_i`. So the cell is
//! final as soon as every robot within the *security radius* `2 R_i` has been used.
//!
//! The global partition (n >= 3) first triangulates the generators (Delaunay, exact
//! predicates, in Hilbert-curve order: [`crate::delaunay`]). A Voronoi vertex is the
//! circumcentre of a Delaunay triangle and the bounded Voronoi neighbours of a site are
//! among its Delaunay neighbours, so most cells need no clipping at all: an interior
//! site whose circumcentres are all inside Q has the fan of its circumcentres as its
//! cell. Cells reaching the boundary of Q are that fan clipped by Q's edges (when every
//! circumcentre is near Q, hence accurate) or, for hull sites, Q clipped by the bisectors
//! of the Delaunay neighbours only. When the triangulation cannot be used (fewer than
//! three generators, all collinear, coincident or duplicate generators, which must be
//! reported) the partition falls back to clipping each cell by the robots found with a
//! uniform bucket grid (about two generators per bucket), expected O(n) after an O(n)
//! bucket sort, which also produces the errors.

use crate::clip::{HalfPlane, clip_convex};
use crate::delaunay::{Fan, Mesh};
use crate::polygon::PolygonView;
use crate::{ConvexPolygon, GeometryError, Point, Vector};

/// What made an edge of a cell: an edge of the region Q, or the bisector with another
/// generator. Edge `k` of a cell runs from vertex `k` to vertex `k + 1` (cyclically).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EdgeSource {
    /// Part of edge `k` of the region (from its vertex `k` to `k + 1`).
    Boundary(usize),
    /// Part of the bisector with generator `j`: a Voronoi edge shared with cell `j`.
    Generator(usize),
}

/// Reusable scratch space for computing one cell (no allocation once warm).
#[derive(Debug, Default, Clone)]
pub struct CellWorkspace {
    vertices: Vec<Point>,
    sources: Vec<EdgeSource>,
    tmp_vertices: Vec<Point>,
    tmp_sources: Vec<EdgeSource>,
    values: Vec<f64>,
    keys: Vec<u64>,
    candidates: Vec<(f64, Point, usize)>,
    radius2: f64,
}

impl CellWorkspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    fn reset(&mut self, region: &ConvexPolygon, p: Point) {
        self.vertices.clear();
        self.sources.clear();
        // Room for cells of high degree, so that a new largest cell does not allocate.
        let room = region.vertices().len() + 64;
        for v in [&mut self.vertices, &mut self.tmp_vertices] {
            v.reserve(room);
        }
        for s in [&mut self.sources, &mut self.tmp_sources] {
            s.reserve(room);
        }
        self.values.reserve(room);
        self.candidates.reserve(64);
        self.keys.reserve(64);
        // Candidates left by an error (`clip_candidates` returns early) must not leak
        // into the next cell.
        self.candidates.clear();
        self.vertices.extend_from_slice(region.vertices());
        self.sources
            .extend((0..region.vertices().len()).map(EdgeSource::Boundary));
        self.radius2 = max_dist2(&self.vertices, p);
    }

    /// Clip by every queued candidate nearer than the security radius, nearest first.
    /// Candidates are ordered by (distance², x, y), which depends on positions only, so
    /// the cell does not depend on how the robots are numbered.
    fn clip_candidates(
        &mut self,
        robot: usize,
        p: Point,
        coincident: f64,
        merge: f64,
    ) -> Result<(), GeometryError> {
        // Sort 8-byte keys, not the 32-byte candidates: the bits of d² (non-negative
        // floats order like their bit patterns) with the low bits replaced by the
        // candidate's slot. Distances equal to within 2^(bits-52) relative tie-break
        // by slot, i.e. by gather order, which depends on positions only (rows of
        // buckets in order, bucket contents sorted by position), so the cell does not
        // depend on how the robots are numbered. Any order gives the same cell up to
        // rounding; nearest-first just makes the security radius shrink fastest.
        let len = self.candidates.len();
        let bits = usize::BITS - len.leading_zeros();
        let mask = (1u64 << bits) - 1;
        self.keys.clear();
        self.keys.extend(
            self.candidates
                .iter()
                .enumerate()
                .map(|(slot, c)| (c.0.to_bits() & !mask) | slot as u64),
        );
        let keys = &mut self.keys;
        for k in 1..keys.len() {
            let item = keys[k];
            let mut m = k;
            while m > 0 && item < keys[m - 1] {
                keys[m] = keys[m - 1];
                m -= 1;
            }
            keys[m] = item;
        }
        let coincident2 = coincident * coincident;
        for k in 0..self.keys.len() {
            let (d2, q, j) = self.candidates[(self.keys[k] & mask) as usize];
            if d2 <= coincident2 {
                return Err(GeometryError::CoincidentGenerators {
                    first: robot.min(j),
                    second: robot.max(j),
                    distance: d2.sqrt(),
                });
            }
            if d2 >= 4.0 * self.radius2 {
                break;
            }
            self.cut(p, q, j, merge);
        }
        self.candidates.clear();
        Ok(())
    }

    /// Clip by the bisector of `p` and generator `j` at `q`.
    #[inline]
    fn cut(&mut self, p: Point, q: Point, j: usize, merge: f64) {
        let plane = HalfPlane::bisector(p, q);
        if clip_convex(
            &self.vertices,
            &self.sources,
            &plane,
            EdgeSource::Generator(j),
            merge,
            &mut self.values,
            &mut self.tmp_vertices,
            &mut self.tmp_sources,
        ) {
            std::mem::swap(&mut self.vertices, &mut self.tmp_vertices);
            std::mem::swap(&mut self.sources, &mut self.tmp_sources);
            self.radius2 = max_dist2(&self.vertices, p);
        }
    }

    /// Clip the cell so far by `plane`, labelling the new edge `label`.
    fn clip_by(&mut self, plane: &HalfPlane, label: EdgeSource, merge: f64) {
        if clip_convex(
            &self.vertices,
            &self.sources,
            plane,
            label,
            merge,
            &mut self.values,
            &mut self.tmp_vertices,
            &mut self.tmp_sources,
        ) {
            std::mem::swap(&mut self.vertices, &mut self.tmp_vertices);
            std::mem::swap(&mut self.sources, &mut self.tmp_sources);
        }
    }

    /// Clip by every queued candidate (a site's Delaunay neighbours, which contain all
    /// of its bounded Voronoi neighbours) nearest first, stopping at the security
    /// radius. The order is by (distance², x, y), which depends on positions only.
    /// Coincident candidates have been ruled out by the caller.
    fn clip_neighbors(&mut self, p: Point, merge: f64) {
        let c = &mut self.candidates;
        for k in 1..c.len() {
            let item = c[k];
            let mut m = k;
            while m > 0 && candidate_before(&item, &c[m - 1]) {
                c[m] = c[m - 1];
                m -= 1;
            }
            c[m] = item;
        }
        for k in 0..self.candidates.len() {
            let (d2, q, j) = self.candidates[k];
            if d2 >= 4.0 * self.radius2 {
                break;
            }
            self.cut(p, q, j, merge);
        }
        self.candidates.clear();
    }

    /// The security radius `2 R_i` of the cell computed so far.
    fn security_radius(&self) -> f64 {
        2.0 * self.radius2.sqrt()
    }
}

/// Whether candidate `a` sorts before `b`: by distance², then position.
#[inline]
fn candidate_before(a: &(f64, Point, usize), b: &(f64, Point, usize)) -> bool {
    a.0.total_cmp(&b.0)
        .then_with(|| a.1.x.total_cmp(&b.1.x))
        .then_with(|| a.1.y.total_cmp(&b.1.y))
        .is_lt()
}

fn max_dist2(vertices: &[Point], p: Point) -> f64 {
    vertices
        .iter()
        .map(|&v| (v - p).norm_squared())
        .fold(0.0, f64::max)
}

/// One robot's bounded Voronoi cell, computed from the robots it knows about, with the
/// certificate that no robot it does not know about can change it.
#[derive(Debug, Clone, PartialEq)]
pub struct VoronoiCell {
    robot: usize,
    position: Point,
    vertices: Vec<Point>,
    sources: Vec<EdgeSource>,
    security_radius: f64,
    edge_tolerance: f64,
}

impl VoronoiCell {
    /// The robot this cell belongs to.
    pub fn robot(&self) -> usize {
        self.robot
    }

    /// The robot's position `p_i` (the generator).
    pub fn position(&self) -> Point {
        self.position
    }

    /// The cell `V_i` as a polygon view (counter-clockwise).
    pub fn polygon(&self) -> PolygonView<'_> {
        PolygonView::new_unchecked(&self.vertices)
    }

    /// What made each edge (edge k runs from vertex k to k + 1).
    pub fn edge_sources(&self) -> &[EdgeSource] {
        &self.sources
    }

    /// `2 R_i`, twice the distance from `p_i` to the cell's farthest vertex. Every robot
    /// nearer than this must have been a candidate for the cell to be exact; robots
    /// farther away cannot cut it.
    pub fn security_radius(&self) -> f64 {
        self.security_radius
    }

    /// The Voronoi neighbours: robots whose bisector contributes an edge of positive
    /// length (longer than `Tolerances::edge_length × scale`), sorted by index.
    pub fn neighbors(&self) -> Vec<usize> {
        let mut out = Vec::new();
        neighbors_of(
            &self.vertices,
            &self.sources,
            self.edge_tolerance,
            &mut out,
            None,
        );
        out
    }

    /// Whether the cell shares a segment of positive length with the boundary of Q.
    pub fn touches_boundary(&self) -> bool {
        touches_boundary(&self.vertices, &self.sources, self.edge_tolerance)
    }
}

/// Robot `robot`'s bounded Voronoi cell from the robots it has heard from.
///
/// `candidates` holds `(index, position)` of other robots, in any order (robot `robot`
/// itself is ignored if present). `unseen_distance` is a lower bound on the distance
/// from `position` to every robot *not* in `candidates` (`f64::INFINITY` if the list is
/// complete). The cell is returned only if it is certified: `security_radius() <=
/// unseen_distance`, so that no unseen robot can cut it. A robot running Cortés et al.'s
/// algorithm widens its communication radius until this holds.
///
/// # Errors
/// [`GeometryError::NonFiniteGenerator`] or [`GeometryError::GeneratorOutside`] for the
/// robot's own position, [`GeometryError::CoincidentGenerators`] for a candidate within
/// `Tolerances::coincident × scale`, and [`GeometryError::NotCertified`] when more robots
/// must be heard from.
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point, voronoi_cell};
/// let q = ConvexPolygon::unit_square();
/// let others = [(1, Point::new(0.75, 0.5))];
/// let cell = voronoi_cell(&q, 0, Point::new(0.25, 0.5), &others, f64::INFINITY).unwrap();
/// assert!((cell.polygon().area() - 0.5).abs() < 1e-15);
/// assert_eq!(cell.neighbors(), vec![1]);
/// ```
pub fn voronoi_cell(
    region: &ConvexPolygon,
    robot: usize,
    position: Point,
    candidates: &[(usize, Point)],
    unseen_distance: f64,
) -> Result<VoronoiCell, GeometryError> {
    let mut ws = CellWorkspace::new();
    voronoi_cell_with(
        region,
        robot,
        position,
        candidates,
        unseen_distance,
        &mut ws,
    )
}

/// [`voronoi_cell`] with caller-owned scratch space, for a control loop that recomputes
/// the cell every step.
///
/// # Errors
/// As [`voronoi_cell`].
pub fn voronoi_cell_with(
    region: &ConvexPolygon,
    robot: usize,
    position: Point,
    candidates: &[(usize, Point)],
    unseen_distance: f64,
    ws: &mut CellWorkspace,
) -> Result<VoronoiCell, GeometryError> {
    check_generator(region, robot, position)?;
    let tol = region.tolerances();
    let scale = region.scale();
    ws.reset(region, position);
    ws.candidates.clear();
    for &(j, q) in candidates {
        if j == robot {
            continue;
        }
        if !(q.x.is_finite() && q.y.is_finite()) {
            return Err(GeometryError::NonFiniteGenerator {
                index: j,
                x: q.x,
                y: q.y,
            });
        }
        ws.candidates.push(((q - position).norm_squared(), q, j));
    }
    ws.clip_candidates(
        robot,
        position,
        tol.coincident * scale,
        tol.vertex_merge * scale,
    )?;
    let security_radius = ws.security_radius();
    if security_radius > unseen_distance {
        return Err(GeometryError::NotCertified {
            robot,
            security_radius,
            unseen_distance,
        });
    }
    Ok(VoronoiCell {
        robot,
        position,
        vertices: ws.vertices.clone(),
        sources: ws.sources.clone(),
        security_radius,
        edge_tolerance: tol.edge_length * scale,
    })
}

fn check_generator(region: &ConvexPolygon, index: usize, p: Point) -> Result<(), GeometryError> {
    if !(p.x.is_finite() && p.y.is_finite()) {
        return Err(GeometryError::NonFiniteGenerator {
            index,
            x: p.x,
            y: p.y,
        });
    }
    let sd = region.signed_distance(p);
    if sd < -region.boundary_tolerance() {
        return Err(GeometryError::GeneratorOutside {
            index,
            x: p.x,
            y: p.y,
            distance: -sd,
        });
    }
    Ok(())
}

fn edge_length2(vertices: &[Point], k: usize) -> f64 {
    let k1 = if k + 1 == vertices.len() { 0 } else { k + 1 };
    (vertices[k1] - vertices[k]).norm_squared()
}

/// Append the cell's neighbours (sorted) to `out`; with `short = Some((i, list))`, also
/// push `(i, j)` to the list for every edge with j between `tol` and `2 tol` long.
fn neighbors_of(
    vertices: &[Point],
    sources: &[EdgeSource],
    tol: f64,
    out: &mut Vec<usize>,
    mut short: Option<(usize, &mut Vec<(usize, usize)>)>,
) {
    let start = out.len();
    let tol2 = tol * tol;
    let m = vertices.len();
    let sources = &sources[..m];
    for k in 0..m {
        if let EdgeSource::Generator(j) = sources[k] {
            let b = if k + 1 < m {
                vertices[k + 1]
            } else {
                vertices[0]
            };
            let len2 = (b - vertices[k]).norm_squared();
            if len2 > tol2 {
                out.push(j);
                if len2 <= 4.0 * tol2 {
                    if let Some((i, list)) = short.as_mut() {
                        list.push((*i, j));
                    }
                }
            }
        }
    }
    sort_neighbors(out, start);
}

/// The edge label of the truncating chord of [`hull_fan`] (never a real edge of Q).
const CHORD: EdgeSource = EdgeSource::Boundary(usize::MAX);

/// A hull site's cell as its fan clipped by Q: the finite circumcentres (counter-
/// clockwise from the triangle on the next hull edge to the one on the previous), closed
/// by the two Voronoi rays (perpendicular to the hull edges, outwards) cut off far
/// beyond Q by a chord. Used only when it is certainly exact: every circumcentre near Q,
/// the polygon convex and Q entirely on the inner side of the chord; otherwise (and if
/// anything of the chord survived) `false`, and the caller clips Q by the bisectors.
/// The cell is left in `ws.vertices`/`ws.sources`.
#[allow(clippy::too_many_arguments)]
fn hull_fan(
    ring: &[(Point, usize)],
    fan: &Fan,
    p: Point,
    mesh: &Mesh,
    region: &ConvexPolygon,
    merge2: f64,
    merge: f64,
    ws: &mut CellWorkspace,
) -> bool {
    let m = ring.len();
    let g = fan.ghost_at;
    if g >= m || m < 2 {
        return false;
    }
    // Finite entries from g + 1 to g - 1 (cyclic); the ring's labels are ranks.
    let before = if g == 0 { m - 1 } else { g - 1 };
    let after = if g + 1 == m { 0 } else { g + 1 };
    let (p_rank_u, w_rank) = (ring[before].1, ring[g].1);
    let (c_u, c_w) = (ring[before].0, ring[after].0);
    let (u, w) = (mesh.pos[p_rank_u], mesh.pos[w_rank]);
    let outward = |a: Point, b: Point| {
        let d = b - a;
        Vector::new(d.y, -d.x) / d.norm()
    };
    let (n_u, n_w) = (outward(u, p), outward(p, w));
    // The exterior angle at p is at most 120 degrees: the chord then lies far out.
    if n_u.dot(&n_w) < -0.5 {
        return false;
    }
    let reach = 16.0 * region.scale();
    let (f1, f2) = (c_u + n_u * reach, c_w + n_w * reach);
    let cross = |a: Vector, b: Vector| a.x * b.y - a.y * b.x;
    let chord = f2 - f1;
    if cross(f1 - c_u, chord) <= 0.0
        || cross(chord, c_w - f2) <= 0.0
        || region
            .vertices()
            .iter()
            .any(|&v| cross(chord, v - f1) <= 0.0)
    {
        return false;
    }
    ws.vertices.clear();
    ws.sources.clear();
    let mut last = Point::new(f64::NAN, f64::NAN);
    for idx in 1..m {
        let k = (g + idx) % m;
        let (c, rj) = ring[k];
        // Centres within the merge distance (nearly cocircular sites): the rays would
        // start from a merged vertex, off their bisectors by up to the merge distance,
        // and disagree with the neighbours' cells by that much along their whole
        // length. Clipping by the bisectors places those edges exactly.
        if (c - last).norm_squared() <= merge2 {
            return false;
        }
        ws.vertices.push(c);
        ws.sources.push(EdgeSource::Generator(mesh.robot[rj]));
        last = c;
    }
    ws.vertices.push(f1);
    ws.sources.push(CHORD);
    ws.vertices.push(f2);
    ws.sources.push(EdgeSource::Generator(mesh.robot[w_rank]));
    for (k, plane) in mesh.planes.iter().enumerate() {
        ws.clip_by(plane, EdgeSource::Boundary(k), merge);
    }
    ws.vertices.len() >= 3 && !ws.sources.contains(&CHORD)
}

/// Sort `out[start..]` (a cell's neighbours: about six) and drop duplicates (defensive:
/// a half-plane contributes one edge to a convex cell). Up to eight entries are padded to
/// eight and sorted by a fixed network of branch-free compare-exchanges: the order of
/// neighbour indices is random, so a comparison sort's branches would mispredict about
/// once per entry. Longer lists by insertion.
fn sort_neighbors(out: &mut Vec<usize>, start: usize) {
    let n = out.len() - start;
    let mut dup = false;
    if n <= 8 {
        // Pad with eight sentinels (a fixed-size copy: no call) and sort the first eight.
        out.extend_from_slice(&[usize::MAX; 8]);
        let mut w: [usize; 8] = out[start..start + 8].try_into().expect("eight entries");
        let [
            mut a0,
            mut a1,
            mut a2,
            mut a3,
            mut a4,
            mut a5,
            mut a6,
            mut a7,
        ] = w;
        // Batcher's 19-comparator network for eight inputs, unrolled.
        macro_rules! cx {
            ($x:ident, $y:ident) => {
                let (lo, hi) = ($x.min($y), $x.max($y));
                $x = lo;
                $y = hi;
            };
        }
        cx!(a0, a1);
        cx!(a2, a3);
        cx!(a4, a5);
        cx!(a6, a7);
        cx!(a0, a2);
        cx!(a1, a3);
        cx!(a4, a6);
        cx!(a5, a7);
        cx!(a1, a2);
        cx!(a5, a6);
        cx!(a0, a4);
        cx!(a3, a7);
        cx!(a1, a5);
        cx!(a2, a6);
        cx!(a1, a4);
        cx!(a3, a6);
        cx!(a2, a4);
        cx!(a3, a5);
        cx!(a3, a4);
        w = [a0, a1, a2, a3, a4, a5, a6, a7];
        for k in 1..8 {
            dup |= (w[k] == w[k - 1]) & (w[k] != usize::MAX);
        }
        out[start..start + 8].copy_from_slice(&w);
        out.truncate(start + n);
    } else {
        let list = &mut out[start..];
        for k in 1..n {
            let item = list[k];
            let mut m = k;
            while m > 0 && item < list[m - 1] {
                list[m] = list[m - 1];
                m -= 1;
            }
            list[m] = item;
        }
        dup = list.windows(2).any(|w| w[0] == w[1]);
    }
    if dup {
        let mut w = start;
        for r in start..out.len() {
            if w == start || out[w - 1] != out[r] {
                out[w] = out[r];
                w += 1;
            }
        }
        out.truncate(w);
    }
}

fn touches_boundary(vertices: &[Point], sources: &[EdgeSource], tol: f64) -> bool {
    sources
        .iter()
        .enumerate()
        .any(|(k, s)| matches!(s, EdgeSource::Boundary(_)) && edge_length2(vertices, k) > tol * tol)
}

/// Append the fan of circumcentres `ring` (counter-clockwise; edge k, to the next
/// centre, lies on the bisector with the site of rank `ring[k].1`, generator
/// `robot[ring[k].1]`) as a cell, merging centres
/// closer than `merge2.sqrt()` as the clipper does (the surviving vertex takes the later
/// edge's label). The cell starts at its lexicographically smallest centre, `ring[k0]`
/// (backed up to the first of a run of equal ones), so that it depends on positions
/// only, not on where the walk began. Returns `false`, appending nothing, if fewer than three vertices remain.
fn emit_fan(
    ring: &[(Point, usize)],
    mut k0: usize,
    robot: &[usize],
    merge2: f64,
    vertices: &mut Vec<Point>,
    sources: &mut Vec<EdgeSource>,
) -> bool {
    let m = ring.len();
    if m < 3 {
        return false;
    }
    let lex = |a: Point, b: Point| a.x.total_cmp(&b.x).then_with(|| a.y.total_cmp(&b.y));
    let best = ring[k0].0;
    // Back up to the start of a run of centres equal to the smallest.
    for _ in 1..m {
        let prev = if k0 == 0 { m - 1 } else { k0 - 1 };
        if lex(ring[prev].0, best).is_ne() {
            break;
        }
        k0 = prev;
    }
    let start = vertices.len();
    let mut last = Point::new(f64::NAN, f64::NAN);
    for idx in 0..m {
        let k = if k0 + idx < m { k0 + idx } else { k0 + idx - m };
        let (c, rj) = ring[k];
        let label = EdgeSource::Generator(robot[rj]);
        // (NaN for the first vertex: the comparison is false.)
        if (c - last).norm_squared() <= merge2 {
            *sources.last_mut().expect("a vertex was pushed") = label;
            continue;
        }
        vertices.push(c);
        sources.push(label);
        last = c;
    }
    // A last vertex that duplicates the first is dropped with its (degenerate) edge.
    while vertices.len() > start + 1
        && (vertices[vertices.len() - 1] - vertices[start]).norm_squared() <= merge2
    {
        vertices.pop();
        sources.pop();
    }
    if vertices.len() < start + 3 {
        vertices.truncate(start);
        sources.truncate(start);
        return false;
    }
    true
}

/// Uniform bucket grid over the region's bounding box.
#[derive(Debug, Default, Clone)]
struct Grid {
    origin: Point,
    h: f64,
    inv_h: f64,
    nx: usize,
    ny: usize,
    start: Vec<usize>,
    cursor: Vec<usize>,
    items: Vec<(Point, usize)>,
}

impl Grid {
    /// Sites per bucket the grid aims for. Two keeps the first 3×3 block (about 18
    /// candidates) large enough that the security radius is usually covered after it.
    const SITES_PER_BUCKET: f64 = 2.0;

    /// Bucket the generators (in bucket order; within a bucket in input order until
    /// [`Grid::sort_buckets`]).
    fn build(&mut self, region: &ConvexPolygon, generators: &[Point]) {
        let (lo, hi) = region.bounding_box();
        let (w, ht) = (hi.x - lo.x, hi.y - lo.y);
        let buckets = (generators.len() as f64 / Self::SITES_PER_BUCKET).max(1.0);
        let h = (w * ht / buckets)
            .sqrt()
            .max(w.max(ht) / buckets.max(1.0).sqrt() * 1e-3);
        self.origin = lo;
        self.h = h;
        self.inv_h = 1.0 / h;
        self.nx = ((w / h).ceil() as usize).clamp(1, 1 << 15);
        self.ny = ((ht / h).ceil() as usize).clamp(1, 1 << 15);
        let nb = self.nx * self.ny;
        self.start.clear();
        self.start.resize(nb + 1, 0);
        for &p in generators {
            let b = self.bucket_of(p);
            self.start[b.1 * self.nx + b.0 + 1] += 1;
        }
        for b in 0..nb {
            self.start[b + 1] += self.start[b];
        }
        self.items.clear();
        self.items.resize(generators.len(), (Point::origin(), 0));
        // Fill using a running cursor per bucket (reuse `start` shifted by one).
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[..nb]);
        for (i, &p) in generators.iter().enumerate() {
            let b = self.bucket_of(p);
            let slot = &mut self.cursor[b.1 * self.nx + b.0];
            self.items[*slot] = (p, i);
            *slot += 1;
        }
    }

    /// Bucket contents in position order (not index order), so that the candidate
    /// order, and with it every rounding, depends on positions only.
    fn sort_buckets(&mut self) {
        for b in 0..self.nx * self.ny {
            let bucket = &mut self.items[self.start[b]..self.start[b + 1]];
            if bucket.len() > 1 {
                bucket.sort_unstable_by(|a, c| {
                    a.0.x
                        .total_cmp(&c.0.x)
                        .then_with(|| a.0.y.total_cmp(&c.0.y))
                });
            }
        }
    }

    #[inline]
    fn bucket_of(&self, p: Point) -> (usize, usize) {
        let fx = ((p.x - self.origin.x) * self.inv_h).floor();
        let fy = ((p.y - self.origin.y) * self.inv_h).floor();
        let bx = (fx.max(0.0) as usize).min(self.nx - 1);
        let by = (fy.max(0.0) as usize).min(self.ny - 1);
        (bx, by)
    }

    /// A lower bound on the distance from `p` (in bucket `(bx, by)`) to every site outside
    /// the block of rings `0..=r`.
    fn unseen_distance(&self, p: Point, bx: usize, by: usize, r: usize) -> f64 {
        let mut d = f64::INFINITY;
        if bx > r {
            d = d.min(p.x - (self.origin.x + (bx - r) as f64 * self.h));
        }
        if bx + r + 1 < self.nx {
            d = d.min(self.origin.x + (bx + r + 1) as f64 * self.h - p.x);
        }
        if by > r {
            d = d.min(p.y - (self.origin.y + (by - r) as f64 * self.h));
        }
        if by + r + 1 < self.ny {
            d = d.min(self.origin.y + (by + r + 1) as f64 * self.h - p.y);
        }
        d.max(0.0)
    }

    /// Queue the sites of buckets `x0..=x1` of row `y` (clamped to the grid) that are
    /// nearer to `p` than `limit2.sqrt()`, except `skip`. A row's buckets are contiguous
    /// in `items`, so this is one slice.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn queue_row(
        &self,
        p: Point,
        x0: isize,
        x1: isize,
        y: isize,
        limit2: f64,
        skip: usize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        if y < 0 || y >= self.ny as isize {
            return;
        }
        let (x0, x1) = (x0.max(0), x1.min(self.nx as isize - 1));
        if x0 > x1 {
            return;
        }
        let row = y as usize * self.nx;
        let items = &self.items[self.start[row + x0 as usize]..self.start[row + x1 as usize + 1]];
        for &(q, j) in items {
            let d2 = (q - p).norm_squared();
            if d2 < limit2 && j != skip {
                out.push((d2, q, j));
            }
        }
    }

    /// Queue the sites of the block of rings `0..=r` around `(bx, by)`.
    fn queue_block(
        &self,
        p: Point,
        bx: usize,
        by: usize,
        r: usize,
        skip: usize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        let (bx, by, r) = (bx as isize, by as isize, r as isize);
        for y in by - r..=by + r {
            self.queue_row(p, bx - r, bx + r, y, f64::INFINITY, skip, out);
        }
    }

    /// Queue the sites of ring `r` (the buckets at Chebyshev distance exactly r) nearer
    /// than `limit2.sqrt()`, skipping rows and columns that are entirely farther.
    #[allow(clippy::too_many_arguments)]
    fn queue_ring(
        &self,
        p: Point,
        bx: usize,
        by: usize,
        r: usize,
        limit2: f64,
        skip: usize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        let (bxi, byi, ri) = (bx as isize, by as isize, r as isize);
        // Distances from p to the ring's four sides (lines), to prune whole sides.
        let left = p.x - (self.origin.x + (bxi - ri) as f64 * self.h + self.h);
        let right = self.origin.x + (bxi + ri) as f64 * self.h - p.x;
        let below = p.y - (self.origin.y + (byi - ri) as f64 * self.h + self.h);
        let above = self.origin.y + (byi + ri) as f64 * self.h - p.y;
        let near = |d: f64| d <= 0.0 || d * d < limit2;
        if near(below) {
            self.queue_row(p, bxi - ri, bxi + ri, byi - ri, limit2, skip, out);
        }
        if near(above) {
            self.queue_row(p, bxi - ri, bxi + ri, byi + ri, limit2, skip, out);
        }
        for y in byi - ri + 1..=byi + ri - 1 {
            if near(left) {
                self.queue_row(p, bxi - ri, bxi - ri, y, limit2, skip, out);
            }
            if near(right) {
                self.queue_row(p, bxi + ri, bxi + ri, y, limit2, skip, out);
            }
        }
    }
}

/// The bounded Voronoi partition `{V_1, ..., V_n}` of a convex region Q.
///
/// Cell i is `V_i = { q ∈ Q : |q - p_i| <= |q - p_j| ∀ j ≠ i }` (the paper's section II),
/// counter-clockwise, with the source of every edge; the neighbours of i are the
/// generators whose cells share an edge of positive length with V_i (longer than
/// `Tolerances::edge_length × scale(Q)`), and the relation is symmetric by construction.
///
/// Computed through the Delaunay triangulation (insertion in bucketed Hilbert order:
/// expected O(n) for well-spread generators, slower for strongly clustered ones), with
/// the bucket-grid clipping route as the fallback; see the module documentation. Cells that are fans of
/// circumcentres start at their lexicographically smallest vertex and every circumcentre
/// is computed from the positions of its triangle only, so cells do not depend on the
/// order of the generators (bit for bit, for inputs without four cocircular generators).
///
/// # Edge cases
/// - n = 1: the cell is Q; no neighbours; it touches the boundary.
/// - n = 2, collinear generators, generators on the boundary of Q (within
///   `Tolerances::boundary × scale`): handled like any other input; cells of collinear
///   generators are strips bounded by parallel bisectors.
/// - Cocircular generators (a regular lattice): the exact diagram has vertices where four
///   or more cells meet; cells touching only at such a point are not neighbours.
/// - Generators closer than `Tolerances::coincident × scale` (1e-12 relative) or equal:
///   [`GeometryError::CoincidentGenerators`] naming both indices.
/// - A generator outside Q: [`GeometryError::GeneratorOutside`]; NaN or infinite:
///   [`GeometryError::NonFiniteGenerator`]; none: [`GeometryError::NoGenerators`].
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
/// let q = ConvexPolygon::unit_square();
/// let p = [Point::new(0.25, 0.25), Point::new(0.75, 0.25), Point::new(0.5, 0.8)];
/// let v = VoronoiPartition::new(&q, &p).unwrap();
/// let total: f64 = (0..3).map(|i| v.cell(i).area()).sum();
/// assert!((total - 1.0).abs() < 1e-14);
/// assert_eq!(v.neighbors(2), &[0, 1]);
/// assert!(v.touches_boundary(0));
/// ```
#[derive(Debug, Default, Clone)]
pub struct VoronoiPartition {
    generators: Vec<Point>,
    vertices: Vec<Point>,
    sources: Vec<EdgeSource>,
    /// Cell i is `slots[slot_of[i]]`: cells are stored in the order they were computed
    /// (Hilbert or bucket order), so that the passes over them, and over neighbouring
    /// cells, run through nearby memory.
    slots: Vec<Slot>,
    slot_of: Vec<usize>,
    neighbors: Vec<usize>,
    grid: Grid,
    work: CellWorkspace,
    mesh: Mesh,
    ring: Vec<(Point, usize)>,
    /// Pairs (i, j) where cell i's edge with j is between one and two edge tolerances
    /// long (the Delaunay route's candidates for an asymmetric neighbour relation).
    short: Vec<(usize, usize)>,
    /// Neighbour pairs (a, b) to add (b to a's list), and the buffer the lists are
    /// rebuilt in.
    missing: Vec<(usize, usize)>,
    rebuilt: Vec<usize>,
}

/// Where one cell's data is: `vertices[cell.0..cell.1]`, `neighbors[nbr.0..nbr.1]`.
#[derive(Debug, Default, Clone, Copy)]
struct Slot {
    robot: usize,
    cell: (usize, usize),
    nbr: (usize, usize),
    touches_boundary: bool,
}

/// Below this many generators the bucket-grid route is used: the triangulation's fixed
/// costs do not pay off (measured: see `benches/voronoi.rs`).
const DELAUNAY_MIN_GENERATORS: usize = 3;

impl VoronoiPartition {
    /// The partition of `region` for `generators`. See the type's documentation.
    ///
    /// # Errors
    /// See the type's *Edge cases*.
    pub fn new(region: &ConvexPolygon, generators: &[Point]) -> Result<Self, GeometryError> {
        let mut v = Self::default();
        v.recompute(region, generators)?;
        Ok(v)
    }

    /// Recompute in place for new generator positions, reusing every buffer, the
    /// triangulation's included (a control loop calls this each step and allocates
    /// nothing once warm, for the same number of generators and region; the Hilbert
    /// order of the buckets is recomputed, once, when either changes).
    ///
    /// # Errors
    /// As [`VoronoiPartition::new`]. On error the partition is left empty.
    pub fn recompute(
        &mut self,
        region: &ConvexPolygon,
        generators: &[Point],
    ) -> Result<(), GeometryError> {
        let result = self.compute(region, generators);
        if result.is_err() {
            self.clear();
        }
        result
    }

    fn clear(&mut self) {
        self.generators.clear();
        self.vertices.clear();
        self.sources.clear();
        self.slots.clear();
        self.slot_of.clear();
        self.neighbors.clear();
    }

    fn compute(
        &mut self,
        region: &ConvexPolygon,
        generators: &[Point],
    ) -> Result<(), GeometryError> {
        self.clear();
        if generators.is_empty() {
            return Err(GeometryError::NoGenerators);
        }
        // Quick test: inside every edge line means inside Q. The exact check, which also
        // names the error, only for the points that fail it (outside, on the boundary,
        // or not finite).
        self.mesh.set_region(region);
        for (i, &p) in generators.iter().enumerate() {
            if !self.mesh.planes.iter().all(|pl| pl.value(p) <= 0.0) {
                check_generator(region, i, p)?;
            }
        }
        let tol = *region.tolerances();
        let scale = region.scale();
        let (coincident, merge, edge_tol) = (
            tol.coincident * scale,
            tol.vertex_merge * scale,
            tol.edge_length * scale,
        );
        self.generators.extend_from_slice(generators);
        let n = generators.len();
        self.slot_of.resize(n, 0);
        // Capacity for every output: a bounded cell has at most (its Voronoi degree +
        // the number of Q's edges it meets + 1) vertices, the degrees of a planar Voronoi
        // diagram sum to less than 6n, and Q's edges are split among at most n + k
        // cells. Reserving the bound once keeps `recompute` free of allocation when the
        // configuration changes (no reallocation when one step needs a few more vertices
        // than the last). Scratch lists get room for cells of high degree.
        let k = region.vertices().len();
        self.vertices.reserve(8 * n + 2 * k + 16);
        self.sources.reserve(8 * n + 2 * k + 16);
        self.neighbors.reserve(6 * n + 16);
        self.rebuilt.reserve(6 * n + 16);
        self.slots.reserve(n);
        self.ring.reserve(64);
        self.short.reserve(64);
        self.missing.reserve(64);
        self.short.clear();
        let fast = n >= DELAUNAY_MIN_GENERATORS
            && self.mesh.build(region, generators, coincident)
            && self.compute_from_mesh(region, merge, edge_tol);
        if fast {
            // Only an edge within rounding of the tolerance can be seen from one side
            // only: one seen longer than twice the tolerance from i is longer than the
            // tolerance from j too (vertex errors are orders of magnitude smaller).
            self.missing.clear();
            for &(i, j) in &self.short {
                if self.neighbors(j).binary_search(&i).is_err() {
                    self.missing.push((j, i));
                }
            }
            self.add_missing_neighbors();
        } else {
            self.vertices.clear();
            self.sources.clear();
            self.neighbors.clear();
            self.slots.clear();
            self.compute_from_grid(region, coincident, merge, edge_tol)?;
            self.symmetrise_neighbors();
        }
        Ok(())
    }

    /// The Delaunay route (see [`crate::delaunay`]). A site's cell is
    /// - interior, every circumcentre inside Q: the fan of its circumcentres;
    /// - interior, every circumcentre within `scale` of Q's bounding box (so accurate):
    ///   the fan clipped by Q's edges;
    /// - otherwise (on the hull, or a sliver's far circumcentre): Q clipped by the
    ///   bisectors of its Delaunay neighbours.
    ///
    /// Sites are taken in rank (Hilbert) order, so that consecutive sites, their
    /// triangles and their cells are near each other in memory. Returns `false` (output
    /// incomplete) if the mesh turns out inconsistent.
    fn compute_from_mesh(&mut self, region: &ConvexPolygon, merge: f64, edge_tol: f64) -> bool {
        let n = self.generators.len();
        let mesh = &self.mesh;
        let ws = &mut self.work;
        let ring = &mut self.ring;
        let limit = mesh.centres.len();
        let merge2 = merge * merge;
        for r in 0..n {
            let (p, i) = (mesh.pos[r], mesh.robot[r]);
            ring.clear();
            let Some(fan) = mesh.fan(r, ring, limit) else {
                return false;
            };
            let start = self.vertices.len();
            let mut done = false;
            let mut touches = true;
            if !fan.on_hull && fan.outside == 0 {
                done = emit_fan(
                    ring,
                    fan.smallest,
                    &mesh.robot,
                    merge2,
                    &mut self.vertices,
                    &mut self.sources,
                );
                touches = !done;
            } else if !fan.on_hull && fan.all_near {
                ws.vertices.clear();
                ws.sources.clear();
                if emit_fan(
                    ring,
                    fan.smallest,
                    &mesh.robot,
                    merge2,
                    &mut ws.vertices,
                    &mut ws.sources,
                ) {
                    // Only the edges of Q that some centre is not inside of can cut.
                    for (k, plane) in mesh.planes.iter().enumerate() {
                        if fan.outside == u32::MAX || fan.outside & (1 << (k & 31)) != 0 {
                            ws.clip_by(plane, EdgeSource::Boundary(k), merge);
                        }
                    }
                    if ws.vertices.len() >= 3 {
                        self.vertices.extend_from_slice(&ws.vertices);
                        self.sources.extend_from_slice(&ws.sources);
                        done = true;
                    }
                }
            }
            if !done && fan.on_hull && fan.all_near {
                done = hull_fan(ring, &fan, p, mesh, region, merge2, merge, ws);
                if done {
                    self.vertices.extend_from_slice(&ws.vertices);
                    self.sources.extend_from_slice(&ws.sources);
                }
            }
            if !done {
                ws.reset(region, p);
                for &(_, rj) in ring.iter() {
                    let q = mesh.pos[rj];
                    ws.candidates
                        .push(((q - p).norm_squared(), q, mesh.robot[rj]));
                }
                ws.clip_neighbors(p, merge);
                self.vertices.extend_from_slice(&ws.vertices);
                self.sources.extend_from_slice(&ws.sources);
            }
            let (vs, ss) = (&self.vertices[start..], &self.sources[start..]);
            let nstart = self.neighbors.len();
            neighbors_of(
                vs,
                ss,
                edge_tol,
                &mut self.neighbors,
                Some((i, &mut self.short)),
            );
            self.slot_of[i] = self.slots.len();
            self.slots.push(Slot {
                robot: i,
                cell: (start, self.vertices.len()),
                nbr: (nstart, self.neighbors.len()),
                touches_boundary: touches && touches_boundary(vs, ss, edge_tol),
            });
        }
        true
    }

    /// The bucket-grid route: every cell is Q clipped by the sites within its security
    /// radius, found ring by ring.
    fn compute_from_grid(
        &mut self,
        region: &ConvexPolygon,
        coincident: f64,
        merge: f64,
        edge_tol: f64,
    ) -> Result<(), GeometryError> {
        self.grid.build(region, &self.generators);
        self.grid.sort_buckets();
        let grid = &self.grid;
        let ws = &mut self.work;
        // Sites in bucket order: neighbouring sites' buckets stay in cache.
        for &(p, i) in &grid.items {
            ws.reset(region, p);
            let (bx, by) = grid.bucket_of(p);
            // Rings 0 and 1 together first, then one ring at a time, each filtered by
            // the security radius of the cell so far. Coincident generators are always
            // in rings 0..=1 (they share or neighbour a bucket), so they are always seen.
            grid.queue_block(p, bx, by, 1, i, &mut ws.candidates);
            ws.clip_candidates(i, p, coincident, merge)?;
            let mut r = 1;
            while grid.unseen_distance(p, bx, by, r) < ws.security_radius() {
                r += 1;
                grid.queue_ring(p, bx, by, r, 4.0 * ws.radius2, i, &mut ws.candidates);
                ws.clip_candidates(i, p, coincident, merge)?;
            }
            let start = self.vertices.len();
            self.vertices.extend_from_slice(&ws.vertices);
            self.sources.extend_from_slice(&ws.sources);
            let nstart = self.neighbors.len();
            neighbors_of(
                &ws.vertices,
                &ws.sources,
                edge_tol,
                &mut self.neighbors,
                None,
            );
            self.slot_of[i] = self.slots.len();
            self.slots.push(Slot {
                robot: i,
                cell: (start, self.vertices.len()),
                nbr: (nstart, self.neighbors.len()),
                touches_boundary: touches_boundary(&ws.vertices, &ws.sources, edge_tol),
            });
        }
        Ok(())
    }

    /// Make the neighbour relation symmetric: an edge whose length is within rounding of
    /// the tolerance may be seen from one side only. The pair is then a neighbour pair
    /// for both (the longer view wins). The common case (already symmetric) costs one
    /// scan of the small lists and allocates nothing.
    fn symmetrise_neighbors(&mut self) {
        self.missing.clear();
        // In storage order: a cell's neighbours are stored nearby.
        for slot in &self.slots {
            let i = slot.robot;
            for &j in &self.neighbors[slot.nbr.0..slot.nbr.1] {
                if self.neighbors(j).binary_search(&i).is_err() {
                    self.missing.push((j, i));
                }
            }
        }
        self.add_missing_neighbors();
    }

    /// Add the neighbour pairs `(a, b)` in `self.missing` (b becomes a neighbour of a),
    /// rebuilding the neighbour lists in a reused buffer.
    fn add_missing_neighbors(&mut self) {
        if self.missing.is_empty() {
            return;
        }
        // By the slot of a, so that the additions are met in storage order.
        let slot_of = &self.slot_of;
        self.missing.sort_unstable_by_key(|&(a, b)| (slot_of[a], b));
        self.rebuilt.clear();
        let mut m = 0;
        for slot in &mut self.slots {
            let start = self.rebuilt.len();
            self.rebuilt
                .extend_from_slice(&self.neighbors[slot.nbr.0..slot.nbr.1]);
            while m < self.missing.len() && self.missing[m].0 == slot.robot {
                self.rebuilt.push(self.missing[m].1);
                m += 1;
            }
            sort_neighbors(&mut self.rebuilt, start);
            slot.nbr = (start, self.rebuilt.len());
        }
        std::mem::swap(&mut self.neighbors, &mut self.rebuilt);
    }

    /// Number of cells (= generators).
    pub fn len(&self) -> usize {
        self.generators.len()
    }

    /// Whether there are no cells (only after a failed `recompute`).
    pub fn is_empty(&self) -> bool {
        self.generators.is_empty()
    }

    /// The generators `p_i`, in input order.
    pub fn generators(&self) -> &[Point] {
        &self.generators
    }

    /// Cell `V_i`, counter-clockwise.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn cell(&self, i: usize) -> PolygonView<'_> {
        let (a, b) = self.slots[self.slot_of[i]].cell;
        PolygonView::new_unchecked(&self.vertices[a..b])
    }

    /// Cell `V_i` as an owned, re-validated [`ConvexPolygon`] (edges shorter than the
    /// merge tolerance and collinear vertices removed).
    ///
    /// # Errors
    /// Only if the cell is degenerate, which the partition's checks rule out.
    pub fn cell_polygon(&self, i: usize) -> Result<ConvexPolygon, GeometryError> {
        ConvexPolygon::new(self.cell(i).vertices())
    }

    /// What made each edge of cell i (edge k runs from vertex k to k + 1).
    pub fn edge_sources(&self, i: usize) -> &[EdgeSource] {
        let (a, b) = self.slots[self.slot_of[i]].cell;
        &self.sources[a..b]
    }

    /// The Voronoi neighbours of i, sorted by index.
    pub fn neighbors(&self, i: usize) -> &[usize] {
        let (a, b) = self.slots[self.slot_of[i]].nbr;
        &self.neighbors[a..b]
    }

    /// Whether cell i shares a segment of positive length with the boundary of Q.
    pub fn touches_boundary(&self, i: usize) -> bool {
        self.slots[self.slot_of[i]].touches_boundary
    }

    /// The length of the edge cells i and j share (0 when they are not neighbours).
    /// Used to weight consensus between neighbours.
    pub fn shared_edge_length(&self, i: usize, j: usize) -> f64 {
        let v = self.cell(i).vertices();
        self.edge_sources(i)
            .iter()
            .enumerate()
            .filter(|(_, s)| **s == EdgeSource::Generator(j))
            .map(|(k, _)| edge_length2(v, k).sqrt())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::sort_neighbors;

    #[test]
    fn small_sort_sorts() {
        let check = |v: Vec<usize>| {
            let mut out = vec![7, 7];
            out.extend_from_slice(&v);
            let mut w = v.clone();
            sort_neighbors(&mut out, 2);
            w.sort_unstable();
            w.dedup();
            assert_eq!(out[..2], [7, 7]);
            assert_eq!(out[2..], w[..]);
        };
        // Every 0/1 input of every length up to 8 (the 0-1 principle), distinct and
        // repeated entries, and longer lists.
        for n in 0..=8usize {
            for bits in 0..1u32 << n {
                check((0..n).map(|k| ((bits >> k) & 1) as usize).collect());
                check((0..n).map(|k| 2 * k + ((bits >> k) & 1) as usize).collect());
            }
        }
        check((0..40).map(|k| (k * 7919) % 41).collect());
        check((0..40).map(|k| (k * 7919) % 13).collect());
    }
}
