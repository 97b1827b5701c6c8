//! The metrics of an adaptive run (sec. IV): `V` (eq. 27), `H` (eq. 1), the errors and
//! `mineig Λ_i` (eq. 34).

use super::{AdaptiveSimulation, MIN_ROBOTS_PER_TASK, TasksOf};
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
            .tasks_of(MIN_ROBOTS_PER_TASK)
            .map(|i| {
                let l = this.learner(i);
                let mut q = 0.0;
                let mut e2 = 0.0;
                for j in 0..m {
                    let d = l.a_hat[j] - this.truth_parameters[j];
                    q += d * d / this.sys.gains.gain()[j];
                    e2 += d * d;
                }
                (q, e2, smallest_eigenvalue(&l))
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

/// `mineig Λ_i` (eq. 34): nalgebra's symmetric eigenvalues (Householder tridiagonalisation,
/// then implicit QR sweeps), for the paper's `m = 10` on a stack matrix of fixed size.
/// The same operations in the same order as on the heap matrix of
/// [`crate::LearnerView::lambda_matrix`] (the dimension is a type parameter of one generic
/// implementation; Rust never reorders or fuses floating-point operations), so the same
/// bits (`fixed_size_eigenvalues_are_the_dynamic_ones`), without the heap matrices and
/// the per-operation allocations the dynamic route makes (the records' eigenvalues were
/// 6% of the instructions of a 1000-robot `ladybug run adaptive-ladybug`, callgrind).
fn smallest_eigenvalue(l: &crate::LearnerView<'_>) -> f64 {
    const M: usize = crate::learner::PAPER_M;
    if l.a_hat.len() == M {
        nalgebra::SMatrix::<f64, M, M>::from_fn(|j, c| l.lambda(j, c))
            .symmetric_eigenvalues()
            .min()
    } else {
        l.lambda_matrix().symmetric_eigenvalues().min()
    }
}

#[cfg(test)]
mod tests {
    use crate::LearnerView;
    use crate::learner::PAPER_M;
    use crate::robot::packed_len;

    /// A `Λ_i` as the learner builds it (eq. 19): a sum of `rank` weighted rank-one
    /// `K Kᵀ` with Gaussian-bump rows of random centre and width (singular below rank m,
    /// as early in a run); entries from a seeded xorshift.
    fn lambda(m: usize, seed: u64, rank: usize) -> Vec<f64> {
        let mut r =
            ladybug_testkit::strategies::Xorshift::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let mut next = || r.unit();
        let mut full = vec![0.0; m * m];
        for _ in 0..rank {
            let (w, centre) = (next(), next() * m as f64);
            let k: Vec<f64> = (0..m)
                .map(|j| (-(j as f64 - centre).powi(2) / (1.0 + 4.0 * next())).exp())
                .collect();
            for j in 0..m {
                for c in 0..m {
                    full[j * m + c] += w * k[j] * k[c];
                }
            }
        }
        let mut packed = Vec::with_capacity(packed_len(m));
        for j in 0..m {
            for c in j..m {
                packed.push(full[j * m + c]);
            }
        }
        packed
    }

    /// The fixed-size route against the dynamic one it replaces: every eigenvalue's bits
    /// (not only the smallest), over ranks 1 to 30 (singular to full) and 200 seeds.
    #[test]
    fn fixed_size_eigenvalues_are_the_dynamic_ones() {
        const M: usize = PAPER_M;
        let (a_hat, small) = ([1.0; M], [0.0; M]);
        for seed in 0..200u64 {
            let rank = 1 + (seed as usize % 30);
            let big = lambda(M, seed, rank);
            let l = LearnerView {
                a_hat: &a_hat,
                big_lambda: &big,
                small_lambda: &small,
            };
            let dynamic = l.lambda_matrix().symmetric_eigenvalues();
            let fixed = nalgebra::SMatrix::<f64, M, M>::from_fn(|j, c| l.lambda(j, c))
                .symmetric_eigenvalues();
            for (d, f) in dynamic.iter().zip(fixed.iter()) {
                assert_eq!(d.to_bits(), f.to_bits(), "seed {seed}, rank {rank}");
            }
            assert_eq!(
                super::smallest_eigenvalue(&l).to_bits(),
                dynamic.min().to_bits()
            );
        }
        // Another m takes the dynamic route itself.
        let big = lambda(7, 3, 4);
        let (a7, s7) = ([1.0; 7], [0.0; 7]);
        let l = LearnerView {
            a_hat: &a7,
            big_lambda: &big,
            small_lambda: &s7,
        };
        assert_eq!(
            super::smallest_eigenvalue(&l).to_bits(),
            l.lambda_matrix().symmetric_eigenvalues().min().to_bits()
        );
    }
}
