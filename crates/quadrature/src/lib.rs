//! Integrals over convex cells: exact where possible, error-controlled elsewhere.
//!
//! Every control law of the paper needs integrals over a Voronoi cell: the mass, first
//! moment and centroid (eq. 2–3), the cost (eq. 1), and for the adaptive law the vector
//! and matrix moments of the basis functions (eq. 14, 21). [`integrate`] does any number
//! of them from one set of density evaluations; [`coverage_moments`] packages the
//! non-adaptive ones.
//!
//! ```
//! use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
//! use ladybug_quadrature::{Rule, coverage_moments};
//!
//! // The paper's density (eq. 11): two Gaussians, sigma = 0.18.
//! let sigma: f64 = 0.18;
//! let norm = 100.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt());
//! let phi = |q: Point| {
//!     [Point::new(1.0 / 6.0, 1.0 / 6.0), Point::new(5.0 / 6.0, 5.0 / 6.0)]
//!         .iter()
//!         .map(|mu| norm * (-(q - mu).norm_squared() / (2.0 * sigma * sigma)).exp())
//!         .sum::<f64>()
//! };
//! let q = ConvexPolygon::unit_square();
//! let robots = [Point::new(0.2, 0.3), Point::new(0.7, 0.6), Point::new(0.4, 0.9)];
//! let cells = VoronoiPartition::new(&q, &robots).unwrap();
//! let m = coverage_moments(cells.cell(0), robots[0], &Rule::default(), phi).unwrap();
//! assert!(m.mass > 0.0 && cells.cell(0).signed_distance(m.centroid) > 0.0);
//! ```
//!
//! # Rules
//! - [`Rule::Triangle`]: fan triangulation plus the Xiao–Gimbutas symmetric rules of
//!   degree 1 to 30 ([`triangle_tables`]), positive weights, interior points.
//! - [`Rule::Adaptive`]: subdivision until a relative tolerance is met, with its error
//!   estimate and evaluation count in the [`Report`].
//! - [`Rule::Auto`]: per cell, the degree (and fixed subdivision) an a-priori bound says
//!   the cell needs for a centroid and mass tolerance, from the density's Gaussian terms
//!   ([`DensityScale`], resolved by [`Rule::for_cell`]).
//! - Below a cell's round-off floor, the adaptive and accuracy-driven rules stop at the
//!   floor and say so ([`Report::at_floor`]) instead of failing.
//! - [`Rule::PaperGrid`]: the paper's 7×7 grid, to reproduce the paper.
//! - [`exact`]: area, first and second moments (any monomial) by Green's theorem, for
//!   constant densities and as the test oracle.
//!
//! # Paper mapping
//! | paper | item |
//! |---|---|
//! | `M_{V_i}`, `L_{V_i}` (eq. 2), `C_{V_i}` (eq. 3) | [`CoverageMoments`] |
//! | `e_i = C_{V_i} − p_i` (eq. 4) | [`CoverageMoments::error`] |
//! | the cell's term of `H(P)` (eq. 1) | [`CoverageMoments::cost`] |
//! | "a 7×7 grid" (sec. III-B) | [`Rule::PaperGrid`] |

mod adaptive;
mod auto;
mod batched;
mod coverage;
mod error;
mod evaluator;
pub mod exact;
mod floor;
mod report;
mod rules;
mod scale;
pub mod simd;
pub mod triangle_tables;

pub use adaptive::ADAPTIVE_DEGREES;
pub use auto::{CellRule, Choice, DEFAULT_TOLERANCE, MAX_LEVELS};
pub use batched::{
    BATCH, CHUNK, PointBatch, batch_dot, integrate_batched, integrate_batched_at,
    integrate_chunked, integrate_chunked_at,
};
pub use coverage::{
    CoverageMoments, coverage_moments, coverage_moments_batched, coverage_moments_batched_at,
};
pub use error::QuadratureError;
pub use report::Report;
pub use rules::{MAX_DEGREE, Rule, integrate};
pub use scale::{DensityScale, GaussianTerm};
