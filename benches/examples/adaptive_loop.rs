//! Adaptive steps in a loop, for profiling:
//! `cargo run --release -p ladybug-benches --example adaptive_loop -- N STEPS`
//! (`LADYBUG_SIMD=baseline|avx2|avx512` forces a SIMD level; unset: the best available).
use ladybug_adaptation::AdaptiveSimulation;
use ladybug_benches::{print_state_hash, robots_and_steps, time_steps, uniform_unit_square};

fn main() {
    let (n, steps) = robots_and_steps(1000, 20);
    // The paper's sec. IV-B run (eq. 35's truth and basis, k = 1, f = 10, γ = 5, Γ = I,
    // a_min = 0.1, semi-implicit Euler: the builder's defaults), signs from seed 1, dt = 0.001.
    let mut sim = AdaptiveSimulation::builder(&uniform_unit_square(n, 3))
        .ladybug(10.0, 1)
        .dt(0.001)
        .build()
        .expect("valid");
    time_steps(n, steps, || sim.step().expect("step"));
    print_state_hash(sim.state());
}
