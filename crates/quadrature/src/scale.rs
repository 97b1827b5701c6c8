//! What a density tells the accuracy-driven rule ([`crate::Rule::Auto`]) about itself: its
//! Gaussian terms, i.e. its length scales and where they sit.

use ladybug_geometry::Point;

/// One term `peak · exp(−‖q − μ‖² / (2σ²))` of a density, as the accuracy-driven rule
/// sees it (`peak` is the term's value at its centre: for the paper's eq. 11 and eq. 35
/// terms, `weight / (σ √(2π))`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianTerm {
    /// Centre μ.
    pub mean: Point,
    /// Width σ > 0: the term's length scale.
    pub sigma: f64,
    /// Value at the centre, ≥ 0.
    pub peak: f64,
}

/// A density of the form `φ(q) = offset + Σ_j peak_j exp(−‖q − μ_j‖² / (2σ_j²))` with
/// `offset ≥ 0` and every `peak_j ≥ 0` (the paper's eq. 11 with a constant, and
/// `φ = K(q)ᵀ a` of eq. 12, 35), described by its terms: what
/// [`crate::Rule::for_cell`] needs to choose a rule a priori. The smallest σ is the
/// density's smallest length scale; each term's distance from a cell, in units of its σ,
/// says how fast it varies there (see `spec/quadrature.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensityScale<'a> {
    /// The constant part, ≥ 0.
    pub offset: f64,
    /// The Gaussian terms.
    pub terms: &'a [GaussianTerm],
}

impl DensityScale<'_> {
    /// The smallest σ among terms with a positive peak (`None`: φ is constant).
    pub fn smallest_sigma(&self) -> Option<f64> {
        self.terms
            .iter()
            .filter(|t| t.peak > 0.0)
            .map(|t| t.sigma)
            .min_by(f64::total_cmp)
    }

    /// Whether every number is finite, the offset and peaks are non-negative and every σ
    /// is positive (what the a-priori bound assumes).
    pub fn is_valid(&self) -> bool {
        self.offset.is_finite()
            && self.offset >= 0.0
            && self.terms.iter().all(|t| {
                t.mean.x.is_finite()
                    && t.mean.y.is_finite()
                    && t.sigma.is_finite()
                    && t.sigma > 0.0
                    && t.peak.is_finite()
                    && t.peak >= 0.0
            })
    }
}
