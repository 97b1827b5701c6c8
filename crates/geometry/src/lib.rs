//! Geometry for coverage control: validated convex polygons, half-plane clipping and
//! bounded Voronoi partitions.
//!
//! ```
//! use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
//!
//! // The paper's region Q (the unit square) and three robots.
//! let q = ConvexPolygon::unit_square();
//! let robots = [Point::new(0.2, 0.2), Point::new(0.8, 0.3), Point::new(0.4, 0.9)];
//! let cells = VoronoiPartition::new(&q, &robots).unwrap();
//!
//! // The cells tile Q and each contains its robot.
//! let area: f64 = (0..3).map(|i| cells.cell(i).area()).sum();
//! assert!((area - q.area()).abs() < 1e-14);
//! for (i, &p) in robots.iter().enumerate() {
//!     assert!(cells.cell(i).signed_distance(p) >= 0.0);
//! }
//! ```
//!
//! # Map of the crate
//! - [`ConvexPolygon`]: validated, counter-clockwise, strictly convex; area, centroid,
//!   `contains`, `on_boundary`, distance to the boundary, closest point (projection
//!   onto Q), clipping by a [`HalfPlane`]. [`PolygonView`] borrows the same operations.
//! - [`VoronoiPartition`]: the bounded Voronoi partition of Q, with neighbours and
//!   boundary contact, from a Delaunay triangulation (a bucket grid as the fallback).
//! - [`voronoi_cell`]: one robot's cell from the robots it knows, with the security
//!   radius that certifies no other robot can cut it (Cortés et al.'s distributed form).
//!   [`voronoi_cell_with`] takes the same inputs as one [`CellRequest`] and reuses a
//!   [`CellWorkspace`].
//! - [`Tolerances`]: every relative tolerance, documented in one place.
//!
//! # Paper mapping
//! | paper | item |
//! |---|---|
//! | Q, a bounded convex region (sec. II) | [`ConvexPolygon`] |
//! | `V_i = {q ∈ Q : ‖q − p_i‖ ≤ ‖q − p_j‖ ∀ j ≠ i}` (sec. II) | [`VoronoiPartition::cell`] |
//! | "robots compute their own Voronoi cell by communicating with their Voronoi neighbours" (sec. III) | [`voronoi_cell`], [`VoronoiPartition::neighbors`] |
//! | `p_i ∈ ∂Q` in the boundary rule (eq. 10) | [`ConvexPolygon::on_boundary`] |
//!
//! All coordinates are `f64` on nalgebra's `Point2`/`Vector2`.

mod clip;
mod delaunay;
mod error;
mod polygon;
mod pool;
mod tolerance;
mod voronoi;

pub use clip::HalfPlane;
pub use error::GeometryError;
pub use polygon::{ConvexPolygon, PolygonView};
pub use pool::{TasksOf, for_each_dynamic, min_items_per_task, on_pool_awake};
pub use tolerance::Tolerances;
pub use voronoi::{
    CellRequest, CellWorkspace, EdgeSource, Route, Triangulation, VoronoiCell, VoronoiPartition,
    voronoi_cell, voronoi_cell_with,
};

/// A point in the plane.
pub type Point = nalgebra::Point2<f64>;
/// A vector in the plane.
pub type Vector = nalgebra::Vector2<f64>;

/// Whether the calling thread is outside rayon's pool: the partition's passes then run on
/// it (a parallel pass called from there would hand its work to the pool and sleep on
/// it, tens of microseconds per pass; a recompute large enough to split enters the pool
/// once instead, `voronoi::partition`'s `on_pool`).
pub(crate) fn outside_pool() -> bool {
    rayon::current_thread_index().is_none()
}
