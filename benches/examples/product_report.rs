//! The product table of docs/performance.md, from criterion's results of the product
//! bench:
//!
//! ```sh
//! cargo bench -p ladybug-benches --bench product
//! cargo run --release -p ladybug-benches --example product_report
//! ```
//!
//! Per case: the whole runs of S steps without and with figures; the library step on the
//! same prepared scenario; the whole run over S library steps (start-up and outputs
//! included); and where the bench has the run of 2S steps, the product's cost per step
//! `(T(2S) − T(S)) / S` (start-up and outputs cancel, as `(time of 110 steps − time of 10
//! steps) / 100` from the command line) and its ratio to the library step (target
//! ≤ 1.25). Criterion medians. A missing result is reported and left out, never guessed.

use std::path::{Path, PathBuf};

const SIZES: [usize; 3] = [10, 1_000, 10_000];
const KINDS: [(&str, &str); 2] = [
    ("known", "known density (nonadaptive-ladybug)"),
    ("learned", "learned density (adaptive-ladybug)"),
];

/// The shorter run's steps, as in `benches/product.rs`.
fn steps(n: usize) -> usize {
    if n <= 10 { 100 } else { 10 }
}

/// Criterion's median time per iteration (ns) of `group/id` (the latest run).
fn median_ns(root: &Path, group: &str, id: &str) -> Option<f64> {
    let file = root.join(group).join(id).join("new").join("estimates.json");
    let text = std::fs::read_to_string(&file).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["median"]["point_estimate"]
        .as_f64()
        .filter(|x| x.is_finite() && *x > 0.0)
}

/// A duration in ns, in the unit that reads best.
fn show(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.2} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.1} µs", ns / 1e3)
    }
}

fn main() {
    let root = PathBuf::from(
        std::env::var("CRITERION_HOME")
            .unwrap_or_else(|_| format!("{}/../target/criterion", env!("CARGO_MANIFEST_DIR"))),
    );
    println!(
        "| density | n | S | whole run, no figures | with figures | library step | whole run / (S × step) | product per step | per step / library step |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (kind, label) in KINDS {
        for n in SIZES {
            let group = format!("product_{kind}_{n}");
            let s = steps(n);
            let get = |id: &str, required: bool| {
                let v = median_ns(&root, &group, id);
                if v.is_none() && required {
                    eprintln!("missing: {group}/{id}");
                }
                v
            };
            let (short, long, figures, step) = (
                get(&format!("run_{s}"), true),
                get(&format!("run_{}", 2 * s), n < 10_000),
                get(&format!("run_{s}_figures"), true),
                get("step", true),
            );
            let per_step = short.zip(long).map(|(a, b)| (b - a) / s as f64);
            let cell = |v: Option<f64>| v.map_or("–".to_string(), show);
            let ratio = |a: Option<f64>, b: Option<f64>| {
                a.zip(b)
                    .map_or("–".to_string(), |(p, q)| format!("{:.2}×", p / q))
            };
            println!(
                "| {label} | {n} | {s} | {} | {} | {} | {} | {} | {} |",
                cell(short),
                cell(figures),
                cell(step),
                ratio(short, step.map(|q| q * s as f64)),
                cell(per_step),
                ratio(per_step, step),
            );
        }
    }
}
