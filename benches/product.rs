//! The product: a whole `ladybug run` as the program executes it — validate the built-in
//! scenario with `--robots n --dt 0.01`, run it (metrics every 10 steps, explored area,
//! trajectories streamed to their CSV), write the summary, the CSVs and (or not) the
//! figures into a temporary folder — next to the library step alone on the same prepared
//! scenario (same robots, density, rule and dt), for n = 10, 10³, 10⁴, known density
//! (`nonadaptive-ladybug`) and learned (`adaptive-ladybug`).
//!
//! ```sh
//! cargo bench -p ladybug-benches --bench product
//! cargo run --release -p ladybug-benches --example product_report   # the table of docs/performance.md
//! ```
//!
//! Per group `product_<known|learned>_<n>`: `run_<S>` (no figures), `run_<S>_figures`
//! (every figure) and `step` (one library step); below 10⁴ robots also `run_<2S>`, whose
//! difference from `run_<S>` over S is the product's cost per step, as `(time of 110 steps
//! − time of 10 steps) / 100` measures it from the command line (start-up and outputs
//! cancelling). At 10⁴ robots that pair would take minutes per sample here: the
//! `product_overhead` example measures the per-step difference there, in one process.

use criterion::{Criterion, criterion_group, criterion_main};
use ladybug_benches::{library_stepper, prepared};
use ladybug_cli::figures::Formats;
use ladybug_cli::progress::Progress;
use ladybug_cli::run::run_one;
use ladybug_simulator::Prepared;

/// Robots.
const SIZES: [usize; 3] = [10, 1_000, 10_000];
/// The built-in scenarios: known and learned density, ladybug law.
const KINDS: [(&str, &str); 2] = [
    ("known", "nonadaptive-ladybug"),
    ("learned", "adaptive-ladybug"),
];

/// Steps of the shorter run: a multiple of the built-ins' `record-every = 10`, so both
/// runs record in the same proportion as a long one.
fn steps(n: usize) -> usize {
    if n <= 10 { 100 } else { 10 }
}

/// One library step of the prepared scenario, in a loop criterion times.
fn library_step(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    p: &Prepared,
) {
    let mut step = library_stepper(p);
    c.bench_function("step", |b| b.iter(&mut step));
}

fn product(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (kind, name) in KINDS {
        for n in SIZES {
            let mut group = c.benchmark_group(format!("product_{kind}_{n}"));
            group.sample_size(10);
            let s = steps(n);
            let mut cases = vec![
                (s, Formats::None, format!("run_{s}")),
                (s, Formats::All, format!("run_{s}_figures")),
            ];
            if n < 10_000 {
                cases.push((2 * s, Formats::None, format!("run_{}", 2 * s)));
            }
            for (steps, formats, id) in cases {
                let p = prepared(name, n, steps);
                let out = dir.path().join(&id);
                group.bench_function(id, |b| {
                    b.iter(|| run_one(&p, &out, formats, Progress::Hidden).expect("the run"))
                });
            }
            library_step(&mut group, &prepared(name, n, s));
            group.finish();
        }
    }
}

criterion_group!(benches, product);
criterion_main!(benches);
