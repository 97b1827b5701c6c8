//! The moment kernels per cell for each rule, on the cells of a real 1000-robot and a real
//! 10-robot partition under the paper's density:
//! - `coverage_moments_per_cell_*`: mass, first moment, centroid, cost through the
//!   per-point API with a plain closure (libm `exp`), the reference;
//! - `cell_coverage_per_cell_*`: the same through the library's batched path
//!   (`ladybug_control::cell_coverage`, vectorised `exp`), what the controller runs;
//! - `learner_update_per_robot_*`: the adaptive robot update alone (`robot_rates`: the
//!   m = 10 basis moments M̂, L̂, ∫K(q−p)ᵀ, F_i, the adaptation law), per robot.
//!
//! `cargo bench -p ladybug-benches --bench quadrature` (`LADYBUG_SIMD=baseline|avx2|avx512`
//! forces a SIMD level; unset: the best this CPU has)

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ladybug_adaptation::{
    AdaptationGains, AdaptiveContext, AdaptiveRobotInput, LearnerView, RobotWorkspace, block_len,
    packed_len, robot_rates,
};
use ladybug_benches::{lloyd_partition, paper_density};
use ladybug_control::{BasisNetwork, GaussianMixture, SensoryFunction, cell_coverage};
use ladybug_geometry::ConvexPolygon;
use ladybug_quadrature::{Rule, coverage_moments};
use std::hint::black_box;

fn moments(c: &mut Criterion) {
    ladybug_benches::simd_level_from_env();
    let rules = [
        ("grid7x7", Rule::PaperGrid),
        ("triangle4", Rule::Triangle { degree: 4 }),
        ("triangle8_default", Rule::default()),
        ("triangle12", Rule::Triangle { degree: 12 }),
        ("triangle20", Rule::Triangle { degree: 20 }),
        (
            "adaptive1e-6",
            Rule::Adaptive {
                tolerance: 1e-6,
                max_evaluations: 10_000_000,
            },
        ),
        (
            "adaptive1e-10",
            Rule::Adaptive {
                tolerance: 1e-10,
                max_evaluations: 10_000_000,
            },
        ),
    ];
    for (n, iterations) in [(1000, 30), (10, 60)] {
        let (p, v) = lloyd_partition(n, 2008, iterations);
        let mut group = c.benchmark_group(format!("coverage_moments_per_cell_{n}_robots"));
        group.sample_size(20);
        group.throughput(Throughput::Elements(n as u64));
        for (name, rule) in &rules {
            group.bench_with_input(BenchmarkId::new(*name, n), rule, |b, rule| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for (i, &pi) in p.iter().enumerate() {
                        acc += coverage_moments(v.cell(i), pi, black_box(rule), paper_density)
                            .expect("valid")
                            .mass;
                    }
                    acc
                });
            });
        }
        group.finish();
        let phi = GaussianMixture::paper();
        let mut group = c.benchmark_group(format!("cell_coverage_per_cell_{n}_robots"));
        group.sample_size(20);
        group.throughput(Throughput::Elements(n as u64));
        for (name, rule) in &rules {
            group.bench_with_input(BenchmarkId::new(*name, n), rule, |b, rule| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for (i, &pi) in p.iter().enumerate() {
                        acc += cell_coverage(v.cell(i), pi, &phi, black_box(rule))
                            .expect("valid")
                            .mass;
                    }
                    acc
                });
            });
        }
        group.finish();
    }
}

/// The adaptive update of every robot of a real 1000-robot partition, one robot at a
/// time, from a mid-run learner state (â above a_min, Λ and λ non-zero).
fn learner_update(c: &mut Criterion) {
    ladybug_benches::simd_level_from_env();
    let n = 1000;
    let (p, v) = lloyd_partition(n, 2008, 30);
    let region = ConvexPolygon::unit_square();
    let basis = BasisNetwork::paper();
    let m = basis.len();
    let gains = AdaptationGains::paper(m);
    let mut a = vec![0.1; m];
    a[1] = 100.0;
    a[9] = 100.0;
    let truth = basis.with_parameters(a.clone(), 0.1).expect("valid");
    let a_hat: Vec<f64> = a.iter().map(|x| 0.5 * x + 1.0).collect();
    let big: Vec<f64> = (0..packed_len(m)).map(|k| 1e-3 * (k % 7) as f64).collect();
    let small = vec![0.01; m];
    let mut group = c.benchmark_group("learner_update_per_robot_1000_robots");
    group.sample_size(20);
    group.throughput(Throughput::Elements(n as u64));
    for (name, rule) in [
        ("grid7x7", Rule::PaperGrid),
        ("triangle8_default", Rule::default()),
        ("triangle20", Rule::Triangle { degree: 20 }),
    ] {
        let ctx = AdaptiveContext {
            region: &region,
            basis: &basis,
            gains: &gains,
            k: 1.0,
            rule: &rule,
            dt: Some(0.001),
        };
        let mut ws = RobotWorkspace::default();
        let mut out = vec![0.0; block_len(m)];
        group.bench_function(BenchmarkId::new(name, n), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for (i, &pi) in p.iter().enumerate() {
                    let input = AdaptiveRobotInput {
                        time: 1.0,
                        position: pi,
                        exploration_gain: if i % 2 == 0 { 10.0 } else { -10.0 },
                        cell: v.cell(i),
                        learner: LearnerView {
                            a_hat: &a_hat,
                            big_lambda: &big,
                            small_lambda: &small,
                        },
                        measurement: truth.value(pi),
                        neighbours: &[],
                    };
                    acc += robot_rates(&ctx, &input, &mut ws, &mut out)
                        .expect("valid")
                        .mass_hat;
                }
                acc
            });
        });
    }
    group.finish();
}

criterion_group!(benches, moments, learner_update);
criterion_main!(benches);
