//! Run-time SIMD dispatch gives the same bits at every level (issue 11): the exponential,
//! the batched densities, the cell integrals of every rule, the adaptive robot update and
//! whole simulation steps (non-adaptive and adaptive, Euler/semi-implicit and RK4) are
//! computed at every level this CPU has ([`SimdLevel::ALL`] filtered by availability,
//! forced with `simd::force_level`) and compared bit for bit with the baseline (SSE2 on
//! x86-64). Levels the CPU lacks are named on stderr, not failed.
//!
//! The comparison is exact: the kernels use IEEE additions and multiplications only, so
//! any difference (a `mul_add` or an approximate instruction in one level, a reduction
//! whose order depends on the width) is a bug. Checked to fail: with the Gaussian exponent
//! `d² c` computed by one `mul_add` in `GaussianMixture::values_at` at the AVX-512 level
//! only, the density, cell-integral and non-adaptive step tests failed (e.g. the paper's
//! mixture 2.0997857790474722e-1 at the baseline, 2.0997857790474703e-1 at avx512).
//!
//! The level is process-wide, so the tests of this binary take a lock.

use ladybug_adaptation::{
    AdaptationGains, AdaptiveContext, AdaptiveIntegrator, AdaptiveRobotInput, AdaptiveSimulation,
    DataWeight, LearnerView, RobotWorkspace, block_len, packed_len, robot_rates,
};
use ladybug_control::{
    BasisNetwork, ConstantTerm, Gaussian, GaussianMixture, Integrator, NonAdaptiveSimulation,
    SensoryFunction, StepBound, cell_coverage, exp_in_place,
};
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::simd::{self, SimdLevel};
use ladybug_quadrature::{BATCH, CHUNK, PointBatch, Rule, integrate_batched};
use ladybug_testkit::strategies::seeded_points;
use std::sync::Mutex;

static LEVEL: Mutex<()> = Mutex::new(());

/// The levels to compare: every available one (the baseline first); the others are
/// named on stderr.
fn levels() -> Vec<SimdLevel> {
    let (have, lack): (Vec<_>, Vec<_>) = SimdLevel::ALL.into_iter().partition(|l| l.is_available());
    for l in lack {
        eprintln!("SIMD level {l}: not available on this CPU, not compared");
    }
    have
}

/// `f()` at every available level (process-wide setting, under the lock), then back to
/// the best level.
fn at_each_level<T>(f: impl Fn() -> T) -> Vec<(SimdLevel, T)> {
    let _guard = LEVEL.lock().unwrap_or_else(|e| e.into_inner());
    let out = levels()
        .into_iter()
        .map(|l| {
            simd::force_level(Some(l)).expect("available");
            assert_eq!(simd::active_level(), l);
            (l, f())
        })
        .collect();
    simd::force_level(None).expect("the best level");
    out
}

/// Every level's numbers have the bits of the first (the baseline); NaN matches NaN
/// (payloads may differ). Returns how many numbers were compared per level.
fn assert_same_bits(what: &str, results: &[(SimdLevel, Vec<f64>)]) -> usize {
    let (base_level, base) = &results[0];
    assert_eq!(*base_level, SimdLevel::Baseline);
    for (level, r) in &results[1..] {
        assert_eq!(r.len(), base.len(), "{what}: length at {level}");
        for (k, (a, b)) in base.iter().zip(r).enumerate() {
            let same = a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            assert!(
                same,
                "{what}: value {k} differs between {base_level} ({a:e}) and {level} ({b:e})"
            );
        }
    }
    eprintln!(
        "{what}: {} numbers identical at {}",
        base.len(),
        results
            .iter()
            .map(|(l, _)| l.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    base.len()
}

#[test]
fn the_baseline_is_always_available_and_forcing_works() {
    assert!(SimdLevel::Baseline.is_available());
    assert!(SimdLevel::best().is_available());
    let _guard = LEVEL.lock().unwrap_or_else(|e| e.into_inner());
    for l in SimdLevel::ALL {
        match simd::force_level(Some(l)) {
            Ok(()) => assert_eq!(simd::active_level(), l),
            Err(e) => {
                assert!(!l.is_available());
                assert!(e.to_string().contains(l.name()), "{e}");
            }
        }
        assert_eq!(l.name().parse::<SimdLevel>().unwrap(), l);
    }
    assert!("sse9".parse::<SimdLevel>().is_err());
    simd::force_level(None).unwrap();
    assert_eq!(simd::active_level(), SimdLevel::best());
}

#[test]
fn exp_has_the_same_bits_at_every_level() {
    // A dense sweep of the whole range (overflow, underflow into the subnormals and to 0
    // included), the Gaussians' exponents, and the special values.
    let mut args: Vec<f64> = (0..20_000)
        .map(|k| -1100.0 + 1900.0 * k as f64 / 20_000.0)
        .collect();
    args.extend((0..5_000).map(|k| -40.0 * (k as f64 + 0.37) / 5_000.0));
    args.extend([
        0.0,
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        709.782712893384,
        709.79,
        -708.39,
        -745.133219101941,
        -745.14,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        1e-300,
        f64::MAX,
        f64::MIN,
    ]);
    // Odd length: the vector loops' remainders are exercised too.
    args.push(0.5);
    let results = at_each_level(|| {
        let mut v = args.clone();
        exp_in_place(&mut v);
        v
    });
    assert_same_bits("exp", &results);
}

/// Batches of real cells (a 300-robot partition of `q`), in chunks as the controllers
/// hand them over.
fn cell_batches(q: &ConvexPolygon, n: usize, seed: u64) -> Vec<PointBatch> {
    let robots = seeded_points(q, n, seed);
    let v = VoronoiPartition::new(q, &robots).unwrap();
    let mut all = Vec::new();
    for i in 0..n {
        integrate_batched(
            v.cell(i),
            &Rule::Triangle { degree: 11 },
            &mut [0.0],
            |b, _| all.push(*b),
        )
        .unwrap();
    }
    all
}

fn densities() -> Vec<(&'static str, Box<dyn SensoryFunction>)> {
    let g = |x: f64, y: f64, sigma: f64, weight: f64| Gaussian {
        mean: Point::new(x, y),
        sigma,
        weight,
    };
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    // 20 scattered centres: more distinct axis factors than the separable path holds.
    let scattered: Vec<(Point, f64)> = (0..20)
        .map(|k| {
            let t = k as f64;
            (
                Point::new((0.37 * t).fract(), (0.61 * t + 0.1).fract()),
                0.05 + 0.01 * t,
            )
        })
        .collect();
    vec![
        ("the paper's mixture", Box::new(GaussianMixture::paper())),
        (
            "a mixture with an offset and cut-off terms",
            Box::new(
                GaussianMixture::new(
                    0.5,
                    vec![
                        g(0.1, 0.2, 0.03, 2.0),
                        g(0.9, 0.8, 0.02, 5.0),
                        g(0.5, 0.5, 0.3, 1.0),
                    ],
                )
                .unwrap(),
            ),
        ),
        (
            "the paper's basis density",
            Box::new(BasisNetwork::paper().with_parameters(a, 0.1).unwrap()),
        ),
        (
            "a 20-centre basis density (direct path, cut-off)",
            Box::new(
                BasisNetwork::new(ConstantTerm::Included, &scattered)
                    .unwrap()
                    .with_parameters((0..21).map(|j| 0.5 + j as f64).collect(), 0.1)
                    .unwrap(),
            ),
        ),
    ]
}

#[test]
fn densities_have_the_same_bits_at_every_level() {
    let q = ConvexPolygon::unit_square();
    let batches = cell_batches(&q, 300, 0x51d);
    for (name, phi) in densities() {
        let results = at_each_level(|| {
            let mut out = Vec::new();
            for chunk in batches.chunks(CHUNK) {
                let mut v = [[0.0; BATCH]; CHUNK];
                phi.values_chunk(chunk, &mut v);
                out.extend(v[..chunk.len()].iter().flatten());
            }
            // The one-batch form too.
            for b in batches.iter().take(50) {
                let mut v = [0.0; BATCH];
                phi.values(b, &mut v);
                out.extend(v);
            }
            out
        });
        assert_same_bits(name, &results);
    }
}

/// Every rule: each triangle degree 1..=30 (points per fan triangle from 1 to 171, so
/// batches that straddle triangles and batches of their own), the paper's grid, the
/// adaptive rule.
fn every_rule() -> Vec<Rule> {
    let mut rules: Vec<Rule> = (1..=30).map(|degree| Rule::Triangle { degree }).collect();
    rules.push(Rule::PaperGrid);
    rules.push(Rule::Adaptive {
        tolerance: 1e-9,
        max_evaluations: 1_000_000,
    });
    rules
}

#[test]
fn cell_integrals_have_the_same_bits_at_every_level_for_every_rule() {
    let q = ConvexPolygon::unit_square();
    let robots = seeded_points(&q, 60, 0xce11);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    let all = densities();
    for rule in every_rule() {
        let results = at_each_level(|| {
            let mut out = Vec::new();
            for (_, phi) in &all {
                for (i, &p) in robots.iter().enumerate() {
                    let c = cell_coverage(v.cell(i), p, phi.as_ref(), &rule).unwrap();
                    out.extend([c.mass, c.moment.x, c.moment.y, c.cost, c.centroid.x]);
                }
            }
            out
        });
        assert_same_bits(&format!("cell integrals, {rule:?}"), &results);
    }
}

#[test]
fn adaptive_robot_update_has_the_same_bits_at_every_level() {
    let q = ConvexPolygon::unit_square();
    let robots = seeded_points(&q, 80, 0xada);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    // m = 10 (the paper's), m = 5 (no constant), m = 21 (beyond the fixed-width paths).
    let small: Vec<(Point, f64)> = (0..5)
        .map(|k| (Point::new(0.2 * k as f64 + 0.1, 0.5), 0.2))
        .collect();
    let big: Vec<(Point, f64)> = (0..20)
        .map(|k| {
            (
                Point::new((0.37 * k as f64).fract(), (0.61 * k as f64).fract()),
                0.15,
            )
        })
        .collect();
    let nets = [
        BasisNetwork::paper(),
        BasisNetwork::new(ConstantTerm::Omitted, &small).unwrap(),
        BasisNetwork::new(ConstantTerm::Included, &big).unwrap(),
    ];
    for basis in &nets {
        let m = basis.len();
        let gains = AdaptationGains::paper(m);
        let a_hat: Vec<f64> = (0..m).map(|j| 0.3 + 7.0 * j as f64).collect();
        let big_l: Vec<f64> = (0..packed_len(m))
            .map(|k| 1e-3 * (k % 7) as f64 + 0.01)
            .collect();
        let small_l = vec![0.02; m];
        for rule in [
            Rule::Triangle { degree: 4 },
            Rule::default(),
            Rule::Triangle { degree: 20 },
            Rule::PaperGrid,
        ] {
            let ctx = AdaptiveContext {
                region: &q,
                basis,
                gains: &gains,
                k: 1.0,
                rule: &rule,
                dt: Some(0.01),
            };
            let results = at_each_level(|| {
                let mut ws = RobotWorkspace::default();
                let mut out = vec![0.0; block_len(m)];
                let mut all = Vec::new();
                for (i, &p) in robots.iter().enumerate() {
                    let input = AdaptiveRobotInput {
                        time: 0.5,
                        position: p,
                        exploration_gain: if i % 2 == 0 { 10.0 } else { -10.0 },
                        cell: v.cell(i),
                        learner: LearnerView {
                            a_hat: &a_hat,
                            big_lambda: &big_l,
                            small_lambda: &small_l,
                        },
                        measurement: 3.0,
                        neighbours: &[],
                    };
                    let est = robot_rates(&ctx, &input, &mut ws, &mut out).unwrap();
                    all.extend_from_slice(&out);
                    all.extend_from_slice(&ws.f_matrix);
                    all.extend([est.mass_hat, est.centroid_hat.x, est.centroid_hat.y]);
                }
                all
            });
            assert_same_bits(&format!("robot_rates, m = {m}, {rule:?}"), &results);
        }
    }
}

fn starts(n: usize) -> Vec<Point> {
    seeded_points(&ConvexPolygon::unit_square(), n, 0x5eed)
}

#[test]
fn nonadaptive_steps_have_the_same_bits_at_every_level() {
    let n = 150;
    for (integrator, steps) in [(Integrator::Euler, 20), (Integrator::Rk4, 5)] {
        let results = at_each_level(|| {
            let mut sim = NonAdaptiveSimulation::builder(&starts(n))
                .ladybug(10.0, 7)
                .integrator(integrator)
                .build()
                .unwrap();
            for _ in 0..steps {
                sim.step().unwrap();
            }
            sim.state().to_vec()
        });
        assert_same_bits(&format!("non-adaptive state, {integrator:?}"), &results);
    }
}

#[test]
fn adaptive_steps_have_the_same_bits_at_every_level() {
    let n = 120;
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    for (method, steps) in [
        (AdaptiveIntegrator::SemiImplicitEuler, 20),
        (AdaptiveIntegrator::Explicit(Integrator::Rk4), 3),
    ] {
        let results = at_each_level(|| {
            let basis = BasisNetwork::paper();
            let truth = basis.with_parameters(a.clone(), 0.1).unwrap();
            let mut sim = AdaptiveSimulation::builder(&starts(n))
                .truth(truth)
                .gains(
                    AdaptationGains::new(5.0, vec![1.0; 10], 0.1, DataWeight::SpeedSquared, 0.5)
                        .unwrap(),
                )
                .ladybug(10.0, 9)
                .integrator(method)
                .dt(0.001)
                .step_bound(StepBound::Unchecked)
                .build()
                .unwrap();
            for _ in 0..steps {
                sim.step().unwrap();
            }
            let mut out = sim.state().to_vec();
            let m = sim.metrics().unwrap();
            out.extend([m.lyapunov, m.cost, m.mean_true_error]);
            out
        });
        assert_same_bits(&format!("adaptive state, {method:?}"), &results);
    }
}

/// `dispatch` runs its operation with the token of the active level (pulp's `V4` for
/// AVX-512, `V3` for AVX2, `Scalar` for the baseline), forced or the best by default;
/// and a level prints as its name.
#[test]
fn dispatch_runs_at_the_active_level() {
    struct Token;
    impl simd::WithSimd for Token {
        type Output = &'static str;
        #[inline(always)]
        fn with_simd<S: simd::Simd>(self, _: S) -> &'static str {
            std::any::type_name::<S>()
        }
    }
    let token = |l: SimdLevel| match l {
        SimdLevel::Baseline => "Scalar",
        SimdLevel::Avx2 => "V3",
        SimdLevel::Avx512 => "V4",
    };
    for l in SimdLevel::ALL {
        assert_eq!(format!("{l}"), l.name());
    }
    for (l, ran) in at_each_level(|| simd::dispatch(Token)) {
        assert!(ran.ends_with(token(l)), "forced {l}: ran {ran}");
    }
    let _guard = LEVEL.lock().unwrap_or_else(|e| e.into_inner());
    let ran = simd::dispatch(Token);
    assert!(
        ran.ends_with(token(SimdLevel::best())),
        "by default: ran {ran}"
    );
}
