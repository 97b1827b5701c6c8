//! The adaptive ladybug controller (the paper's sec. IV): the robots learn the sensory
//! function `φ = K(q)ᵀ a` from their own measurements with the projected adaptation law.
//!
//! ```
//! use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator, AdaptiveSimulation};
//! use ladybug_control::{BasisNetwork, LadybugLaw, SensoryFunction};
//! use ladybug_geometry::{ConvexPolygon, Point};
//! use ladybug_quadrature::Rule;
//!
//! let q = ConvexPolygon::unit_square();
//! let k = BasisNetwork::paper(); // constant + 3×3 Gaussians, m = 10
//! let mut a = vec![0.1; 10];
//! a[1] = 100.0;
//! a[9] = 100.0;                  // the paper's a = [a_min, 100, a_min, ..., 100]
//! let truth = k.with_parameters(a.clone(), 0.1).unwrap();
//! let start = [Point::new(0.03, 0.04), Point::new(0.07, 0.02), Point::new(0.05, 0.08)];
//! let law = LadybugLaw::ladybug(1.0, 10.0, 3, 1).unwrap();
//! let mut sim = AdaptiveSimulation::new(
//!     q, &start, truth, a, k, AdaptationGains::paper(10), law,
//!     Rule::default(), AdaptiveIntegrator::SemiImplicitEuler, 0.01, false,
//! ).unwrap();
//! let v0 = sim.metrics().unwrap().lyapunov;
//! for _ in 0..50 { sim.step().unwrap(); }
//! let m = sim.metrics().unwrap();
//! assert!(m.lyapunov < v0);
//! assert!((0..3).all(|i| sim.learner(i).a_hat.iter().all(|&x| x >= 0.1)));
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
//! | consensus (Schwager, Rus, Slotine, IJRR 2009) | [`AdaptationGains::consensus`], [`Neighbour`] |
//! | `V` (eq. 27), `mineig Λ_i` (eq. 34) | [`AdaptiveMetrics`] |

mod gains;
mod learner;
mod network;
mod robot;

pub use gains::{AdaptationGains, DataWeight};
pub use network::{AdaptiveIntegrator, AdaptiveMetrics, AdaptiveSimulation, AdaptiveSystem};
pub use robot::{
    AdaptiveContext, AdaptiveRobotInput, LearnerView, Neighbour, RobotEstimates, RobotWorkspace,
    block_len, compact_len, packed_index, packed_len, robot_rates, robot_terms,
};
