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
        self.candidates.sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.x.total_cmp(&b.1.x))
                .then(a.1.y.total_cmp(&b.1.y))
        });
        let coincident2 = coincident * coincident;
        for c in 0..self.candidates.len() {
            let (d2, q, j) = self.candidates[c];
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

fn edge_length(vertices: &[Point], k: usize) -> f64 {
    (vertices[(k + 1) % vertices.len()] - vertices[k]).norm()
}

fn neighbors_of(vertices: &[Point], sources: &[EdgeSource], tol: f64, out: &mut Vec<usize>) {
    let start = out.len();
    for (k, s) in sources.iter().enumerate() {
        if let EdgeSource::Generator(j) = *s {
            if edge_length(vertices, k) > tol {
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
        .any(|(k, s)| matches!(s, EdgeSource::Boundary(_)) && edge_length(vertices, k) > tol)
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
        let mut cursor: Vec<usize> = self.start[..nb].to_vec();
        for (i, &p) in generators.iter().enumerate() {
            let b = self.bucket_of(p);
            let slot = &mut cursor[b.1 * self.nx + b.0];
            self.items[*slot] = (p, i);
            *slot += 1;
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

    #[inline]
    fn bucket(&self, bx: usize, by: usize) -> &[(Point, usize)] {
        let b = by * self.nx + bx;
        &self.items[self.start[b]..self.start[b + 1]]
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

    /// Queue the sites of ring `r` around `(bx, by)` (all buckets at Chebyshev distance r).
    fn queue_ring(
        &self,
        p: Point,
        bx: usize,
        by: usize,
        r: usize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        let (x0, x1) = (bx as isize - r as isize, bx as isize + r as isize);
        let (y0, y1) = (by as isize - r as isize, by as isize + r as isize);
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        let take = |x: isize, y: isize, out: &mut Vec<(f64, Point, usize)>| {
            if (0..nx).contains(&x) && (0..ny).contains(&y) {
                for &(q, j) in self.bucket(x as usize, y as usize) {
                    out.push(((q - p).norm_squared(), q, j));
                }
            }
        };
        if r == 0 {
            take(x0, y0, out);
            return;
        }
        // Bottom and top rows in full, then the left and right columns between them.
        for x in x0.max(0)..=x1.min(nx - 1) {
            take(x, y0, out);
            take(x, y1, out);
        }
        for y in (y0 + 1).max(0)..=(y1 - 1).min(ny - 1) {
            take(x0, y, out);
            take(x1, y, out);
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
    cell_start: Vec<usize>,
    neighbor_start: Vec<usize>,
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
        self.cell_start.clear();
        self.neighbor_start.clear();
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
        self.cell_start.push(0);
        self.neighbor_start.push(0);
        let grid = &self.grid;
        let ws = &mut self.work;
        for (i, &p) in generators.iter().enumerate() {
            ws.reset(region, p);
            let (bx, by) = grid.bucket_of(p);
            let mut r = 1;
            // Rings 0 and 1 together first, then one ring at a time.
            grid.queue_ring(p, bx, by, 0, &mut ws.candidates);
            grid.queue_ring(p, bx, by, 1, &mut ws.candidates);
            remove_self(&mut ws.candidates, i);
            ws.clip_candidates(i, p, coincident, merge)?;
            while grid.unseen_distance(p, bx, by, r) < ws.security_radius() {
                r += 1;
                grid.queue_ring(p, bx, by, r, &mut ws.candidates);
                ws.clip_candidates(i, p, coincident, merge)?;
            }
            self.vertices.extend_from_slice(&ws.vertices);
            self.sources.extend_from_slice(&ws.sources);
            self.cell_start.push(self.vertices.len());
            neighbors_of(&ws.vertices, &ws.sources, edge_tol, &mut self.neighbors);
            self.neighbor_start.push(self.neighbors.len());
            self.touches_boundary
                .push(touches_boundary(&ws.vertices, &ws.sources, edge_tol));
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
            for &j in &self.neighbors[self.neighbor_start[i]..self.neighbor_start[i + 1]] {
                let nj = &self.neighbors[self.neighbor_start[j]..self.neighbor_start[j + 1]];
                if nj.binary_search(&i).is_err() {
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
        self.neighbor_start.clear();
        self.neighbor_start.push(0);
        for mut l in lists {
            l.sort_unstable();
            l.dedup();
            self.neighbors.extend_from_slice(&l);
            self.neighbor_start.push(self.neighbors.len());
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
        PolygonView::new_unchecked(&self.vertices[self.cell_start[i]..self.cell_start[i + 1]])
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
        &self.sources[self.cell_start[i]..self.cell_start[i + 1]]
    }

    /// The Voronoi neighbours of i, sorted by index.
    pub fn neighbors(&self, i: usize) -> &[usize] {
        &self.neighbors[self.neighbor_start[i]..self.neighbor_start[i + 1]]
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
            .map(|(k, _)| edge_length(v, k))
            .sum()
    }
}

fn remove_self(candidates: &mut Vec<(f64, Point, usize)>, i: usize) {
    candidates.retain(|c| c.2 != i);
}
