//! The control crate's typed errors.

use ladybug_geometry::GeometryError;
use ladybug_quadrature::QuadratureError;
use thiserror::Error;

/// What can go wrong in the densities, the control law and the integrators.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A named parameter is out of its range (e.g. `sigma` not positive, NaN anywhere).
    #[error("{name} must be {requirement}, got {value}")]
    InvalidParameter {
        /// The parameter's name (as in the paper or the scenario file).
        name: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// The sensory function is not strictly positive on the region.
    #[error(
        "the sensory function is not strictly positive on Q: phi({x}, {y}) is bounded below by {bound:e}"
    )]
    NotPositive {
        /// Where the bound was found.
        x: f64,
        /// Where the bound was found.
        y: f64,
        /// The lower bound found.
        bound: f64,
    },
    /// A time step above the integrator's stability (or invariance) bound.
    #[error(
        "time step dt = {dt} exceeds the {integrator} bound {bound} for k = {k}, f = {f} ({reason}); \
         lower dt or explicitly allow unstable steps"
    )]
    StepTooLarge {
        /// The integrator.
        integrator: &'static str,
        /// The step asked for.
        dt: f64,
        /// The largest allowed step.
        bound: f64,
        /// Control gain.
        k: f64,
        /// Exploration gain magnitude.
        f: f64,
        /// Which bound.
        reason: &'static str,
    },
    /// An explicit step of the adaptation law above its stiffness bound
    /// `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))`.
    #[error(
        "time step dt = {dt} exceeds the explicit adaptation bound {bound} for robot {robot} \
         (2 / (gamma lambda_max(Gamma) lambda_max(Lambda_i))); use the semi-implicit step or a smaller dt"
    )]
    AdaptationStiff {
        /// The robot whose Λ_i sets the bound.
        robot: usize,
        /// The step.
        dt: f64,
        /// The bound.
        bound: f64,
    },
    /// The Voronoi partition failed (coincident robots, a robot outside Q, ...).
    #[error("Voronoi partition: {0}")]
    Geometry(#[from] GeometryError),
    /// A cell integral failed.
    #[error("cell integrals of robot {robot}: {source}")]
    Quadrature {
        /// The robot.
        robot: usize,
        /// What failed.
        source: QuadratureError,
    },
    /// Vectors of different lengths where one per robot is needed.
    #[error("{name} has {got} entries for {robots} robots")]
    LengthMismatch {
        /// What.
        name: &'static str,
        /// Its length.
        got: usize,
        /// The number of robots.
        robots: usize,
    },
}

/// `Ok` if `value` is finite and positive; otherwise a named error.
pub fn positive(name: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControlError::InvalidParameter {
            name,
            requirement: "positive and finite",
            value,
        })
    }
}

/// `Ok` if `value` is finite and not negative; otherwise a named error.
pub fn non_negative(name: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ControlError::InvalidParameter {
            name,
            requirement: "non-negative and finite",
            value,
        })
    }
}
