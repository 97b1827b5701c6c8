//! The semi-implicit step's per-robot update: explicit Euler for positions, Λ and λ, and
//! the stiff linear term of the adaptation law solved implicitly by Cholesky. Robots go
//! [`LANES`] at a time: each builds its own system, and the [`LANES`] Cholesky solves run
//! side by side, one robot per SIMD lane (a solve alone is a chain of m dependent square
//! roots and divisions with 1- to m-long row updates: latency-bound). Dispatched once per
//! group to the active SIMD level ([`ladybug_quadrature::simd`]); every lane does the
//! scalar solve's operations in its order, so the bits are those of one robot at a time,
//! at every level.

use super::{AdaptiveSimulation, MIN_ROBOTS_PER_TASK, TasksOf};
use crate::learner::{Dim, Fixed, PAPER_M};
use crate::robot::{block_len, compact_len, packed_len};
use ladybug_control::SensoryFunction;
use ladybug_quadrature::simd::{self, Simd, WithSimd};
use rayon::prelude::*;
use std::cell::RefCell;

/// Robots whose Cholesky solves run side by side ([`cholesky_solve_lanes`]): one AVX-512
/// register of `f64`.
const LANES: usize = 8;

/// A group's systems, lane-interleaved: `A` (m × m, row-major) and `r` (m).
type LaneSystems = (Vec<[f64; LANES]>, Vec<[f64; LANES]>);

thread_local! {
    static SOLVE: RefCell<LaneSystems> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Solve `A x = r` in place for a symmetric positive definite `A` (m × m, row-major; only
/// its upper triangle is read): Cholesky `A = Uᵀ U` into `a`'s upper triangle (`U = Lᵀ`:
/// row k of `U` is column k of the lower factor `L`, so the updates run along contiguous
/// rows and vectorise), with the *reciprocals* of the diagonal on the diagonal (m
/// divisions instead of m (m + 1) / 2 + 2m), then the two triangular solves into `r`.
/// Every entry is computed by the same operations in the same order as the textbook
/// row-by-row `L` (`s = a_ij − Σ_{k<j} L_ik L_jk`, k ascending), so the bits do not
/// depend on the SIMD width. Returns `false` (leaving `r` unspecified) when a pivot is
/// not positive. The oracle of [`cholesky_solve_lanes`] (bit for bit, in the tests).
#[cfg(test)]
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

/// [`cholesky_solve`] for [`LANES`] systems side by side: `a[j * m + c][l]` is entry
/// `(j, c)` of system `l` (only the upper triangle is read) and `r[j][l]` its right-hand
/// side. Each lane runs exactly the scalar solve's operations in its order (no lane ever
/// reads another), so a lane's result has the bits of [`cholesky_solve`] on its system.
/// Returns, per lane, whether every pivot was positive (where not, that lane's `r` is
/// unspecified; the other lanes are unaffected).
#[inline(always)]
fn cholesky_solve_lanes<D: Dim>(
    d: D,
    a: &mut [[f64; LANES]],
    r: &mut [[f64; LANES]],
) -> [bool; LANES] {
    let m = d.get();
    let (a, r) = (&mut a[..m * m], &mut r[..m]);
    let mut ok = [true; LANES];
    for j in 0..m {
        let (done, rest) = a.split_at_mut(j * m);
        let row = &mut rest[j..m];
        for k in 0..j {
            let uk = &done[k * m + j..k * m + m];
            let ukj = uk[0];
            for (x, u) in row.iter_mut().zip(uk) {
                for l in 0..LANES {
                    x[l] -= u[l] * ukj[l];
                }
            }
        }
        let (d, mut inv) = (row[0], [0.0; LANES]);
        for l in 0..LANES {
            ok[l] &= d[l] > 0.0 && d[l].is_finite();
            inv[l] = 1.0 / d[l].sqrt();
        }
        row[0] = inv;
        for x in &mut row[1..] {
            for l in 0..LANES {
                x[l] *= inv[l];
            }
        }
    }
    for k in 0..m {
        let uk = &a[k * m + k..k * m + m];
        let mut rk = r[k];
        for l in 0..LANES {
            rk[l] *= uk[0][l];
        }
        r[k] = rk;
        for (x, u) in r[k + 1..].iter_mut().zip(&uk[1..]) {
            for l in 0..LANES {
                x[l] -= u[l] * rk[l];
            }
        }
    }
    for i in (0..m).rev() {
        let ui = &a[i * m + i..i * m + m];
        let mut s = r[i];
        for (u, x) in ui[1..].iter().zip(&r[i + 1..]) {
            for l in 0..LANES {
                s[l] -= u[l] * x[l];
            }
        }
        for l in 0..LANES {
            s[l] *= ui[0][l];
        }
        r[i] = s;
    }
    ok
}

/// The semi-implicit update of up to [`LANES`] consecutive robots (see
/// [`AdaptiveSimulation::step`]).
struct GroupUpdate<'a> {
    m: usize,
    dt: f64,
    gamma: f64,
    consensus: f64,
    /// `1/Γ_jj`.
    inv_gain: &'a [f64],
    /// The robots' state blocks, one after another, updated in place.
    blocks: &'a mut [f64],
    /// Their compact rates `[u | w K_i | K_i | φ_i]`, one after another.
    rates: &'a [f64],
    /// Their `F_i â_i` and consensus sums of the evaluation (m each).
    fa: &'a [f64],
    cons: &'a [f64],
    /// The lane-interleaved systems (m × m and m).
    lhs: &'a mut [[f64; LANES]],
    rhs: &'a mut [[f64; LANES]],
}

impl WithSimd for GroupUpdate<'_> {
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

impl GroupUpdate<'_> {
    #[inline(always)]
    fn run<D: Dim>(self, d: D) {
        let m = d.get();
        let GroupUpdate {
            m: _,
            dt,
            gamma,
            consensus,
            inv_gain,
            blocks,
            rates,
            fa,
            cons,
            lhs,
            rhs,
        } = self;
        let (b, c) = (block_len(m), compact_len(m));
        let robots = blocks.len() / b;
        let dg = dt * gamma;
        for (lane, (blk, r)) in blocks
            .chunks_exact_mut(b)
            .zip(rates.chunks_exact(c))
            .enumerate()
        {
            // Positions, Λ and λ: explicit Euler, from the compact rates
            // [u | w K_i | K_i | φ_i]: Λ̇[j][c] = (w K_i)[j] K_i[c] (upper triangle, packed
            // row by row), λ̇[j] = (w K_i)[j] φ_i.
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
            // â: (Γ⁻¹ + dt γ Λ⁺) â⁺ = Γ⁻¹ â + dt (−F â + γ λ⁺ − ζ cons), into this robot's
            // lane (the upper triangle, from Λ⁺'s packed rows). Γ⁻¹ is positive definite
            // and Λ⁺ positive semidefinite, so the matrix is SPD.
            let (fa, cons) = (
                &fa[lane * m..(lane + 1) * m],
                &cons[lane * m..(lane + 1) * m],
            );
            let mut off = 0;
            for j in 0..m {
                let row = &mut lhs[j * m + j..j * m + m];
                for (v, &l) in row.iter_mut().zip(&big[off..off + m - j]) {
                    v[lane] = dg * l;
                }
                off += m - j;
                row[0][lane] += inv_gain[j];
                rhs[j][lane] =
                    inv_gain[j] * a[j] + dt * (-fa[j] + gamma * small[j] - consensus * cons[j]);
            }
        }
        // Lanes without a robot: the identity system (solved, never read).
        for lane in robots..LANES {
            for j in 0..m {
                for (k, v) in lhs[j * m + j..j * m + m].iter_mut().enumerate() {
                    v[lane] = if k == 0 { 1.0 } else { 0.0 };
                }
                rhs[j][lane] = 0.0;
            }
        }
        // If rounding makes a pivot non-positive, that robot's â keeps its explicit value.
        let ok = cholesky_solve_lanes(d, lhs, rhs);
        for (lane, blk) in blocks.chunks_exact_mut(b).enumerate() {
            if ok[lane] {
                for (a, x) in blk[2..2 + m].iter_mut().zip(&rhs[..m]) {
                    *a = x[lane];
                }
            }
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
        x.par_chunks_mut(LANES * b)
            .zip(rates.par_chunks(LANES * compact_len(m)))
            .zip(fa_all.par_chunks(LANES * m))
            .zip(cons_all.par_chunks(LANES * m))
            .tasks_of(MIN_ROBOTS_PER_TASK / LANES)
            .for_each(|(((blocks, r), fa), cons)| {
                SOLVE.with(|cell| {
                    let mut buf = cell.borrow_mut();
                    let (lhs, rhs) = &mut *buf;
                    lhs.resize(m * m, [0.0; LANES]);
                    rhs.resize(m, [0.0; LANES]);
                    simd::dispatch(GroupUpdate {
                        m,
                        dt,
                        gamma,
                        consensus,
                        inv_gain,
                        blocks,
                        rates: r,
                        fa,
                        cons,
                        lhs,
                        rhs,
                    });
                });
            });
    }
}

#[cfg(test)]
mod tests {
    use super::{LANES, cholesky_solve, cholesky_solve_lanes};
    use crate::learner::{Fixed, PAPER_M};
    use ladybug_testkit::strategies::Xorshift;

    /// A random SPD system of size m (row-major, full): `B Bᵀ` (entries of `B` uniform in
    /// [−1, 1)) plus a diagonal uniform in [0.1, 1.1), and a right-hand side in [−2, 2).
    fn spd(r: &mut Xorshift, m: usize) -> (Vec<f64>, Vec<f64>) {
        let b: Vec<f64> = (0..m * m).map(|_| r.range(-1.0, 1.0)).collect();
        let mut a = vec![0.0; m * m];
        for j in 0..m {
            for c in 0..m {
                let s: f64 = (0..m).map(|k| b[j * m + k] * b[c * m + k]).sum();
                a[j * m + c] = s + if j == c { 0.1 + r.unit() } else { 0.0 };
            }
        }
        let rhs = (0..m).map(|_| r.range(-2.0, 2.0)).collect();
        (a, rhs)
    }

    /// Each lane of the side-by-side solve has the bits of the scalar solve (the oracle)
    /// on its own system, and its own verdict: lanes whose system has a non-positive, a
    /// zero or a NaN pivot (in the first row, or a later one made singular) fail alone,
    /// the others are unaffected. m = 1, 2, 5, the paper's 10 (its fixed size too) and 17.
    #[test]
    fn lanes_are_the_scalar_solve_bit_for_bit() {
        let mut r = Xorshift::new(0x1a9e5);
        for m in [1usize, 2, 5, PAPER_M, 17] {
            for round in 0..4 {
                let mut systems: Vec<(Vec<f64>, Vec<f64>)> =
                    (0..LANES).map(|_| spd(&mut r, m)).collect();
                if round > 0 {
                    // Break some lanes: a negative, a zero and a NaN first pivot, and (m ≥ 2)
                    // a singular trailing block (row m − 1 a copy of row m − 2).
                    systems[round].0[0] = -1.0;
                    systems[(round + 2) % LANES].0[0] = 0.0;
                    systems[(round + 4) % LANES].0[0] = f64::NAN;
                    if m >= 2 {
                        let (a, _) = &mut systems[(round + 6) % LANES];
                        for c in 0..m {
                            a[(m - 1) * m + c] = a[(m - 2) * m + c];
                            a[c * m + m - 1] = a[c * m + m - 2];
                        }
                    }
                }
                let mut a = vec![[0.0; LANES]; m * m];
                let mut rhs = vec![[0.0; LANES]; m];
                for (l, (sa, sr)) in systems.iter().enumerate() {
                    for (e, &v) in a.iter_mut().zip(sa) {
                        e[l] = v;
                    }
                    for (e, &v) in rhs.iter_mut().zip(sr) {
                        e[l] = v;
                    }
                }
                let ok = if m == PAPER_M {
                    cholesky_solve_lanes(Fixed::<PAPER_M>, &mut a, &mut rhs)
                } else {
                    cholesky_solve_lanes(m, &mut a, &mut rhs)
                };
                let mut failed = 0;
                for (l, (sa, sr)) in systems.iter().enumerate() {
                    let (mut sa, mut sr) = (sa.clone(), sr.clone());
                    let want = cholesky_solve(m, &mut sa, &mut sr);
                    assert_eq!(ok[l], want, "m {m}, round {round}, lane {l}");
                    if want {
                        for (j, x) in sr.iter().enumerate() {
                            assert_eq!(rhs[j][l].to_bits(), x.to_bits(), "m {m}, lane {l}, x_{j}");
                        }
                    } else {
                        failed += 1;
                    }
                }
                // The broken lanes did fail (the singular block may round either way).
                let broken = match round {
                    0 => 0,
                    _ => 3,
                };
                assert!(failed >= broken, "m {m}, round {round}: {failed} failed");
            }
        }
    }
}
