//! What an integration cost and how accurate it is believed to be (shared by every rule).

/// What an integration cost, and (adaptive and accuracy-driven rules) how accurate it is
/// believed to be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// Integrand evaluations.
    pub evaluations: usize,
    /// The final relative error estimate: the adaptive rule's (max over components, each
    /// relative to `∫|f_c|`) or the accuracy-driven rule's a-priori one (centroid error
    /// relative to the cell's size, and mass relative); `None` for fixed rules.
    pub error_estimate: Option<f64>,
    /// The requested tolerance was below what floating point can deliver on this cell
    /// (tiny or extremely thin cells, coordinates large against the cell, a huge dynamic
    /// range of φ): the rule stopped at the attainable accuracy, and `error_estimate` is
    /// the attained estimate, above the tolerance (see `spec/quadrature.md`, "The floor").
    pub at_floor: bool,
}
