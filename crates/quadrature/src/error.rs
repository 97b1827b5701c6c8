//! The quadrature crate's typed errors.

use thiserror::Error;

/// What can go wrong when integrating over a cell.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum QuadratureError {
    /// No Xiao–Gimbutas rule of this degree is tabulated (degrees 1 to 30 are).
    #[error("no triangle rule of degree {degree} (degrees 1 to {max} are tabulated)")]
    UnknownDegree {
        /// The degree asked for.
        degree: u32,
        /// The highest tabulated degree.
        max: u32,
    },
    /// An adaptive tolerance that is not a positive finite number.
    #[error("the adaptive tolerance must be positive and finite, got {tolerance}")]
    InvalidTolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// The adaptive rule ran out of its evaluation budget before meeting the tolerance.
    #[error(
        "adaptive quadrature did not reach relative tolerance {tolerance:e} within {evaluations} evaluations \
         (estimated error {estimate:e})"
    )]
    ToleranceNotMet {
        /// The tolerance asked for.
        tolerance: f64,
        /// The evaluations spent.
        evaluations: usize,
        /// The relative error estimate reached.
        estimate: f64,
    },
    /// The cell's mass `M = ∫ φ` is zero, negative or not finite, so its centroid is undefined.
    #[error(
        "the cell's mass is {mass} (it must be positive and finite for the centroid L/M to exist)"
    )]
    NonPositiveMass {
        /// The mass found.
        mass: f64,
    },
    /// An integral came out NaN or infinite (the integrand returned a non-finite value).
    #[error("the integral of component {component} is not finite ({value})")]
    NonFinite {
        /// Index of the integrand component.
        component: usize,
        /// Its value.
        value: f64,
    },
}
