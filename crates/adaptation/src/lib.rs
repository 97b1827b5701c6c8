//! The adaptive ladybug controller (the paper's sec. IV): the robots learn the sensory
//! function `φ = K(q)ᵀ a` from their own measurements with the projected adaptation law.
//!
//! Ten robots with the adaptive ladybug law, f = 10, in the unit square, learning the
//! paper's density (sec. IV-B):
//!
//! ```
//! use ladybug_adaptation::AdaptiveSimulation;
//! use ladybug_geometry::Point;
//!
//! // Started in the lower-left 1/10 square of Q.
//! let start: Vec<Point> = (0..10)
//!     .map(|i| Point::new(0.01 + 0.008 * i as f64, 0.02 + 0.007 * (i % 3) as f64))
//!     .collect();
//! // φ = K(q)ᵀ a of eq. 35 with a = [a_min, 100, a_min, …, a_min, 100], each robot a copy
//! // of K (9 Gaussians and a constant), â_i = a_min at the start; k = 1, f_i = ±10 with the
//! // sign of each robot drawn from seed 1; γ = 5, Γ = I, a_min = 0.1, w(t) = ‖ṗ_i‖²: the
//! // paper's values are the defaults (and, where the paper names none, the semi-implicit
//! // Euler step with dt = 0.01 and the default rule).
//! let mut sim = AdaptiveSimulation::builder(&start).ladybug(10.0, 1).build().unwrap();
//! let v0 = sim.metrics().unwrap().lyapunov;
//! for _ in 0..50 {
//!     sim.step().unwrap();
//! }
//! let m = sim.metrics().unwrap();
//! assert!(m.lyapunov < v0); // V decreases (Theorem 2)
//! assert!((0..10).all(|i| sim.learner(i).a_hat.iter().all(|&x| x >= 0.1))); // eq. 23–24
//! ```
//!
//! Another truth, basis, gains and stepping, by name:
//!
//! ```
//! use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator, AdaptiveSimulation, DataWeight};
//! use ladybug_control::{BasisNetwork, ConstantTerm, Integrator, StepBound};
//! use ladybug_geometry::{ConvexPolygon, Point};
//!
//! let q = ConvexPolygon::unit_square();
//! let k = BasisNetwork::grid(&q, 2, 2, 0.3, ConstantTerm::Included).unwrap(); // m = 5
//! let truth = k.with_parameters(vec![0.5, 3.0, 0.5, 0.5, 3.0], 0.1).unwrap();
//! let gains = AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
//! let start = [Point::new(0.3, 0.4), Point::new(0.7, 0.2), Point::new(0.5, 0.8)];
//! let mut sim = AdaptiveSimulation::builder(&start)
//!     .truth(truth) // the robots learn with a copy of its network
//!     .gains(gains)
//!     .basic() // f_i = 0
//!     .integrator(AdaptiveIntegrator::Explicit(Integrator::Rk4))
//!     .dt(0.005)
//!     .step_bound(StepBound::Checked) // and the stiffness bound before every step
//!     .build()
//!     .unwrap();
//! sim.step().unwrap();
//! assert_eq!(sim.system().basis_len(), 5);
//! ```
//!
//! # Paper mapping
//! | paper | item |
//! |---|---|
//! | `φ̂_i = K(q)ᵀ â_i`, `M̂`, `L̂`, `Ĉ` (eq. 14), `ê_i` (eq. 17) | [`robot_rates`], [`RobotEstimates`] |
//! | `u_i = K ê_i` (eq. 18) | [`RobotEstimates::velocity`] |
//! | `Λ_i`, `λ_i` (eq. 19–20), `w(t)` | [`LearnerView`], [`DataWeight`] |
//! | `F_i` (eq. 21) | [`RobotWorkspace::f_matrix`] |
//! | `â̇_pre` (eq. 22), projection (eq. 23–24) | [`robot_rates`]; discrete clamp in [`AdaptiveSimulation::step`] |
//! | `Γ`, `γ`, `a_min` | [`AdaptationGains`] |
//! | the simulations of sec. IV-B (k = 1, f = 10, γ = 5, Γ = I, a_min = 0.1, w = ‖ṗ_i‖², eq. 35) | [`AdaptiveSimulation::builder`], [`AdaptiveBuilder`] |
//! | consensus (Schwager, Rus, Slotine, IJRR 2009) | [`AdaptationGains::consensus`], [`Neighbour`] |
//! | `V` (eq. 27), `mineig Λ_i` (eq. 34) | [`AdaptiveMetrics`] |

mod gains;
mod learner;
mod network;
mod robot;

pub use gains::{AdaptationGains, DataWeight};
pub use network::{
    AdaptiveBuilder, AdaptiveIntegrator, AdaptiveMetrics, AdaptiveSimulation, AdaptiveSystem,
};
pub use robot::{
    AdaptiveContext, AdaptiveRobotInput, LearnerView, Neighbour, RobotEstimates, RobotWorkspace,
    block_len, compact_len, packed_index, packed_len, robot_rates, robot_terms,
};
