//! `ladybug run`: one scenario (a file or a built-in name, with command-line overrides),
//! its summary, CSVs and figures.

use crate::error::{CliError, InternalError};
use crate::figures;
use crate::outputs::{
    RunSummary, metrics_csv, to_json, trajectories_csv, write_atomic, write_figure,
};
use crate::progress::bar;
use ladybug_simulator::{
    IntegratorKind, Overrides, Prepared, Record, RunOutput, Scenario, builtin, run,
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

/// The per-run figures of `ladybug run`.
fn run_figures(run: &RunOutput, dir: &Path) -> Result<(), CliError> {
    let figure = |stem: &str, f: Result<figures::Figure, figures::FigureError>| {
        write_figure(dir, stem, &f.map_err(figure_error(stem))?)
    };
    figure("configuration", figures::configuration(run, &run.scenario))?;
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
        figures::time_series("Mean position error", "mean error", &errors, true),
    )?;
    let (name, values) = if run.adaptive {
        ("Lyapunov function V", series(run, |r| r.lyapunov))
    } else {
        ("Cost H", series(run, |r| Some(r.cost)))
    };
    figure(
        "lyapunov",
        figures::time_series(name, name, &[(name.to_string(), values)], true),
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
            false,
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
                true,
            ),
        )?;
    }
    Ok(())
}

/// `ladybug run`: run one prepared scenario, write its summary, CSVs and figures into
/// `out`, and return the summary.
///
/// # Errors
/// A failed run ([`CliError::run_failed`]), a file that cannot be written (exit status 1).
pub fn run_one(prepared: &Prepared, out: &Path, progress: bool) -> Result<RunSummary, CliError> {
    let pb = bar(1000, progress, &prepared.scenario.name);
    let result = run(prepared, &|f| pb.set_position((f * 1000.0) as u64));
    pb.finish_and_clear();
    let output = result.map_err(|e| {
        CliError::run_failed(
            &prepared.scenario.name,
            prepared.scenario.integrator.allow_unstable,
            e,
        )
    })?;
    let summary = RunSummary::of(&output);
    let mut keyed = Map::new();
    keyed.insert(
        output.scenario.clone(),
        serde_json::to_value(&summary).map_err(InternalError::Serialize)?,
    );
    write_atomic(&out.join("summary.json"), to_json(&keyed)?.as_bytes())?;
    write_atomic(&out.join("metrics.csv"), metrics_csv(&output).as_bytes())?;
    write_atomic(
        &out.join("trajectories.csv"),
        trajectories_csv(&output).as_bytes(),
    )?;
    run_figures(&output, out)?;
    Ok(summary)
}
