//! The bounded Voronoi partition of Q: its storage, the choice of route, the neighbour
//! relation made symmetric, and the accessors.

use super::EdgeSource;
use super::cell::{CellWorkspace, check_generator};
use super::edges::{edge_length2, sort_neighbors};
use super::from_grid::Grid;
use crate::delaunay::Mesh;
use crate::polygon::PolygonView;
use crate::{ConvexPolygon, GeometryError, Point};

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
    pub(super) generators: Vec<Point>,
    pub(super) vertices: Vec<Point>,
    pub(super) sources: Vec<EdgeSource>,
    /// Cell i is `slots[slot_of[i]]`: cells are stored in the order they were computed
    /// (Hilbert or bucket order), so that the passes over them, and over neighbouring
    /// cells, run through nearby memory.
    pub(super) slots: Vec<Slot>,
    pub(super) slot_of: Vec<usize>,
    pub(super) neighbors: Vec<usize>,
    pub(super) grid: Grid,
    pub(super) work: CellWorkspace,
    pub(super) mesh: Mesh,
    pub(super) ring: Vec<(Point, usize)>,
    /// Pairs (i, j) where cell i's edge with j is between one and two edge tolerances
    /// long (the Delaunay route's candidates for an asymmetric neighbour relation).
    pub(super) short: Vec<(usize, usize)>,
    /// Neighbour pairs (a, b) to add (b to a's list), and the buffer the lists are
    /// rebuilt in.
    pub(super) missing: Vec<(usize, usize)>,
    pub(super) rebuilt: Vec<usize>,
}

/// Where one cell's data is: `vertices[cell.0..cell.1]`, `neighbors[nbr.0..nbr.1]`.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct Slot {
    pub(super) robot: usize,
    pub(super) cell: (usize, usize),
    pub(super) nbr: (usize, usize),
    pub(super) touches_boundary: bool,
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
