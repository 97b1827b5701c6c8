//! Sensory functions and the non-adaptive ladybug coverage controller (the paper's
//! sec. II–III).
//!
//! ```
//! use ladybug_control::{GaussianMixture, Integrator, LadybugLaw, NonAdaptiveSimulation};
//! use ladybug_geometry::{ConvexPolygon, Point};
//! use ladybug_quadrature::Rule;
//!
//! let q = ConvexPolygon::unit_square();
//! let start: Vec<Point> = (0..5).map(|i| Point::new(0.02 + 0.015 * i as f64, 0.05)).collect();
//! // The ladybug law: k = 1, f = 10 with random signs (seed 7).
//! let law = LadybugLaw::ladybug(1.0, 10.0, start.len(), 7).unwrap();
//! let mut sim = NonAdaptiveSimulation::new(
//!     q, &start, GaussianMixture::paper(), Rule::Triangle { degree: 20 }, law,
//!     Integrator::Euler, 0.01, false,
//! ).unwrap();
//! let before = sim.snapshot().unwrap().cost;
//! for _ in 0..200 { sim.step().unwrap(); }
//! let after = sim.snapshot().unwrap();
//! assert!(after.cost < before);                 // H decreases (Theorem 1)
//! assert!(sim.positions().iter().all(|p| (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y)));
//! ```
//!
//! # Paper mapping
//! | paper | item |
//! |---|---|
//! | φ, the sensory function (sec. II); eq. 11 | [`SensoryFunction`], [`GaussianMixture`] |
//! | `φ = K(q)ᵀ a` (eq. 12, 35), `a(j) ≥ a_min` (eq. 13) | [`BasisNetwork`], [`BasisDensity`] |
//! | `M`, `L`, `C`, `e` (eq. 2–4), `H(P)` (eq. 1) | [`CellCoverage`], [`cell_coverage`], [`network_coverage`], [`coverage_cost`] |
//! | `ṗ_i = u_i` (eq. 6) | [`CoverageNetwork`] as [`Dynamics`] |
//! | `u_i = K e_i`, `K = [[k, −f_i], [f_i, k]]` (eq. 7) | [`GainMatrix`], [`robot_control`] |
//! | `f_i = ±f`, random sign (sec. III-A) | [`exploration_gains`], [`LadybugLaw::ladybug`] |
//! | boundary rule (eq. 10) and its discrete form | [`effective_exploration_gain`] |
//! | `dH/dt = −Σ M k ‖e‖²` (eq. 9) | [`Snapshot::cost_rate`] |

mod coverage;
mod density;
pub(crate) mod error;
mod exp;
mod integrator;
mod law;
mod network;

pub use coverage::{CellCoverage, cell_coverage, coverage_cost, network_coverage};
pub use density::{
    BasisDensity, BasisNetwork, CUTOFF_SIGMAS, Gaussian, GaussianMixture, SensoryFunction,
    values_chunk_per_point, values_per_point,
};
pub use error::ControlError;
/// Parameter validation shared by the crates above (a named [`ControlError`] otherwise).
pub use error::{non_negative as check_non_negative, positive as check_positive};
pub use exp::{exp, exp_in_place};
pub use integrator::{Dynamics, Integrator, Stepper};
pub use law::{
    GainMatrix, LadybugLaw, effective_exploration_gain, exploration_gains, perpendicular,
};
pub use network::{
    CoverageNetwork, NonAdaptiveSimulation, RobotInput, RobotUpdate, Snapshot, positions_in_region,
    robot_control,
};
