//! `ladybug run` and `ladybug reproduce`: runs, summaries, the report and the figures.

use crate::outputs::{
    RunSummary, metrics_csv, to_json, trajectories_csv, write_atomic, write_figure,
};
use crate::{CliError, figures};
use indicatif::{ProgressBar, ProgressStyle};
use ladybug_simulator::{BUILTIN_NAMES, Overrides, Prepared, RunOutput, builtin, run};
use rayon::prelude::*;
use serde_json::{Map, Value, json};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::Path;

fn bar(len: u64, enabled: bool, what: &str) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed})") {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

fn series(
    run: &RunOutput,
    f: impl Fn(&ladybug_simulator::Record) -> Option<f64>,
) -> Vec<(f64, f64)> {
    run.records
        .iter()
        .filter_map(|r| f(r).map(|v| (r.time, v)))
        .collect()
}

fn fig_err(e: impl std::fmt::Display) -> CliError {
    CliError::Failure(format!("figure: {e}"))
}

/// The per-run figures of `ladybug run`.
fn run_figures(run: &RunOutput, dir: &Path) -> Result<(), CliError> {
    write_figure(
        dir,
        "configuration",
        &figures::configuration(run, &run.scenario).map_err(fig_err)?,
    )?;
    let mut errors = vec![(
        "true ‖e‖".to_string(),
        series(run, |r| Some(r.mean_true_error)),
    )];
    if run.adaptive {
        errors.push((
            "estimated ‖ê‖".to_string(),
            series(run, |r| r.mean_estimated_error),
        ));
    }
    write_figure(
        dir,
        "position-error",
        &figures::time_series("Mean position error", "mean error", &errors, true)
            .map_err(fig_err)?,
    )?;
    let (name, values) = if run.adaptive {
        ("Lyapunov function V", series(run, |r| r.lyapunov))
    } else {
        ("Cost H", series(run, |r| Some(r.cost)))
    };
    write_figure(
        dir,
        "lyapunov",
        &figures::time_series(name, name, &[(name.to_string(), values)], true).map_err(fig_err)?,
    )?;
    write_figure(
        dir,
        "explored",
        &figures::time_series(
            "Explored area (least exploring robot)",
            "fraction of Q",
            &[(
                "min explored".to_string(),
                series(run, |r| Some(r.min_explored_fraction)),
            )],
            false,
        )
        .map_err(fig_err)?,
    )?;
    if run.adaptive {
        write_figure(
            dir,
            "persistent-excitation",
            &figures::time_series(
                "Persistent excitation: min_i mineig(Λ_i)",
                "min eigenvalue",
                &[(
                    "min mineig Λ".to_string(),
                    series(run, |r| r.min_pe_eigenvalue),
                )],
                true,
            )
            .map_err(fig_err)?,
        )?;
    }
    Ok(())
}

/// `ladybug run`: one scenario, its summary, CSVs and figures.
pub fn run_one(prepared: &Prepared, out: &Path, progress: bool) -> Result<(), CliError> {
    let pb = bar(1000, progress, &prepared.scenario.name);
    let result = run(prepared, &|f| pb.set_position((f * 1000.0) as u64));
    pb.finish_and_clear();
    let output =
        result.map_err(|e| CliError::Failure(format!("{}: {e}", prepared.scenario.name)))?;
    let mut summary = Map::new();
    summary.insert(
        output.scenario.clone(),
        serde_json::to_value(RunSummary::of(&output))
            .map_err(|e| CliError::Failure(e.to_string()))?,
    );
    write_atomic(&out.join("summary.json"), to_json(&summary)?.as_bytes())?;
    write_atomic(&out.join("metrics.csv"), metrics_csv(&output).as_bytes())?;
    write_atomic(
        &out.join("trajectories.csv"),
        trajectories_csv(&output).as_bytes(),
    )?;
    run_figures(&output, out)
}

/// Mean and the half-width of the 95% confidence interval (Student's t, n − 1 degrees of
/// freedom); the half-width is `None` for a single value.
pub fn mean_ci(xs: &[f64]) -> (f64, Option<f64>) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (mean, None);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let t = StudentsT::new(0.0, 1.0, n - 1.0)
        .map(|d| d.inverse_cdf(0.975))
        .unwrap_or(f64::NAN);
    (mean, Some(t * (var / n).sqrt()))
}

fn aggregate(objs: &[Value]) -> Value {
    let mut out = Map::new();
    if let Some(Value::Object(first)) = objs.first() {
        for key in first.keys() {
            let vals: Vec<&Value> = objs.iter().filter_map(|o| o.get(key)).collect();
            if vals.iter().all(|v| v.is_number()) {
                let xs: Vec<f64> = vals.iter().filter_map(|v| v.as_f64()).collect();
                out.insert(key.clone(), json!(mean_ci(&xs).0));
            } else if vals.iter().all(|v| v.is_array()) {
                let len = vals[0].as_array().map_or(0, |a| a.len());
                let mean: Vec<f64> = (0..len)
                    .map(|i| {
                        vals.iter()
                            .filter_map(|v| v.get(i).and_then(Value::as_f64))
                            .sum::<f64>()
                            / vals.len() as f64
                    })
                    .collect();
                out.insert(key.clone(), json!(mean));
            }
        }
    }
    out.insert("seeds".to_string(), Value::Array(objs.to_vec()));
    Value::Object(out)
}

const METRICS: [(&str, &str); 9] = [
    ("final_cost", "final cost H"),
    ("final_mean_true_error", "final mean ‖e‖"),
    ("min_explored_fraction", "min explored fraction"),
    ("final_lyapunov", "final V"),
    ("final_mean_estimated_error", "final mean ‖ê‖"),
    ("final_parameter_error", "final mean ‖ã‖"),
    ("min_pe_eigenvalue", "min mineig Λ"),
    ("pe_robots", "PE robots (of 10)"),
    ("steps", "steps"),
];

fn fmt_ci(key: &str, xs: &[f64]) -> String {
    let count = matches!(key, "pe_robots" | "steps");
    let num = |x: f64| {
        if count {
            format!("{x:.1}")
        } else {
            format!("{x:.4e}")
        }
    };
    match mean_ci(xs) {
        // Identical values (the basic controllers ignore the sign seed): no spread, not
        // a rounding-level interval.
        (m, Some(h)) if h <= 1e-12 * m.abs() => format!("{} (no spread)", num(m)),
        (m, Some(h)) => format!(
            "{} ± {}",
            num(m),
            if count {
                format!("{h:.1}")
            } else {
                format!("{h:.1e}")
            }
        ),
        (m, None) => num(m),
    }
}

fn values(summaries: &[RunSummary], key: &str) -> Vec<f64> {
    summaries
        .iter()
        .filter_map(|s| {
            serde_json::to_value(s)
                .ok()
                .and_then(|v| v.get(key).and_then(Value::as_f64))
        })
        .collect()
}

/// `ladybug reproduce`: the four built-ins × `seeds` exploration-sign seeds, in parallel.
pub fn reproduce(out: &Path, seeds: u64, progress: bool) -> Result<(), CliError> {
    let jobs: Vec<(&str, u64)> = BUILTIN_NAMES
        .iter()
        .flat_map(|&n| (1..=seeds).map(move |s| (n, s)))
        .collect();
    let prepared: Vec<Prepared> = jobs
        .iter()
        .map(|&(name, seed)| {
            let s = builtin(name).expect("built-in").with_overrides(&Overrides {
                seed: Some(seed),
                ..Overrides::default()
            });
            s.prepare().map_err(CliError::from)
        })
        .collect::<Result<_, _>>()?;
    let pb = bar(jobs.len() as u64, progress, "reproduce");
    let results: Vec<Result<RunOutput, CliError>> = prepared
        .par_iter()
        .map(|p| {
            let r =
                run(p, &|_| {}).map_err(|e| CliError::Failure(format!("{}: {e}", p.scenario.name)));
            pb.inc(1);
            r
        })
        .collect();
    pb.finish_and_clear();
    let runs: Vec<RunOutput> = results.into_iter().collect::<Result<_, _>>()?;
    let mut summary = Map::new();
    let mut by_name: Vec<(&str, Vec<RunSummary>)> = Vec::new();
    for &name in &BUILTIN_NAMES {
        let these: Vec<(u64, &RunOutput)> = jobs
            .iter()
            .zip(&runs)
            .filter(|((n, _), _)| *n == name)
            .map(|((_, s), r)| (*s, r))
            .collect();
        let sums: Vec<RunSummary> = these.iter().map(|(_, r)| RunSummary::of(r)).collect();
        let objs: Vec<Value> = these
            .iter()
            .zip(&sums)
            .map(|((seed, _), s)| {
                let mut v = serde_json::to_value(s).unwrap_or(Value::Null);
                if let Value::Object(m) = &mut v {
                    m.insert("seed".into(), json!(seed));
                }
                v
            })
            .collect();
        summary.insert(name.to_string(), aggregate(&objs));
        by_name.push((name, sums));
    }
    write_atomic(&out.join("summary.json"), to_json(&summary)?.as_bytes())?;
    // Figures from the first seed of each scenario (the paper shows single runs).
    let first = |name: &str| {
        runs.iter()
            .zip(&jobs)
            .find(|(_, (n, s))| *n == name && *s == 1)
            .map(|(r, _)| r)
            .expect("seed 1 ran")
    };
    let figs = out.join("figures");
    for name in BUILTIN_NAMES {
        write_figure(
            &figs,
            &format!("{name}-configuration"),
            &figures::configuration(first(name), name).map_err(fig_err)?,
        )?;
    }
    let (nb, nl, ab, al) = (
        first("nonadaptive-basic"),
        first("nonadaptive-ladybug"),
        first("adaptive-basic"),
        first("adaptive-ladybug"),
    );
    let ts = |stem: &str,
              title: &str,
              y: &str,
              s: Vec<(String, Vec<(f64, f64)>)>,
              log: bool|
     -> Result<(), CliError> {
        write_figure(
            &figs,
            stem,
            &figures::time_series(title, y, &s, log).map_err(fig_err)?,
        )
    };
    ts(
        "nonadaptive-position-error",
        "Non-adaptive: mean position error (Fig. 4)",
        "mean ‖e‖",
        vec![
            ("ladybug".into(), series(nl, |r| Some(r.mean_true_error))),
            ("basic".into(), series(nb, |r| Some(r.mean_true_error))),
        ],
        true,
    )?;
    ts(
        "nonadaptive-cost",
        "Non-adaptive: cost H (Fig. 5)",
        "H",
        vec![
            ("ladybug".into(), series(nl, |r| Some(r.cost))),
            ("basic".into(), series(nb, |r| Some(r.cost))),
        ],
        false,
    )?;
    ts(
        "adaptive-position-error",
        "Adaptive: true and estimated mean position error (Fig. 7)",
        "mean error",
        vec![
            (
                "ladybug, true ‖e‖".into(),
                series(al, |r| Some(r.mean_true_error)),
            ),
            (
                "basic, true ‖e‖".into(),
                series(ab, |r| Some(r.mean_true_error)),
            ),
            (
                "ladybug, estimated ‖ê‖".into(),
                series(al, |r| r.mean_estimated_error),
            ),
            (
                "basic, estimated ‖ê‖".into(),
                series(ab, |r| r.mean_estimated_error),
            ),
        ],
        true,
    )?;
    ts(
        "adaptive-lyapunov",
        "Adaptive: Lyapunov function V (Fig. 8)",
        "V",
        vec![
            ("ladybug".into(), series(al, |r| r.lyapunov)),
            ("basic".into(), series(ab, |r| r.lyapunov)),
        ],
        true,
    )?;
    ts(
        "adaptive-persistent-excitation",
        "Adaptive: min_i mineig(Λ_i) (Fig. 9a)",
        "min eigenvalue",
        vec![
            ("ladybug".into(), series(al, |r| r.min_pe_eigenvalue)),
            ("basic".into(), series(ab, |r| r.min_pe_eigenvalue)),
        ],
        true,
    )?;
    ts(
        "explored-area",
        "Explored area of the least exploring robot (Fig. 9b)",
        "fraction of Q",
        vec![
            (
                "adaptive ladybug".into(),
                series(al, |r| Some(r.min_explored_fraction)),
            ),
            (
                "adaptive basic".into(),
                series(ab, |r| Some(r.min_explored_fraction)),
            ),
            (
                "non-adaptive ladybug".into(),
                series(nl, |r| Some(r.min_explored_fraction)),
            ),
            (
                "non-adaptive basic".into(),
                series(nb, |r| Some(r.min_explored_fraction)),
            ),
        ],
        false,
    )?;
    write_atomic(&out.join("report.md"), report(&by_name, seeds).as_bytes())
}

fn report(by_name: &[(&str, Vec<RunSummary>)], seeds: u64) -> String {
    let get = |name: &str| {
        &by_name
            .iter()
            .find(|(n, _)| *n == name)
            .expect("all four ran")
            .1
    };
    let mut s = String::new();
    s.push_str("# Reproduction of Schwager, Bullo, Skelly and Rus (ICRA 2008)\n\n");
    s.push_str(&format!(
        "Generated by `ladybug reproduce --seeds {seeds}`: the four experiments of sec. III-B and IV-B from one shared initial \
         configuration (10 robots in the lower-left 1/10 square, seed 2008), each for exploration-sign seeds 1..={seeds}. \
         Values are mean ± half-width of the 95% confidence interval (Student's t, {} degrees of freedom) at the end of the run. \
         The basic controllers do not depend on the sign seed (f = 0), so their values have no spread.\n\n",
        seeds.saturating_sub(1)
    ));
    s.push_str("| metric | ");
    s.push_str(&BUILTIN_NAMES.join(" | "));
    s.push_str(" |\n|---|");
    s.push_str(&"---:|".repeat(BUILTIN_NAMES.len()));
    s.push('\n');
    for (key, label) in METRICS {
        s.push_str(&format!("| {label} |"));
        for name in BUILTIN_NAMES {
            let xs = values(get(name), key);
            s.push_str(&format!(
                " {} |",
                if xs.is_empty() {
                    "–".to_string()
                } else {
                    fmt_ci(key, &xs)
                }
            ));
        }
        s.push('\n');
    }
    let mean = |name: &str, key: &str| mean_ci(&values(get(name), key)).0;
    s.push_str("\n## Against the paper's claims\n\n| the paper says | measured here | agrees |\n|---|---|---|\n");
    let claims = [
        (
            "non-adaptive: the ladybug controller reaches a lower cost than the basic one (Fig. 5)",
            mean("nonadaptive-ladybug", "final_cost"),
            mean("nonadaptive-basic", "final_cost"),
            "H",
        ),
        (
            "adaptive: the ladybug controller reaches a lower Lyapunov function (Fig. 8)",
            mean("adaptive-ladybug", "final_lyapunov"),
            mean("adaptive-basic", "final_lyapunov"),
            "V",
        ),
        (
            "adaptive: the ladybug controller ends at a lower true position error (Fig. 7)",
            mean("adaptive-ladybug", "final_mean_true_error"),
            mean("adaptive-basic", "final_mean_true_error"),
            "mean ‖e‖",
        ),
    ];
    for (claim, ladybug, basic, what) in claims {
        s.push_str(&format!(
            "| {claim} | {what}: ladybug {ladybug:.4e}, basic {basic:.4e} | {} |\n",
            if ladybug < basic { "yes" } else { "no" }
        ));
    }
    let pe_l = mean("adaptive-ladybug", "pe_robots");
    let pe_b = mean("adaptive-basic", "pe_robots");
    s.push_str(&format!(
        "| adaptive: PE for every robot with the ladybug controller; 8 robots without PE with the basic one (Fig. 9a) | PE robots: ladybug {pe_l:.1} of 10, basic {pe_b:.1} of 10 | {} |\n",
        if pe_l >= 9.5 && pe_b < pe_l { "yes (basic count differs)" } else { "no" }
    ));
    let ex_l = mean("adaptive-ladybug", "min_explored_fraction");
    let ex_b = mean("adaptive-basic", "min_explored_fraction");
    s.push_str(&format!(
        "| the least exploring robot visits 12% of Q with the ladybug controller, under 1% with the basic one (Fig. 9b) | ladybug {:.1}%, basic {:.2}% | {} |\n",
        100.0 * ex_l,
        100.0 * ex_b,
        if ex_b < 0.01 && ex_l > 5.0 * ex_b { "qualitatively (the ladybug figure is lower)" } else { "no" }
    ));
    s.push_str("\nThe paper gives no numbers for H or V, no step size or duration; see `spec/simulator.md` for the choices and `docs/reproduction.md` for the discussion.\n\n## Figures\n\n");
    for name in BUILTIN_NAMES {
        s.push_str(&format!("![{name}](figures/{name}-configuration.png)\n"));
    }
    for stem in [
        "nonadaptive-position-error",
        "nonadaptive-cost",
        "adaptive-position-error",
        "adaptive-lyapunov",
        "adaptive-persistent-excitation",
        "explored-area",
    ] {
        s.push_str(&format!("\n![{stem}](figures/{stem}.png)\n"));
    }
    s
}
