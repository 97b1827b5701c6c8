//! Non-adaptive steps in a loop, for profiling:
//! `cargo run --release -p ladybug-benches --example nonadaptive_loop -- N STEPS`
//! (`LADYBUG_SIMD=baseline|avx2|avx512` forces a SIMD level; unset: the best available).
use ladybug_benches::{robots_and_steps, simd_level_from_env, uniform_unit_square};
use ladybug_control::NonAdaptiveSimulation;

fn main() {
    let (n, steps) = robots_and_steps(10_000, 20);
    // The paper's sec. III-B run (k = 1, f = 10, Q the unit square, φ of eq. 11, explicit
    // Euler, dt = 0.01: the builder's defaults), signs from seed 1, from seeded uniform starts.
    let mut sim = NonAdaptiveSimulation::builder(&uniform_unit_square(n, 3))
        .ladybug(10.0, 1)
        .build()
        .expect("valid");
    let level = simd_level_from_env();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().expect("step");
    }
    println!(
        "n = {n}: {:.2} us per robot-step (simd {level})",
        t.elapsed().as_secs_f64() / (steps * n) as f64 * 1e6
    );
    // A hash of the final state's bits: equal across builds (e.g. with and without
    // `-C target-cpu=native`) and thread counts exactly when the results are identical.
    let hash = sim.state().iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
    });
    println!("state hash {hash:016x}");
}
