//! The geometry crate's typed errors.

use thiserror::Error;

/// Everything that can be wrong with geometric input.
///
/// Every variant carries the offending index and value so that a caller (the
/// scenario loader, the command line) can name the field and the number.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    /// Fewer than three distinct vertices remain after removing repeated and collinear ones.
    #[error("a polygon needs at least 3 distinct, non-collinear vertices, got {count}")]
    TooFewVertices {
        /// Number of vertices left after cleaning.
        count: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {index} is not finite: ({x}, {y})")]
    NonFiniteVertex {
        /// Index of the vertex in the input.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// The vertices enclose no area (all collinear, or a sliver below the tolerance).
    #[error("the polygon has zero area (|signed area| = {area:e})")]
    ZeroArea {
        /// The absolute signed area that was found.
        area: f64,
    },
    /// The polygon turns the wrong way at a vertex (a reflex vertex or a spike).
    #[error("the polygon is not convex at vertex {vertex} ({x}, {y})")]
    NotConvex {
        /// Index of the offending vertex in the input.
        vertex: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// The boundary crosses itself (for example a bow-tie or a pentagram).
    #[error(
        "the polygon boundary intersects itself (edges starting at vertices {first} and {second})"
    )]
    SelfIntersecting {
        /// Input index of the start of the first crossing edge.
        first: usize,
        /// Input index of the start of the second crossing edge.
        second: usize,
    },
    /// A partition was requested for zero generators.
    #[error("at least one generator (robot) is required")]
    NoGenerators,
    /// A generator coordinate is NaN or infinite.
    #[error("generator {index} is not finite: ({x}, {y})")]
    NonFiniteGenerator {
        /// Index of the generator.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// A generator lies outside the region (farther than the boundary tolerance).
    #[error("generator {index} at ({x}, {y}) is outside the region (distance {distance:e})")]
    GeneratorOutside {
        /// Index of the generator.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
        /// Its distance to the region.
        distance: f64,
    },
    /// Two generators are equal or closer than the coincidence tolerance; their
    /// bisector is undefined.
    #[error("generators {first} and {second} coincide (distance {distance:e})")]
    CoincidentGenerators {
        /// The smaller index.
        first: usize,
        /// The larger index.
        second: usize,
        /// Their distance.
        distance: f64,
    },
    /// The per-robot cell's certificate does not cover the robots left out of the candidate set.
    #[error(
        "robot {robot}'s cell is not certified: the nearest robot not considered is at {unseen_distance:e}, \
         but the cell needs every robot within {security_radius:e}"
    )]
    NotCertified {
        /// The robot whose cell was computed.
        robot: usize,
        /// Twice the cell's farthest vertex distance from the robot.
        security_radius: f64,
        /// The distance to the nearest robot that was not a candidate.
        unseen_distance: f64,
    },
}
