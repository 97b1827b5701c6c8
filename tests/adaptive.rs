//! Property tests of the adaptive ladybug controller (paper sec. IV): the projection, the
//! data integrals, the Lyapunov function (Theorem 2), invariance of Q, decentralisation,
//! consensus, and parameter convergence under persistent excitation (Corollary 1).

use ladybug_adaptation::{
    AdaptationGains, AdaptiveBuilder, AdaptiveIntegrator, AdaptiveRobotInput, AdaptiveSimulation,
    DataWeight, LearnerView, Neighbour, RobotWorkspace, block_len, packed_index, packed_len,
    robot_rates,
};
use ladybug_control::{
    BasisDensity, BasisNetwork, ConstantTerm, ControlError, Integrator, StepBound,
};
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::Rule;
use ladybug_testkit::strategies::{config, seeded_points};
use nalgebra::{DMatrix, SymmetricEigen};
use proptest::prelude::*;

/// A small matching network on the unit square: constant + 2×2 Gaussians (m = 5).
fn small_network() -> BasisNetwork {
    BasisNetwork::grid(
        &ConvexPolygon::unit_square(),
        2,
        2,
        0.3,
        ConstantTerm::Included,
    )
    .unwrap()
}

fn starts(n: usize, seed: u64) -> Vec<Point> {
    seeded_points(&ConvexPolygon::unit_square(), n, seed)
}

/// The run every test here starts from: `n` robots at seeded points of the unit square,
/// the truth `K(q)ᵀ a` on [`small_network`] (the robots learn with a copy of it), `gains`,
/// the ladybug law with k = 1 and `f`, signs from `seed`. The caller names the stepping.
fn sim(
    n: usize,
    seed: u64,
    a: &[f64],
    gains: AdaptationGains,
    f: f64,
) -> Result<AdaptiveBuilder<BasisDensity>, ControlError> {
    let truth = small_network().with_parameters(a.to_vec(), gains.a_min())?;
    Ok(AdaptiveSimulation::builder(&starts(n, seed))
        .truth(truth)
        .gains(gains)
        .ladybug(f, seed))
}

fn lambda_mat(s: &AdaptiveSimulation<BasisDensity>, i: usize, m: usize) -> DMatrix<f64> {
    let l = s.learner(i);
    assert_eq!(l.big_lambda.len(), packed_len(m));
    l.lambda_matrix()
}

fn params() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(0.1f64..20.0, 5)
}

proptest! {
    #![proptest_config(config(24, 0x6164_6170_0001, "proptest-regressions/adaptive.txt"))]

    /// Every â_i(j) ≥ a_min after every step, for arbitrary gains and an adversarial state
    /// (huge Λ, λ = 0: the law drives â towards zero as hard as it can).
    #[test]
    fn projection_keeps_estimates_above_a_min(
        a in params(), gamma in 0.1f64..1e3, g in proptest::collection::vec(0.01f64..10.0, 5),
        lam in 1.0f64..1e6, seed in any::<u64>(), semi in any::<bool>(), dt in 0.001f64..0.01
    ) {
        let gains = AdaptationGains::new(gamma, g, 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
        let method = if semi { AdaptiveIntegrator::SemiImplicitEuler } else { AdaptiveIntegrator::Explicit(Integrator::Euler) };
        // Explicit steps are allowed to be unstable here: the projection must hold anyway.
        let bound = if semi { StepBound::Checked } else { StepBound::Unchecked };
        let mut s = sim(4, seed, &a, gains, 5.0).unwrap().integrator(method).dt(dt).step_bound(bound).build().unwrap();
        let m = 5;
        let b = block_len(m);
        let mut x = s.state().to_vec();
        for blk in x.chunks_exact_mut(b) {
            for (j, v) in blk[2..2 + m].iter_mut().enumerate() { *v = 0.1 + j as f64; }
            for j in 0..m { blk[2 + m + packed_index(m, j, j)] = lam; }
            blk[2 + m + packed_len(m)..].fill(0.0);
        }
        s.set_state(&x).unwrap();
        for _ in 0..20 {
            if s.step().is_err() { break; } // an unstable explicit run may blow up the cells
            for i in 0..4 {
                for &v in s.learner(i).a_hat {
                    prop_assert!(v >= 0.1, "a_hat = {} < a_min", v);
                }
            }
        }
    }

    /// Λ_i stays exactly symmetric, positive semidefinite, and never decreases in the
    /// Loewner order; with noiseless sensing λ_i = Λ_i a (eq. 19–20), for Euler, RK4 and
    /// the semi-implicit step.
    #[test]
    fn data_integrals_are_consistent(a in params(), seed in any::<u64>(), which in 0usize..3) {
        let method = [AdaptiveIntegrator::SemiImplicitEuler, AdaptiveIntegrator::Explicit(Integrator::Euler), AdaptiveIntegrator::Explicit(Integrator::Rk4)][which];
        let mut s = sim(5, seed, &a, AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap(), 5.0).unwrap().integrator(method).dt(0.005).build().unwrap();
        let m = 5;
        let mut prev: Vec<DMatrix<f64>> = (0..5).map(|i| lambda_mat(&s, i, m)).collect();
        for _ in 0..40 {
            s.step().unwrap();
            for (i, p) in prev.iter_mut().enumerate() {
                let l = lambda_mat(&s, i, m);
                prop_assert_eq!(l.transpose(), l.clone());
                let scale = l.trace().max(1e-300);
                // Rounding of the accumulated sums: a few ulps of the trace.
                let tol = 64.0 * f64::EPSILON * scale;
                prop_assert!(SymmetricEigen::new(l.clone()).eigenvalues.min() >= -tol);
                prop_assert!(SymmetricEigen::new(&l - &*p).eigenvalues.min() >= -tol, "Λ decreased");
                // λ = Λ a: both accumulate w K (Kᵀ a) vs w K φ with φ = Kᵀ a evaluated
                // separately; each term differs by rounding only.
                let lv = s.learner(i).small_lambda;
                for j in 0..m {
                    let la: f64 = (0..m).map(|c| l[(j, c)] * a[c]).sum();
                    let mag: f64 = (0..m).map(|c| l[(j, c)].abs() * a[c]).sum::<f64>();
                    prop_assert!((lv[j] - la).abs() <= 1e-12 * mag.max(1e-300), "λ {} vs Λa {}", lv[j], la);
                }
                *p = l;
            }
        }
    }

    /// Robots stay in Q, the exploration term drops out of ê·u (ê^T K ê = k‖ê‖²), and V
    /// (eq. 27) is non-increasing along trajectories with a small step.
    #[test]
    fn lyapunov_decreases_and_robots_stay_in_q(a in params(), seed in any::<u64>(), f in prop_oneof![Just(0.0), 1.0f64..20.0]) {
        let gains = AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
        let dt = 0.05 * Integrator::Euler.max_stable_step(1.0, f).min(1.0);
        let mut s = sim(5, seed, &a, gains, f).unwrap().integrator(AdaptiveIntegrator::SemiImplicitEuler).dt(dt).rule(Rule::Triangle { degree: 20 }).build().unwrap();
        let q = ConvexPolygon::unit_square();
        let mut v_prev = s.metrics().unwrap().lyapunov;
        for step in 0..60 {
            s.step().unwrap();
            for p in s.positions() { prop_assert!(q.contains(p)); }
            let met = s.metrics().unwrap();
            for e in s.system().estimates() {
                let ku = e.error_hat.dot(&e.velocity);
                prop_assert!((ku - e.error_hat.norm_squared()).abs() <= 16.0 * f64::EPSILON * (1.0 + f) * e.error_hat.norm_squared());
            }
            // V̇ ≤ 0 in continuous time (eq. 29). A step of dt changes V by dt V̇ + O(dt²);
            // dt is 1/20 of the stability bound, and the degree-20 rule's error in H is
            // ~1e-12 relative (docs/quadrature.md); 1e-9 V of slack covers both.
            prop_assert!(met.lyapunov <= v_prev * (1.0 + 1e-9), "step {}: V rose from {} to {}", step, v_prev, met.lyapunov);
            v_prev = met.lyapunov;
        }
        prop_assert_eq!(s.system().projections(), 0);
    }
}

/// With the consensus term on, the contributions Σ_j l_ij (â_i − â_j) sum to zero over
/// the network (l_ij = l_ji), and turning it on does not break the projection.
#[test]
fn consensus_sums_to_zero() {
    let a = vec![0.5, 3.0, 0.2, 0.2, 3.0];
    let gains =
        AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 2.0).unwrap();
    let mut s = sim(12, 5, &a, gains, 5.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::SemiImplicitEuler)
        .dt(0.005)
        .build()
        .unwrap();
    for _ in 0..30 {
        s.step().unwrap();
    }
    s.evaluate().unwrap();
    let c = s.system().consensus_terms();
    let m = 5;
    let mut total = vec![0.0; m];
    let mut mag = 0.0;
    for i in 0..12 {
        for j in 0..m {
            total[j] += c[i * m + j];
            mag += c[i * m + j].abs();
        }
    }
    assert!(
        mag > 0.0,
        "consensus terms are all zero: the test would be vacuous"
    );
    for t in total {
        // l_ij and l_ji are the same bisector segment computed from either cell: equal to
        // ~1e-15 of the scale, so the sum cancels to ~1e-13 of the magnitudes.
        assert!(t.abs() <= 1e-12 * mag, "sum {t:e} vs magnitude {mag:e}");
    }
}

/// Robot i's update depends only on its own state, cell, measurement and neighbours:
/// changing a non-neighbour's learner state (with consensus on) leaves it bit-identical,
/// changing a neighbour's does not.
#[test]
fn update_is_decentralised() {
    let a = vec![0.5, 3.0, 0.2, 0.2, 3.0];
    let gains =
        AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 1.0).unwrap();
    let mut s = sim(12, 9, &a, gains, 5.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::SemiImplicitEuler)
        .dt(0.005)
        .build()
        .unwrap();
    for _ in 0..20 {
        s.step().unwrap();
    }
    let m = 5;
    let b = block_len(m);
    let before = s.evaluate().unwrap().to_vec();
    let i = 0;
    let nbrs = s.system().partition().neighbors(i).to_vec();
    let far = (1..12)
        .find(|j| !nbrs.contains(j))
        .expect("12 robots: some are not neighbours of robot 0");
    let near = nbrs[0];
    for (j, should_change) in [(far, false), (near, true)] {
        let mut x = s.state().to_vec();
        for v in &mut x[j * b + 2..(j + 1) * b] {
            *v = *v * 1.5 + 0.3; // a different â_j, Λ_j, λ_j (positions unchanged)
        }
        let saved = s.state().to_vec();
        s.set_state(&x).unwrap();
        let after = s.evaluate().unwrap().to_vec();
        let same = before[i * b..(i + 1) * b] == after[i * b..(i + 1) * b];
        assert_eq!(
            !same, should_change,
            "robot {j} (neighbour: {should_change}) changed robot 0's update: {}",
            !same
        );
        s.set_state(&saved).unwrap();
    }
}

/// Every robot's data integrals set to `Λ_i = 100 I` and `λ_i = Λ_i a` (consistent with
/// the true parameters `a`, noiseless): `λ_max(Λ_i) = 100` exactly, for the stiffness tests.
fn stiffen(s: &mut AdaptiveSimulation<BasisDensity>, a: &[f64]) {
    let m = a.len();
    let mut x = s.state().to_vec();
    for blk in x.chunks_exact_mut(block_len(m)) {
        for j in 0..m {
            for c in j..m {
                blk[2 + m + packed_index(m, j, c)] = if c == j { 100.0 } else { 0.0 };
            }
            blk[2 + m + packed_len(m) + j] = 100.0 * a[j];
        }
    }
    s.set_state(&x).unwrap();
}

/// The explicit adaptation step is refused above `2 / (γ λ_max(Γ) λ_max(Λ))`; the
/// semi-implicit step is stable there (its estimates stay bounded).
#[test]
fn stiff_adaptation_term() {
    let a = vec![0.5, 3.0, 0.2, 0.2, 3.0];
    let gains =
        || AdaptationGains::new(50.0, vec![1.0; 5], 0.1, DataWeight::Constant(1.0), 0.0).unwrap();
    // λ_max(Λ) >= 100, γ = 50: the explicit bound is <= 4e-4, dt = 0.01 is far above.
    let mut explicit = sim(4, 3, &a, gains(), 0.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::Explicit(Integrator::Euler))
        .dt(0.01)
        .build()
        .unwrap();
    stiffen(&mut explicit, &a);
    assert!(matches!(
        explicit.step(),
        Err(ControlError::AdaptationStiff { .. })
    ));
    let mut semi = sim(4, 3, &a, gains(), 0.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::SemiImplicitEuler)
        .dt(0.01)
        .build()
        .unwrap();
    stiffen(&mut semi, &a);
    for _ in 0..200 {
        semi.step().unwrap();
    }
    // With Λ = 100 I and λ = Λ a (then data), the implicit term pulls â to a: bounded, and close.
    let err = semi.metrics().unwrap().mean_parameter_error;
    assert!(
        err.is_finite() && err < 0.5,
        "semi-implicit parameter error {err}"
    );
}

/// Corollary 1: with persistently exciting trajectories (mineig Λ_i > 0 for every robot)
/// the estimates converge to the true parameters, at the rate the proof predicts.
///
/// Once the robots have settled (ê → 0) the data stop (w = ‖ṗ‖² → 0) and Λ_i freezes;
/// then `d/dt ½‖ã_i‖² = −ã_iᵀF_i â_i − γ ã_iᵀΛ_iã_i ≤ −γ λ_min(Λ_i)‖ã_i‖² + O(‖ê‖)` (Γ = I),
/// so `‖ã_i‖` decays at least like `exp(−γ λ_min t)`. The test asks for half that rate
/// over t ∈ [20, 120] (margin for the F_i coupling and for averaging norms over robots).
/// Measured on this instance: λ_min = 6.4e-4, ‖ã‖ falls 1.24 → 0.22 (predicted bound at
/// the full rate: × 0.28; asked: × 0.53).
#[test]
fn persistent_excitation_gives_parameter_convergence() {
    let a = vec![0.5, 3.0, 0.2, 0.2, 3.0];
    let gamma = 20.0;
    let gains =
        AdaptationGains::new(gamma, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
    // The ladybug law spirals every robot around its cell (f = 10): rich trajectories.
    let mut s = sim(4, 21, &a, gains, 10.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::SemiImplicitEuler)
        .dt(0.01)
        .build()
        .unwrap();
    let initial = s.metrics().unwrap().mean_parameter_error;
    for _ in 0..2000 {
        s.step().unwrap();
    }
    let at20 = s.metrics().unwrap();
    let lmin = at20.min_pe_eigenvalue();
    assert!(lmin > 0.0, "PE not reached: {:?}", at20.pe_eigenvalues);
    assert!(at20.mean_parameter_error < initial);
    let mut prev = at20.mean_parameter_error;
    for _ in 0..10 {
        for _ in 0..1000 {
            s.step().unwrap();
        }
        let e = s.metrics().unwrap().mean_parameter_error;
        assert!(e < prev, "parameter error rose from {prev} to {e}");
        prev = e;
    }
    let bound = at20.mean_parameter_error * (-0.5 * gamma * lmin * 100.0).exp();
    assert!(
        prev <= bound,
        "parameter error {prev} at t = 120 above the rate bound {bound} (lambda_min {lmin:e})"
    );
}

proptest! {
    #![proptest_config(config(16, 0x6164_6170_0002, "proptest-regressions/adaptive-rate.txt"))]

    /// Eq. 29 exactly: along the vector field, `dV/dt = −Σ_i [M̂_i k ‖ê_i‖² + γ ã_iᵀ Λ_i ã_i]`
    /// (noiseless sensing, no component at a_min, no consensus), checked by a central
    /// finite difference of V. This is the identity in which `−ãᵀFâ` cancels the cross
    /// term `ãᵀ A K ê` of dH/dt: a transposed or symmetrised F breaks it.
    #[test]
    fn lyapunov_rate_matches_eq_29(a in params(), seed in any::<u64>(), f in 1.0f64..20.0, warm in 50usize..200) {
        let m = 5;
        let b = block_len(m);
        let gains = AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
        // The same high-degree rule for the robots' estimates and for the metric's H, so
        // that both sides are integrated to ~1e-12.
        let rule = Rule::Triangle { degree: 20 };
        let mut s = sim(5, seed, &a, gains, f).unwrap().integrator(AdaptiveIntegrator::SemiImplicitEuler).dt(0.005).rule(rule).build().unwrap();
        for _ in 0..warm { s.step().unwrap(); }
        // Move every estimate well above a_min (I_proj = 0) but keep λ = Λ a.
        let mut x = s.state().to_vec();
        for (i, blk) in x.chunks_exact_mut(b).enumerate() {
            for (j, v) in blk[2..2 + m].iter_mut().enumerate() { *v = a[j] + 0.5 + 0.1 * ((i + j) % 3) as f64; }
        }
        s.set_state(&x).unwrap();
        let r = s.evaluate().unwrap().to_vec();
        let est = s.system().estimates().to_vec();
        let mut predicted = 0.0;
        let mut scale = 0.0;
        for (i, e) in est.iter().enumerate() {
            let l = s.learner(i);
            let at: Vec<f64> = (0..m).map(|j| l.a_hat[j] - a[j]).collect();
            let mut quad = 0.0;
            for j in 0..m { for c in 0..m { quad += at[j] * l.lambda(j, c) * at[c]; } }
            predicted -= e.mass_hat * e.error_hat.norm_squared() + 5.0 * quad;
            // Magnitude of the terms that cancel (control and parameter parts).
            scale += e.mass_hat * e.error_hat.norm() * e.velocity.norm() + 5.0 * quad.abs()
                + at.iter().zip(&r[i * b + 2..i * b + 2 + m]).map(|(x, y)| (x * y).abs()).sum::<f64>();
        }
        let rmax = r.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        let h = 1e-6 / rmax;
        let v_at = |s: &mut AdaptiveSimulation<BasisDensity>, t: f64| {
            let moved: Vec<f64> = x.iter().zip(&r).map(|(xi, ri)| xi + t * ri).collect();
            s.set_state(&moved).unwrap();
            s.metrics().unwrap().lyapunov
        };
        let (vp, vm) = (v_at(&mut s, h), v_at(&mut s, -h));
        let fd = (vp - vm) / (2.0 * h);
        // Central difference: truncation O(h²) and rounding ε V / h ≈ 1e-16 · 10 / 1e-6 = 1e-9
        // of the rates; quadrature 1e-12. Measured: at most 4.4e-9 of the scale of the
        // cancelling terms. 1e-7 leaves 20× margin; F with K transposed misses by 4.5e-6.
        prop_assert!((fd - predicted).abs() <= 1e-7 * scale, "dV/dt: fd {} vs eq. 29 {} (scale {})", fd, predicted, scale);
    }
}

/// The semi-implicit step is a consistent discretisation of the same vector field as
/// `evaluate()`: from one state, its increment of â must match the explicit Euler
/// increment `dt · â̇` up to O(dt²). Implicit in `−γ Γ Λ â` only, the two differ by
/// `dt² γ Γ Λ⁺ â̇`-sized terms (plus dt·γΓ·Λ̇ from using Λ⁺), so at dt = 1e-6 the relative
/// difference is ~1e-6 · γ λmax(Γ) λmax(Λ); any term missing from the semi-implicit
/// right-hand side (e.g. `−F_i â_i`) shows up at O(1) instead.
#[test]
fn semi_implicit_step_matches_the_vector_field() {
    let m = 5;
    let b = block_len(m);
    let a = [0.1, 40.0, 0.1, 0.1, 60.0];
    let gains =
        AdaptationGains::new(1.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
    let rule = Rule::default();
    let mut warm = sim(6, 11, &a, gains.clone(), 5.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::SemiImplicitEuler)
        .dt(0.01)
        .rule(rule)
        .build()
        .unwrap();
    for _ in 0..100 {
        warm.step().unwrap();
    }
    let mut x = warm.state().to_vec();
    for (i, blk) in x.chunks_exact_mut(b).enumerate() {
        for (j, v) in blk[2..2 + m].iter_mut().enumerate() {
            *v = a[j] + 0.5 + 0.1 * ((i + j) % 3) as f64;
        }
    }
    let dt = 1e-6;
    let mut s = sim(6, 11, &a, gains, 5.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::SemiImplicitEuler)
        .dt(dt)
        .rule(rule)
        .build()
        .unwrap();
    s.set_state(&x).unwrap();
    let rates = s.evaluate().unwrap().to_vec();
    s.step().unwrap();
    let after = s.state().to_vec();
    let mut lmax: f64 = 0.0;
    for i in 0..6 {
        lmax = lmax.max(lambda_mat(&s, i, m).symmetric_eigenvalues().max());
    }
    for i in 0..6 {
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for j in 2..2 + m {
            let semi = after[i * b + j] - x[i * b + j];
            let explicit = dt * rates[i * b + j];
            diff = diff.max((semi - explicit).abs());
            size = size.max(explicit.abs());
        }
        // γ = λmax(Γ) = 1; 10× margin on the O(dt) relative term, plus rounding of the
        // increments (ε |â| / |dt â̇|).
        let bound = 10.0 * dt * lmax.max(1.0) * size + 1e-15 * 100.0;
        assert!(
            diff <= bound,
            "robot {i}: semi-implicit increment differs from dt·â̇ by {diff:e} (size {size:e}, bound {bound:e})"
        );
    }
}

/// The rates at a state with some `â_i(j) < a_min` (what an RK4 stage can reach) are
/// exactly those of the state with only those estimates raised to `a_min` (the discrete
/// projection of eq. 13, `AdaptiveSystem::evaluate`'s contract), and nothing else of the
/// state changed: the data integrals `Λ_i`, whose packed entries right after the
/// estimates are themselves below `a_min` early in a run, must be left as they are.
/// Both evaluations see the same positions, so the same partition: the same bits.
#[test]
fn rates_below_a_min_are_those_of_the_projected_estimates() {
    let m = 5;
    let b = block_len(m);
    let a = [0.1, 40.0, 0.1, 0.1, 60.0];
    let gains =
        AdaptationGains::new(5.0, vec![1.0; 5], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
    let mut s = sim(6, 16, &a, gains, 5.0)
        .unwrap()
        .integrator(AdaptiveIntegrator::Explicit(Integrator::Rk4))
        .dt(0.005)
        .build()
        .unwrap();
    for _ in 0..20 {
        s.step().unwrap();
    }
    let mut below = s.state().to_vec();
    let mut projected = below.clone();
    let mut small_lambda_entries = 0;
    for (i, (lo, hi)) in below
        .chunks_exact_mut(b)
        .zip(projected.chunks_exact_mut(b))
        .enumerate()
    {
        // Two estimates per robot below a_min (one far below, one just below), in
        // different components from robot to robot.
        for (j, v) in [(i % m, 0.02), ((i + 2) % m, 0.0999)] {
            lo[2 + j] = v;
            hi[2 + j] = 0.1;
        }
        small_lambda_entries += lo[2 + m..2 + 2 * m]
            .iter()
            .filter(|&&l| l > 0.0 && l < 0.1)
            .count();
    }
    // What makes the test discriminating: Λ entries in 0 < Λ < a_min just after the
    // estimates (a clamp over too wide a range would raise them and change every rate).
    assert!(
        small_lambda_entries > 0,
        "no packed Λ entry in (0, a_min): the run is too long"
    );
    s.set_state(&below).unwrap();
    let from_below = s.evaluate().unwrap().to_vec();
    s.set_state(&projected).unwrap();
    let from_projected = s.evaluate().unwrap().to_vec();
    assert_eq!(from_below.len(), from_projected.len());
    for (k, (x, y)) in from_below.iter().zip(&from_projected).enumerate() {
        assert_eq!(
            x.to_bits(),
            y.to_bits(),
            "rate {k} (robot {}, entry {}): {x} vs {y}",
            k / b,
            k % b
        );
    }
}

/// The explicit step's stiffness check against its closed form
/// `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))` with `Γ ≠ I`: Λ_i = 100 I, γ = 50 and Γ = 4 I put
/// the bound at 1e-4, so a step of 0.9e-4 is taken and one of 1.1e-4 refused. (With
/// `Γ = I`, as in `stiff_adaptation_term`, a check that divided by `λ_max(Γ)` instead of
/// multiplying would pass unnoticed.)
#[test]
fn stiffness_bound_scales_with_the_largest_adaptation_gain() {
    let (m, a) = (5, vec![0.5, 3.0, 0.2, 0.2, 3.0]);
    let step_with = |dt: f64| {
        let gains =
            AdaptationGains::new(50.0, vec![4.0; m], 0.1, DataWeight::Constant(1.0), 0.0).unwrap();
        let mut s = sim(4, 3, &a, gains, 0.0)
            .unwrap()
            .integrator(AdaptiveIntegrator::Explicit(Integrator::Euler))
            .dt(dt)
            .build()
            .unwrap();
        stiffen(&mut s, &a);
        s.step()
    };
    assert!(step_with(0.9e-4).is_ok());
    assert!(matches!(
        step_with(1.1e-4),
        Err(ControlError::AdaptationStiff { .. })
    ));
}

/// Two of the metrics against their definitions: eq. 34's count `pe_robots(t)` is the
/// number of robots whose `Λ_i − t I` is positive definite, decided here by a Cholesky
/// factorisation (independent of the eigenvalues the metrics compute), at thresholds
/// between the robots' smallest eigenvalues, below all and above all; the mean
/// estimated error is the mean of the robots' `‖ê_i‖` (eq. 17) as the system reports them;
/// the mean true error is the mean of `‖C_i − p_i‖` under the true density (eq. 4),
/// integrated here by another rule.
#[test]
#[allow(clippy::float_cmp, reason = "the same sum in the same order")]
fn pe_count_and_mean_errors_match_their_definitions() {
    let (n, m, a) = (6, 5, vec![0.5, 3.0, 0.2, 0.2, 3.0]);
    let gains =
        AdaptationGains::new(5.0, vec![1.0; m], 0.1, DataWeight::Constant(1.0), 0.0).unwrap();
    let mut s = sim(n, 5, &a, gains, 10.0)
        .unwrap()
        .rule(Rule::auto(1e-10).unwrap())
        .dt(0.01)
        .build()
        .unwrap();
    for _ in 0..100 {
        s.step().unwrap();
    }
    let metrics = s.metrics().unwrap();
    let mut smallest: Vec<f64> = (0..n)
        .map(|i| SymmetricEigen::new(lambda_mat(&s, i, m)).eigenvalues.min())
        .collect();
    smallest.sort_by(f64::total_cmp);
    let mut thresholds = vec![smallest[0] - 1.0, smallest[n - 1] + 1.0];
    for w in smallest.windows(2) {
        // Midpoints of well separated eigenvalues only: there the sign is certain.
        if w[1] - w[0] > 1e-9 * w[1].abs() {
            thresholds.push(0.5 * (w[0] + w[1]));
        }
    }
    assert!(thresholds.len() >= 4, "eigenvalues {smallest:?}");
    for t in thresholds {
        let definite = (0..n)
            .filter(|&i| {
                (lambda_mat(&s, i, m) - DMatrix::identity(m, m) * t)
                    .cholesky()
                    .is_some()
            })
            .count();
        assert_eq!(metrics.pe_robots(t), definite, "threshold {t:e}");
    }
    let est = s.system().estimates();
    let mean = est.iter().map(|e| e.error_hat.norm()).sum::<f64>() / n as f64;
    assert_eq!(metrics.mean_estimated_error, mean);
    assert!(mean > 0.0);
    // The mean true error: `‖C_i − p_i‖` under the true density, each cell integrated
    // here with the degree-20 triangle rule (on cells of radius < 0.8 against the basis'
    // σ = 0.3, well below 1e-11 of the cell: docs/quadrature.md measures 4e-13 on
    // 10-robot partitions at σ = 0.18), the run's with `auto` at 1e-10 of the cell, so
    // each centroid, hence the mean of the norms, agrees to 1e-10 of a cell size ≤ 1.5,
    // i.e. 2.1e-9 relative to a mean error of 0.07: 3e-9 (measured: 4e-14).
    let truth = small_network().with_parameters(a.clone(), 0.1).unwrap();
    let (p, v) = (s.positions(), s.system().partition());
    let true_mean = (0..n)
        .map(|i| {
            let c = ladybug_quadrature::coverage_moments(
                v.cell(i),
                p[i],
                &Rule::triangle(20).unwrap(),
                |q| ladybug_control::SensoryFunction::value(&truth, q),
            )
            .unwrap();
            (c.centroid - p[i]).norm()
        })
        .sum::<f64>()
        / n as f64;
    assert!(
        (metrics.mean_true_error - true_mean).abs() <= 3e-9 * true_mean,
        "mean true error {} against {true_mean}",
        metrics.mean_true_error
    );
}

/// `rates_below_a_min_are_those_of_the_projected_estimates` with a one-function basis
/// (m = 1, one Gaussian, no constant term): the rates at a state whose estimates are
/// below a_min are, bit for bit, those at the state with the estimates raised to a_min.
/// With m = 1 the block's estimates are the single entry 2 (a test of `2..2m` instead
/// of `2..2 + m` would see an empty range and never project).
#[test]
fn one_function_basis_rates_below_a_min_are_those_of_the_projected_estimates() {
    let q = ConvexPolygon::unit_square();
    let basis = BasisNetwork::grid(&q, 1, 1, 0.3, ConstantTerm::Omitted).unwrap();
    let truth = basis.with_parameters(vec![50.0], 0.1).unwrap();
    let gains = AdaptationGains::new(5.0, vec![1.0], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
    let mut s = AdaptiveSimulation::builder(&starts(5, 9))
        .truth(truth)
        .gains(gains)
        .ladybug(5.0, 9)
        .dt(0.005)
        .build()
        .unwrap();
    for _ in 0..10 {
        s.step().unwrap();
    }
    let b = block_len(1);
    let mut below = s.state().to_vec();
    let mut projected = below.clone();
    for (lo, hi) in below.chunks_exact_mut(b).zip(projected.chunks_exact_mut(b)) {
        lo[2] = 0.02;
        hi[2] = 0.1;
    }
    s.set_state(&below).unwrap();
    let from_below = s.evaluate().unwrap().to_vec();
    s.set_state(&projected).unwrap();
    let from_projected = s.evaluate().unwrap().to_vec();
    for (k, (x, y)) in from_below.iter().zip(&from_projected).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "rate {k}: {x} vs {y}");
    }
}

/// Robots put outside Q (as a restart or an RK4 step can leave them) are brought back
/// onto it by the step, and counted once each (`AdaptiveSystem::projections`): two robots
/// half a side beyond an edge, a step of 1e-4 (they move by about 1e-4, so stay outside
/// before the projection), and a second step that projects nobody (the robots now on ∂Q
/// have f_i = 0 there, and a coverage step from Q stays in Q, eq. 10). Both steppings.
#[test]
fn steps_project_robots_outside_q_back_and_count_them() {
    let q = ConvexPolygon::unit_square();
    let m = 5;
    let b = block_len(m);
    let a = [1.0, 2.0, 3.0, 4.0, 5.0];
    for method in [
        AdaptiveIntegrator::SemiImplicitEuler,
        AdaptiveIntegrator::Explicit(Integrator::Euler),
    ] {
        let gains =
            AdaptationGains::new(1.0, vec![1.0; m], 0.1, DataWeight::SpeedSquared, 0.0).unwrap();
        let mut s = sim(8, 3, &a, gains, 5.0)
            .unwrap()
            .integrator(method)
            .dt(1e-4)
            .build()
            .unwrap();
        let mut x = s.state().to_vec();
        x[0] = 1.5; // robot 0 beyond the right edge
        x[3 * b + 1] = -0.5; // robot 3 below the bottom edge
        s.set_state(&x).unwrap();
        s.step().unwrap();
        assert_eq!(s.system().projections(), 2, "{method:?}");
        let p = s.positions();
        assert!(p.iter().all(|&pi| q.contains(pi)), "{method:?}: {p:?}");
        // Moved by dt |u| first: |u| = |K e| ≤ √(k² + f²) |e| ≤ 5.1 · 1.9 < 10 (|e| is at
        // most the distance from (1.5, y) to a point of Q), so by under 1e-3; then clamped
        // onto the edge, to rounding.
        assert!(
            (p[0].x - 1.0).abs() < 1e-12 && (p[0].y - x[1]).abs() < 5e-3,
            "{:?}",
            p[0]
        );
        assert!(
            p[3].y.abs() < 1e-12 && (p[3].x - x[3 * b]).abs() < 5e-3,
            "{:?}",
            p[3]
        );
        s.step().unwrap();
        assert_eq!(s.system().projections(), 2, "{method:?}: a robot left Q");
    }
}

/// The shared parts of one robot's update for the rate tests below: k = 1, the
/// continuous boundary rule (no step).
fn context<'a>(
    q: &'a ConvexPolygon,
    net: &'a BasisNetwork,
    gains: &'a AdaptationGains,
    rule: &'a Rule,
) -> ladybug_adaptation::AdaptiveContext<'a> {
    ladybug_adaptation::AdaptiveContext {
        region: q,
        basis: net,
        gains,
        k: 1.0,
        rule,
        dt: None,
    }
}

/// One robot's rates (`robot_rates`) with non-zero data integrals and two neighbours,
/// against eq. 19–24 written out: `Λ̇ = w K_i K_iᵀ`, `λ̇ = w K_i φ_i` with `w = ‖u_i‖²`
/// (eq. 19–20, the paper's weighting), and `â̇ = Γ (â̇_pre − I_proj â̇_pre)`, `â̇_pre =
/// −F â − γ (Λ â − λ) − ζ Σ_j l_ij (â_i − â_j)` (eq. 22–24 with the consensus term; F â as
/// the library computes it, which `tests/kernels.rs` checks against plain eq. 21), Λ â by
/// nalgebra from a random positive definite Λ (`B Bᵀ`), λ of both signs. Some estimates
/// sit at `a_min` so that the projection (eq. 24) acts. Tolerance: the library sums Λ â
/// over c in another order, `(m + 1) ε Σ_c |Λ_jc â_c|`, and the few operations of eq. 22
/// add `4 ε` of each term's size.
#[test]
fn robot_rates_are_eq_19_to_24_with_data_integrals() {
    let q = ConvexPolygon::unit_square();
    let net = BasisNetwork::paper();
    let m = net.len();
    let robots = starts(12, 0x5a7e);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    let mut r = ladybug_testkit::strategies::Xorshift::new(0x1e55);
    let gain: Vec<f64> = (0..m).map(|_| r.range(0.5, 2.0)).collect();
    let (gamma, a_min, zeta) = (3.0, 0.1, 0.7);
    let gains =
        AdaptationGains::new(gamma, gain.clone(), a_min, DataWeight::SpeedSquared, zeta).unwrap();
    let rule = Rule::default();
    let ctx = context(&q, &net, &gains, &rule);
    let eps = f64::EPSILON;
    let (mut frozen, mut free) = (0, 0);
    let mut ws = RobotWorkspace::default();
    for (i, &p) in robots.iter().enumerate() {
        let a_hat: Vec<f64> = (0..m)
            .map(|j| {
                if (i + j) % 4 == 0 {
                    a_min
                } else {
                    r.range(1.0, 20.0)
                }
            })
            .collect();
        let b = DMatrix::from_fn(m, m, |_, _| r.range(-1.0, 1.0));
        let big = &b * b.transpose();
        let mut packed = vec![0.0; packed_len(m)];
        for j in 0..m {
            for c in j..m {
                packed[packed_index(m, j, c)] = big[(j, c)];
            }
        }
        let small: Vec<f64> = (0..m).map(|_| r.range(-5.0, 5.0)).collect();
        let measurement = r.range(0.5, 4.0);
        let others: Vec<Vec<f64>> = (0..2)
            .map(|_| (0..m).map(|_| r.range(0.1, 30.0)).collect())
            .collect();
        let edges = [r.range(0.05, 0.3), r.range(0.05, 0.3)];
        let neighbours: Vec<Neighbour<'_>> = (0..2)
            .map(|k| Neighbour {
                index: (i + k + 1) % robots.len(),
                a_hat: &others[k],
                shared_edge: edges[k],
            })
            .collect();
        let input = AdaptiveRobotInput {
            time: 0.0,
            position: p,
            exploration_gain: if i % 2 == 0 { 4.0 } else { -4.0 },
            cell: v.cell(i),
            learner: LearnerView {
                a_hat: &a_hat,
                big_lambda: &packed,
                small_lambda: &small,
            },
            measurement,
            neighbours: &neighbours,
        };
        let mut out = vec![0.0; block_len(m)];
        let est = robot_rates(&ctx, &input, &mut ws, &mut out).unwrap();
        let (u, a_rate) = ((out[0], out[1]), &out[2..2 + m]);
        let big_rate = &out[2 + m..2 + m + packed_len(m)];
        let small_rate = &out[2 + m + packed_len(m)..];
        // eq. 19–20 with w = ‖u‖².
        let w = u.0 * u.0 + u.1 * u.1;
        assert!(
            w > 0.0,
            "robot {i}: the data weight is tested only where it is not 0"
        );
        assert_eq!(est.weight.to_bits(), w.to_bits(), "robot {i}: w");
        let mut kp = vec![0.0; m];
        net.fill(p, &mut kp);
        for j in 0..m {
            assert_eq!(
                small_rate[j].to_bits(),
                (w * kp[j] * measurement).to_bits(),
                "robot {i}: λ̇[{j}]"
            );
            for c in j..m {
                let got = big_rate[packed_index(m, j, c)];
                assert_eq!(
                    got.to_bits(),
                    (w * kp[j] * kp[c]).to_bits(),
                    "robot {i}: Λ̇[{j}][{c}]"
                );
            }
        }
        // eq. 22–24.
        let ah = nalgebra::DVector::from_column_slice(&a_hat);
        let la = &big * &ah;
        for j in 0..m {
            let size_la: f64 = (0..m).map(|c| (big[(j, c)] * a_hat[c]).abs()).sum();
            let fa = ws.f_times_a[j];
            let c: f64 = (0..2).map(|k| edges[k] * (a_hat[j] - others[k][j])).sum();
            let size_c: f64 = (0..2)
                .map(|k| edges[k] * (a_hat[j].abs() + others[k][j].abs()))
                .sum();
            let pre = -fa - gamma * (la[j] - small[j]) - zeta * c;
            let tol = (m as f64 + 1.0) * eps * gamma * size_la
                + 4.0 * eps * (fa.abs() + gamma * (la[j].abs() + small[j].abs()) + zeta * size_c);
            assert!(
                pre.abs() > tol,
                "robot {i}, j {j}: â̇_pre within rounding of 0"
            );
            let want = if a_hat[j] <= a_min && pre < 0.0 {
                frozen += 1;
                0.0
            } else {
                free += 1;
                gain[j] * pre
            };
            let d = (a_rate[j] - want).abs();
            assert!(
                d <= gain[j] * tol,
                "robot {i}: â̇[{j}] {} against eq. 22–24's {want} (tol {:e})",
                a_rate[j],
                gain[j] * tol
            );
        }
    }
    // Both branches of the projection were taken.
    assert!(frozen > 0 && free > 0, "frozen {frozen}, free {free}");
}

/// A basis whose only Gaussian lies 100σ outside Q (no constant term): φ̂ underflows to
/// exactly 0 on every cell, and the rates must report the zero estimated mass, not
/// divide by it (no NaN reaches a state).
#[test]
fn robot_rates_reject_a_zero_estimated_mass() {
    use ladybug_quadrature::QuadratureError;
    let q = ConvexPolygon::unit_square();
    let net = BasisNetwork::new(ConstantTerm::Omitted, &[(Point::new(-10.0, -10.0), 0.1)]).unwrap();
    let robots = starts(4, 0x3a55);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    let gains = AdaptationGains::paper(1);
    let rule = Rule::default();
    let ctx = context(&q, &net, &gains, &rule);
    let mut ws = RobotWorkspace::default();
    for (i, &p) in robots.iter().enumerate() {
        let input = AdaptiveRobotInput {
            time: 0.0,
            position: p,
            exploration_gain: 0.0,
            cell: v.cell(i),
            learner: LearnerView {
                a_hat: &[1.0],
                big_lambda: &[0.0],
                small_lambda: &[0.0],
            },
            measurement: 1.0,
            neighbours: &[],
        };
        let mut out = vec![0.0; block_len(1)];
        match robot_rates(&ctx, &input, &mut ws, &mut out) {
            Err(QuadratureError::NonPositiveMass { mass }) => {
                assert_eq!(mass.to_bits(), 0f64.to_bits(), "robot {i}")
            }
            other => panic!("robot {i}: {other:?}"),
        }
    }
}

/// `pe_robots(t)` counts `mineig Λ_i > t`, strictly (eq. 34's threshold: a robot exactly at
/// it is not persistently excited), and `min_pe_eigenvalue` is the smallest.
#[test]
fn pe_count_is_strict_at_the_threshold() {
    let m = ladybug_adaptation::AdaptiveMetrics {
        lyapunov: 0.0,
        cost: 0.0,
        mean_true_error: 0.0,
        mean_estimated_error: 0.0,
        mean_parameter_error: 0.0,
        pe_eigenvalues: vec![0.5, 1.0, 2.0, 1.0 + f64::EPSILON, 1e-3],
    };
    assert_eq!(m.pe_robots(1.0), 2);
    assert_eq!(m.pe_robots(0.0), 5);
    assert_eq!(m.pe_robots(2.0), 0);
    assert_eq!(m.min_pe_eigenvalue().to_bits(), 1e-3f64.to_bits());
}

/// A state of `s` (after 40 steps, so that Λ_i and λ_i are not zero) with every estimate
/// set well above `a_min` and spread over the robots (so that no projection acts and the
/// consensus sums are not zero): `â_i(j) = 1 + 0.5 j + 0.37 (i mod 5)`.
fn spread_estimates(s: &mut AdaptiveSimulation<BasisDensity>, m: usize) {
    for _ in 0..40 {
        s.step().unwrap();
    }
    let b = block_len(m);
    let mut x = s.state().to_vec();
    for (i, blk) in x.chunks_exact_mut(b).enumerate() {
        for (j, v) in blk[2..2 + m].iter_mut().enumerate() {
            *v = 1.0 + 0.5 * j as f64 + 0.37 * (i % 5) as f64;
        }
    }
    s.set_state(&x).unwrap();
}

/// The semi-implicit step solves, robot by robot, its defining system
/// `(Γ⁻¹ + dt γ Λ⁺) â⁺ = Γ⁻¹ â + dt (−F â + γ λ⁺ − ζ Σ_j l_ij (â − â_j))` with
/// `Λ⁺ = Λ + dt Λ̇`, `λ⁺ = λ + dt λ̇`, and moves `p⁺ = p + dt ṗ`. The rates of the same
/// state (`evaluate`, no projection acting) give the right-hand side without F and the
/// consensus sum: `−F â − ζ Σ = Γ⁻¹ â̇ + γ (Λ â − λ)`. Solved here by nalgebra's LU on
/// the dense matrices: 11 robots (the solves go eight side by side: one full group and
/// one of three), ζ = 0.7, Γ not a multiple of I, for m = 5 (the general size) and the
/// paper's m = 10 (its fixed size). The matrix is `Γ⁻¹` plus a small term (condition
/// below 10), so the two solves agree to a few hundred roundings: 1e-12 relative.
#[test]
fn semi_implicit_step_solves_its_system_robot_by_robot() {
    for m in [5usize, 10] {
        let gain: Vec<f64> = (0..m).map(|j| 0.5 + 0.25 * (j % 4) as f64).collect();
        let gains =
            AdaptationGains::new(2.0, gain.clone(), 0.1, DataWeight::SpeedSquared, 0.7).unwrap();
        let builder = if m == 5 {
            sim(11, 4, &[0.1, 40.0, 0.1, 0.1, 60.0], gains.clone(), 5.0).unwrap()
        } else {
            AdaptiveSimulation::builder(&starts(11, 4))
                .gains(gains.clone())
                .ladybug(5.0, 4)
        };
        let dt = 0.01;
        let mut s = builder
            .integrator(AdaptiveIntegrator::SemiImplicitEuler)
            .dt(dt)
            .build()
            .unwrap();
        spread_estimates(&mut s, m);
        let b = block_len(m);
        let x = s.state().to_vec();
        let r = s.evaluate().unwrap().to_vec();
        s.step().unwrap();
        let after = s.state().to_vec();
        let gamma = gains.gamma();
        for i in 0..11 {
            let (blk, rate) = (&x[i * b..(i + 1) * b], &r[i * b..(i + 1) * b]);
            let l = s.learner(i); // Λ⁺ and λ⁺ after the step, to compare below
            let lam =
                |v: &[f64], j: usize, c: usize| v[2 + m + packed_index(m, j.min(c), j.max(c))];
            let a = &blk[2..2 + m];
            let mut lhs = DMatrix::zeros(m, m);
            let mut rhs = nalgebra::DVector::zeros(m);
            for j in 0..m {
                let mut lam_a = 0.0;
                for c in 0..m {
                    let plus = lam(blk, j, c) + dt * lam(rate, j, c);
                    lhs[(j, c)] = dt * gamma * plus + if j == c { 1.0 / gain[j] } else { 0.0 };
                    lam_a += lam(blk, j, c) * a[c];
                    assert!(
                        (l.lambda(j, c) - plus).abs() <= 1e-14 * (1.0 + plus.abs()),
                        "robot {i}: Λ⁺"
                    );
                }
                let small_rate = rate[2 + m + packed_len(m) + j];
                let pre = rate[2 + j] / gain[j] + gamma * lam_a; // −F â − ζ Σ + γ λ
                rhs[j] = a[j] / gain[j] + dt * (pre + gamma * dt * small_rate);
            }
            let want = lhs.lu().solve(&rhs).unwrap();
            for j in 0..m {
                let got = after[i * b + 2 + j];
                assert!(
                    got > 0.1,
                    "robot {i}: â_{j} = {got} reached a_min (the test wants no projection)"
                );
                assert!(
                    (got - want[j]).abs() <= 1e-12 * want[j].abs(),
                    "m {m}, robot {i}, â_{j}: {got} vs {}",
                    want[j]
                );
            }
            for c in 0..2 {
                let p = blk[c] + dt * rate[c];
                assert!((after[i * b + c] - p).abs() <= 1e-15, "robot {i}: position");
            }
        }
    }
}

/// The consensus term of eq. 22 is assembled from the Voronoi neighbours: at one state,
/// the rates with ζ = 0.7 less those with ζ = 0 are `−Γ ζ Σ_{j ∈ N_i} l_ij (â_i − â_j)`,
/// with the neighbours and shared edge lengths `l_ij` of a partition built here from the
/// robots' positions. Everything else in the rate is the same computation in both, so
/// the difference is exact but for the rounding of `pre − ζ Σ` (a few ulps of the rate).
/// For m = 1 (one Gaussian) and m = 5.
#[test]
fn consensus_rates_come_from_the_voronoi_neighbours() {
    let q = ConvexPolygon::unit_square();
    for m in [1usize, 5] {
        let gain: Vec<f64> = (0..m).map(|j| 1.0 + 0.5 * j as f64).collect();
        let build = |zeta: f64| {
            let gains =
                AdaptationGains::new(2.0, gain.clone(), 0.1, DataWeight::SpeedSquared, zeta)
                    .unwrap();
            let builder = if m == 1 {
                let basis = BasisNetwork::grid(&q, 1, 1, 0.3, ConstantTerm::Omitted).unwrap();
                AdaptiveSimulation::builder(&starts(9, 2))
                    .truth(basis.with_parameters(vec![50.0], 0.1).unwrap())
                    .gains(gains)
                    .ladybug(5.0, 2)
            } else {
                sim(9, 2, &[0.1, 40.0, 0.1, 0.1, 60.0], gains, 5.0).unwrap()
            };
            builder.dt(0.005).build().unwrap()
        };
        let mut s = build(0.7);
        spread_estimates(&mut s, m);
        let x = s.state().to_vec();
        let with = s.evaluate().unwrap().to_vec();
        let mut s0 = build(0.0);
        s0.set_state(&x).unwrap();
        let without = s0.evaluate().unwrap().to_vec();
        let b = block_len(m);
        let positions: Vec<Point> = x.chunks_exact(b).map(|c| Point::new(c[0], c[1])).collect();
        let v = VoronoiPartition::new(&q, &positions).unwrap();
        let mut seen = 0.0f64;
        for i in 0..9 {
            for j in 0..m {
                let a_i = x[i * b + 2 + j];
                let sum: f64 = v
                    .neighbors(i)
                    .iter()
                    .map(|&k| v.shared_edge_length(i, k) * (a_i - x[k * b + 2 + j]))
                    .sum();
                let want = -gain[j] * 0.7 * sum;
                let (w, wo) = (with[i * b + 2 + j], without[i * b + 2 + j]);
                let got = w - wo;
                assert!(
                    (got - want).abs() <= 1e-13 * (w.abs() + wo.abs()) + 1e-15,
                    "m {m}, robot {i}, j {j}: {got} vs {want}"
                );
                seen = seen.max(want.abs());
            }
        }
        assert!(
            seen > 0.05,
            "m {m}: the consensus terms are not negligible ({seen})"
        );
    }
}
