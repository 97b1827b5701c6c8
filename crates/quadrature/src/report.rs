//! What an integration cost and how accurate it is believed to be (shared by every rule).

/// What an integration cost, and (adaptive rule) how accurate it is believed to be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// Integrand evaluations.
    pub evaluations: usize,
    /// The adaptive rule's final relative error estimate (max over components);
    /// `None` for fixed rules.
    pub error_estimate: Option<f64>,
}
