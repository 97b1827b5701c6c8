//! One full control step (partition, cell integrals, control law, and for the adaptive
//! law the learner update), per robot, for n = 10 .. 1e5 robots uniform in the unit
//! square, the paper's densities and the default quadrature rule.
//!
//! `cargo bench -p ladybug-benches --bench step` (`LADYBUG_SIMD=baseline|avx2|avx512`
//! forces a SIMD level; unset: the best this CPU has)

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator, AdaptiveSimulation};
use ladybug_benches::{SIZES, uniform_unit_square};
use ladybug_control::{
    BasisNetwork, GaussianMixture, Integrator, LadybugLaw, NonAdaptiveSimulation,
};
use ladybug_geometry::ConvexPolygon;
use ladybug_quadrature::Rule;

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
            let law = LadybugLaw::ladybug(1.0, 10.0, n, 1).unwrap();
            let mut sim = NonAdaptiveSimulation::new(
                ConvexPolygon::unit_square(),
                &start,
                GaussianMixture::paper(),
                Rule::default(),
                law,
                integrator,
                0.01,
                false,
            )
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
    let basis = BasisNetwork::paper();
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    for (name, method) in [
        ("semi_implicit_euler", AdaptiveIntegrator::SemiImplicitEuler),
        ("rk4", AdaptiveIntegrator::Explicit(Integrator::Rk4)),
    ] {
        let mut group = c.benchmark_group(format!("adaptive_step_{name}"));
        for &n in &SIZES {
            group.sample_size(samples(n));
            group.throughput(Throughput::Elements(n as u64));
            let start = uniform_unit_square(n, 0xbee5 + n as u64);
            let law = LadybugLaw::ladybug(1.0, 10.0, n, 1).unwrap();
            let truth = basis.with_parameters(a.clone(), 0.1).unwrap();
            // The explicit RK4 variant is timed with the stiffness check off: criterion runs
            // thousands of steps, over which Λ grows past the explicit bound.
            let allow = matches!(method, AdaptiveIntegrator::Explicit(_));
            let mut sim = AdaptiveSimulation::new(
                ConvexPolygon::unit_square(),
                &start,
                truth,
                a.clone(),
                basis.clone(),
                AdaptationGains::paper(10),
                law,
                Rule::default(),
                method,
                0.001,
                allow,
            )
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
