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
        let (mut sfa, mut sla) = ([0.0; LANES], [0.0; LANES]);
        for c in 0..m {
            let (ac0, ac1, ah) = (a[2 * c], a[2 * c + 1], a_hat[c]);
            let mut col = [0.0; LANES];
            for j in 0..LANES {
                col[j] = bx[j] * ac0 + by[j] * ac1;
                sfa[j] += col[j] * ah;
            }
            f[c * m..(c + 1) * m].copy_from_slice(&col[..m]);
            // Column c of the symmetric Λ: packed rows j < c at offset c − j, then row c.
            let mut lc = [0.0; LANES];
            let mut off = 0;
            for (j, l) in lc.iter_mut().enumerate().take(c) {
                *l = packed_lambda[off + c - j];
                off += m - j;
            }
            lc[c..m].copy_from_slice(&packed_lambda[off..off + m - c]);
            for j in 0..LANES {
                sla[j] += lc[j] * ah;
            }
        }
        fa.copy_from_slice(&sfa[..m]);
        la.copy_from_slice(&sla[..m]);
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
