//! The semi-implicit step's per-robot update: explicit Euler for positions, Λ and λ, and
//! the stiff linear term of the adaptation law solved implicitly by Cholesky.

use super::{AdaptiveSimulation, MIN_ROBOTS_PER_TASK};
use crate::robot::{block_len, compact_len, packed_index, packed_len};
use ladybug_control::SensoryFunction;
use rayon::prelude::*;
use std::cell::RefCell;

thread_local! {
    static SOLVE: RefCell<(Vec<f64>, Vec<f64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Solve `A x = r` in place for a symmetric positive definite `A` (m × m, row-major; only
/// its lower triangle is read): Cholesky `A = L Lᵀ` into `a`'s lower triangle, with the
/// *reciprocals* of L's diagonal on the diagonal (m divisions instead of m (m + 1) / 2 + 2m),
/// then two triangular solves into `r`. Returns `false` (leaving `r` unspecified) when a
/// pivot is not positive.
fn cholesky_solve(a: &mut [f64], r: &mut [f64], m: usize) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        a[j * m + j] = inv;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s * inv;
        }
    }
    for i in 0..m {
        let mut s = r[i];
        for k in 0..i {
            s -= a[i * m + k] * r[k];
        }
        r[i] = s * a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = r[i];
        for k in i + 1..m {
            s -= a[k * m + i] * r[k];
        }
        r[i] = s * a[i * m + i];
    }
    true
}

impl<S: SensoryFunction> AdaptiveSimulation<S> {
    pub(super) fn semi_implicit_update(&self, x: &mut [f64], rates: &[f64]) {
        let m = self.sys.basis.len();
        let b = block_len(m);
        let dt = self.dt;
        let g = &self.sys.gains;
        let (fa_all, cons_all) = (&self.sys.f_times_a, &self.sys.consensus);
        x.par_chunks_mut(b)
            .zip(rates.par_chunks(compact_len(m)))
            .enumerate()
            .with_min_len(MIN_ROBOTS_PER_TASK)
            .for_each(|(i, (blk, r))| {
                // Positions, Λ and λ: explicit Euler, from the compact rates
                // [u | w K_i | K_i | φ_i]: Λ̇[j][c] = (w K_i)[j] K_i[c] (upper triangle,
                // packed), λ̇[j] = (w K_i)[j] φ_i.
                blk[0] += dt * r[0];
                blk[1] += dt * r[1];
                let (wk, kp, phi) = (&r[2..2 + m], &r[2 + m..2 + 2 * m], r[2 + 2 * m]);
                let (big, small) = blk[2 + m..].split_at_mut(packed_len(m));
                for j in 0..m {
                    for c in j..m {
                        big[packed_index(m, j, c)] += dt * (wk[j] * kp[c]);
                    }
                    small[j] += dt * (wk[j] * phi);
                }
                // â: (Γ⁻¹ + dt γ Λ⁺) â⁺ = Γ⁻¹ â + dt (−F â + γ λ⁺ − ζ cons), by Cholesky.
                SOLVE.with(|cell| {
                    let mut buf = cell.borrow_mut();
                    let (lhs, rhs) = &mut *buf;
                    lhs.resize(m * m, 0.0);
                    rhs.resize(m, 0.0);
                    let fa = &fa_all[i * m..(i + 1) * m];
                    let cons = &cons_all[i * m..(i + 1) * m];
                    let big = &blk[2 + m..2 + m + packed_len(m)];
                    let small = &blk[2 + m + packed_len(m)..];
                    let a = &blk[2..2 + m];
                    for j in 0..m {
                        let gi = 1.0 / g.gain()[j];
                        // Lower triangle only (what the Cholesky reads): Λ[j][c] = Λ[c][j].
                        for c in 0..=j {
                            lhs[j * m + c] = dt * g.gamma() * big[packed_index(m, c, j)];
                        }
                        lhs[j * m + j] += gi;
                        rhs[j] = gi * a[j]
                            + dt * (-fa[j] + g.gamma() * small[j] - g.consensus() * cons[j]);
                    }
                    // Γ⁻¹ is positive definite and Λ⁺ positive semidefinite, so the matrix is
                    // SPD; if rounding makes a pivot non-positive, â keeps its explicit value.
                    if cholesky_solve(lhs, rhs, m) {
                        blk[2..2 + m].copy_from_slice(rhs);
                    }
                });
            });
    }
}
