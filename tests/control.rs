//! Property tests of the non-adaptive ladybug controller (paper sec. III): the exploration
//! term is orthogonal and invisible to dH/dt, the gradient formula (eq. 5), Lyapunov
//! monotonicity (Theorem 1), invariance of Q (eq. 10), and convergence.

use ladybug_control::{
    BasisNetwork, ControlError, GainMatrix, Gaussian, GaussianMixture, Integrator, LadybugLaw,
    NonAdaptiveSimulation, SensoryFunction, StepBound, coverage_cost, effective_exploration_gain,
    exploration_gains, network_coverage, perpendicular, values_chunk_per_point,
};
use ladybug_geometry::{ConvexPolygon, Point, Vector, VoronoiPartition};
use ladybug_quadrature::{BATCH, DensityScale, PointBatch, Rule};
use ladybug_testkit::strategies::{config, point_in, region_and_generators, seeded_points};
use proptest::prelude::*;

/// A quadratic density `φ(q) = 1 + c ‖q − m‖²`, c ≥ 0: strictly positive, and integrated
/// *exactly* (to rounding) by any rule of degree ≥ 4 (the cost integrand ½‖q−p‖²φ has
/// degree 4). Finite differences of H then see no quadrature error at all.
#[derive(Debug, Clone, Copy)]
struct Quadratic {
    m: Point,
    c: f64,
}

impl SensoryFunction for Quadratic {
    fn value(&self, q: Point) -> f64 {
        1.0 + self.c * (q - self.m).norm_squared()
    }
    fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]) {
        values_chunk_per_point(self, batches, out);
    }
    /// `φ ≥ 1` everywhere (c ≥ 0), attained at `m` (or approached, if m is outside).
    fn lower_bound_on(&self, _: &ConvexPolygon) -> (f64, Point) {
        (1.0, self.m)
    }
    /// A polynomial has no Gaussian length scale (`Rule::Auto` is the adaptive rule).
    fn length_scales(&self) -> Option<DensityScale<'_>> {
        None
    }
}

const EXACT: Rule = Rule::Triangle { degree: 6 };

fn cost(q: &ConvexPolygon, p: &[Point], phi: &dyn SensoryFunction) -> Option<f64> {
    coverage_cost(q, p, phi, &EXACT).ok()
}

fn ulp_tol(x: f64) -> f64 {
    // A few roundings of a product of magnitude x.
    8.0 * f64::EPSILON * x
}

proptest! {
    #![proptest_config(config(256, 0x6c61_6479_0004, "proptest-regressions/control.txt"))]

    /// `e · (f e^⊥) = 0` and `eᵀ K e = k ‖e‖²`, to rounding (Fig. 2, eq. 9).
    #[test]
    fn exploration_term_is_orthogonal(ex in -10.0f64..10.0, ey in -10.0f64..10.0, k in 0.01f64..10.0, f in -100.0f64..100.0) {
        let e = Vector::new(ex, ey);
        let ep = perpendicular(e);
        prop_assert!((ep.norm() - e.norm()).abs() <= ulp_tol(e.norm()));
        prop_assert!(e.dot(&(ep * f)).abs() <= ulp_tol(f.abs() * e.norm_squared()));
        let ke = GainMatrix { k, f }.apply(e);
        prop_assert!((e.dot(&ke) - k * e.norm_squared()).abs() <= ulp_tol((k + f.abs()) * e.norm_squared()));
        // K e = k e + f e^⊥.
        prop_assert!((ke - (e * k + ep * f)).norm() <= ulp_tol((k + f.abs()) * e.norm()));
    }
}

proptest! {
    #![proptest_config(config(48, 0x6c61_6479_0005, "proptest-regressions/control-fd.txt"))]

    /// `∂H/∂p_i = −M_i e_i` (eq. 5), against central finite differences of H.
    #[test]
    fn gradient_matches_finite_differences((q, g) in region_and_generators(8), mu in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), c in 0.0f64..5.0) {
        let phi = Quadratic { m: point_in(&q, mu.0, mu.1, mu.2), c };
        let Ok(v) = VoronoiPartition::new(&q, &g) else { return Err(TestCaseError::reject("coincident")) };
        let mut cells = Vec::new();
        network_coverage(&v, &phi, &EXACT, &mut cells).unwrap();
        let h = 1e-6 * q.scale();
        for i in 0..g.len() {
            for axis in 0..2 {
                let mut plus = g.clone();
                let mut minus = g.clone();
                plus[i][axis] += h;
                minus[i][axis] -= h;
                let (Some(hp), Some(hm)) = (cost(&q, &plus, &phi), cost(&q, &minus, &phi)) else {
                    return Err(TestCaseError::reject("perturbed robot left Q"));
                };
                let fd = (hp - hm) / (2.0 * h);
                let exact = -cells[i].mass * cells[i].error[axis];
                // Central difference: truncation h² H''' / 6 with H''' ~ M_total / L (H is
                // piecewise smooth in p; cells change smoothly) ≈ 1e-12 M L, and rounding
                // ε_mach H / h ≈ 1e-16 M L² / 1e-6 L = 1e-10 M L. 1e-8 M L bounds both.
                let m_total: f64 = cells.iter().map(|c| c.mass).sum();
                prop_assert!((fd - exact).abs() <= 1e-8 * m_total * q.scale(),
                    "robot {} axis {}: fd {} vs -M e {}", i, axis, fd, exact);
            }
        }
    }

    /// `dH/dt` along the ladybug velocity field equals `−Σ M_i k ‖e_i‖²` for any f: the
    /// exploration term contributes nothing (eq. 9).
    #[test]
    fn exploration_does_not_change_cost_rate(
        (q, g) in region_and_generators(8), mu in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0),
        c in 0.0f64..5.0, k in 0.2f64..3.0, f in 0.0f64..50.0, seed in any::<u64>()
    ) {
        let phi = Quadratic { m: point_in(&q, mu.0, mu.1, mu.2), c };
        let Ok(v) = VoronoiPartition::new(&q, &g) else { return Err(TestCaseError::reject("coincident")) };
        let mut cells = Vec::new();
        network_coverage(&v, &phi, &EXACT, &mut cells).unwrap();
        let signs = exploration_gains(g.len(), f, seed).unwrap();
        let u: Vec<Vector> = cells.iter().zip(&signs).map(|(cc, &fi)| GainMatrix { k, f: fi }.apply(cc.error)).collect();
        let umax = u.iter().map(|x| x.norm()).fold(0.0, f64::max);
        prop_assume!(umax > 0.0);
        let h = 1e-6 * q.scale() / umax;
        let along = |s: f64| -> Option<f64> {
            let p: Vec<Point> = g.iter().zip(&u).map(|(p, ui)| p + ui * s).collect();
            cost(&q, &p, &phi)
        };
        let (Some(hp), Some(hm)) = (along(h), along(-h)) else { return Err(TestCaseError::reject("left Q")) };
        let rate = (hp - hm) / (2.0 * h);
        let predicted: f64 = -cells.iter().map(|cc| cc.mass * k * cc.error.norm_squared()).sum::<f64>();
        // Scale of the terms that must cancel: Σ M |u| |e| includes the exploration part.
        let scale: f64 = cells.iter().zip(&u).map(|(cc, ui)| cc.mass * ui.norm() * cc.error.norm()).sum();
        // Same error budget as the gradient test, in units of the rate (h chosen so that
        // every robot moves 1e-6 L): 1e-6 of the scale.
        prop_assert!((rate - predicted).abs() <= 1e-6 * scale.max(1e-300),
            "rate {} vs predicted {} (scale {})", rate, predicted, scale);
    }
}

proptest! {
    #![proptest_config(config(24, 0x6c61_6479_0006, "proptest-regressions/control-sim.txt"))]

    /// H is non-increasing along simulated trajectories (Theorem 1), basic and ladybug,
    /// Euler and RK4, with a small step.
    #[test]
    fn cost_is_non_increasing((q, g) in region_and_generators(8), c in 0.0f64..5.0, k in 0.5f64..2.0,
                              f in prop_oneof![Just(0.0), 1.0f64..20.0], seed in any::<u64>(), rk4 in any::<bool>()) {
        let phi = Quadratic { m: q.centroid(), c };
        let integrator = if rk4 { Integrator::Rk4 } else { Integrator::Euler };
        let law = LadybugLaw::ladybug(k, f, g.len(), seed).unwrap();
        // A tenth of the stability bound: the O(dt²) term of the step is then a small
        // fraction of the O(dt) decrease (ratio ≈ dt (k² + f²) / (2k) ≤ 0.1 times the
        // Hessian's relative size).
        let dt = 0.1 * Integrator::Euler.max_stable_step(k, f).min(1.0 / k);
        let Ok(mut sim) = NonAdaptiveSimulation::builder(&g).region(q.clone()).density(phi).law(law).rule(EXACT).integrator(integrator).dt(dt).build() else {
            return Err(TestCaseError::reject("coincident"));
        };
        let mut prev = sim.snapshot().unwrap().cost;
        for step in 0..60 {
            sim.step().unwrap();
            let now = sim.snapshot().unwrap().cost;
            // Exact quadrature: only rounding of the sum, ~1e-15 H; 1e-12 H of slack.
            prop_assert!(now <= prev + 1e-12 * prev, "step {}: H rose from {} to {}", step, prev, now);
            prev = now;
        }
    }

    /// Every robot stays in Q at every step, for f up to 100, starting on the boundary and
    /// in the corners (explicit Euler, dt k ≤ 1: the boundary rule's guarantee, so no
    /// projection is ever needed).
    #[test]
    fn robots_stay_in_q(q in ladybug_testkit::strategies::convex_polygon(), f in prop_oneof![Just(100.0), 0.0f64..100.0],
                        k in 0.5f64..2.0, seed in any::<u64>(), frac in 0.05f64..0.95) {
        let v = q.vertices();
        // Every vertex (corner) and a point on every edge.
        let mut start: Vec<Point> = v.to_vec();
        for i in 0..v.len() {
            start.push(v[i] + (v[(i + 1) % v.len()] - v[i]) * frac);
        }
        start.push(q.centroid());
        let law = LadybugLaw::ladybug(k, f, start.len(), seed).unwrap();
        let dt = 0.5 * Integrator::Euler.max_stable_step(k, f).min(1.0 / k);
        let phi = GaussianMixture::new(0.1, vec![Gaussian { mean: q.centroid(), sigma: 0.3, weight: 1.0 }]).unwrap();
        let mut sim = NonAdaptiveSimulation::builder(&start).region(q.clone()).density(phi).law(law).dt(dt).build().unwrap();
        for step in 0..100 {
            sim.step().unwrap();
            for (i, p) in sim.positions().iter().enumerate() {
                prop_assert!(q.contains(*p), "step {}: robot {} at {:?} left Q (distance {:e})", step, i, p, -q.signed_distance(*p));
            }
        }
        prop_assert_eq!(sim.network().projections(), 0);
    }
}

/// The basic law converges to a centroidal Voronoi configuration: mean ‖e_i‖ < 1e-6.
#[test]
fn basic_law_converges() {
    let q = ConvexPolygon::unit_square();
    for (n, seed) in [(3, 11), (5, 12), (8, 13), (10, 14)] {
        let start = seeded_points(&q, n, seed);
        // dt k = 0.9: close to Lloyd's iteration, stable (bound 2/k) and invariant (≤ 1/k).
        let mut sim = NonAdaptiveSimulation::builder(&start)
            .region(q.clone())
            .basic()
            .rule(Rule::Triangle { degree: 20 })
            .dt(0.9)
            .build()
            .unwrap();
        let mut steps = 0;
        while sim.snapshot().unwrap().mean_error >= 1e-6 {
            sim.step().unwrap();
            steps += 1;
            assert!(
                steps < 20_000,
                "n = {n}: mean error still {:e}",
                sim.snapshot().unwrap().mean_error
            );
        }
    }
}

#[test]
fn step_bounds() {
    // Euler: dt < 2k / (k² + f²) (0.0198 for k = 1, f = 10).
    assert!((Integrator::Euler.max_stable_step(1.0, 10.0) - 2.0 / 101.0).abs() < 1e-15);
    // RK4 on the real axis: |1 + z + z²/2 + z³/6 + z⁴/24| = 1 at z ≈ −2.785293563405282.
    assert!((Integrator::Rk4.max_stable_step(1.0, 0.0) - 2.785_293_563_405_282).abs() < 1e-9);
    // On the imaginary axis (k → 0) the RK4 limit is 2√2 / f.
    assert!((Integrator::Rk4.max_stable_step(1e-12, 1.0) - 2.0 * 2f64.sqrt()).abs() < 1e-6);
    let e = Integrator::Euler.check_step(0.02, 1.0, 10.0, StepBound::Checked);
    assert!(
        matches!(
            e,
            Err(ControlError::StepTooLarge {
                integrator: "euler",
                ..
            })
        ),
        "{e:?}"
    );
    assert!(
        Integrator::Euler
            .check_step(0.02, 1.0, 10.0, StepBound::Unchecked)
            .is_ok()
    );
    assert!(
        Integrator::Euler
            .check_step(0.019, 1.0, 10.0, StepBound::Checked)
            .is_ok()
    );
    // dt k <= 1 (invariance) is enforced too: k = 1, f = 0 allows dt < 2 for stability only.
    assert!(matches!(
        Integrator::Euler.check_step(1.5, 1.0, 0.0, StepBound::Checked),
        Err(ControlError::StepTooLarge { .. })
    ));
    assert!(matches!(
        Integrator::Rk4.check_step(-0.1, 1.0, 0.0, StepBound::Unchecked),
        Err(ControlError::InvalidParameter { .. })
    ));
}

#[test]
fn exploration_signs_are_seeded() {
    let a = exploration_gains(64, 10.0, 42).unwrap();
    assert_eq!(a, exploration_gains(64, 10.0, 42).unwrap());
    assert_ne!(a, exploration_gains(64, 10.0, 43).unwrap());
    // Exactly ±f: the gains are copies of f with a sign, no arithmetic.
    #[allow(clippy::float_cmp)]
    let exact = a.iter().all(|&f| f.abs() == 10.0);
    assert!(exact);
    let plus = a.iter().filter(|&&f| f > 0.0).count();
    // 64 fair signs: P(fewer than 16 of one sign) < 1e-4.
    assert!((16..=48).contains(&plus), "{plus} positive of 64");
    assert!(exploration_gains(3, -1.0, 0).is_err());
}

#[test]
fn densities_are_validated() {
    let q = ConvexPolygon::unit_square();
    let g = |sigma: f64, weight: f64| Gaussian {
        mean: Point::new(0.5, 0.5),
        sigma,
        weight,
    };
    assert!(matches!(
        GaussianMixture::new(0.0, vec![g(0.0, 1.0)]),
        Err(ControlError::InvalidParameter {
            name: "gaussian sigma",
            ..
        })
    ));
    assert!(matches!(
        GaussianMixture::new(0.0, vec![g(0.1, -1.0)]),
        Err(ControlError::InvalidParameter {
            name: "gaussian weight",
            ..
        })
    ));
    assert!(matches!(
        GaussianMixture::new(f64::NAN, vec![]),
        Err(ControlError::InvalidParameter {
            name: "density offset",
            ..
        })
    ));
    // Underflow: a narrow Gaussian far away is zero on Q in floating point.
    let far = GaussianMixture::new(
        0.0,
        vec![Gaussian {
            mean: Point::new(10.0, 10.0),
            sigma: 0.01,
            weight: 1.0,
        }],
    )
    .unwrap();
    assert!(matches!(
        far.check_positive_on(&q),
        Err(ControlError::NotPositive { .. })
    ));
    assert!(GaussianMixture::paper().check_positive_on(&q).is_ok());
    // The paper's normalisation: 100 / (σ √(2π)) at the centre.
    let peak = GaussianMixture::paper().value(Point::new(1.0 / 6.0, 1.0 / 6.0));
    let own = 100.0 / (0.18 * (2.0 * std::f64::consts::PI).sqrt());
    let other = own * (-(2.0 * (4.0f64 / 6.0).powi(2)) / (2.0 * 0.18 * 0.18)).exp();
    assert!((peak - (own + other)).abs() < 1e-12 * own);
    // The basis network: fill and value agree; a below a_min is rejected.
    let k = BasisNetwork::paper();
    assert_eq!(k.len(), 10);
    let mut buf = vec![0.0; 10];
    let p = Point::new(0.3, 0.7);
    k.fill(p, &mut buf);
    let a: Vec<f64> = (0..10).map(|j| 0.1 + j as f64).collect();
    let dot: f64 = buf.iter().zip(&a).map(|(x, y)| x * y).sum();
    assert!((k.value(p, &a) - dot).abs() < 1e-13 * dot);
    // The separable evaluation (6 exponentials for the 3 × 3 grid) equals the direct one,
    // exp(−‖q − μ‖²/(2σ²)) / (σ √(2π)). exp(−x) amplifies the rounding of its argument:
    // relative error ≈ ε |x|, so the two routes agree to about 8 ε (1 + |x|).
    for t in 0..50 {
        let q = Point::new((t as f64 * 0.137).fract(), (t as f64 * 0.291).fract());
        k.fill(q, &mut buf);
        for (j, g) in k.gaussians().iter().enumerate() {
            let direct = g.basis(q);
            let x = (q - g.mean).norm_squared() / (2.0 * g.sigma * g.sigma);
            assert!(
                (buf[j + 1] - direct).abs() <= 8.0 * f64::EPSILON * (1.0 + x) * direct,
                "K_{} at {q:?}: {} vs {direct}",
                j + 1,
                buf[j + 1]
            );
        }
    }
    assert!(k.with_parameters(vec![0.05; 10], 0.1).is_err());
    let d = k.with_parameters(a, 0.1).unwrap();
    assert!(d.check_positive_on(&q).is_ok());
}

#[test]
fn simulation_rejects_bad_input() {
    let q = ConvexPolygon::unit_square();
    let law = LadybugLaw::basic(1.0, 2).unwrap();
    let mk = |p: &[Point], law: LadybugLaw, dt: f64| {
        NonAdaptiveSimulation::builder(p)
            .region(q.clone())
            .law(law)
            .dt(dt)
            .build()
            .map(|_| ())
    };
    let ok = [Point::new(0.2, 0.2), Point::new(0.8, 0.8)];
    assert!(mk(&ok, law.clone(), 0.1).is_ok());
    assert!(matches!(
        mk(
            &[Point::new(0.2, 0.2), Point::new(1.8, 0.8)],
            law.clone(),
            0.1
        ),
        Err(ControlError::Geometry(_))
    ));
    assert!(matches!(
        mk(
            &[Point::new(0.2, 0.2), Point::new(0.2, 0.2)],
            law.clone(),
            0.1
        ),
        Err(ControlError::Geometry(_))
    ));
    assert!(matches!(
        mk(&ok, law.clone(), -0.1),
        Err(ControlError::InvalidParameter {
            name: "time step dt",
            ..
        })
    ));
    assert!(matches!(
        mk(&ok, LadybugLaw::basic(1.0, 3).unwrap(), 0.1),
        Err(ControlError::LengthMismatch { .. })
    ));
    assert!(matches!(
        mk(&[], LadybugLaw::basic(1.0, 0).unwrap(), 0.1),
        Err(ControlError::Geometry(_))
    ));
    assert!(matches!(
        LadybugLaw::basic(0.0, 2),
        Err(ControlError::InvalidParameter {
            name: "control gain k",
            ..
        })
    ));
}

proptest! {
    #![proptest_config(config(32, 0x6c61_6479_0007, "proptest-regressions/control-law.txt"))]

    /// One explicit Euler step is `p_i + dt K_i e_i` with `K_i = [[k, −f_i], [f_i, k]]`
    /// (eq. 7), each robot with its own k and signed f_i, and `e_i = C_i − p_i` from the
    /// cell's closed-form centroid (φ ≡ 1: the shoelace centroid, no quadrature), or the
    /// pure coverage step `p_i + dt k e_i` where the boundary rule (eq. 10) sets f_i = 0.
    /// The other suites check properties that hold for any k (orthogonality, H
    /// non-increasing, Q invariant); this one pins the law itself.
    #[test]
    fn one_euler_step_is_the_ladybug_law((q, g) in region_and_generators(8), k in 0.1f64..5.0,
                                         f in 0.0f64..20.0, signs in any::<u64>()) {
        let gains: Vec<f64> = (0..g.len()).map(|i| if signs >> (i % 64) & 1 == 1 { f } else { -f }).collect();
        let law = LadybugLaw::new(k, gains.clone()).unwrap();
        let dt = 0.5 * Integrator::Euler.max_stable_step(k, f).min(1.0 / k);
        let phi = Quadratic { m: q.centroid(), c: 0.0 };
        let Ok(mut sim) = NonAdaptiveSimulation::builder(&g).region(q.clone()).density(phi).law(law).rule(EXACT).dt(dt).build() else {
            return Err(TestCaseError::reject("coincident"));
        };
        let Ok(part) = VoronoiPartition::new(&q, &g) else {
            return Err(TestCaseError::reject("coincident"));
        };
        sim.step().unwrap();
        let after = sim.positions();
        // A margin beyond rounding (positions and moments O(1), a few roundings each) for
        // deciding on which side of ∂Q a point is; robots inside the margin are skipped.
        let margin = 1e-9;
        for (i, &p) in g.iter().enumerate() {
            let e = part.cell(i).centroid() - p;
            let fi = gains[i];
            let ladybug = p + dt * Vector::new(k * e.x - fi * e.y, fi * e.x + k * e.y);
            let coverage = p + dt * k * e;
            let expected = if q.signed_distance(p) > margin && q.signed_distance(ladybug) > margin {
                ladybug
            } else if q.signed_distance(p) < -margin || q.signed_distance(ladybug) < -margin || fi == 0.0 {
                coverage
            } else {
                continue;
            };
            // e from exact moments of φ ≡ 1 (degree-6 rule: exact to rounding, ~1e-15
            // relative) against the shoelace centroid (same order of rounding); dt |K| ≤ 1.
            let d = (after[i] - expected).norm();
            prop_assert!(d <= 1e-12, "robot {}: moved to {:?}, the law says {:?} ({:e} apart)", i, after[i], expected, d);
        }
    }
}

/// `GaussianMixture::lower_bound_on` is the documented bound `c + max_j w_j min_Q G_j`:
/// a Gaussian's minimum over a convex polygon is at the vertex farthest from its centre,
/// computed here from the formula written out (libm's `exp`), and the point returned is
/// that vertex. The best term comes first and a heavier but far one last, so a bound that
/// kept the last term, or ranked terms by weight, would be far lower. And it is a lower
/// bound of φ on a 101 × 101 sample of Q.
#[test]
fn mixture_lower_bound_is_the_best_vertex_bound() {
    let q = ConvexPolygon::unit_square();
    let gs = vec![
        Gaussian {
            mean: Point::new(0.4, 0.6),
            sigma: 0.5,
            weight: 1.0,
        },
        Gaussian {
            mean: Point::new(3.0, 3.0),
            sigma: 0.8,
            weight: 10.0,
        },
    ];
    let offset = 0.05;
    let phi = GaussianMixture::new(offset, gs.clone()).unwrap();
    let written = |g: &Gaussian, p: Point| {
        g.weight * (-(p - g.mean).norm_squared() / (2.0 * g.sigma * g.sigma)).exp()
            / (g.sigma * (2.0 * std::f64::consts::PI).sqrt())
    };
    let (mut expected, mut expected_at) = (0.0f64, q.centroid());
    for g in &gs {
        for &v in q.vertices() {
            let at_v = q.vertices().iter().all(|&u| written(g, v) <= written(g, u));
            if at_v && written(g, v) > expected {
                (expected, expected_at) = (written(g, v), v);
            }
        }
    }
    expected += offset;
    let (bound, at) = phi.lower_bound_on(&q);
    // The library's exp and normalisation against libm's: a few ulps.
    assert!(
        (bound - expected).abs() <= 1e-14 * expected,
        "bound {bound} vs c + max_j w_j min G_j = {expected}"
    );
    assert_eq!(at, expected_at);
    for i in 0..=100 {
        for j in 0..=100 {
            let p = Point::new(f64::from(i) / 100.0, f64::from(j) / 100.0);
            assert!(
                phi.value(p) >= bound,
                "phi({p:?}) = {} < {bound}",
                phi.value(p)
            );
        }
    }
}

/// `Kᵀ` is the adjoint of `K` (eq. 7's gain matrix): `u · (K v) = (Kᵀ u) · v` for every
/// `u`, `v`, with `K v` from `GainMatrix::apply`. Two products of O(1) numbers, each with
/// a few roundings: 1e-14 of `|u| |v| (|k| + |f|)`.
#[test]
fn gain_matrix_transpose_is_the_adjoint() {
    let vectors = [
        Vector::new(1.0, 0.0),
        Vector::new(0.0, 1.0),
        Vector::new(0.3, -0.7),
        Vector::new(-1.9, 0.45),
        Vector::new(2.5, 3.25),
    ];
    for (k, f) in [(1.0, 0.0), (1.0, 10.0), (0.3, -4.0), (2.0, 0.25)] {
        let gain = GainMatrix { k, f };
        for u in vectors {
            for v in vectors {
                let (left, right) = (u.dot(&gain.apply(v)), gain.apply_transpose(u).dot(&v));
                assert!(
                    (left - right).abs() <= 1e-14 * u.norm() * v.norm() * (k.abs() + f.abs()),
                    "k {k}, f {f}, u {u:?}, v {v:?}: u·Kv = {left}, Kᵀu·v = {right}"
                );
            }
        }
    }
}

/// Eq. 10 in continuous time (no step given): `f_i = 0` for a robot on ∂Q, whatever its
/// error, and `f_i = f` inside; the discrete rule keeps `f` inside for a step that stays
/// in Q and sets 0 for one that would leave it.
#[test]
#[allow(clippy::float_cmp, reason = "the rule returns exactly 0 or f itself")]
fn boundary_rule_sets_f_to_zero_on_the_boundary() {
    let square = ConvexPolygon::unit_square();
    let triangle = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(2.0, 0.0),
        Point::new(0.5, 1.5),
    ])
    .unwrap();
    let gain = GainMatrix { k: 1.0, f: 10.0 };
    let errors = [
        Vector::new(0.1, 0.0),
        Vector::new(-0.05, 0.2),
        Vector::new(0.0, -0.3),
    ];
    for q in [&square, &triangle] {
        let v = q.vertices();
        for (a, b) in v.iter().zip(v.iter().cycle().skip(1)) {
            for p in [*a, Point::from((a.coords + b.coords) * 0.5)] {
                assert!(q.on_boundary(p));
                for e in errors {
                    let fi = effective_exploration_gain(q, p, e, gain, None);
                    assert_eq!(fi, 0.0, "f_i = {fi} at {p:?} on the boundary (e = {e:?})");
                }
            }
        }
        let inside = q.centroid();
        for e in errors {
            assert_eq!(effective_exploration_gain(q, inside, e, gain, None), gain.f);
            // A step of 1e-3 from the centroid stays in Q: f kept.
            assert_eq!(
                effective_exploration_gain(q, inside, e, gain, Some(1e-3)),
                gain.f
            );
            // A step of 100 (|K e| ≥ 0.1 · |K|) leaves it: f dropped.
            assert_eq!(
                effective_exploration_gain(q, inside, e, gain, Some(100.0)),
                0.0
            );
        }
    }
}

/// A step advances the time by dt: after three steps it is `((0 + dt) + dt) + dt`.
#[test]
#[allow(clippy::float_cmp, reason = "the same additions in the same order")]
fn steps_advance_time_by_dt() {
    let q = ConvexPolygon::unit_square();
    let dt = 0.013;
    let mut sim = NonAdaptiveSimulation::builder(&seeded_points(&q, 5, 3))
        .dt(dt)
        .build()
        .unwrap();
    assert_eq!(sim.time(), 0.0);
    for _ in 0..3 {
        sim.step().unwrap();
    }
    assert_eq!(sim.time(), ((0.0 + dt) + dt) + dt);
}

/// The hook after every completed step (`Dynamics::after_step`) puts a robot that the
/// step left outside Q back at its closest point of Q and counts it, and leaves robots
/// in Q (its boundary included) alone. Against the closed form for the unit square (the
/// closest point clamps each coordinate to [0, 1]), on both of its routes: a few robots
/// (sequential) and 2 × 8192 (parallel), one in three outside, bit for bit.
#[test]
#[allow(clippy::float_cmp, reason = "a clamp is exact")]
fn after_step_projects_robots_that_left_q_back_onto_it() {
    let q = ConvexPolygon::unit_square();
    let phi = GaussianMixture::new(
        0.1,
        vec![Gaussian {
            mean: q.centroid(),
            sigma: 0.3,
            weight: 1.0,
        }],
    )
    .unwrap();
    for n in [4, 2 * 8192] {
        let law = LadybugLaw::basic(1.0, n).unwrap();
        let mut net =
            ladybug_control::CoverageNetwork::new(q.clone(), phi.clone(), Rule::default(), law);
        // Robot i: inside, on the boundary, or outside (beyond an edge or a corner).
        let before: Vec<f64> = (0..n)
            .flat_map(|i| {
                let t = (i as f64 + 0.5) / n as f64;
                match i % 6 {
                    0 => [t, 1.0 - t],
                    1 => [1.0, t],
                    2 => [1.0 + t, 0.25],
                    3 => [t, -0.5 * t],
                    4 => [-t, 1.0 + t],
                    _ => [0.0, 0.0],
                }
            })
            .collect();
        let mut x = before.clone();
        ladybug_control::Dynamics::after_step(&mut net, &mut x);
        let expected: Vec<f64> = before.iter().map(|c| c.clamp(0.0, 1.0)).collect();
        assert_eq!(x, expected, "{n} robots");
        let outside = (0..n).filter(|i| (2..=4).contains(&(i % 6))).count();
        assert_eq!(net.projections(), outside, "{n} robots");
    }
}

/// RK4's stability bound along the ray `z = −dt (k + i f)` scales as `1/|λ|`: scaling both
/// gains by `s` scales the bound by `1/s` (the amplification depends on `dt k` and `dt f`
/// only), over eighteen decades of gain. On the real axis it is the real root of
/// `x³ − 4x² + 12x − 24 = 0` (`1 + z + z²/2 + z³/6 + z⁴/24 = 1` at `z = −x`, divided by
/// `x/24`), found here by Newton's method.
#[test]
fn rk4_step_bound_scales_as_one_over_the_gain() {
    let mut x = 3.0_f64;
    for _ in 0..50 {
        x -= (((x - 4.0) * x + 12.0) * x - 24.0) / ((3.0 * x - 8.0) * x + 12.0);
    }
    // Bisection to adjacent floats locates the crossing of |R(z)| = 1 to a few ulps of
    // the roundings in R (|d|R|/d dt| · dt is of order 1 at the crossing on these rays);
    // the scaled gains s k, s f carry one rounding each. 1e-12 leaves three decades.
    let tol = 1e-12;
    for (k, f) in [(1.0, 0.0), (1.0, 10.0), (0.3, 2.0), (1e-3, 1.0)] {
        let unit = Integrator::Rk4.max_stable_step(k, f);
        if f == 0.0 {
            assert!((unit * k - x).abs() < tol * x, "{unit} vs {x}");
        }
        for e in -6..=12 {
            let s = 10f64.powi(e);
            let scaled = Integrator::Rk4.max_stable_step(s * k, s * f) * s;
            assert!(
                ((scaled - unit) / unit).abs() < tol,
                "k = {k}, f = {f}, s = 1e{e}: {scaled} vs {unit}"
            );
        }
    }
}

/// `state()` is the flat `[x_0, y_0, x_1, y_1, …]` of the robots: the start positions as
/// given before any step (copied, no arithmetic), and `positions()` flattened after steps.
#[test]
fn the_flat_state_is_the_robots_positions() {
    let q = ConvexPolygon::unit_square();
    let start = seeded_points(&q, 7, 21);
    let mut sim = NonAdaptiveSimulation::builder(&start)
        .region(q.clone())
        .dt(0.01)
        .build()
        .unwrap();
    let flat = |p: &[Point]| p.iter().flat_map(|p| [p.x, p.y]).collect::<Vec<f64>>();
    assert_eq!(sim.state(), flat(&start).as_slice());
    for _ in 0..3 {
        sim.step().unwrap();
    }
    assert_eq!(sim.state(), flat(&sim.positions()).as_slice());
    assert_ne!(
        sim.state(),
        flat(&start).as_slice(),
        "the robots did not move"
    );
}

/// `snapshot().cost_rate` is `dH/dt` along the robots' motion (eq. 6 and 9: `−Σ M_i k
/// ‖e_i‖²`, whatever f): against a forward difference of the snapshot's own cost over one
/// Euler step of 1e-6. The density is quadratic and the rule exact for `φ ‖q − p‖²`
/// (degree 4 ≤ 6), so H is exact to rounding and the difference is dH/dt up to
/// `dt/2 · |d²H/dt²|` (relative ~1e-6 here; 3.8e-7 and 4.0e-6 measured) plus rounding `ε H / dt`
/// (~1e-10): 1e-4 relative leaves a wide margin, and a sign error is off by 2.
#[test]
fn snapshot_cost_rate_is_the_cost_derivative() {
    let q = ConvexPolygon::unit_square();
    let phi = Quadratic {
        m: Point::new(0.3, 0.6),
        c: 2.0,
    };
    for (f, seed) in [(0.0, 31), (5.0, 32)] {
        let start = seeded_points(&q, 9, seed);
        let law = LadybugLaw::ladybug(1.0, f, start.len(), seed).unwrap();
        let dt = 1e-6;
        let mut sim = NonAdaptiveSimulation::builder(&start)
            .region(q.clone())
            .density(phi)
            .law(law)
            .rule(EXACT)
            .dt(dt)
            .build()
            .unwrap();
        let before = sim.snapshot().unwrap();
        sim.step().unwrap();
        let after = sim.snapshot().unwrap();
        let difference = (after.cost - before.cost) / dt;
        eprintln!(
            "f = {f}: |forward difference − cost_rate| / |cost_rate| = {:.1e}",
            ((difference - before.cost_rate) / before.cost_rate).abs()
        );
        assert!(before.cost_rate < 0.0, "f = {f}: {}", before.cost_rate);
        assert!(
            (difference - before.cost_rate).abs() < 1e-4 * before.cost_rate.abs(),
            "f = {f}: dH/dt ≈ {difference} against cost_rate {}",
            before.cost_rate
        );
    }
}

/// `BasisNetwork::grid` puts its centres at the centres of an `nx × ny` subdivision of the
/// region's bounding box, row by row from the lower left, all with the given σ: checked
/// on a triangle whose bounding box is away from the origin, [2, 5] × [−1, 3].
#[test]
fn basis_grid_centres_subdivide_the_bounding_box() {
    let q = ConvexPolygon::new(&[
        Point::new(2.0, -1.0),
        Point::new(5.0, -1.0),
        Point::new(3.0, 3.0),
    ])
    .unwrap();
    let (nx, ny) = (3, 2);
    let net = BasisNetwork::grid(&q, nx, ny, 0.4, ladybug_control::ConstantTerm::Omitted).unwrap();
    assert_eq!(net.gaussians().len(), nx * ny);
    for (k, g) in net.gaussians().iter().enumerate() {
        let (i, j) = (k % nx, k / nx);
        // The sub-box [2 + i, 3 + i] × [−1 + 2j, 1 + 2j]: width 3/3 = 1, height 4/2 = 2.
        let expected = Point::new(2.5 + i as f64, 2.0 * j as f64);
        assert!(
            (g.mean - expected).norm() < 1e-14,
            "centre {k}: {:?}",
            g.mean
        );
        assert_eq!(g.sigma.to_bits(), 0.4f64.to_bits());
    }
}

/// `ẋ = t³`: a system whose rate depends on time alone.
struct Cubic;

impl ladybug_control::Dynamics for Cubic {
    fn dim(&self) -> usize {
        1
    }
    fn derivative(&mut self, t: f64, _: &[f64], dx: &mut [f64]) -> Result<(), ControlError> {
        dx[0] = t * t * t;
        Ok(())
    }
}

/// RK4 takes its stages at `t`, `t + dt/2` (twice) and `t + dt`: on `ẋ = f(t)` it is
/// Simpson's rule, exact for a cubic f, so one step from t = 0.3 by dt = 0.2 adds
/// `∫ t³ dt = (0.5⁴ − 0.3⁴)/4` to rounding (a few operations on numbers ≤ 0.07: 1e-16). A
/// stage at a wrong time (`t − dt/2`, `t · dt/2`) misses by ≥ 1e-3. Euler adds `dt · t³`.
#[test]
fn rk4_takes_its_stages_at_their_times() {
    use ladybug_control::Stepper;
    let (t, dt) = (0.3, 0.2);
    let mut x = [1.0];
    Stepper::new(Integrator::Rk4)
        .step(&mut Cubic, t, dt, &mut x)
        .unwrap();
    let want = 1.0 + (0.5f64.powi(4) - 0.3f64.powi(4)) / 4.0;
    assert!((x[0] - want).abs() <= 1e-15, "{} vs {want}", x[0]);
    let mut x = [1.0];
    Stepper::new(Integrator::Euler)
        .step(&mut Cubic, t, dt, &mut x)
        .unwrap();
    assert!((x[0] - (1.0 + dt * t * t * t)).abs() <= 1e-16, "{}", x[0]);
}

/// The network reports the rule it was built with.
#[test]
fn the_network_reports_its_rule() {
    let start = seeded_points(&ConvexPolygon::unit_square(), 6, 3);
    for rule in [Rule::Triangle { degree: 12 }, Rule::adaptive(1e-7).unwrap()] {
        let sim = NonAdaptiveSimulation::builder(&start)
            .rule(rule)
            .build()
            .unwrap();
        assert_eq!(sim.network().rule(), &rule);
    }
}

/// `evaluate` skips only an evaluation at the very same positions: moving one robot in y
/// alone (its x bits unchanged) is evaluated afresh, with the bits of a new network's
/// evaluation there; the same positions again keep the same results.
#[test]
fn evaluation_is_repeated_when_only_a_y_changes() {
    use ladybug_control::CoverageNetwork;
    let q = ConvexPolygon::unit_square();
    let p = seeded_points(&q, 8, 5);
    let law = LadybugLaw::ladybug(1.0, 10.0, p.len(), 1).unwrap();
    let network = || {
        CoverageNetwork::new(
            q.clone(),
            GaussianMixture::paper(),
            Rule::default(),
            law.clone(),
        )
    };
    let bits = |n: &CoverageNetwork<GaussianMixture>| -> Vec<u64> {
        n.last_evaluation()
            .1
            .iter()
            .flat_map(|u| [u.velocity.x, u.velocity.y, u.coverage.mass, u.coverage.cost])
            .map(f64::to_bits)
            .collect()
    };
    let mut moved = p.clone();
    moved[3].y += 0.01;
    assert_eq!(moved[3].x.to_bits(), p[3].x.to_bits());
    let mut n = network();
    n.evaluate(&p).unwrap();
    let before = bits(&n);
    n.evaluate(&p).unwrap();
    assert_eq!(bits(&n), before, "the same positions, the same results");
    n.evaluate(&moved).unwrap();
    let mut fresh = network();
    fresh.evaluate(&moved).unwrap();
    assert_eq!(bits(&n), bits(&fresh), "robot 3 moved in y only");
    assert_ne!(bits(&n), before);
}

/// The snapshot's mean error is `Σ_i ‖e_i‖ / n` of the cells computed independently
/// (`network_coverage` on a partition of the same positions, same rule: the same cell
/// integrals, so agreement to a few roundings of the sum, 1e-14 relative).
#[test]
fn snapshot_mean_error_is_the_mean_of_the_cells_errors() {
    let q = ConvexPolygon::unit_square();
    let start = seeded_points(&q, 12, 9);
    let mut sim = NonAdaptiveSimulation::builder(&start).build().unwrap();
    for _ in 0..3 {
        sim.step().unwrap();
    }
    let s = sim.snapshot().unwrap();
    let p = sim.positions();
    let mut cells = Vec::new();
    network_coverage(
        &VoronoiPartition::new(&q, &p).unwrap(),
        &GaussianMixture::paper(),
        &Rule::default(),
        &mut cells,
    )
    .unwrap();
    let want = cells.iter().map(|c| c.error.norm()).sum::<f64>() / cells.len() as f64;
    assert!(
        (s.mean_error - want).abs() <= 1e-14 * want,
        "{} vs {want}",
        s.mean_error
    );
}

/// Without a constant term, a batch's rows of Gaussians beyond the cut-off
/// (`CUTOFF_SIGMAS` σ from the batch's cell along an axis) are exactly 0 while other
/// Gaussians are near, and the near ones' rows have the bits of `fill` at every lane (the
/// documented contract). A 3 × 3 grid of σ = 0.05 on the unit square (centres at 1/6,
/// 1/2, 5/6 on each axis: the separable route), a batch in [0.1, 0.2]²: the Gaussians
/// at x = 5/6 or y = 5/6 are at least 0.63 = 12.7σ away (their value there, about e⁻⁷⁹,
/// is not 0), the others within 8σ. Also the 2 × 1 grid (two Gaussians: the direct route).
#[test]
fn far_rows_are_zero_beside_near_ones() {
    use ladybug_control::ConstantTerm;
    let q = ConvexPolygon::unit_square();
    let grid = BasisNetwork::grid(&q, 3, 3, 0.05, ConstantTerm::Omitted).unwrap();
    let pair = BasisNetwork::new(
        ConstantTerm::Omitted,
        &[(Point::new(0.1, 0.5), 0.05), (Point::new(0.9, 0.5), 0.05)],
    )
    .unwrap();
    for (basis, lo, far) in [
        (grid, Point::new(0.1, 0.1), 0.63),
        (pair, Point::new(0.05, 0.45), 0.75),
    ] {
        let m = basis.len();
        let mut b = PointBatch {
            len: BATCH,
            x: [0.0; BATCH],
            y: [0.0; BATCH],
            w: [1.0; BATCH],
            bounds: (lo, Point::new(lo.x + 0.1, lo.y + 0.1)),
        };
        for k in 0..BATCH {
            b.x[k] = lo.x + 0.1 * k as f64 / BATCH as f64;
            b.y[k] = lo.y + 0.1 * ((k * 7) % BATCH) as f64 / BATCH as f64;
        }
        let mut rows = vec![[f64::NAN; BATCH]; m];
        basis.fill_batch(&b, &mut rows);
        let mut at = vec![0.0; m];
        let (mut zero, mut near) = (0, 0);
        for k in 0..BATCH {
            basis.fill(b.point(k), &mut at);
            for (j, ((row, &v), g)) in rows.iter().zip(&at).zip(basis.gaussians()).enumerate() {
                let c = g.mean;
                let d = (c.x - b.bounds.1.x)
                    .max(lo.x - c.x)
                    .max(c.y - b.bounds.1.y)
                    .max(lo.y - c.y);
                assert!(v > 0.0, "lane {k}, Gaussian {j}: not 0 in truth ({v})");
                if d >= far - 1e-12 {
                    assert_eq!(
                        row[k].to_bits(),
                        0f64.to_bits(),
                        "lane {k}: far Gaussian {j}"
                    );
                    zero += 1;
                } else {
                    assert_eq!(row[k].to_bits(), v.to_bits(), "lane {k}, Gaussian {j}");
                    near += 1;
                }
            }
        }
        assert!(zero > 0 && near > 0, "{zero} far and {near} near values");
    }
}
