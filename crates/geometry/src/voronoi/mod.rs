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
//! predicates, in Hilbert-curve order: [`crate::delaunay`]), or carries the last
//! triangulation to the new positions when only the positions changed (a control
//! step). A Voronoi vertex is the circumcentre of a Delaunay triangle and the bounded
//! Voronoi neighbours of a site are among its Delaunay neighbours, so most cells need no
//! clipping at all: an interior site whose circumcentres are all inside Q has the fan of
//! its circumcentres as its cell. Cells reaching the boundary of Q are that fan clipped
//! by Q's edges (when every circumcentre is near Q, hence accurate) or, for hull sites,
//! Q clipped by the bisectors of the Delaunay neighbours only. The cells are computed in
//! parallel, in fixed blocks of sites ([`block`]). Generators that all lie on one line
//! have slabs for cells, from their order along it ([`from_line`]). Coincident or equal
//! generators are reported from the triangulation (or the line). Fewer than three
//! generators, or the triangulation's safety net, take the fallback: each cell clipped
//! by the robots found with a uniform bucket grid (about two generators per bucket),
//! expected O(n) after an O(n) bucket sort, for well-spread generators.
//!
//! Routes, in [`VoronoiPartition::route`] terms: [`Route::Delaunay`],
//! [`Route::CarriedDelaunay`], [`Route::Collinear`], [`Route::Grid`].

mod block;
mod cell;
mod edges;
mod from_grid;
mod from_line;
mod from_mesh;
mod partition;

pub use cell::{CellRequest, CellWorkspace, VoronoiCell, voronoi_cell, voronoi_cell_with};
pub use partition::{Route, Triangulation, VoronoiPartition};

/// What made an edge of a cell: an edge of the region Q, or the bisector with another
/// generator. Edge `k` of a cell runs from vertex `k` to vertex `k + 1` (cyclically).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EdgeSource {
    /// Part of edge `k` of the region (from its vertex `k` to `k + 1`).
    Boundary(usize),
    /// Part of the bisector with generator `j`: a Voronoi edge shared with cell `j`.
    Generator(usize),
}
