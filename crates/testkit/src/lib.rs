//! Slow, independent oracles and proptest strategies for the ladybug test suites.
//!
//! Nothing here is used by the library: it is what the library is checked against.
//! - [`strategies`]: named proptest strategies for valid inputs;
//! - [`voronoi_oracle`]: the O(n²) brute-force bounded Voronoi partition and the
//!   partition invariant checker;
//! - [`gaussian_exact`]: exact integrals of Gaussians over convex polygons.

pub mod gaussian_exact;
pub mod strategies;
pub mod voronoi_oracle;
