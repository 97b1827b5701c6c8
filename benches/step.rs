//! One full control step (partition, cell integrals, control law, and for the adaptive
//! law the learner update), per robot, for n = 10 .. 1e5 robots uniform in the unit
//! square, the paper's densities and the default quadrature rule.
//!
//! `cargo bench -p ladybug-benches --bench step` (`LADYBUG_SIMD=baseline|avx2|avx512`
//! forces a SIMD level; unset: the best this CPU has)

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ladybug_adaptation::{AdaptiveIntegrator, AdaptiveSimulation};
use ladybug_benches::{SIZES, uniform_unit_square};
use ladybug_control::{Integrator, NonAdaptiveSimulation, StepBound};

fn samples(n: usize) -> usize {
    if n >= 10_000 { 10 } else { 20 }
}

fn non_adaptive(c: &mut Criterion) {
    ladybug_benches::simd_level_from_env();
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        let mut group = c.benchmark_group(format!("nonadaptive_step_{}", integrator.name()));
        for &n in &SIZES {
            group.sample_size(samples(n));
            group.throughput(Throughput::Elements(n as u64));
            let start = uniform_unit_square(n, 0xbee5 + n as u64);
            let mut sim = NonAdaptiveSimulation::builder(&start)
                .ladybug(10.0, 1)
                .integrator(integrator)
                .build()
                .unwrap();
            group.bench_function(BenchmarkId::from_parameter(n), |b| {
                b.iter(|| sim.step().unwrap())
            });
        }
        group.finish();
    }
}

fn adaptive(c: &mut Criterion) {
    ladybug_benches::simd_level_from_env();
    for (name, method) in [
        ("semi_implicit_euler", AdaptiveIntegrator::SemiImplicitEuler),
        ("rk4", AdaptiveIntegrator::Explicit(Integrator::Rk4)),
    ] {
        let mut group = c.benchmark_group(format!("adaptive_step_{name}"));
        for &n in &SIZES {
            group.sample_size(samples(n));
            group.throughput(Throughput::Elements(n as u64));
            let start = uniform_unit_square(n, 0xbee5 + n as u64);
            // The explicit RK4 variant is timed with the stiffness check off: criterion runs
            // thousands of steps, over which Λ grows past the explicit bound.
            let bound = match method {
                AdaptiveIntegrator::Explicit(_) => StepBound::Unchecked,
                AdaptiveIntegrator::SemiImplicitEuler => StepBound::Checked,
            };
            let mut sim = AdaptiveSimulation::builder(&start)
                .ladybug(10.0, 1)
                .integrator(method)
                .dt(0.001)
                .step_bound(bound)
                .build()
                .unwrap();
            group.bench_function(BenchmarkId::from_parameter(n), |b| {
                b.iter(|| sim.step().unwrap())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, non_adaptive, adaptive);
criterion_main!(benches);
