//! No allocation per step in steady state, measured with a counting global allocator.
//! (This test binary has its own allocator and no test harness, so nothing else of the
//! process runs while it counts; it runs single-threaded in the allocation window by
//! installing a 1-thread pool, and after a warm-up so every buffer and thread-local
//! scratch has reached its size.)

use ladybug_adaptation::AdaptiveSimulation;
use ladybug_control::{Integrator, NonAdaptiveSimulation};
use ladybug_geometry::Point;
use ladybug_quadrature::Rule;
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;

// The counting allocator (stats_alloc: the system allocator with counters), so that this
// crate needs no unsafe code of its own.
#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn starts(n: usize) -> Vec<Point> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.618_033_988_749_894_9;
            Point::new(
                0.02 + 0.96 * t.fract(),
                0.02 + 0.96 * ((i as f64 + 0.5) / n as f64),
            )
        })
        .collect()
}

fn allocations_during(f: impl FnOnce()) -> usize {
    let region = Region::new(GLOBAL);
    f();
    let stats = region.change();
    stats.allocations + stats.reallocations
}

/// Run as a plain program (`harness = false`): a failed check panics, and the binary
/// exits non-zero, which `cargo test` reports.
fn main() {
    steps_allocate_nothing_in_steady_state();
    println!("test steps_allocate_nothing_in_steady_state ... ok");
}

fn steps_allocate_nothing_in_steady_state() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        // 200 robots: the partition's cell pass in two blocks; 700: in six, more than
        // the pass splits from on several threads (each block's workspace reused).
        for n in [200, 700] {
            steady_state_at(n);
        }
    });
}

fn steady_state_at(n: usize) {
    {
        // The accuracy-driven rule too: choosing a rule per cell allocates nothing.
        let auto = Rule::auto(ladybug_quadrature::DEFAULT_TOLERANCE).unwrap();
        for (integrator, rule) in [
            (Integrator::Euler, Rule::default()),
            (Integrator::Rk4, Rule::default()),
            (Integrator::Euler, auto),
        ] {
            let mut sim = NonAdaptiveSimulation::builder(&starts(n))
                .ladybug(10.0, 3)
                .rule(rule)
                .integrator(integrator)
                .dt(0.005)
                .build()
                .unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            let count = allocations_during(|| {
                for _ in 0..10 {
                    sim.step().unwrap();
                }
            });
            assert_eq!(
                count, 0,
                "{n} robots, {integrator:?}, {rule:?}: {count} allocations in 10 non-adaptive steps"
            );
        }
        for rule in [Rule::default(), auto] {
            // The paper's truth and basis (eq. 35) and gains: the builder's defaults.
            let mut sim = AdaptiveSimulation::builder(&starts(n))
                .ladybug(10.0, 3)
                .rule(rule)
                .dt(0.005)
                .build()
                .unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            let count = allocations_during(|| {
                for _ in 0..10 {
                    sim.step().unwrap();
                }
            });
            assert_eq!(
                count, 0,
                "{n} robots, {rule:?}: {count} allocations in 10 adaptive steps"
            );
        }
    }
}
