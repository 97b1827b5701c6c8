//! The scaling table and plot of docs/performance.md, from criterion's saved results of
//! the step bench with one and with two threads:
//!
//! ```sh
//! RAYON_NUM_THREADS=1 cargo bench -p ladybug-benches --bench step -- --save-baseline threads1
//! RAYON_NUM_THREADS=2 cargo bench -p ladybug-benches --bench step -- --save-baseline threads2
//! cargo run --release -p ladybug-benches --example scaling_report
//! ```
//!
//! Prints the markdown table (µs per robot-step, criterion medians) and writes
//! `docs/figures/scaling.svg` (written to a temporary file, then renamed). A missing
//! result is reported and left out, never guessed.

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::{Path, PathBuf};

const SIZES: [usize; 6] = [10, 20, 100, 1_000, 10_000, 100_000];
const GROUPS: [(&str, &str); 4] = [
    ("nonadaptive_step_euler", "non-adaptive, Euler"),
    ("nonadaptive_step_rk4", "non-adaptive, RK4"),
    (
        "adaptive_step_semi_implicit_euler",
        "adaptive m = 10, semi-implicit Euler",
    ),
    ("adaptive_step_rk4", "adaptive m = 10, RK4"),
];
const FONT: &[u8] = include_bytes!("../../crates/cli/assets/DejaVuSans.ttf");

/// Criterion's median time per iteration (ns) for `group/n` in `baseline`.
fn median_ns(root: &Path, group: &str, n: usize, baseline: &str) -> Option<f64> {
    let file = root
        .join(group)
        .join(n.to_string())
        .join(baseline)
        .join("estimates.json");
    let text = std::fs::read_to_string(&file).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["median"]["point_estimate"]
        .as_f64()
        .filter(|x| x.is_finite() && *x > 0.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(
        std::env::var("CRITERION_HOME")
            .unwrap_or_else(|_| format!("{}/../target/criterion", env!("CARGO_MANIFEST_DIR"))),
    );
    // Per group and baseline: (n, µs per robot-step).
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    println!(
        "| n | {} |",
        GROUPS
            .map(|g| format!("{} (1 thread / 2 threads)", g.1))
            .join(" | ")
    );
    println!("|---:|{}", "---:|".repeat(GROUPS.len()));
    let mut table = vec![vec![String::new(); GROUPS.len()]; SIZES.len()];
    for (g, (group, label)) in GROUPS.iter().enumerate() {
        for baseline in ["threads1", "threads2"] {
            let mut pts = Vec::new();
            for (r, &n) in SIZES.iter().enumerate() {
                match median_ns(&root, group, n, baseline) {
                    Some(ns) => {
                        let us = ns / n as f64 / 1e3;
                        pts.push((n as f64, us));
                        let cell = &mut table[r][g];
                        if !cell.is_empty() {
                            cell.push_str(" / ");
                        }
                        cell.push_str(&format!("{us:.2} µs"));
                    }
                    None => eprintln!("no result for {group}/{n} ({baseline})"),
                }
            }
            if !pts.is_empty() {
                let threads = if baseline == "threads1" { 1 } else { 2 };
                series.push((
                    format!(
                        "{label}, {threads} thread{}",
                        if threads > 1 { "s" } else { "" }
                    ),
                    pts,
                ));
            }
        }
    }
    for (r, &n) in SIZES.iter().enumerate() {
        println!("| {n} | {} |", table[r].join(" | "));
    }
    if series.is_empty() {
        return Err(
            "no criterion results found: run the step bench first (see the doc comment)".into(),
        );
    }
    register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| "font")?;
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/figures/scaling.svg");
    let tmp = out.with_extension("svg.tmp");
    {
        let root = SVGBackend::new(&tmp, (820, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        let values = || series.iter().flat_map(|s| s.1.iter().map(|p| p.1));
        let ymax = values().fold(0.0, f64::max) * 2.0;
        let ymin = values().fold(f64::INFINITY, f64::min) * 0.15;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Time per robot-step against n (criterion medians)",
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((5f64..2e5f64).log_scale(), (ymin..ymax).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("robots n")
            .y_desc("µs per robot-step")
            .max_light_lines(1)
            .y_labels(12)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.1}"))
            .label_style(("sans-serif", 13))
            .draw()?;
        // One colour per step kind; solid for 1 thread, dashed for 2 threads.
        let colours = [BLUE, GREEN, RED, RGBColor(200, 120, 0)];
        for (k, (name, pts)) in series.iter().enumerate() {
            let c = colours[(k / 2) % colours.len()];
            if name.ends_with("2 threads") {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts.iter().copied(),
                        6,
                        4,
                        c.stroke_width(2),
                    ))?
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 7, y)], c.stroke_width(2))
                    });
            } else {
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
            }
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()?;
        root.present()?;
    }
    std::fs::rename(&tmp, &out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
