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
//! The global partition finds those robots with a uniform bucket grid (about two
//! generators per bucket), which makes it expected O(n) after an O(n) bucket sort.

use crate::clip::{HalfPlane, clip_convex};
use crate::polygon::PolygonView;
use crate::{ConvexPolygon, GeometryError, Point};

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
        self.candidates.clear();
        Ok(())
    }

    /// The security radius `2 R_i` of the cell computed so far.
    fn security_radius(&self) -> f64 {
        2.0 * self.radius2.sqrt()
    }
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
        neighbors_of(&self.vertices, &self.sources, self.edge_tolerance, &mut out);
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
    voronoi_cell_with(region, robot, position, candidates, unseen_distance, &mut ws)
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

fn neighbors_of(vertices: &[Point], sources: &[EdgeSource], tol: f64, out: &mut Vec<usize>) {
    let start = out.len();
    for (k, s) in sources.iter().enumerate() {
        if let EdgeSource::Generator(j) = *s {
            if edge_length2(vertices, k) > tol * tol {
                out.push(j);
            }
        }
    }
    out[start..].sort_unstable();
    // A half-plane contributes one edge to a convex cell; dedup is defensive only.
    let mut w = start;
    for r in start..out.len() {
        if w == start || out[w - 1] != out[r] {
            out[w] = out[r];
            w += 1;
        }
    }
    out.truncate(w);
}

fn touches_boundary(vertices: &[Point], sources: &[EdgeSource], tol: f64) -> bool {
    sources
        .iter()
        .enumerate()
        .any(|(k, s)| matches!(s, EdgeSource::Boundary(_)) && edge_length2(vertices, k) > tol * tol)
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

    fn build(&mut self, region: &ConvexPolygon, generators: &[Point]) {
        let (lo, hi) = region.bounding_box();
        let (w, ht) = (hi.x - lo.x, hi.y - lo.y);
        let buckets = (generators.len() as f64 / Self::SITES_PER_BUCKET).max(1.0);
        let h = (w * ht / buckets).sqrt().max(w.max(ht) / buckets.max(1.0).sqrt() * 1e-3);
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
        // Bucket contents in position order (not index order), so that the candidate
        // order, and with it every rounding, depends on positions only.
        for b in 0..nb {
            let bucket = &mut self.items[self.start[b]..self.start[b + 1]];
            if bucket.len() > 1 {
                bucket.sort_unstable_by(|a, c| a.0.x.total_cmp(&c.0.x).then_with(|| a.0.y.total_cmp(&c.0.y)));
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
    fn queue_block(&self, p: Point, bx: usize, by: usize, r: usize, skip: usize, out: &mut Vec<(f64, Point, usize)>) {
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
    /// `vertices[cell_range[i].0..cell_range[i].1]` is cell i (cells are stored in the
    /// order they were computed, which is bucket order, for memory locality).
    cell_range: Vec<(usize, usize)>,
    neighbor_range: Vec<(usize, usize)>,
    neighbors: Vec<usize>,
    touches_boundary: Vec<bool>,
    grid: Grid,
    work: CellWorkspace,
}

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

    /// Recompute in place for new generator positions, reusing every buffer (a control
    /// loop calls this each step and allocates nothing once warm).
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
        self.cell_range.clear();
        self.neighbor_range.clear();
        self.neighbors.clear();
        self.touches_boundary.clear();
    }

    fn compute(&mut self, region: &ConvexPolygon, generators: &[Point]) -> Result<(), GeometryError> {
        self.clear();
        if generators.is_empty() {
            return Err(GeometryError::NoGenerators);
        }
        for (i, &p) in generators.iter().enumerate() {
            check_generator(region, i, p)?;
        }
        let tol = *region.tolerances();
        let scale = region.scale();
        let (coincident, merge, edge_tol) = (
            tol.coincident * scale,
            tol.vertex_merge * scale,
            tol.edge_length * scale,
        );
        self.generators.extend_from_slice(generators);
        self.grid.build(region, generators);
        let n = generators.len();
        self.cell_range.resize(n, (0, 0));
        self.neighbor_range.resize(n, (0, 0));
        self.touches_boundary.resize(n, false);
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
            self.cell_range[i] = (start, self.vertices.len());
            let start = self.neighbors.len();
            neighbors_of(&ws.vertices, &ws.sources, edge_tol, &mut self.neighbors);
            self.neighbor_range[i] = (start, self.neighbors.len());
            self.touches_boundary[i] = touches_boundary(&ws.vertices, &ws.sources, edge_tol);
        }
        self.symmetrise_neighbors();
        Ok(())
    }

    /// Make the neighbour relation symmetric: an edge whose length is within rounding of
    /// the tolerance may be seen from one side only. The pair is then a neighbour pair
    /// for both (the longer view wins). The common case (already symmetric) costs one
    /// scan of the small lists and allocates nothing.
    fn symmetrise_neighbors(&mut self) {
        let n = self.generators.len();
        let mut missing: Vec<(usize, usize)> = Vec::new();
        for i in 0..n {
            for &j in self.neighbors(i) {
                if self.neighbors(j).binary_search(&i).is_err() {
                    missing.push((j, i));
                }
            }
        }
        if missing.is_empty() {
            return;
        }
        let mut lists: Vec<Vec<usize>> = (0..n).map(|i| self.neighbors(i).to_vec()).collect();
        for (a, b) in missing {
            lists[a].push(b);
        }
        self.neighbors.clear();
        for (i, mut l) in lists.into_iter().enumerate() {
            l.sort_unstable();
            l.dedup();
            let start = self.neighbors.len();
            self.neighbors.extend_from_slice(&l);
            self.neighbor_range[i] = (start, self.neighbors.len());
        }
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
        let (a, b) = self.cell_range[i];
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
        let (a, b) = self.cell_range[i];
        &self.sources[a..b]
    }

    /// The Voronoi neighbours of i, sorted by index.
    pub fn neighbors(&self, i: usize) -> &[usize] {
        let (a, b) = self.neighbor_range[i];
        &self.neighbors[a..b]
    }

    /// Whether cell i shares a segment of positive length with the boundary of Q.
    pub fn touches_boundary(&self, i: usize) -> bool {
        self.touches_boundary[i]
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

