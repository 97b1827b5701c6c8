//! Same seed, same configuration: bit-identical results whatever the thread count.
//! The per-robot work runs on rayon; each robot writes only its own slots, so 1 and 2
//! threads must give the same bits. Networks are large enough (600 robots) to be split
//! into many parallel tasks.

use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator, AdaptiveSimulation};
use ladybug_control::{
    BasisNetwork, GaussianMixture, Integrator, LadybugLaw, NonAdaptiveSimulation,
};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::Rule;
use ladybug_testkit::strategies::point_in;

fn starts(n: usize) -> Vec<Point> {
    let q = ConvexPolygon::unit_square();
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| point_in(&q, next(), next(), next()))
        .collect()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn non_adaptive_steps_do_not_depend_on_threads() {
    let run = |threads: usize, integrator: Integrator| -> Vec<u64> {
        pool(threads).install(|| {
            let n = 600;
            let law = LadybugLaw::ladybug(1.0, 10.0, n, 5).unwrap();
            let mut sim = NonAdaptiveSimulation::new(
                ConvexPolygon::unit_square(),
                &starts(n),
                GaussianMixture::paper(),
                Rule::default(),
                law,
                integrator,
                0.005,
                false,
            )
            .unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            sim.state().iter().map(|v| v.to_bits()).collect()
        })
    };
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        let one = run(1, integrator);
        assert_eq!(
            one,
            run(2, integrator),
            "{integrator:?}: 1 and 2 threads differ"
        );
        assert_eq!(
            one,
            run(3, integrator),
            "{integrator:?}: 1 and 3 threads differ"
        );
    }
}

#[test]
fn adaptive_steps_do_not_depend_on_threads() {
    let basis = BasisNetwork::paper();
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    let run = |threads: usize, consensus: f64| -> Vec<u64> {
        pool(threads).install(|| {
            let n = 600;
            let law = LadybugLaw::ladybug(1.0, 10.0, n, 5).unwrap();
            let gains = AdaptationGains::new(
                5.0,
                vec![1.0; 10],
                0.1,
                ladybug_adaptation::DataWeight::SpeedSquared,
                consensus,
            )
            .unwrap();
            let truth = basis.with_parameters(a.clone(), 0.1).unwrap();
            let mut sim = AdaptiveSimulation::new(
                ConvexPolygon::unit_square(),
                &starts(n),
                truth,
                a.clone(),
                basis.clone(),
                gains,
                law,
                Rule::default(),
                AdaptiveIntegrator::SemiImplicitEuler,
                0.005,
                false,
            )
            .unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            sim.state().iter().map(|v| v.to_bits()).collect()
        })
    };
    for consensus in [0.0, 1.0] {
        assert_eq!(
            run(1, consensus),
            run(2, consensus),
            "consensus {consensus}: 1 and 2 threads differ"
        );
    }
}
