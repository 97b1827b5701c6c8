//! The bounded Voronoi partition of Q: its storage, the choice of route, the neighbour
//! relation made symmetric, and the accessors.

use super::EdgeSource;
use super::block::{CellBlock, Slot};
use super::cell::check_generator;
use super::edges::edge_length2;
use super::from_grid::Grid;
use crate::delaunay::{Mesh, Unusable};
use crate::polygon::PolygonView;
use crate::{ConvexPolygon, GeometryError, Point};
use rayon::prelude::*;

/// The bounded Voronoi partition `{V_1, ..., V_n}` of a convex region Q.
///
/// Cell i is `V_i = { q ∈ Q : |q - p_i| <= |q - p_j| ∀ j ≠ i }` (the paper's section II),
/// counter-clockwise, with the source of every edge; the neighbours of i are the
/// generators whose cells share an edge of positive length with V_i (longer than
/// `Tolerances::edge_length × scale(Q)`), and the relation is symmetric by construction.
///
/// Computed through the Delaunay triangulation (insertion in bucketed Hilbert order, or
/// along the principal axis of nearly collinear generators: expected O(n) for
/// well-spread generators), carried from one [`VoronoiPartition::recompute`] to the
/// next when only the positions change ([`Triangulation`]), with the collinear route for
/// generators on one line and the bucket-grid clipping route as the fallback; see the
/// module documentation and [`Route`]. Cells that are fans of circumcentres start at
/// their lexicographically smallest vertex and every circumcentre is computed from the
/// positions of its triangle only, so cells do not depend on the order of the
/// generators (bit for bit, for inputs without four cocircular generators), nor on the
/// number of threads (the parallel passes run in fixed blocks).
///
/// # Edge cases
/// - n = 1: the cell is Q; no neighbours; it touches the boundary.
/// - n = 2, collinear generators, generators on the boundary of Q (within
///   `Tolerances::boundary × scale`): handled like any other input; cells of collinear
///   generators are strips bounded by parallel bisectors (O(n log n): sorted along the
///   line), cells of generators collinear up to rounding come from the triangulation.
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
    pub(super) generators: Vec<Point>,
    /// The cells, in blocks of consecutive cells (Hilbert rank order for the Delaunay
    /// route, bucket or line order for the others), so that the passes over them, and
    /// over neighbouring cells, run through nearby memory; `blocks[..used]` hold the
    /// current ones (the rest keep their memory for later).
    pub(super) blocks: Vec<CellBlock>,
    pub(super) used: usize,
    /// Cell i is `blocks[slot_of[i].0].slots[slot_of[i].1]`.
    pub(super) slot_of: Vec<(u32, u32)>,
    pub(super) grid: Grid,
    pub(super) mesh: Mesh,
    /// The generators in order along their line (the collinear route).
    pub(super) line: Vec<(Point, usize)>,
    /// Neighbour pairs to add, as (block, slot, neighbour), sorted before use.
    pub(super) missing: Vec<(u32, u32, usize)>,
    /// The region the mesh was last built or updated for (an update needs the same).
    pub(super) mesh_region: Vec<Point>,
    pub(super) triangulation: Triangulation,
    /// The mesh build whose ranks `slot_of` was made from (the Delaunay route).
    pub(super) indexed_epoch: Option<u64>,
    pub(super) route: Route,
}

/// Which route computed the cells (see the module documentation and
/// `spec/geometry.md`).
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// No cells (before the first computation, or after an error).
    #[default]
    None,
    /// A fresh Delaunay triangulation: cells from its fans and neighbours.
    Delaunay,
    /// The last Delaunay triangulation carried to the new positions.
    CarriedDelaunay,
    /// Every generator on one line: slabs between neighbours along it.
    Collinear,
    /// The bucket grid and clipping (fewer than three generators, or the triangulation's
    /// safety net).
    Grid,
}

/// How [`VoronoiPartition::recompute`] gets its Delaunay triangulation.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub enum Triangulation {
    /// Carry the last triangulation to the new positions when the number of generators
    /// and the region are unchanged (robots moving by `dt · u` between steps): the
    /// unsafe vertices are removed and inserted again, Lawson's flips do the rest, and a
    /// rebuild is the fallback. The cells are those of a fresh triangulation, bit for
    /// bit, wherever no four generators are cocircular; where some are (a lattice), the
    /// triangulation, and with it the rounding of the cells, may depend on the earlier
    /// positions.
    #[default]
    Carried,
    /// Triangulate afresh on every call: the cells never depend on earlier calls.
    Fresh,
}

/// Below this many generators the input checks run on the calling thread.
const PARALLEL_MIN_GENERATORS: usize = 8192;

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
        let result = on_pool(generators.len(), || self.compute(region, generators));
        if result.is_err() {
            self.clear();
        }
        result
    }

    /// Choose how later recomputes get their triangulation (see [`Triangulation`];
    /// [`Triangulation::Carried`] by default).
    pub fn set_triangulation(&mut self, triangulation: Triangulation) {
        self.triangulation = triangulation;
    }

    /// Which route computed the current cells.
    pub fn route(&self) -> Route {
        self.route
    }

    fn clear(&mut self) {
        self.route = Route::None;
        self.generators.clear();
        self.slot_of.clear();
        self.indexed_epoch = None;
        for block in &mut self.blocks[..self.used] {
            block.reset(0, 0);
        }
        self.used = 0;
    }

    /// `used` blocks, the first `used` of them reset for `sites_per_block` cells each in
    /// a region of `k` edges.
    pub(super) fn use_blocks(&mut self, used: usize, sites_per_block: usize, k: usize) {
        if self.blocks.len() < used {
            self.blocks.resize_with(used, CellBlock::default);
        }
        for block in &mut self.blocks[..used] {
            block.reset(sites_per_block, k);
        }
        self.used = used;
    }

    fn compute(
        &mut self,
        region: &ConvexPolygon,
        generators: &[Point],
    ) -> Result<(), GeometryError> {
        // (Not `clear`: the cells' slots are kept, and reused when the ranks are.)
        self.generators.clear();
        self.used = 0;
        self.route = Route::None;
        if generators.is_empty() {
            return Err(GeometryError::NoGenerators);
        }
        // Quick test: inside every edge line means inside Q. The exact check, which also
        // names the error, only for the points that fail it (outside, on the boundary,
        // or not finite).
        // In parallel for many generators; the first bad one by index is reported.
        self.mesh.set_region(region);
        let planes = &self.mesh.planes;
        let bad = |(i, &p): (usize, &Point)| {
            !planes.iter().all(|pl| pl.value(p) <= 0.0) && check_generator(region, i, p).is_err()
        };
        let first_bad = if generators.len() < PARALLEL_MIN_GENERATORS {
            generators.iter().enumerate().find(|&g| bad(g))
        } else {
            generators
                .par_iter()
                .enumerate()
                .with_min_len(crate::min_items_per_task(PARALLEL_MIN_GENERATORS / 2))
                .find_first(|&g| bad(g))
        };
        if let Some((i, &p)) = first_bad {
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
        let n = generators.len();
        self.slot_of.resize(n, (0, 0));
        if n >= DELAUNAY_MIN_GENERATORS && !grid_forced() {
            // Carry the last triangulation to the new positions when it was made for the
            // same region (and, checked by the update, the same number of generators);
            // else, or when the update gives up or its result fails the cell pass's
            // check, triangulate afresh.
            let mut carry = self.triangulation == Triangulation::Carried
                && self.mesh_region.as_slice() == region.vertices();
            loop {
                let outcome = if carry {
                    self.mesh.update(region, generators, coincident)
                } else {
                    self.mesh.build(region, generators, coincident)
                };
                self.mesh_region.clear();
                if outcome.is_ok() {
                    self.mesh_region.extend_from_slice(region.vertices());
                }
                match outcome {
                    Ok(()) => {
                        if self.cells_from_mesh(region, merge, edge_tol) {
                            // A carried triangulation keeps the ranks, so the cells are
                            // where they were.
                            if self.indexed_epoch != Some(self.mesh.epoch) {
                                self.index_slots();
                                self.indexed_epoch = Some(self.mesh.epoch);
                            }
                            self.symmetrise_short();
                            self.route = if carry {
                                Route::CarriedDelaunay
                            } else {
                                Route::Delaunay
                            };
                            return Ok(());
                        }
                        if !carry {
                            break;
                        }
                        self.mesh_region.clear();
                    }
                    Err(Unusable::Other) if carry => {}
                    Err(Unusable::Collinear) => {
                        self.cells_from_line(region, coincident, merge, edge_tol)?;
                        self.index_slots();
                        self.symmetrise_neighbors();
                        self.route = Route::Collinear;
                        return Ok(());
                    }
                    Err(Unusable::Coincident(a, b)) => {
                        return Err(GeometryError::CoincidentGenerators {
                            first: a.min(b),
                            second: a.max(b),
                            distance: (generators[a] - generators[b]).norm(),
                        });
                    }
                    Err(Unusable::Other) => break,
                }
                carry = false;
            }
        }
        self.cells_from_grid(region, coincident, merge, edge_tol)?;
        self.index_slots();
        self.symmetrise_neighbors();
        self.route = Route::Grid;
        Ok(())
    }

    /// `slot_of` from the blocks (for a route other than the mesh's, or a new mesh).
    fn index_slots(&mut self) {
        self.indexed_epoch = None;
        for (c, block) in self.blocks[..self.used].iter().enumerate() {
            for (s, slot) in block.slots.iter().enumerate() {
                self.slot_of[slot.robot] = (c as u32, s as u32);
            }
        }
    }

    /// The Delaunay route's symmetry check: only an edge within rounding of the
    /// tolerance can be seen from one side only, and one seen longer than twice the
    /// tolerance from i is longer than the tolerance from j too (vertex errors are
    /// orders of magnitude smaller), so only the recorded near-tolerance pairs are
    /// checked.
    fn symmetrise_short(&mut self) {
        self.missing.clear();
        for block in &self.blocks[..self.used] {
            for &(i, j) in &block.short {
                if self.neighbors(j).binary_search(&i).is_err() {
                    let (c, s) = self.slot_of[j];
                    self.missing.push((c, s, i));
                }
            }
        }
        self.add_missing_neighbors();
    }

    /// Make the neighbour relation symmetric: an edge whose length is within rounding of
    /// the tolerance may be seen from one side only. The pair is then a neighbour pair
    /// for both (the longer view wins). The common case (already symmetric) costs one
    /// scan of the small lists and allocates nothing.
    fn symmetrise_neighbors(&mut self) {
        self.missing.clear();
        // In storage order: a cell's neighbours are stored nearby.
        for block in &self.blocks[..self.used] {
            for slot in &block.slots {
                let i = slot.robot;
                for &j in &block.neighbors[slot.nbr.0..slot.nbr.1] {
                    if self.neighbors(j).binary_search(&i).is_err() {
                        let (c, s) = self.slot_of[j];
                        self.missing.push((c, s, i));
                    }
                }
            }
        }
        self.add_missing_neighbors();
    }

    /// Add the pairs in `self.missing` to their blocks' neighbour lists.
    fn add_missing_neighbors(&mut self) {
        if self.missing.is_empty() {
            return;
        }
        self.missing.sort_unstable();
        let mut rest = &self.missing[..];
        while let Some(&(c, _, _)) = rest.first() {
            let len = rest.iter().take_while(|m| m.0 == c).count();
            self.blocks[c as usize].add_neighbors(&rest[..len]);
            rest = &rest[len..];
        }
    }

    fn slot(&self, i: usize) -> (&CellBlock, &Slot) {
        let (c, s) = self.slot_of[i];
        let block = &self.blocks[c as usize];
        (block, &block.slots[s as usize])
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
        let (block, slot) = self.slot(i);
        PolygonView::new_unchecked(&block.vertices[slot.cell.0..slot.cell.1])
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
        let (block, slot) = self.slot(i);
        &block.sources[slot.cell.0..slot.cell.1]
    }

    /// The Voronoi neighbours of i, sorted by index.
    pub fn neighbors(&self, i: usize) -> &[usize] {
        let (block, slot) = self.slot(i);
        &block.neighbors[slot.nbr.0..slot.nbr.1]
    }

    /// Whether cell i shares a segment of positive length with the boundary of Q.
    pub fn touches_boundary(&self, i: usize) -> bool {
        self.slot(i).1.touches_boundary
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

// The bucket-grid route is the fallback when the triangulation cannot be used (fewer
// than three generators, or a failed build): the unit tests below force it on layouts
// the triangulation handles, to check it against the Delaunay route. Test builds only.
#[cfg(test)]
thread_local! {
    static FORCE_GRID: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread's partitions must take the grid route (unit tests only).
#[inline]
fn grid_forced() -> bool {
    #[cfg(test)]
    return FORCE_GRID.with(std::cell::Cell::get);
    #[cfg(not(test))]
    false
}

/// Generators from which some pass of a recompute splits among threads: the cell pass,
/// from `PARALLEL_MIN_BLOCKS` blocks of `SITES_PER_BLOCK` sites (513 today); the
/// per-triangle passes split about there too, from `delaunay`'s `PARALLEL_MIN_TRIANGLES`
/// (1024 triangles, about 514 generators).
const ENTER_POOL_MIN_GENERATORS: usize =
    super::from_mesh::SITES_PER_BLOCK * (super::from_mesh::PARALLEL_MIN_BLOCKS - 1) + 1;

/// `f` on a worker of rayon's pool when a recompute of `generators` splits and the pool
/// has two threads or more: called from a thread outside the pool (a program's main
/// thread, a Python call), each splitting pass would otherwise queue its work, wake a
/// worker and sleep on it (as `ladybug_control::on_thread_pool` explains for a step).
/// Inside the pool, below [`ENTER_POOL_MIN_GENERATORS`] and on one thread, `f` runs on the
/// calling thread, and outside the pool every pass then runs there too
/// ([`crate::outside_pool`]: one worker could only take the work in turn, after a
/// hand-over). The passes combine their results in a fixed order, so the bits do not
/// depend on where `f` runs.
fn on_pool<R: Send>(generators: usize, f: impl FnOnce() -> R + Send) -> R {
    // (Not with the grid route forced: the unit tests force it for the calling thread.)
    if generators >= ENTER_POOL_MIN_GENERATORS && rayon::current_num_threads() > 1 && !grid_forced()
    {
        crate::on_pool_awake(f)
    } else {
        f()
    }
}

#[cfg(test)]
mod grid_route_tests {
    use super::{FORCE_GRID, Route};
    use crate::delaunay::tests::pseudo_random;
    use crate::{ConvexPolygon, Point, VoronoiPartition};

    /// `n` points strictly inside `q`: [`pseudo_random`]'s points of the unit square
    /// mapped onto the box of `q`, those outside `q` or on its boundary dropped.
    fn points_in(q: &ConvexPolygon, n: usize, seed: u64) -> Vec<Point> {
        let (mut lo, mut hi) = (q.vertices()[0], q.vertices()[0]);
        for v in q.vertices() {
            lo = Point::new(lo.x.min(v.x), lo.y.min(v.y));
            hi = Point::new(hi.x.max(v.x), hi.y.max(v.y));
        }
        // The box of a triangle holds it at least half: 4n tries are plenty.
        let out: Vec<Point> = pseudo_random(4 * n, seed)
            .into_iter()
            .map(|u| Point::new(lo.x + (hi.x - lo.x) * u.x, lo.y + (hi.y - lo.y) * u.y))
            .filter(|&p| q.contains(p) && !q.on_boundary(p))
            .take(n)
            .collect();
        assert_eq!(out.len(), n);
        out
    }

    /// The grid route (forced) and the Delaunay route give the same partition: the
    /// same neighbours, and the same cells vertex for vertex (each vertex of one within
    /// 1e-12 of the region's size of a vertex of the other: the two routes clip in
    /// different orders, so they round differently), on random layouts of 3 to 2000
    /// robots in a square, a thin rectangle and a triangle. Two independent algorithms:
    /// the grid clips Q by the sites its rings find within each cell's security radius,
    /// the Delaunay route reads the cells off the triangulation.
    #[test]
    fn grid_route_matches_the_delaunay_route() {
        let regions = [
            ConvexPolygon::unit_square(),
            ConvexPolygon::new(&[
                Point::new(0.0, 0.0),
                Point::new(40.0, 0.0),
                Point::new(40.0, 1.0),
                Point::new(0.0, 1.0),
            ])
            .unwrap(),
            ConvexPolygon::new(&[
                Point::new(-1.0, -1.0),
                Point::new(2.0, -0.5),
                Point::new(0.3, 1.7),
            ])
            .unwrap(),
        ];
        for (r, q) in regions.iter().enumerate() {
            let tol = 1e-12 * q.scale();
            for (n, seed) in [(3usize, 1u64), (40, 2), (500, 3), (2000, 4)] {
                let g = points_in(q, n, seed + 10 * r as u64);
                let delaunay = VoronoiPartition::new(q, &g).unwrap();
                assert_eq!(delaunay.route(), Route::Delaunay);
                FORCE_GRID.with(|f| f.set(true));
                let grid = VoronoiPartition::new(q, &g);
                FORCE_GRID.with(|f| f.set(false));
                let grid = grid.unwrap();
                assert_eq!(grid.route(), Route::Grid);
                for i in 0..n {
                    assert_eq!(
                        grid.neighbors(i),
                        delaunay.neighbors(i),
                        "region {r}, n {n}, cell {i}"
                    );
                    let (a, b) = (grid.cell(i).vertices(), delaunay.cell(i).vertices());
                    assert_eq!(
                        a.len(),
                        b.len(),
                        "region {r}, n {n}, cell {i}: {a:?} vs {b:?}"
                    );
                    for p in a {
                        assert!(
                            b.iter().any(|v| (v - p).norm() <= tol),
                            "region {r}, n {n}, cell {i}: grid vertex {p:?} not in {b:?}"
                        );
                    }
                    assert_eq!(grid.touches_boundary(i), delaunay.touches_boundary(i));
                }
            }
        }
    }
}
