//! `ladybug run`: one scenario (a file or a built-in name, with command-line overrides),
//! its summary, CSVs and figures.

use crate::error::{CliError, InternalError};
use crate::figures::{self, Formats, MAX_DRAWN, YAxis};
use crate::outputs::{
    RunSummary, TrajectoryWriter, metrics_csv, to_json, write_atomic, write_figure,
};
use crate::progress::{Progress, bar};
use ladybug_simulator::{
    IntegratorKind, Overrides, Prepared, Record, RunOptions, RunOutput, Scenario, Track, builtin,
    run_with,
};
use serde_json::Map;
use std::path::{Path, PathBuf};

/// The integrator named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IntegratorArg {
    /// Explicit Euler.
    Euler,
    /// Classical RK4.
    Rk4,
    /// Semi-implicit Euler (adaptive runs).
    SemiImplicitEuler,
}

impl From<IntegratorArg> for IntegratorKind {
    fn from(i: IntegratorArg) -> Self {
        match i {
            IntegratorArg::Euler => IntegratorKind::Euler,
            IntegratorArg::Rk4 => IntegratorKind::Rk4,
            IntegratorArg::SemiImplicitEuler => IntegratorKind::SemiImplicitEuler,
        }
    }
}

/// The arguments of `ladybug run`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RunArgs {
    /// A scenario file or a built-in name (see `ladybug scenarios`).
    pub scenario: String,
    /// Output directory (default: out/<scenario name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Exploration-sign seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Draw this many robots uniformly in Q (from the scenario's robot seed).
    #[arg(long)]
    pub robots: Option<usize>,
    /// Time step.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Simulated time.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Integrator.
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
    /// Which figures to write (`none` for sweeps).
    #[arg(long, value_enum, default_value_t = Formats::All)]
    pub figures: Formats,
}

impl RunArgs {
    /// The overrides these arguments make to the scenario.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            seed: self.seed,
            robots: self.robots,
            dt: self.dt,
            duration: self.duration,
            integrator: self.integrator.map(IntegratorKind::from),
        }
    }
}

/// The scenario named by `arg`: a built-in name, else a TOML file.
///
/// # Errors
/// [`CliError::UnknownScenario`], [`CliError::ReadInput`], [`CliError::Scenario`].
pub fn load_scenario(arg: &str) -> Result<Scenario, CliError> {
    if let Some(s) = builtin(arg) {
        return Ok(s);
    }
    let path = Path::new(arg);
    if !path.exists() {
        return Err(CliError::UnknownScenario {
            arg: arg.to_string(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| CliError::ReadInput {
        path: arg.to_string(),
        source,
    })?;
    Scenario::from_toml(&text).map_err(|source| CliError::Scenario {
        origin: arg.to_string(),
        source,
    })
}

/// The validated scenario of `ladybug run` and its output directory: everything the
/// program checks before it computes or writes anything.
///
/// # Errors
/// Bad input (exit status 2), naming the argument or field: as [`load_scenario`], then
/// [`CliError::Invalid`] for `--robots 0` and [`CliError::Scenario`] for the overridden
/// scenario's validation.
pub fn prepare(args: &RunArgs) -> Result<(Prepared, PathBuf), CliError> {
    if args.robots == Some(0) {
        return Err(CliError::Invalid {
            name: "--robots".into(),
            value: "0".into(),
            requirement: "at least 1",
        });
    }
    let scenario = load_scenario(&args.scenario)?.with_overrides(&args.overrides());
    let prepared = scenario.prepare().map_err(|source| CliError::Scenario {
        origin: args.scenario.clone(),
        source,
    })?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    Ok((prepared, out))
}

/// One metric over the recorded steps, as `(t, value)` points.
pub(crate) fn series(run: &RunOutput, f: impl Fn(&Record) -> Option<f64>) -> Vec<(f64, f64)> {
    run.records
        .iter()
        .filter_map(|r| f(r).map(|v| (r.time, v)))
        .collect()
}

/// The error of a figure that could not be drawn (in memory: a bug).
pub(crate) fn figure_error(name: &str) -> impl Fn(figures::FigureError) -> CliError + '_ {
    move |source| {
        InternalError::Figure {
            name: name.to_string(),
            source,
        }
        .into()
    }
}

/// The per-run figures of `ladybug run`; returns how many files were written.
fn run_figures(run: &RunOutput, dir: &Path, formats: Formats) -> Result<usize, CliError> {
    let mut written = 0;
    let mut figure = |stem: &str, f: Result<figures::Figure, figures::FigureError>| {
        written += formats.extensions().len();
        write_figure(dir, stem, &f.map_err(figure_error(stem))?, formats)
    };
    figure(
        "configuration",
        figures::configuration(run, &run.scenario, formats),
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
    figure(
        "position-error",
        figures::time_series(
            "Mean position error",
            "mean error",
            &errors,
            YAxis::Log,
            formats,
        ),
    )?;
    let (name, values) = if run.adaptive {
        ("Lyapunov function V", series(run, |r| r.lyapunov))
    } else {
        ("Cost H", series(run, |r| Some(r.cost)))
    };
    figure(
        "lyapunov",
        figures::time_series(
            name,
            name,
            &[(name.to_string(), values)],
            YAxis::Log,
            formats,
        ),
    )?;
    figure(
        "explored",
        figures::time_series(
            "Explored area (least exploring robot)",
            "fraction of Q",
            &[(
                "min explored".to_string(),
                series(run, |r| Some(r.min_explored_fraction)),
            )],
            YAxis::Linear,
            formats,
        ),
    )?;
    if run.adaptive {
        figure(
            "persistent-excitation",
            figures::time_series(
                "Persistent excitation: min_i mineig(Λ_i)",
                "min eigenvalue",
                &[(
                    "min mineig Λ".to_string(),
                    series(run, |r| r.min_pe_eigenvalue),
                )],
                YAxis::Log,
                formats,
            ),
        )?;
    }
    Ok(written)
}

/// What `ladybug run` did: the final metrics and where it wrote them.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The scenario's name.
    pub scenario: String,
    /// Whether the robots learned φ.
    pub adaptive: bool,
    /// The final metrics (as in `summary.json`).
    pub summary: RunSummary,
    /// The output directory.
    pub out: PathBuf,
    /// The figure files written.
    pub figures: usize,
}

impl RunReport {
    /// The lines `ladybug run` prints when it is done: where the outputs went and the
    /// headline numbers (final H, V and PE robots for a learned density, explored area).
    pub fn headline(&self) -> String {
        let s = &self.summary;
        let mut text = format!(
            "{}: {} robots, {} steps of dt = {} (t = {})\n  final H = {:.4e}, mean ‖e‖ = {:.3e}, least explored area {:.2}% of Q\n",
            self.scenario,
            s.robots,
            s.steps,
            s.dt,
            s.duration,
            s.final_cost,
            s.final_mean_true_error,
            100.0 * s.min_explored_fraction,
        );
        if let (Some(v), Some(pe)) = (s.final_lyapunov, s.pe_robots) {
            text.push_str(&format!(
                "  final V = {v:.4e}, PE robots {pe} of {}, mean ‖ê‖ = {:.3e}\n",
                s.robots,
                s.final_mean_estimated_error.unwrap_or(f64::NAN)
            ));
        }
        let figures = match self.figures {
            0 => String::new(),
            k => format!(", {k} figure files"),
        };
        text.push_str(&format!(
            "wrote {}: summary.json, metrics.csv, trajectories.csv{figures}\n",
            self.out.display()
        ));
        text
    }
}

/// The directories `create_dir_all(dir)` would create, innermost first.
fn missing_dirs(dir: &Path) -> Vec<PathBuf> {
    dir.ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
        .map(Path::to_path_buf)
        .collect()
}

/// `ladybug run`: run one prepared scenario, write its summary, CSVs and `formats` figures
/// into `out`, and return what it did. A run that fails leaves nothing behind (no file, no
/// directory it created).
///
/// # Errors
/// A failed run ([`CliError::run_failed`]), a file that cannot be written (exit status 1).
pub fn run_one(
    prepared: &Prepared,
    out: &Path,
    formats: Formats,
    progress: Progress,
) -> Result<RunReport, CliError> {
    let created = missing_dirs(out);
    let mut trajectories = TrajectoryWriter::create(&out.join("trajectories.csv"))?;
    let pb = bar(1000, progress, &prepared.scenario.name);
    let result = run_with(
        prepared,
        RunOptions {
            track: Track::AtMost(MAX_DRAWN),
            progress: &|f| pb.set_position((f * 1000.0) as u64),
            on_record: Some(&mut |r, p| trajectories.record(r, p)),
        },
    );
    pb.finish_and_clear();
    let output = match result {
        Ok(output) => output,
        Err(e) => {
            drop(trajectories);
            for d in &created {
                // Only what this run created, and only if still empty.
                let _ = std::fs::remove_dir(d);
            }
            return Err(CliError::run_failed(
                &prepared.scenario.name,
                prepared.scenario.integrator.step_bound(),
                e,
            ));
        }
    };
    let summary = RunSummary::of(&output);
    let mut keyed = Map::new();
    keyed.insert(
        output.scenario.clone(),
        serde_json::to_value(&summary).map_err(InternalError::Serialize)?,
    );
    write_atomic(&out.join("summary.json"), to_json(&keyed)?.as_bytes())?;
    write_atomic(&out.join("metrics.csv"), metrics_csv(&output).as_bytes())?;
    trajectories.finish()?;
    let figures = if formats.any() {
        run_figures(&output, out, formats)?
    } else {
        0
    };
    Ok(RunReport {
        scenario: output.scenario.clone(),
        adaptive: output.adaptive,
        summary,
        out: out.to_path_buf(),
        figures,
    })
}
