//! `ladybug reproduce`: the paper's four experiments for several exploration-sign seeds,
//! their summary (means over the seeds) and the figures.

use crate::error::{CliError, InternalError};
use crate::figures::{self, Formats, YAxis};
use crate::outputs::{RunSummary, to_json, write_atomic, write_figure};
use crate::progress::{Progress, bar};
use crate::report::{mean_ci, report};
use crate::run::{figure_error, series};
use ladybug_simulator::{BUILTIN_NAMES, Overrides, Prepared, RunOutput, builtin, run};
use rayon::prelude::*;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};

/// The arguments of `ladybug reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReproduceArgs {
    /// Output directory.
    #[arg(long, default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Number of exploration-sign seeds (1, 2, ..., N).
    #[arg(long, default_value_t = 8)]
    pub seeds: u64,
    /// Which figures to write (`none`: the report lists no figures).
    #[arg(long, value_enum, default_value_t = Formats::All)]
    pub figures: Formats,
}

/// What `ladybug reproduce` did: per scenario, the per-seed summaries; where it wrote.
#[derive(Debug, Clone)]
pub struct ReproduceReport {
    /// `(scenario, one summary per seed)`, in [`BUILTIN_NAMES`] order.
    pub by_name: Vec<(&'static str, Vec<RunSummary>)>,
    /// The output directory.
    pub out: PathBuf,
    /// The figure files written.
    pub figures: usize,
}

impl ReproduceReport {
    /// The lines `ladybug reproduce` prints when it is done: the headline numbers of each
    /// scenario (means over the seeds) and where the outputs went.
    pub fn headline(&self) -> String {
        let mean = |xs: Vec<f64>| mean_ci(&xs).0;
        let mut text = String::new();
        for (name, sums) in &self.by_name {
            let of = |f: fn(&RunSummary) -> Option<f64>| mean(sums.iter().filter_map(f).collect());
            text.push_str(&format!(
                "{name:20} H = {:.4e}  least explored {:.1}% of Q",
                of(|s| Some(s.final_cost)),
                100.0 * of(|s| Some(s.min_explored_fraction)),
            ));
            if sums.iter().all(|s| s.final_lyapunov.is_some()) {
                text.push_str(&format!(
                    "  V = {:.4e}  PE robots {:.1} of {}",
                    of(|s| s.final_lyapunov),
                    of(|s| s.pe_robots),
                    sums.first().map_or(0, |s| s.robots),
                ));
            }
            text.push('\n');
        }
        let seeds = self.by_name.first().map_or(0, |(_, s)| s.len());
        text.push_str(&format!(
            "means over {seeds} seeds; wrote {}: summary.json, report.md{}\n",
            self.out.display(),
            match self.figures {
                0 => String::new(),
                k => format!(", {k} figure files in figures/"),
            }
        ));
        text
    }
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

/// `ladybug reproduce`: the four built-ins × `seeds` exploration-sign seeds, in parallel;
/// writes `summary.json`, `report.md` and `figures/` into `out`.
///
/// # Errors
/// [`CliError::Invalid`] for `seeds == 0`; a failed run ([`CliError::run_failed`]), a
/// file that cannot be written (exit status 1).
pub fn reproduce(
    out: &Path,
    seeds: u64,
    formats: Formats,
    progress: Progress,
) -> Result<ReproduceReport, CliError> {
    if seeds == 0 {
        return Err(CliError::Invalid {
            name: "--seeds".into(),
            value: "0".into(),
            requirement: "at least 1",
        });
    }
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
            s.prepare().map_err(|source| CliError::Scenario {
                origin: name.to_string(),
                source,
            })
        })
        .collect::<Result<_, _>>()?;
    let pb = bar(jobs.len() as u64, progress, "reproduce");
    let results: Vec<Result<RunOutput, CliError>> = prepared
        .par_iter()
        .map(|p| {
            let r = run(p, &|_| {}).map_err(|e| {
                CliError::run_failed(&p.scenario.name, p.scenario.integrator.step_bound(), e)
            });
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
                let mut v = serde_json::to_value(s).map_err(InternalError::Serialize)?;
                if let Value::Object(m) = &mut v {
                    m.insert("seed".into(), json!(seed));
                }
                Ok(v)
            })
            .collect::<Result<_, CliError>>()?;
        summary.insert(name.to_string(), aggregate(&objs));
        by_name.push((name, sums));
    }
    write_atomic(&out.join("summary.json"), to_json(&summary)?.as_bytes())?;
    let figures = if formats.any() {
        // Figures from the first seed of each scenario (the paper shows single runs).
        let first: Vec<&RunOutput> = BUILTIN_NAMES
            .iter()
            .map(|name| {
                runs.iter()
                    .zip(&jobs)
                    .find(|(_, (n, s))| n == name && *s == 1)
                    .map(|(r, _)| r)
                    .ok_or_else(|| InternalError::Panic(format!("{name}: seed 1 did not run")))
            })
            .collect::<Result<_, _>>()?;
        let first: [&RunOutput; 4] = first
            .try_into()
            .map_err(|_| InternalError::Panic("not four built-ins".into()))?;
        reproduce_figures(first, &out.join("figures"), formats)?
    } else {
        0
    };
    write_atomic(
        &out.join("report.md"),
        report(&by_name, seeds, formats).as_bytes(),
    )?;
    Ok(ReproduceReport {
        by_name,
        out: out.to_path_buf(),
        figures,
    })
}

/// The figures of `ladybug reproduce`, from the first seed's run of each built-in
/// (`first` in [`BUILTIN_NAMES`] order); returns how many files were written.
fn reproduce_figures(
    first: [&RunOutput; 4],
    figs: &Path,
    formats: Formats,
) -> Result<usize, CliError> {
    let mut written = 0;
    for (name, run) in BUILTIN_NAMES.iter().zip(first) {
        let stem = format!("{name}-configuration");
        write_figure(
            figs,
            &stem,
            &figures::configuration(run, name, formats).map_err(figure_error(&stem))?,
            formats,
        )?;
        written += formats.extensions().len();
    }
    // BUILTIN_NAMES order.
    let [nb, nl, ab, al] = first;
    let ts = |stem: &str,
              title: &str,
              y: &str,
              s: Vec<(String, Vec<(f64, f64)>)>,
              y_axis: YAxis|
     -> Result<usize, CliError> {
        write_figure(
            figs,
            stem,
            &figures::time_series(title, y, &s, y_axis, formats).map_err(figure_error(stem))?,
            formats,
        )?;
        Ok(formats.extensions().len())
    };
    written += ts(
        "nonadaptive-position-error",
        "Non-adaptive: mean position error (Fig. 4)",
        "mean ‖e‖",
        vec![
            ("ladybug".into(), series(nl, |r| Some(r.mean_true_error))),
            ("basic".into(), series(nb, |r| Some(r.mean_true_error))),
        ],
        YAxis::Log,
    )?;
    written += ts(
        "nonadaptive-cost",
        "Non-adaptive: cost H (Fig. 5)",
        "H",
        vec![
            ("ladybug".into(), series(nl, |r| Some(r.cost))),
            ("basic".into(), series(nb, |r| Some(r.cost))),
        ],
        YAxis::Linear,
    )?;
    written += ts(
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
        YAxis::Log,
    )?;
    written += ts(
        "adaptive-lyapunov",
        "Adaptive: Lyapunov function V (Fig. 8)",
        "V",
        vec![
            ("ladybug".into(), series(al, |r| r.lyapunov)),
            ("basic".into(), series(ab, |r| r.lyapunov)),
        ],
        YAxis::Log,
    )?;
    written += ts(
        "adaptive-persistent-excitation",
        "Adaptive: min_i mineig(Λ_i) (Fig. 9a)",
        "min eigenvalue",
        vec![
            ("ladybug".into(), series(al, |r| r.min_pe_eigenvalue)),
            ("basic".into(), series(ab, |r| r.min_pe_eigenvalue)),
        ],
        YAxis::Log,
    )?;
    written += ts(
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
        YAxis::Linear,
    )?;
    Ok(written)
}
