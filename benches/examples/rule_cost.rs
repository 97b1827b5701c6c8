//! Steps of either controller with a chosen quadrature rule, for measuring what a rule
//! costs in the loop (e.g. under `valgrind --tool=callgrind`, `RAYON_NUM_THREADS=1`):
//! `cargo run --release -p ladybug-benches --example rule_cost -- N STEPS RULE [adaptive]`
//! with `RULE` one of `d8` (the default rule), `d20` (the former built-in default),
//! `auto` (`Rule::Auto` at `DEFAULT_TOLERANCE`). Uniform robots (seed 3), the paper's
//! density (eq. 11) or basis (eq. 35, paper's a), Euler (known) or semi-implicit Euler
//! (learned) steps of 0.01 and 0.001.

use ladybug_adaptation::AdaptiveSimulation;
use ladybug_benches::uniform_unit_square;
use ladybug_control::NonAdaptiveSimulation;
use ladybug_quadrature::{DEFAULT_TOLERANCE, Rule};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let steps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let rule = match args.get(2).map_or("auto", String::as_str) {
        "d8" => Rule::default(),
        "d20" => Rule::Triangle { degree: 20 },
        "auto" => Rule::auto(DEFAULT_TOLERANCE).expect("valid"),
        other => panic!("unknown rule {other:?} (d8, d20, auto)"),
    };
    let start = uniform_unit_square(n, 3);
    let t = std::time::Instant::now();
    if args.get(3).is_some_and(|a| a == "adaptive") {
        let mut sim = AdaptiveSimulation::builder(&start)
            .ladybug(10.0, 1)
            .rule(rule)
            .dt(0.001)
            .build()
            .expect("valid");
        for _ in 0..steps {
            sim.step().expect("step");
        }
    } else {
        let mut sim = NonAdaptiveSimulation::builder(&start)
            .ladybug(10.0, 1)
            .rule(rule)
            .build()
            .expect("valid");
        for _ in 0..steps {
            sim.step().expect("step");
        }
    }
    println!(
        "n = {n}: {:.2} us per robot-step",
        t.elapsed().as_secs_f64() / (steps * n) as f64 * 1e6
    );
}
