//! The control for the 2-thread question (docs/performance.md, "Issue 11's targets"): a
//! loop split as `CoverageNetwork::evaluate` splits its robots (`par_iter_mut`,
//! `with_min_len(64)`), each item pure arithmetic (a chain of multiply-adds on eight
//! numbers, no memory beyond its own slot), so that its 2-thread speed-up is rayon's
//! splitting and hand-overs alone:
//! `RAYON_NUM_THREADS=T cargo run --release -p ladybug-benches --example split_control -- ITEMS ITERS REPS`
//! (defaults 2000 200 300: about 0.4 µs per item here). Prints µs per item and a checksum.
use ladybug_benches::EVALUATE_ROBOTS_PER_TASK;
use rayon::prelude::*;
use std::time::Instant;

fn item(i: usize, iters: usize) -> f64 {
    let mut x = [i as f64 * 1e-3 + 1.0; 8];
    for _ in 0..iters {
        for v in &mut x {
            *v = *v * 1.000_000_1 + 1e-9;
        }
    }
    x.iter().sum()
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer"))
        .collect();
    let arg = |k: usize, d: usize| args.get(k).copied().unwrap_or(d);
    let (items, iters, reps) = (arg(0, 2000), arg(1, 200), arg(2, 300));
    let mut out = vec![0.0; items];
    let t = Instant::now();
    for _ in 0..reps {
        out.par_iter_mut()
            .enumerate()
            .with_min_len(EVALUATE_ROBOTS_PER_TASK)
            .for_each(|(i, o)| *o = item(i, iters));
    }
    let per = t.elapsed().as_secs_f64() / (reps * items) as f64 * 1e6;
    println!(
        "{} threads: {per:.3} us per item (checksum {})",
        rayon::current_num_threads(),
        out.iter().sum::<f64>()
    );
}
