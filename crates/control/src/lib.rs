//! Sensory functions and the non-adaptive ladybug coverage controller (the paper's
//! sec. II–III).
//!
//! Ten robots with the ladybug law, f = 10, in the unit square, under the paper's density
//! (sec. III-B):
//!
//! ```
//! use ladybug_control::NonAdaptiveSimulation;
//! use ladybug_geometry::Point;
//!
//! // Started in the lower-left 1/10 square of Q.
//! let start: Vec<Point> = (0..10)
//!     .map(|i| Point::new(0.01 + 0.008 * i as f64, 0.02 + 0.007 * (i % 3) as f64))
//!     .collect();
//! // k = 1, f_i = ±10 with the sign of each robot drawn from seed 7, Q the unit square,
//! // φ of eq. 11: the paper's values are the defaults (and, where the paper names none,
//! // explicit Euler with dt = 0.01 and the default rule).
//! let mut sim = NonAdaptiveSimulation::builder(&start).ladybug(10.0, 7).build().unwrap();
//! let before = sim.snapshot().unwrap().cost;
//! for _ in 0..200 {
//!     sim.step().unwrap();
//! }
//! let after = sim.snapshot().unwrap();
//! assert!(after.cost < before); // H decreases (Theorem 1)
//! assert!(sim.positions().iter().all(|p| (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y)));
//! ```
//!
//! The basic controller on another region, with another rule and step:
//!
//! ```
//! use ladybug_control::{Integrator, NonAdaptiveSimulation, StepBound};
//! use ladybug_geometry::{ConvexPolygon, Point};
//! use ladybug_quadrature::Rule;
//!
//! let q = ConvexPolygon::new(&[Point::new(0.0, 0.0), Point::new(2.0, 0.0), Point::new(0.0, 2.0)])
//!     .unwrap();
//! let start = [Point::new(0.2, 0.2), Point::new(0.5, 0.3), Point::new(0.3, 0.6)];
//! let mut sim = NonAdaptiveSimulation::builder(&start)
//!     .region(q)
//!     .basic() // f_i = 0
//!     .rule(Rule::Triangle { degree: 20 })
//!     .integrator(Integrator::Rk4)
//!     .dt(0.05)
//!     .build()
//!     .unwrap();
//! sim.step().unwrap();
//! // A step above the bound is refused unless explicitly allowed.
//! let too_large = NonAdaptiveSimulation::builder(&start).dt(0.05).build();
//! assert!(too_large.is_err());
//! let allowed = NonAdaptiveSimulation::builder(&start).dt(0.05).step_bound(StepBound::Unchecked);
//! assert!(allowed.build().is_ok());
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
//! | `f_i = ±f`, random sign (sec. III-A) | [`exploration_gains`], [`LadybugLaw::ladybug`], [`Exploration`] |
//! | the simulations of sec. III-B (k = 1, f = 10, Q the unit square, eq. 11) | [`NonAdaptiveSimulation::builder`], [`NonAdaptiveBuilder`] |
//! | the stability bound of the fixed-step solver | [`Integrator::max_stable_step`], [`StepBound`] |
//! | boundary rule (eq. 10) and its discrete form | [`effective_exploration_gain`] |
//! | `dH/dt = −Σ M k ‖e‖²` (eq. 9) | [`Snapshot::cost_rate`] |

mod builder;
mod coverage;
mod density;
pub(crate) mod error;
mod exp;
mod integrator;
mod law;
mod network;
mod pool;

pub use builder::{DEFAULT_DT, NonAdaptiveBuilder};
pub use coverage::{CellCoverage, cell_coverage, coverage_cost, network_coverage};
pub use density::{
    BasisDensity, BasisNetwork, CUTOFF_SIGMAS, ConstantTerm, Gaussian, GaussianMixture,
    SensoryFunction, values_chunk_per_point, values_per_point,
};
pub use error::ControlError;
/// Parameter validation shared by the crates above (a named [`ControlError`] otherwise).
pub use error::{non_negative as check_non_negative, positive as check_positive};
pub use exp::{exp, exp_in_place};
pub use integrator::{Dynamics, Integrator, StepBound, Stepper};
pub use law::{
    Exploration, GainMatrix, LadybugLaw, effective_exploration_gain, exploration_gains,
    perpendicular,
};
pub use network::{
    CoverageContext, CoverageNetwork, NonAdaptiveSimulation, RobotInput, RobotUpdate, Snapshot,
    positions_in_region, robot_control,
};
pub use pool::{Loops, on_thread_pool};
