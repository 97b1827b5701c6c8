//! The semi-implicit step's per-robot update: explicit Euler for positions, Λ and λ, and
//! the stiff linear term of the adaptation law solved implicitly by Cholesky; dispatched
//! once per robot to the active SIMD level ([`ladybug_quadrature::simd`]), the lane loops
//! over a row of the packed Λ vectorised, the same bits at every level.

use super::{AdaptiveSimulation, MIN_ROBOTS_PER_TASK};
use crate::learner::{Dim, Fixed, PAPER_M};
use crate::robot::{block_len, compact_len, packed_len};
use ladybug_control::SensoryFunction;
use ladybug_quadrature::simd::{self, Simd, WithSimd};
use rayon::prelude::*;
use std::cell::RefCell;

thread_local! {
    static SOLVE: RefCell<(Vec<f64>, Vec<f64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Solve `A x = r` in place for a symmetric positive definite `A` (m × m, row-major; only
/// its upper triangle is read): Cholesky `A = Uᵀ U` into `a`'s upper triangle (`U = Lᵀ`:
/// row k of `U` is column k of the lower factor `L`, so the updates run along contiguous
/// rows and vectorise), with the *reciprocals* of the diagonal on the diagonal (m
/// divisions instead of m (m + 1) / 2 + 2m), then the two triangular solves into `r`.
/// Every entry is computed by the same operations in the same order as the textbook
/// row-by-row `L` (`s = a_ij − Σ_{k<j} L_ik L_jk`, k ascending), so the bits do not
/// depend on the SIMD width. Returns `false` (leaving `r` unspecified) when a pivot is
/// not positive.
#[inline(always)]
fn cholesky_solve<D: Dim>(d: D, a: &mut [f64], r: &mut [f64]) -> bool {
    let m = d.get();
    let (a, r) = (&mut a[..m * m], &mut r[..m]);
    for j in 0..m {
        // Row j of U (entries j..m), minus the contributions of rows k < j.
        let (done, rest) = a.split_at_mut(j * m);
        let row = &mut rest[j..m];
        for k in 0..j {
            let uk = &done[k * m + j..k * m + m];
            let ukj = uk[0];
            for (x, &u) in row.iter_mut().zip(uk) {
                *x -= u * ukj;
            }
        }
        let d = row[0];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        row[0] = inv;
        for x in &mut row[1..] {
            *x *= inv;
        }
    }
    // Forward: Uᵀ y = r, column by column (r_i receives its terms in ascending k).
    for k in 0..m {
        let uk = &a[k * m + k..k * m + m];
        let rk = r[k] * uk[0];
        r[k] = rk;
        for (x, &u) in r[k + 1..].iter_mut().zip(&uk[1..]) {
            *x -= u * rk;
        }
    }
    // Backward: U x = y, row by row.
    for i in (0..m).rev() {
        let ui = &a[i * m + i..i * m + m];
        let mut s = r[i];
        for (&u, &x) in ui[1..].iter().zip(&r[i + 1..]) {
            s -= u * x;
        }
        r[i] = s * ui[0];
    }
    true
}

/// One robot's semi-implicit update (see [`AdaptiveSimulation::step`]).
struct RobotUpdate<'a> {
    m: usize,
    dt: f64,
    gamma: f64,
    consensus: f64,
    /// `1/Γ_jj`.
    inv_gain: &'a [f64],
    /// The robot's state block, updated in place.
    blk: &'a mut [f64],
    /// Its compact rates `[u | w K_i | K_i | φ_i]`.
    rates: &'a [f64],
    /// `F_i â_i` and the consensus sum of the evaluation.
    fa: &'a [f64],
    cons: &'a [f64],
    lhs: &'a mut [f64],
    rhs: &'a mut [f64],
}

impl WithSimd for RobotUpdate<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        if self.m == PAPER_M {
            self.run(Fixed::<PAPER_M>);
        } else {
            let m = self.m;
            self.run(m);
        }
    }
}

impl RobotUpdate<'_> {
    #[inline(always)]
    fn run<D: Dim>(self, d: D) {
        let m = d.get();
        let RobotUpdate {
            m: _,
            dt,
            gamma,
            consensus,
            inv_gain,
            blk,
            rates: r,
            fa,
            cons,
            lhs,
            rhs,
        } = self;
        // Positions, Λ and λ: explicit Euler, from the compact rates [u | w K_i | K_i | φ_i]:
        // Λ̇[j][c] = (w K_i)[j] K_i[c] (upper triangle, packed row by row), λ̇[j] = (w K_i)[j] φ_i.
        blk[0] += dt * r[0];
        blk[1] += dt * r[1];
        let (wk, kp, phi) = (&r[2..2 + m], &r[2 + m..2 + 2 * m], r[2 + 2 * m]);
        let (a, tail) = blk[2..].split_at_mut(m);
        let (big, small) = tail.split_at_mut(packed_len(m));
        let mut off = 0;
        for j in 0..m {
            let row = &mut big[off..off + m - j];
            for (x, &k) in row.iter_mut().zip(&kp[j..]) {
                *x += dt * (wk[j] * k);
            }
            off += m - j;
            small[j] += dt * (wk[j] * phi);
        }
        // â: (Γ⁻¹ + dt γ Λ⁺) â⁺ = Γ⁻¹ â + dt (−F â + γ λ⁺ − ζ cons), by Cholesky on the upper
        // triangle (Λ⁺'s packed rows). Γ⁻¹ is positive definite and Λ⁺ positive
        // semidefinite, so the matrix is SPD; if rounding makes a pivot non-positive, â
        // keeps its explicit value.
        let dg = dt * gamma;
        let mut off = 0;
        for j in 0..m {
            let row = &mut lhs[j * m + j..j * m + m];
            for (v, &l) in row.iter_mut().zip(&big[off..off + m - j]) {
                *v = dg * l;
            }
            off += m - j;
            row[0] += inv_gain[j];
            rhs[j] = inv_gain[j] * a[j] + dt * (-fa[j] + gamma * small[j] - consensus * cons[j]);
        }
        if cholesky_solve(d, lhs, rhs) {
            a.copy_from_slice(&rhs[..m]);
        }
    }
}

impl<S: SensoryFunction> AdaptiveSimulation<S> {
    pub(super) fn semi_implicit_update(&self, x: &mut [f64], rates: &[f64]) {
        let m = self.sys.basis.len();
        let b = block_len(m);
        let (dt, g) = (self.dt, &self.sys.gains);
        let (gamma, consensus) = (g.gamma(), g.consensus());
        let inv_gain = &self.inv_gain;
        let (fa_all, cons_all) = (&self.sys.f_times_a, &self.sys.consensus);
        x.par_chunks_mut(b)
            .zip(rates.par_chunks(compact_len(m)))
            .enumerate()
            .with_min_len(MIN_ROBOTS_PER_TASK)
            .for_each(|(i, (blk, r))| {
                SOLVE.with(|cell| {
                    let mut buf = cell.borrow_mut();
                    let (lhs, rhs) = &mut *buf;
                    lhs.resize(m * m, 0.0);
                    rhs.resize(m, 0.0);
                    simd::dispatch(RobotUpdate {
                        m,
                        dt,
                        gamma,
                        consensus,
                        inv_gain,
                        blk,
                        rates: r,
                        fa: &fa_all[i * m..(i + 1) * m],
                        cons: &cons_all[i * m..(i + 1) * m],
                        lhs,
                        rhs,
                    });
                });
            });
    }
}
