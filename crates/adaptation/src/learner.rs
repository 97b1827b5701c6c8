//! The learner's small dense products per robot (eq. 21–22): `F_i`, `F_i â_i` and
//! `Λ_i â_i`, written so that they vectorise across the rows j (each entry keeps its own
//! operations in its own order: a sum over c runs c = 0, 1, …, m − 1 from 0 whatever the
//! SIMD width), in rows padded to a fixed 16 lanes for m ≤ 16, with the same bits as the
//! plain loops.

use ladybug_control::GainMatrix;

/// The basis size m: a compile-time constant ([`Fixed`], so that the small loops unroll
/// and the small copies are inline moves) or a run-time one (`usize`); the same
/// operations either way.
pub(crate) trait Dim: Copy {
    /// m.
    fn get(self) -> usize;
}

/// m known at compile time.
#[derive(Clone, Copy)]
pub(crate) struct Fixed<const N: usize>;

impl<const N: usize> Dim for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

impl Dim for usize {
    #[inline(always)]
    fn get(self) -> usize {
        self
    }
}

/// The paper's basis size (a constant and a 3 × 3 grid), the one specialised.
pub(crate) const PAPER_M: usize = 10;

/// Lanes of the fixed-width paths (networks with m ≤ 16): rows padded with zeros to 16
/// lanes, so that the lane loops have a fixed length and vectorise at every width.
pub(crate) const LANES: usize = 16;

/// Scratch of [`learner_products`] (m × m and 2m numbers, reused).
#[derive(Debug, Default, Clone)]
pub(crate) struct LearnerScratch {
    /// `Λ_i` unpacked into a dense symmetric matrix.
    dense: Vec<f64>,
    /// `(A_j0, A_j1) K / M̂` by rows j: x parts, then y parts.
    b: Vec<f64>,
}

/// What [`learner_products`] reads: one robot's cell moments, gain and learner state.
pub(crate) struct LearnerInputs<'a> {
    /// `A = ∫ K(q) (q − p_i)ᵀ` (m × 2, interleaved: `a[2j] = A_j0`, `a[2j + 1] = A_j1`).
    pub(crate) a: &'a [f64],
    /// `1 / M̂_i`.
    pub(crate) inv_mass: f64,
    /// `K` with the effective `f_i`.
    pub(crate) kg: GainMatrix,
    /// `â_i`.
    pub(crate) a_hat: &'a [f64],
    /// `Λ_i`, packed (upper triangle by rows).
    pub(crate) packed_lambda: &'a [f64],
}

/// Where [`learner_products`] writes: `F_i` (m × m, column-major), `F_i â_i` and
/// `Λ_i â_i` (m each).
pub(crate) struct LearnerProducts<'a> {
    /// `F_i`: `f[c m + j] = F_jc`.
    pub(crate) f: &'a mut [f64],
    /// `F_i â_i`.
    pub(crate) fa: &'a mut [f64],
    /// `Λ_i â_i`.
    pub(crate) la: &'a mut [f64],
}

/// `F_i = A K Aᵀ / M̂` (eq. 21) column by column into `out.f`, `F_i â_i` into `out.fa` and
/// `Λ_i â_i` into `out.la` (see [`LearnerInputs`], [`LearnerProducts`]). Entry by entry:
/// `F_jc = b_j·x A_c0 + b_j·y A_c1` with `b_j = (A_j0 / M̂, A_j1 / M̂) K` (as
/// `A_j0 · (1/M̂)`), and the sums over c in ascending order from 0.
#[inline(always)]
pub(crate) fn learner_products<D: Dim>(
    d: D,
    input: &LearnerInputs<'_>,
    scratch: &mut LearnerScratch,
    out: LearnerProducts<'_>,
) {
    let LearnerInputs {
        a,
        inv_mass,
        kg,
        a_hat,
        packed_lambda,
    } = *input;
    let LearnerProducts { f, fa, la } = out;
    let m = d.get();
    let (a, a_hat, f, fa, la) = (
        &a[..2 * m],
        &a_hat[..m],
        &mut f[..m * m],
        &mut fa[..m],
        &mut la[..m],
    );
    if m <= LANES {
        // Rows j in fixed lanes (zero padding: the padded lanes compute zeros, never read).
        let (mut bx, mut by) = ([0.0; LANES], [0.0; LANES]);
        for j in 0..m {
            let (a0, a1) = (a[2 * j] * inv_mass, a[2 * j + 1] * inv_mass);
            bx[j] = a0 * kg.k + a1 * kg.f;
            by[j] = -a0 * kg.f + a1 * kg.k;
        }
        let mut sfa = [0.0; LANES];
        for c in 0..m {
            let (ac0, ac1, ah) = (a[2 * c], a[2 * c + 1], a_hat[c]);
            let mut col = [0.0; LANES];
            for j in 0..LANES {
                col[j] = bx[j] * ac0 + by[j] * ac1;
                sfa[j] += col[j] * ah;
            }
            f[c * m..(c + 1) * m].copy_from_slice(&col[..m]);
        }
        fa.copy_from_slice(&sfa[..m]);
        // Λ â row by row, each sum over c ascending from 0 (as in the general route):
        // row j of the symmetric Λ is packed row c's entry j − c for c < j, then packed
        // row j from its diagonal. Scalar sums straight from the packed rows: gathering
        // the columns into lanes first stalled on every column (the lanes' vector load
        // waited for the scalar stores that built them: 6% of `adaptive_loop`, `perf
        // annotate`).
        let mut starts = [0usize; LANES];
        let mut off = 0;
        for (j, s) in starts.iter_mut().enumerate().take(m) {
            *s = off;
            off += m - j;
        }
        for (j, l) in la.iter_mut().enumerate() {
            let mut s = 0.0;
            for (c, &ah) in a_hat.iter().enumerate().take(j) {
                s += packed_lambda[starts[c] + j - c] * ah;
            }
            let row = &packed_lambda[starts[j]..starts[j] + m - j];
            for (&v, &ah) in row.iter().zip(&a_hat[j..]) {
                s += v * ah;
            }
            *l = s;
        }
        return;
    }
    scratch.b.resize(2 * m, 0.0);
    let (bx, by) = scratch.b.split_at_mut(m);
    for j in 0..m {
        let (a0, a1) = (a[2 * j] * inv_mass, a[2 * j + 1] * inv_mass);
        bx[j] = a0 * kg.k + a1 * kg.f;
        by[j] = -a0 * kg.f + a1 * kg.k;
    }
    fa.fill(0.0);
    for c in 0..m {
        let (ac0, ac1, ah) = (a[2 * c], a[2 * c + 1], a_hat[c]);
        let col = &mut f[c * m..(c + 1) * m];
        for j in 0..m {
            let fjc = bx[j] * ac0 + by[j] * ac1;
            col[j] = fjc;
            fa[j] += fjc * ah;
        }
    }
    scratch.dense.resize(m * m, 0.0);
    let dense = &mut scratch.dense[..m * m];
    let mut off = 0;
    for j in 0..m {
        for c in j..m {
            let v = packed_lambda[off + c - j];
            dense[j * m + c] = v;
            dense[c * m + j] = v;
        }
        off += m - j;
    }
    la.fill(0.0);
    for c in 0..m {
        let (row, ah) = (&dense[c * m..(c + 1) * m], a_hat[c]);
        for j in 0..m {
            la[j] += row[j] * ah;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Fixed, LearnerInputs, LearnerProducts, LearnerScratch, PAPER_M, learner_products};
    use crate::robot::{packed_index, packed_len};
    use ladybug_control::GainMatrix;
    use ladybug_testkit::strategies::Xorshift;

    /// One robot's inputs with every part non-zero (Λ_i too, so that `Λ_i â_i` is tested).
    fn inputs(m: usize, seed: u64) -> (Vec<f64>, f64, GainMatrix, Vec<f64>, Vec<f64>) {
        let mut r = Xorshift::new(seed);
        let a = (0..2 * m).map(|_| r.range(-0.3, 0.3)).collect();
        let a_hat = (0..m).map(|_| r.range(0.1, 50.0)).collect();
        let lambda = (0..packed_len(m)).map(|_| r.range(-2.0, 2.0)).collect();
        (
            a,
            1.0 / r.range(0.5, 20.0),
            GainMatrix { k: 3.0, f: -7.5 },
            a_hat,
            lambda,
        )
    }

    fn products(
        m: usize,
        (a, inv_mass, kg, a_hat, lambda): &(Vec<f64>, f64, GainMatrix, Vec<f64>, Vec<f64>),
        scratch: &mut LearnerScratch,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (mut f, mut fa, mut la) = (vec![0.0; m * m], vec![0.0; m], vec![0.0; m]);
        let input = LearnerInputs {
            a,
            inv_mass: *inv_mass,
            kg: *kg,
            a_hat,
            packed_lambda: lambda,
        };
        let out = LearnerProducts {
            f: &mut f,
            fa: &mut fa,
            la: &mut la,
        };
        if m == PAPER_M {
            learner_products(Fixed::<PAPER_M>, &input, scratch, out);
        } else {
            learner_products(m, &input, scratch, out);
        }
        (f, fa, la)
    }

    /// Every route of `learner_products` (the 16 lanes at m = 5, the paper's fixed m = 10,
    /// the general route at m = 17 and 26; a scratch reused from a larger m, so stale
    /// entries would show) against (1) the plain loops the module documents, bit for bit,
    /// and (2) the matrices of eq. 21–22 by nalgebra, `F = A K Aᵀ / M̂`, `F â`, `Λ â`,
    /// within `8 ε Σ|terms|` per entry (a product of at most 4 factors and a sum of at most
    /// m terms, in a different order).
    #[test]
    fn products_are_the_plain_loops_and_eq_21() {
        let mut scratch = LearnerScratch::default();
        for (m, seed) in [(26, 1u64), (5, 2), (PAPER_M, 3), (17, 4), (26, 5)] {
            let x = inputs(m, seed);
            let (f, fa, la) = products(m, &x, &mut scratch);
            let (a, inv_mass, kg, a_hat, lambda) = &x;
            let lam = |j: usize, c: usize| lambda[packed_index(m, j.min(c), j.max(c))];
            // (1) The documented plain loops.
            for j in 0..m {
                let (a0, a1) = (a[2 * j] * inv_mass, a[2 * j + 1] * inv_mass);
                let (bx, by) = (a0 * kg.k + a1 * kg.f, -a0 * kg.f + a1 * kg.k);
                let (mut sfa, mut sla) = (0.0, 0.0);
                for c in 0..m {
                    let fjc = bx * a[2 * c] + by * a[2 * c + 1];
                    assert_eq!(f[c * m + j].to_bits(), fjc.to_bits(), "m {m}: F[{j}][{c}]");
                    sfa += fjc * a_hat[c];
                    sla += lam(j, c) * a_hat[c];
                }
                assert_eq!(fa[j].to_bits(), sfa.to_bits(), "m {m}: (F â)[{j}]");
                assert_eq!(la[j].to_bits(), sla.to_bits(), "m {m}: (Λ â)[{j}]");
            }
            // (2) eq. 21–22 as matrices.
            let am = nalgebra::DMatrix::from_fn(m, 2, |j, c| a[2 * j + c]);
            let k = nalgebra::Matrix2::new(kg.k, -kg.f, kg.f, kg.k);
            let k = nalgebra::DMatrix::from_fn(2, 2, |r, c| k[(r, c)]);
            let want_f = &am * &k * am.transpose() * *inv_mass;
            let ah = nalgebra::DVector::from_column_slice(a_hat);
            let want_fa = &want_f * &ah;
            let want_la = nalgebra::DMatrix::from_fn(m, m, lam) * &ah;
            let eps = 8.0 * f64::EPSILON;
            for j in 0..m {
                let mut size_fa = 0.0;
                for c in 0..m {
                    let size = (a[2 * j].abs() + a[2 * j + 1].abs())
                        * (kg.k.abs() + kg.f.abs())
                        * (a[2 * c].abs() + a[2 * c + 1].abs())
                        * inv_mass;
                    let d = (f[c * m + j] - want_f[(j, c)]).abs();
                    assert!(d <= eps * size, "m {m}: F[{j}][{c}] off by {d:e}");
                    size_fa += size * a_hat[c];
                }
                let size_la: f64 = (0..m).map(|c| (lam(j, c) * a_hat[c]).abs()).sum();
                let (dfa, dla) = ((fa[j] - want_fa[j]).abs(), (la[j] - want_la[j]).abs());
                assert!(
                    dfa <= m as f64 * eps * size_fa,
                    "m {m}: (F â)[{j}] off by {dfa:e}"
                );
                assert!(
                    dla <= m as f64 * eps * size_la,
                    "m {m}: (Λ â)[{j}] off by {dla:e}"
                );
            }
        }
    }
}
