//! One robot's adaptive update: a function of its own state, its own cell, its own
//! measurement `φ(p_i)` and its Voronoi neighbours (their `â_j` and shared edge lengths,
//! for consensus) — nothing else reaches it.

use crate::AdaptationGains;
use crate::learner::{
    Fixed, LearnerInputs, LearnerProducts, LearnerScratch, PAPER_M, learner_products,
};
use ladybug_control::{BasisNetwork, GainMatrix, effective_exploration_gain};
use ladybug_geometry::{ConvexPolygon, Point, PolygonView, Vector};
use ladybug_quadrature::simd::{self, Simd, WithSimd};
use ladybug_quadrature::{
    BATCH, DensityScale, GaussianTerm, QuadratureError, Rule, batch_dot, integrate_batched_at,
};

/// Robot i's learner state as slices of the flat state: `â_i` (m), `Λ_i` (symmetric,
/// its upper triangle packed: [`packed_len`] numbers, see [`packed_index`]) and `λ_i` (m)
/// (eq. 19–20).
#[derive(Debug, Clone, Copy)]
pub struct LearnerView<'a> {
    /// `â_i`.
    pub a_hat: &'a [f64],
    /// `Λ_i = ∫ w K_i K_iᵀ dτ`, upper triangle packed row by row.
    pub big_lambda: &'a [f64],
    /// `λ_i = ∫ w K_i φ_i dτ`.
    pub small_lambda: &'a [f64],
}

impl LearnerView<'_> {
    /// `Λ_i[j][c]` (either triangle).
    #[inline]
    pub fn lambda(&self, j: usize, c: usize) -> f64 {
        let m = self.a_hat.len();
        self.big_lambda[packed_index(m, j.min(c), j.max(c))]
    }

    /// `Λ_i` as a full symmetric matrix.
    pub fn lambda_matrix(&self) -> nalgebra::DMatrix<f64> {
        let m = self.a_hat.len();
        nalgebra::DMatrix::from_fn(m, m, |j, c| self.lambda(j, c))
    }
}

/// Numbers in a packed symmetric m × m matrix: `m (m + 1) / 2`.
pub fn packed_len(m: usize) -> usize {
    m * (m + 1) / 2
}

/// Position of entry `(j, c)`, `j ≤ c`, of a symmetric m × m matrix stored as its upper
/// triangle row by row: `j m − j (j − 1) / 2 + (c − j)`.
#[inline]
pub fn packed_index(m: usize, j: usize, c: usize) -> usize {
    debug_assert!(j <= c && c < m);
    j * (2 * m + 1 - j) / 2 + (c - j)
}

/// What robot i hears from a Voronoi neighbour j.
#[derive(Debug, Clone, Copy)]
pub struct Neighbour<'a> {
    /// j.
    pub index: usize,
    /// `â_j` (for the consensus term).
    pub a_hat: &'a [f64],
    /// `l_ij`, the length of the shared cell edge (the consensus weight).
    pub shared_edge: f64,
}

/// Everything robot i's update may use.
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveRobotInput<'a> {
    /// Time t.
    pub time: f64,
    /// `p_i`.
    pub position: Point,
    /// `f_i`.
    pub exploration_gain: f64,
    /// `V_i`.
    pub cell: PolygonView<'a>,
    /// Own learner state.
    pub learner: LearnerView<'a>,
    /// The measurement `φ(p_i)` (Assumption 2).
    pub measurement: f64,
    /// The Voronoi neighbours.
    pub neighbours: &'a [Neighbour<'a>],
}

/// The fixed, shared parts of the law.
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveContext<'a> {
    /// Q.
    pub region: &'a ConvexPolygon,
    /// `K(q)`.
    pub basis: &'a BasisNetwork,
    /// γ, Γ, a_min, w, ζ.
    pub gains: &'a AdaptationGains,
    /// Control gain k.
    pub k: f64,
    /// Cell integrals' rule.
    pub rule: &'a Rule,
    /// Step for the discrete boundary rule.
    pub dt: Option<f64>,
}

/// Scratch buffers reused across calls (nothing is allocated per quadrature point, nor
/// per call once warm). After a call it also holds `F_i` and the consensus sum, which the
/// semi-implicit step reads.
#[derive(Debug, Default, Clone)]
pub struct RobotWorkspace {
    /// `K_i = K(p_i)` of the last call.
    pub basis_at_position: Vec<f64>,
    /// `w K_i` of the last call.
    pub weighted_basis: Vec<f64>,
    /// `â̇_i` of the last call (eq. 23, projected).
    pub a_rate: Vec<f64>,
    basis_rows: Vec<[f64; BATCH]>,
    acc: Vec<f64>,
    /// `F_i` (m × m, column-major: `f_matrix[c m + j] = F_jc`) of the last call (eq. 21).
    pub f_matrix: Vec<f64>,
    /// `F_i â_i` of the last call (what the semi-implicit step needs; m values).
    pub f_times_a: Vec<f64>,
    /// `Σ_j l_ij (â_i − â_j)` of the last call.
    pub consensus: Vec<f64>,
    /// `φ̂_i`'s terms for the accuracy-driven rule (`Rule::Auto`) of the last call.
    scale: Vec<GaussianTerm>,
    /// `â̇_pre` of the last call (eq. 22, with the consensus term).
    pub a_pre_rate: Vec<f64>,
    /// `Λ_i â_i`.
    lambda_a: Vec<f64>,
    learner: LearnerScratch,
}

/// Robot i's estimated quantities and control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotEstimates {
    /// `M̂_i = ∫_{V_i} φ̂_i` (eq. 14).
    pub mass_hat: f64,
    /// `Ĉ_i = L̂_i / M̂_i` (eq. 14).
    pub centroid_hat: Point,
    /// `ê_i = Ĉ_i − p_i` (eq. 17).
    pub error_hat: Vector,
    /// `u_i = K ê_i` (eq. 18).
    pub velocity: Vector,
    /// The exploration gain used (0 under the boundary rule).
    pub effective_gain: f64,
    /// `w(t)`.
    pub weight: f64,
}

/// Block length of one robot in the flat state: `[p (2) | â (m) | Λ (packed, m (m + 1) / 2)
/// | λ (m)]`.
pub fn block_len(m: usize) -> usize {
    2 + m + packed_len(m) + m
}

/// Robot i's rates, written into `out` with the state block layout
/// `[ṗ (2) | â̇ (m) | Λ̇ (packed) | λ̇ (m)]`:
///
/// - `ṗ_i = u_i = K ê_i` (eq. 18) with the boundary rule;
/// - `Λ̇_i = w K_i K_iᵀ`, `λ̇_i = w K_i φ_i` (eq. 19–20), `K_i = K(p_i)`, `φ_i` measured;
/// - `â̇_pre = −F_i â_i − γ (Λ_i â_i − λ_i) − ζ Σ_j l_ij (â_i − â_j)` (eq. 22, consensus
///   optional), `F_i = (∫ K (q − p_i)ᵀ) K (∫ (q − p_i) Kᵀ) / M̂_i` (eq. 21, the full
///   non-symmetric gain matrix K of the control actually applied);
/// - `â̇_i = Γ (â̇_pre − I_proj â̇_pre)` (eq. 23, with the time derivative the proof
///   needs), `I_proj(j) = 1` exactly when `â_i(j) ≤ a_min` and `â̇_pre(j) < 0` (eq. 24).
///
/// # Errors
/// [`QuadratureError`] when the estimated mass is not positive or an integral fails.
///
/// # Panics
/// If the slices do not match the basis size m.
pub fn robot_rates(
    ctx: &AdaptiveContext<'_>,
    input: &AdaptiveRobotInput<'_>,
    ws: &mut RobotWorkspace,
    out: &mut [f64],
) -> Result<RobotEstimates, QuadratureError> {
    let m = ctx.basis.len();
    assert_eq!(out.len(), block_len(m));
    let est = robot_terms(ctx, input, ws)?;
    let (wk, kp) = (&ws.weighted_basis, &ws.basis_at_position);
    out[0] = est.velocity.x;
    out[1] = est.velocity.y;
    let (a_rate, rest) = out[2..].split_at_mut(m);
    let (big_rate, small_rate) = rest.split_at_mut(packed_len(m));
    a_rate.copy_from_slice(&ws.a_rate);
    for j in 0..m {
        small_rate[j] = wk[j] * input.measurement;
        for c in j..m {
            big_rate[packed_index(m, j, c)] = wk[j] * kp[c];
        }
    }
    Ok(est)
}

/// Length of robot i's compact rates ([`robot_terms`]): `[u (2) | w K_i (m) | K_i (m) | φ_i]`.
pub fn compact_len(m: usize) -> usize {
    3 + 2 * m
}

/// What [`robot_rates`] computes (dispatched once per robot to the active SIMD level,
/// [`ladybug_quadrature::simd`]), without writing the `m²` entries of `Λ̇_i = w K_i K_iᵀ`
/// (a rank-one matrix): afterwards `ws` holds `â̇_i` ([`RobotWorkspace::a_rate`]),
/// `K_i = K(p_i)` ([`RobotWorkspace::basis_at_position`]) and `w K_i`
/// ([`RobotWorkspace::weighted_basis`]), from which `Λ̇_i[j][c] = (w K_i)[j] K_i[c]` and
/// `λ̇_i = (w K_i) φ_i` follow with the same bits as in [`robot_rates`].
///
/// # Errors
/// As [`robot_rates`].
///
/// # Panics
/// If the slices do not match the basis size m.
pub fn robot_terms(
    ctx: &AdaptiveContext<'_>,
    input: &AdaptiveRobotInput<'_>,
    ws: &mut RobotWorkspace,
) -> Result<RobotEstimates, QuadratureError> {
    struct Op<'a, 'b, 'c> {
        ctx: &'a AdaptiveContext<'b>,
        input: &'a AdaptiveRobotInput<'c>,
        ws: &'a mut RobotWorkspace,
    }
    impl WithSimd for Op<'_, '_, '_> {
        type Output = Result<RobotEstimates, QuadratureError>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            robot_terms_at(simd, self.ctx, self.input, self.ws)
        }
    }
    simd::dispatch(Op { ctx, input, ws })
}

/// [`robot_terms`] at the caller's SIMD level (`simd` is its token): the whole robot, the
/// cell integrals with the basis evaluations and the law, in one dispatch.
#[inline(always)]
fn robot_terms_at<S: Simd>(
    simd: S,
    ctx: &AdaptiveContext<'_>,
    input: &AdaptiveRobotInput<'_>,
    ws: &mut RobotWorkspace,
) -> Result<RobotEstimates, QuadratureError> {
    let m = ctx.basis.len();
    let l = input.learner;
    assert_eq!(l.a_hat.len(), m);
    assert_eq!(l.big_lambda.len(), packed_len(m));
    assert_eq!(l.small_lambda.len(), m);
    let p = input.position;
    // One pass: M̂, ∫(q−p)φ̂ and A = ∫ K(q)(q−p)ᵀ (m × 2), from one basis evaluation per
    // point, a batch of points at a time (structure of arrays; the lane loops and the
    // exponentials vectorise). acc = [M̂, ∫(x−px)φ̂, ∫(y−py)φ̂, A_00, A_01, A_10, …].
    ws.basis_at_position.resize(m, 0.0);
    ws.basis_rows.resize(m, [0.0; BATCH]);
    ws.acc.resize(3 + 2 * m, 0.0);
    // `Rule::Auto` (and the adaptive rule's floor) per cell, for φ̂_i = K(q)ᵀ â_i: its
    // tolerance holds for M̂_i and Ĉ_i, and so for ê_i (eq. 17–18).
    let rule = match ctx.rule {
        Rule::Auto { .. } | Rule::Adaptive { .. } => {
            let offset = ctx.basis.scale_terms(l.a_hat, &mut ws.scale);
            let scale = DensityScale {
                offset,
                terms: &ws.scale,
            };
            ctx.rule.for_cell(input.cell, Some(&scale))
        }
        r => *r,
    };
    let (rows, acc) = (&mut ws.basis_rows, &mut ws.acc);
    let basis = ctx.basis;
    integrate_batched_at(
        simd,
        input.cell,
        &rule,
        acc,
        #[inline(always)]
        |b, o: &mut [f64]| {
            basis.fill_batch(b, rows);
            let mut phi_hat = [0.0; BATCH];
            for (row, &a) in rows.iter().zip(l.a_hat) {
                for (ph, r) in phi_hat.iter_mut().zip(row) {
                    *ph += a * r;
                }
            }
            let (mut wdx, mut wdy) = ([0.0; BATCH], [0.0; BATCH]);
            for k in 0..BATCH {
                wdx[k] = b.w[k] * (b.x[k] - p.x);
                wdy[k] = b.w[k] * (b.y[k] - p.y);
            }
            o[0] += batch_dot(&b.w, &phi_hat);
            o[1] += batch_dot(&wdx, &phi_hat);
            o[2] += batch_dot(&wdy, &phi_hat);
            for (row, pair) in rows.iter().zip(o[3..].chunks_exact_mut(2)) {
                pair[0] += batch_dot(row, &wdx);
                pair[1] += batch_dot(row, &wdy);
            }
        },
    )?;
    let mass_hat = acc[0];
    if !(mass_hat.is_finite() && mass_hat > 0.0) {
        return Err(QuadratureError::NonPositiveMass { mass: mass_hat });
    }
    let error_hat = Vector::new(acc[1], acc[2]) / mass_hat;
    let gain = GainMatrix {
        k: ctx.k,
        f: input.exploration_gain,
    };
    let f_eff = effective_exploration_gain(ctx.region, p, error_hat, gain, ctx.dt);
    let kg = GainMatrix { k: ctx.k, f: f_eff };
    let u = kg.apply(error_hat);
    // F = A K Aᵀ / M̂ (row j of A K / M̂ is (A_j0, A_j1) K / M̂), F â and Λ â.
    ws.f_matrix.resize(m * m, 0.0);
    ws.f_times_a.resize(m, 0.0);
    ws.lambda_a.resize(m, 0.0);
    let inputs = LearnerInputs {
        a: &acc[3..],
        inv_mass: 1.0 / mass_hat,
        kg,
        a_hat: l.a_hat,
        packed_lambda: l.big_lambda,
    };
    let out = LearnerProducts {
        f: &mut ws.f_matrix,
        fa: &mut ws.f_times_a,
        la: &mut ws.lambda_a,
    };
    if m == PAPER_M {
        learner_products(Fixed::<PAPER_M>, &inputs, &mut ws.learner, out);
    } else {
        learner_products(m, &inputs, &mut ws.learner, out);
    }
    // Consensus Σ_j l_ij (â_i − â_j).
    ws.consensus.clear();
    ws.consensus.resize(m, 0.0);
    for nb in input.neighbours {
        for (c, (ai, aj)) in ws.consensus.iter_mut().zip(l.a_hat.iter().zip(nb.a_hat)) {
            *c += nb.shared_edge * (ai - aj);
        }
    }
    let g = ctx.gains;
    ws.a_pre_rate.resize(m, 0.0);
    for j in 0..m {
        let (fa, la) = (ws.f_times_a[j], ws.lambda_a[j]);
        ws.a_pre_rate[j] =
            -fa - g.gamma() * (la - l.small_lambda[j]) - g.consensus() * ws.consensus[j];
    }
    let weight = g.weight().weight(input.time, u);
    ctx.basis.fill(p, &mut ws.basis_at_position);
    ws.a_rate.resize(m, 0.0);
    ws.weighted_basis.resize(m, 0.0);
    for j in 0..m {
        let pre = ws.a_pre_rate[j];
        let frozen = l.a_hat[j] <= g.a_min() && pre < 0.0;
        ws.a_rate[j] = if frozen { 0.0 } else { g.gain()[j] * pre };
        ws.weighted_basis[j] = weight * ws.basis_at_position[j];
    }
    Ok(RobotEstimates {
        mass_hat,
        centroid_hat: p + error_hat,
        error_hat,
        velocity: u,
        effective_gain: f_eff,
        weight,
    })
}

#[cfg(test)]
mod layout_tests {
    use super::{block_len, packed_index, packed_len};

    /// The packed layout of Λ_i: `packed_len(m)` counts the upper triangle's entries
    /// (j ≤ c, counted here one by one), `packed_index` numbers them row by row as
    /// 0, 1, …, packed_len(m) − 1 (a bijection), and a robot's state block is
    /// `[p (2) | â (m) | Λ (packed) | λ (m)]`: 77 numbers for the paper's m = 10.
    #[test]
    fn packed_layout_counts_and_numbers_the_upper_triangle() {
        for m in [1, 2, 5, 10, 17] {
            let mut next = 0;
            for j in 0..m {
                for c in j..m {
                    assert_eq!(packed_index(m, j, c), next, "m {m}, ({j}, {c})");
                    next += 1;
                }
            }
            assert_eq!(packed_len(m), next, "m {m}");
            assert_eq!(block_len(m), 2 + m + next + m, "m {m}");
        }
        assert_eq!(block_len(10), 77);
    }
}
