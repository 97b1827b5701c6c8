//! What a whole `ladybug run` adds to the library step, measured in one process so that
//! both sides see the same machine load:
//!
//! ```sh
//! cargo run --release -p ladybug-benches --example product_overhead -- KIND N S [ROUNDS]
//! ```
//!
//! KIND is `known` (`nonadaptive-ladybug`) or `learned` (`adaptive-ladybug`), with
//! `--robots N --dt 0.01`. Each round times, alternately: the whole run as `ladybug run`
//! executes it (no figures) for S and for 2S steps, and S library steps of the same
//! prepared scenario (same robots, density, rule, dt) after one warm-up step. It prints
//! the medians over the rounds of the product's cost per step `(T(2S) − T(S)) / S` and of
//! the library's, and their ratio.
//!
//! With `MODE` as a fifth argument it does one thing once, for instruction counts under
//! `valgrind --tool=callgrind`: `run`, the whole run of S steps; `steps`, the library
//! simulation's setup and S steps. Counted at S and at 2S, the difference over S is the
//! cost per step of each, setup cancelling.

use ladybug_benches::{library_stepper, prepared};
use ladybug_cli::figures::Formats;
use ladybug_cli::progress::Progress;
use ladybug_cli::run::run_one;
use ladybug_simulator::Prepared;
use std::time::Instant;

/// Build the library simulation of `p` and take `steps` steps; returns the time of the
/// steps after the first (the first warms the buffers up).
fn library_steps(p: &Prepared, steps: usize) -> f64 {
    let mut step = library_stepper(p);
    step();
    let t = Instant::now();
    for _ in 1..steps {
        step();
    }
    t.elapsed().as_secs_f64() / (steps - 1).max(1) as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = match args.first().map(String::as_str) {
        Some("learned") => "adaptive-ladybug",
        _ => "nonadaptive-ladybug",
    };
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let s: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(10);
    let rounds: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(5);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (short, long) = (prepared(name, n, s), prepared(name, n, 2 * s));
    let whole = |p: &Prepared| {
        let t = Instant::now();
        run_one(p, dir.path(), Formats::None, Progress::Hidden).expect("the run");
        t.elapsed().as_secs_f64()
    };
    match args.get(4).map(String::as_str) {
        Some("run") => {
            whole(&short);
            return;
        }
        Some("steps") => {
            library_steps(&short, s);
            return;
        }
        _ => {}
    }
    let (mut product, mut library) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let a = whole(&short);
        let b = whole(&long);
        product.push((b - a) / s as f64);
        library.push(library_steps(&short, s + 1));
    }
    let (p, l) = (median(product), median(library));
    println!(
        "{name} n = {n}, S = {s}, {rounds} rounds: product {:.3} ms per step, library step {:.3} ms, ratio {:.2}",
        p * 1e3,
        l * 1e3,
        p / l
    );
}
