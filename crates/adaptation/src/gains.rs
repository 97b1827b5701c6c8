//! The adaptation law's gains and data weighting (eq. 19–24).

use ladybug_control::{ControlError, check_non_negative, check_positive};
use nalgebra::Vector2;

/// The data weighting `w(t) ≥ 0` of eq. 19–20.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DataWeight {
    /// `w = ‖ṗ_i‖²`, the paper's choice (sec. IV-B): data count as the robot moves.
    SpeedSquared,
    /// `w = c` (constant). Not in L¹ over infinite time, so Λ_i grows without bound; use
    /// with the semi-implicit step.
    Constant(f64),
    /// `w = 1` until the given time, then 0 (collect for a while, then stop).
    Until(f64),
}

impl DataWeight {
    /// `w(t)` for a robot moving with velocity `u`.
    #[inline]
    pub fn weight(&self, t: f64, u: Vector2<f64>) -> f64 {
        match *self {
            DataWeight::SpeedSquared => u.norm_squared(),
            DataWeight::Constant(c) => c,
            DataWeight::Until(end) => {
                if t <= end {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// `γ`, the diagonal of `Γ`, `a_min`, the data weighting and the consensus gain.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationGains {
    gamma: f64,
    gain: Vec<f64>,
    a_min: f64,
    weight: DataWeight,
    consensus: f64,
}

impl AdaptationGains {
    /// Validated gains: `γ > 0`; `Γ = diag(gain)` positive definite; `a_min > 0`; the
    /// consensus gain `ζ ≥ 0` (0: off, the paper's law).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the gain.
    pub fn new(
        gamma: f64,
        gain: Vec<f64>,
        a_min: f64,
        weight: DataWeight,
        consensus: f64,
    ) -> Result<Self, ControlError> {
        check_positive("adaptation gain gamma", gamma)?;
        for &g in &gain {
            check_positive("adaptation gain matrix Gamma (diagonal)", g)?;
        }
        check_positive("a_min", a_min)?;
        check_non_negative("consensus gain", consensus)?;
        match weight {
            DataWeight::Constant(c) => {
                check_non_negative("data weight", c)?;
            }
            DataWeight::Until(t) => {
                if t.is_nan() {
                    check_non_negative("data weight end time", t)?;
                }
            }
            DataWeight::SpeedSquared => {}
        }
        Ok(Self {
            gamma,
            gain,
            a_min,
            weight,
            consensus,
        })
    }

    /// The paper's gains (sec. IV-B) for `m` basis functions: γ = 5, Γ = I, a_min = 0.1,
    /// w = ‖ṗ‖², no consensus.
    pub fn paper(m: usize) -> Self {
        Self::new(5.0, vec![1.0; m], 0.1, DataWeight::SpeedSquared, 0.0)
            .expect("the paper's gains are valid")
    }

    /// γ.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The diagonal of Γ.
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }

    /// a_min.
    pub fn a_min(&self) -> f64 {
        self.a_min
    }

    /// The data weighting.
    pub fn weight(&self) -> DataWeight {
        self.weight
    }

    /// The consensus gain ζ (0 = off).
    pub fn consensus(&self) -> f64 {
        self.consensus
    }
}

#[cfg(test)]
mod tests {
    use super::DataWeight;
    use nalgebra::Vector2;

    /// `w(t)` of eq. 19–20 for each weighting, at closed-form values: `‖(3, 4)‖² = 25`; a
    /// constant; 1 up to and including the end time, 0 after it.
    #[test]
    fn data_weights_are_their_formulas() {
        let u = Vector2::new(3.0, -4.0);
        assert_eq!(
            DataWeight::SpeedSquared.weight(7.0, u).to_bits(),
            25.0f64.to_bits()
        );
        assert_eq!(
            DataWeight::SpeedSquared
                .weight(0.0, Vector2::zeros())
                .to_bits(),
            0.0f64.to_bits()
        );
        assert_eq!(
            DataWeight::Constant(2.5).weight(100.0, u).to_bits(),
            2.5f64.to_bits()
        );
        let until = DataWeight::Until(1.5);
        assert_eq!(until.weight(0.0, u).to_bits(), 1.0f64.to_bits());
        assert_eq!(until.weight(1.5, u).to_bits(), 1.0f64.to_bits());
        assert_eq!(until.weight(1.5 + 1e-12, u).to_bits(), 0.0f64.to_bits());
        assert_eq!(
            until.weight(9.0, Vector2::zeros()).to_bits(),
            0.0f64.to_bits()
        );
    }
}
