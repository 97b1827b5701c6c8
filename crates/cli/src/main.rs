//! `ladybug`: reproduce the experiments of Schwager, Bullo, Skelly and Rus (ICRA 2008),
//! run scenario files, and inspect Voronoi cells.
//!
//! Exit status: 0 on success, 2 for bad usage or input (one line naming what is wrong),
//! 1 for anything else. Output files are written whole or not at all.

mod cells;
mod figures;
mod outputs;
mod reproduce;
mod swarm;

use clap::{Parser, Subcommand, ValueEnum};
use ladybug_simulator::{
    BUILTIN_NAMES, IntegratorKind, Overrides, Scenario, ScenarioError, builtin,
};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use thiserror::Error;

#[derive(Parser)]
#[command(
    name = "ladybug",
    version,
    about = "Distributed adaptive coverage control with ladybug exploration (Schwager et al., ICRA 2008)"
)]
struct Cli {
    /// No progress bar.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the paper's four experiments for several exploration-sign seeds and write the
    /// summary, the report and the figures.
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
        /// Number of exploration-sign seeds (1, 2, ..., N).
        #[arg(long, default_value_t = 8)]
        seeds: u64,
    },
    /// Run one scenario (a TOML file or a built-in name).
    Run {
        /// A scenario file or a built-in name (see `ladybug scenarios`).
        scenario: String,
        /// Output directory (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exploration-sign seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Draw this many robots uniformly in Q (from the scenario's robot seed).
        #[arg(long)]
        robots: Option<usize>,
        /// Time step.
        #[arg(long)]
        dt: Option<f64>,
        /// Simulated time.
        #[arg(long)]
        duration: Option<f64>,
        /// Integrator.
        #[arg(long, value_enum)]
        integrator: Option<IntegratorArg>,
    },
    /// List the built-in scenarios, or print one as TOML.
    Scenarios {
        #[command(subcommand)]
        action: Option<ScenariosAction>,
    },
    /// Voronoi cells, masses, centroids and costs of a configuration: JSON in (file or `-`), JSON out.
    Cells {
        /// Input JSON file, or `-` for standard input.
        input: String,
        /// Relative accuracy of the cell integrals.
        #[arg(long, default_value_t = 1e-11)]
        tolerance: f64,
    },
    /// One robot process of a distributed swarm: its own share of the scenario, every other
    /// robot's state over Zenoh (needs the `swarm` feature).
    Robot(swarm::RobotArgs),
    /// Spawn N robot processes on 127.0.0.1, observe them (with deaths and freezes), and
    /// write the outputs of `run` plus swarm.json (needs the `swarm` feature).
    Swarm(swarm::SwarmArgs),
}

#[derive(Subcommand)]
enum ScenariosAction {
    /// Print a built-in scenario as TOML, ready to copy and edit.
    Show {
        /// Its name.
        name: String,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Euler,
    Rk4,
    SemiImplicitEuler,
}

/// Everything that ends the program with a message.
#[derive(Debug, Error)]
pub enum CliError {
    /// Bad input: exit status 2.
    #[error("{0}")]
    Input(String),
    /// Anything else: exit status 1.
    #[error("{0}")]
    Failure(String),
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        CliError::Input(e.to_string())
    }
}

fn load_scenario(arg: &str) -> Result<Scenario, CliError> {
    if let Some(s) = builtin(arg) {
        return Ok(s);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(CliError::Input(format!(
            "{arg}: neither a scenario file nor a built-in scenario (built-ins: {})",
            BUILTIN_NAMES.join(", ")
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| CliError::Input(format!("{arg}: {e}")))?;
    Scenario::from_toml(&text).map_err(|e| CliError::Input(format!("{arg}: {e}")))
}

fn progress_enabled(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

fn dispatch(cli: Cli) -> Result<(), CliError> {
    let progress = progress_enabled(cli.quiet);
    match cli.command {
        Command::Reproduce { out, seeds } => {
            if seeds == 0 {
                return Err(CliError::Input(
                    "--seeds 0: at least one seed is needed".into(),
                ));
            }
            reproduce::reproduce(&out, seeds, progress)
        }
        Command::Run {
            scenario,
            out,
            seed,
            robots,
            dt,
            duration,
            integrator,
        } => {
            if robots == Some(0) {
                return Err(CliError::Input(
                    "--robots 0: at least one robot is needed".into(),
                ));
            }
            let o = Overrides {
                seed,
                robots,
                dt,
                duration,
                integrator: integrator.map(|i| match i {
                    IntegratorArg::Euler => IntegratorKind::Euler,
                    IntegratorArg::Rk4 => IntegratorKind::Rk4,
                    IntegratorArg::SemiImplicitEuler => IntegratorKind::SemiImplicitEuler,
                }),
            };
            let s = load_scenario(&scenario)?.with_overrides(&o);
            let prepared = s.prepare()?;
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(&s.name));
            reproduce::run_one(&prepared, &out, progress)
        }
        Command::Scenarios { action: None } => {
            for name in BUILTIN_NAMES {
                let s = builtin(name).expect("listed built-ins exist");
                println!("{name:22} {}", s.description);
            }
            Ok(())
        }
        Command::Scenarios {
            action: Some(ScenariosAction::Show { name }),
        } => {
            let s = builtin(&name)
                .ok_or_else(|| CliError::from(ScenarioError::UnknownBuiltin(name.clone())))?;
            print!("{}", s.to_toml());
            Ok(())
        }
        Command::Cells { input, tolerance } => cells::cells(&input, tolerance),
        Command::Robot(args) => swarm::robot(args),
        Command::Swarm(args) => swarm::swarm(args),
    }
}

fn main() -> ExitCode {
    // --help and --version print as usual; a usage error is one line and exit status 2.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.use_stderr() {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // clap's first paragraph, joined into one line (it names the argument on the
            // line after the message); the usage block and tips are left out.
            let text = e.render().to_string();
            let first: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.is_empty())
                .collect();
            eprintln!("{} (see `ladybug --help`)", first.join(" "));
            return ExitCode::from(2);
        }
    };
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli)));
    match result {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(CliError::Input(msg))) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Ok(Err(CliError::Failure(msg))) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
        Err(_) => {
            eprintln!(
                "error: internal error (a bug in ladybug; please report it with the command line)"
            );
            ExitCode::from(1)
        }
    }
}
