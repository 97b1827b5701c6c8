//! The metrics of an adaptive run (sec. IV): `V` (eq. 27), `H` (eq. 1), the errors and
//! `mineig Λ_i` (eq. 34).

use super::{AdaptiveSimulation, MIN_ROBOTS_PER_TASK};
use crate::robot::compact_len;
use ladybug_control::{ControlError, SensoryFunction, network_coverage};
use rayon::prelude::*;

/// The metrics of the adaptive run at one instant (sec. IV).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveMetrics {
    /// `V = Σ_i (∫_{V_i} ½‖q − p_i‖² φ + ½ ã_iᵀ Γ⁻¹ ã_i)` (eq. 27), true φ.
    pub lyapunov: f64,
    /// `H(P)` with the true φ (eq. 1).
    pub cost: f64,
    /// Mean of the true `‖e_i‖ = ‖C_i − p_i‖` (eq. 4).
    pub mean_true_error: f64,
    /// Mean of the estimated `‖ê_i‖` (eq. 17).
    pub mean_estimated_error: f64,
    /// Mean of `‖ã_i‖ = ‖â_i − a‖` (eq. 15).
    pub mean_parameter_error: f64,
    /// `mineig(Λ_i)` per robot (eq. 34).
    pub pe_eigenvalues: Vec<f64>,
}

impl AdaptiveMetrics {
    /// `min_i mineig(Λ_i)`.
    pub fn min_pe_eigenvalue(&self) -> f64 {
        self.pe_eigenvalues
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Robots whose `Λ_i` is positive definite to the threshold: `mineig(Λ_i) > threshold`.
    pub fn pe_robots(&self, threshold: f64) -> usize {
        self.pe_eigenvalues
            .iter()
            .filter(|&&e| e > threshold)
            .count()
    }
}

impl<S: SensoryFunction> AdaptiveSimulation<S> {
    /// The metrics at the current state.
    ///
    /// # Errors
    /// As the evaluation.
    pub fn metrics(&mut self) -> Result<AdaptiveMetrics, ControlError> {
        if !self.fresh {
            let mut rates = std::mem::take(&mut self.compact);
            rates.resize(self.sys.robots() * compact_len(self.sys.basis.len()), 0.0);
            let result = self.sys.evaluate(self.time, &self.state, &mut rates, true);
            self.compact = rates;
            result?;
            self.fresh = true;
        }
        let m = self.sys.basis.len();
        let n = self.sys.robots();
        let mut cells = Vec::with_capacity(n);
        let cost = network_coverage(
            &self.sys.partition,
            &self.sys.truth,
            &self.sys.rule,
            &mut cells,
        )?;
        // Per robot, in parallel: `ã_iᵀ Γ⁻¹ ã_i`, `‖ã_i‖²` and `mineig Λ_i` (eigenvalues
        // only: the same bits as `SymmetricEigen::new`, whose eigenvectors are accumulated
        // beside the same QR sweeps); the sums are then taken in robot order.
        let this = &*self;
        let per_robot: Vec<(f64, f64, f64)> = (0..n)
            .into_par_iter()
            .with_min_len(MIN_ROBOTS_PER_TASK)
            .map(|i| {
                let l = this.learner(i);
                let mut q = 0.0;
                let mut e2 = 0.0;
                for j in 0..m {
                    let d = l.a_hat[j] - this.truth_parameters[j];
                    q += d * d / this.sys.gains.gain()[j];
                    e2 += d * d;
                }
                (q, e2, l.lambda_matrix().symmetric_eigenvalues().min())
            })
            .collect();
        let mut lyapunov = cost;
        let mut param_err = 0.0;
        let mut pe = Vec::with_capacity(n);
        for (q, e2, eig) in per_robot {
            lyapunov += 0.5 * q;
            param_err += e2.sqrt();
            pe.push(eig);
        }
        let est = self.sys.estimates();
        Ok(AdaptiveMetrics {
            lyapunov,
            cost,
            mean_true_error: cells.iter().map(|c| c.error.norm()).sum::<f64>() / n as f64,
            mean_estimated_error: est.iter().map(|e| e.error_hat.norm()).sum::<f64>() / n as f64,
            mean_parameter_error: param_err / n as f64,
            pe_eigenvalues: pe,
        })
    }
}
