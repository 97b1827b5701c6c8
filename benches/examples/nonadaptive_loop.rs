//! Non-adaptive steps in a loop, for profiling:
//! `cargo run --release -p ladybug-benches --example nonadaptive_loop -- N STEPS`
//! (`LADYBUG_SIMD=baseline|avx2|avx512` forces a SIMD level; unset: the best available).
use ladybug_benches::{print_state_hash, robots_and_steps, time_steps, uniform_unit_square};
use ladybug_control::NonAdaptiveSimulation;

fn main() {
    let (n, steps) = robots_and_steps(10_000, 20);
    // The paper's sec. III-B run (k = 1, f = 10, Q the unit square, φ of eq. 11, explicit
    // Euler, dt = 0.01: the builder's defaults), signs from seed 1, from seeded uniform starts.
    let mut sim = NonAdaptiveSimulation::builder(&uniform_unit_square(n, 3))
        .ladybug(10.0, 1)
        .build()
        .expect("valid");
    time_steps(n, steps, || sim.step().expect("step"));
    print_state_hash(sim.state());
}
