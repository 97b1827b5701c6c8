//! Where the partition keeps its cells: blocks of consecutive cells, each with its own
//! output lists and scratch space, so that blocks are computed in parallel and read in
//! place (no concatenation).

use super::EdgeSource;
use super::cell::CellWorkspace;
use super::edges::{neighbors_of, sort_neighbors, touches_boundary};
use crate::Point;

/// Where one cell's data is in its block: `vertices[cell.0..cell.1]`,
/// `neighbors[nbr.0..nbr.1]`.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct Slot {
    pub(super) robot: usize,
    pub(super) cell: (usize, usize),
    pub(super) nbr: (usize, usize),
    pub(super) touches_boundary: bool,
}

/// A run of cells (one block of the Delaunay route's sites, in rank order; all cells for
/// the other routes) with their edge sources and neighbour lists, and the scratch space
/// that computes them.
///
/// Aligned to 128 bytes (two cache lines, the pair Intel's adjacent-line prefetcher
/// fetches) so that no two blocks share a line: the cell pass writes a block's vector
/// lengths on every push, and two blocks on two threads sharing the line between them made
/// each block markedly slower than alone, the 2-thread pass no faster than the 1-thread
/// one (timed per block with a temporary probe; `docs/performance.md`, twelfth session).
#[derive(Debug, Default, Clone)]
#[repr(align(128))]
pub(super) struct CellBlock {
    pub(super) vertices: Vec<Point>,
    pub(super) sources: Vec<EdgeSource>,
    pub(super) neighbors: Vec<usize>,
    pub(super) slots: Vec<Slot>,
    /// Pairs (i, j) where cell i's edge with j is between one and two edge tolerances
    /// long (the Delaunay route's candidates for an asymmetric neighbour relation).
    pub(super) short: Vec<(usize, usize)>,
    pub(super) work: CellWorkspace,
    pub(super) ring: Vec<(Point, usize)>,
    /// The buffer the neighbour lists are rebuilt in when pairs are added.
    rebuilt: Vec<usize>,
}

impl CellBlock {
    /// Empty the outputs (keeping their memory) and make room for `sites` cells in a
    /// region of `k` edges: a bounded cell has at most (its Voronoi degree + the number
    /// of Q's edges it meets + 1) vertices, the degrees of a planar Voronoi diagram sum
    /// to less than 6n, and Q's edges are split among at most n + k cells. Reserving the
    /// bound keeps a recompute free of allocation when the configuration changes.
    pub(super) fn reset(&mut self, sites: usize, k: usize) {
        self.vertices.clear();
        self.sources.clear();
        self.neighbors.clear();
        self.slots.clear();
        self.short.clear();
        self.vertices.reserve(8 * sites + 2 * k + 16);
        self.sources.reserve(8 * sites + 2 * k + 16);
        self.neighbors.reserve(6 * sites + 16);
        self.rebuilt.reserve(6 * sites + 16);
        self.slots.reserve(sites);
        self.ring.reserve(64);
        self.short.reserve(16);
    }

    /// Append robot `robot`'s cell: `vertices[start..]`/`sources[start..]` were just
    /// pushed. Its neighbours are read off its edges (with the near-tolerance pairs
    /// recorded when `record_short`); `may_touch` false says the cell certainly does not
    /// touch ∂Q (a fan of circumcentres inside Q).
    pub(super) fn finish_cell(
        &mut self,
        robot: usize,
        start: usize,
        edge_tol: f64,
        record_short: bool,
        may_touch: bool,
    ) {
        let (vs, ss) = (&self.vertices[start..], &self.sources[start..]);
        let nstart = self.neighbors.len();
        let short = if record_short {
            Some((robot, &mut self.short))
        } else {
            None
        };
        neighbors_of(vs, ss, edge_tol, &mut self.neighbors, short);
        self.slots.push(Slot {
            robot,
            cell: (start, self.vertices.len()),
            nbr: (nstart, self.neighbors.len()),
            touches_boundary: may_touch && touches_boundary(vs, ss, edge_tol),
        });
    }

    /// Append the workspace's cell for robot `robot`.
    pub(super) fn push_workspace_cell(&mut self, robot: usize, edge_tol: f64, record_short: bool) {
        let start = self.vertices.len();
        self.vertices.extend_from_slice(&self.work.vertices);
        self.sources.extend_from_slice(&self.work.sources);
        self.finish_cell(robot, start, edge_tol, record_short, true);
    }

    /// Add the pairs `missing` (this block's, sorted by slot; `(block, slot, b)`: b
    /// becomes a neighbour of the cell in that slot), rebuilding the neighbour lists in
    /// the reused buffer.
    pub(super) fn add_neighbors(&mut self, missing: &[(u32, u32, usize)]) {
        if missing.is_empty() {
            return;
        }
        self.rebuilt.clear();
        let mut m = 0;
        for (s, slot) in self.slots.iter_mut().enumerate() {
            let start = self.rebuilt.len();
            self.rebuilt
                .extend_from_slice(&self.neighbors[slot.nbr.0..slot.nbr.1]);
            while m < missing.len() && missing[m].1 as usize == s {
                self.rebuilt.push(missing[m].2);
                m += 1;
            }
            sort_neighbors(&mut self.rebuilt, start);
            slot.nbr = (start, self.rebuilt.len());
        }
        std::mem::swap(&mut self.neighbors, &mut self.rebuilt);
    }
}
