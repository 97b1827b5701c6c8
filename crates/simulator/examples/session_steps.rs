//! The Rust side of the Python step-overhead measurement (docs/python.md): the median time
//! of one `Session::step` of a built-in scenario with n robots drawn in Q, the same steps
//! `examples/python/step_overhead.py` times through `ladybug_coverage.Simulation.step`.
//!
//! `cargo run --release -p ladybug-simulator --example session_steps -- [scenario] [n] [steps]`
//! (defaults: nonadaptive-ladybug 1000 200; 10 warm-up steps first).
use ladybug_simulator::{Overrides, Session, builtin};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("nonadaptive-ladybug", String::as_str);
    let n: usize = args.get(2).map_or(1000, |s| s.parse().expect("n"));
    let steps: usize = args.get(3).map_or(200, |s| s.parse().expect("steps"));
    let o = Overrides {
        robots: Some(n),
        ..Overrides::default()
    };
    let s = builtin(name)
        .expect("a built-in scenario")
        .with_overrides(&o);
    let mut sim = Session::start(&s.prepare().expect("valid")).expect("starts");
    for _ in 0..10 {
        sim.step().expect("steps");
    }
    let mut times: Vec<f64> = (0..steps)
        .map(|_| {
            let t = Instant::now();
            sim.step().expect("steps");
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "rust {name} n={n}: median step {:.1} us over {steps} steps (t = {:.3})",
        1e6 * times[steps / 2],
        sim.time()
    );
}
