//! The adaptive network: every robot's position and learner state, stepped together.
//!
//! - `system`: the network as a [`ladybug_control::Dynamics`] (every robot's rates, in
//!   parallel, and the discrete projection);
//! - `builder`: a run's parameters by name, with the paper's defaults;
//! - `simulation`: a validated run and its stepping;
//! - `semi_implicit`: the semi-implicit step's per-robot solve;
//! - `metrics`: `V`, `H`, the errors and the persistency of excitation.

use ladybug_control::Integrator;
use ladybug_geometry::TasksOf;

mod builder;
mod metrics;
mod semi_implicit;
mod simulation;
mod system;

pub use builder::AdaptiveBuilder;
pub use metrics::AdaptiveMetrics;
pub use simulation::AdaptiveSimulation;
pub use system::AdaptiveSystem;

/// Robots per parallel task (smaller networks run on the calling thread).
pub const MIN_ROBOTS_PER_TASK: usize = 32;

/// Robots per task of the split loop over the robots' cells and learners (a few
/// microseconds each): small, so that its two threads finish close together
/// ([`ladybug_geometry::TasksOf::small_tasks_of`]).
pub const ROBOTS_PER_CELL_TASK: usize = 8;

/// How the adaptive system is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdaptiveIntegrator {
    /// Explicit Euler for positions, Λ, λ and the explicit part of the adaptation law,
    /// implicit in the stiff linear term `−γ Γ Λ_i â_i`:
    /// `(Γ⁻¹ + dt γ Λ_i⁺) â_i⁺ = Γ⁻¹ â_i + dt (−F_i â_i + γ λ_i⁺ − ζ Σ_j l_ij (â_i − â_j))`,
    /// then the projection. Unconditionally stable in that term (the matrix is SPD).
    SemiImplicitEuler,
    /// The shared explicit integrators on the whole state; each step checks the
    /// stiffness bound `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))` for every robot.
    Explicit(Integrator),
}
