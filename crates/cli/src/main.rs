//! `ladybug`: reproduce the experiments of Schwager, Bullo, Skelly and Rus (ICRA 2008),
//! run scenario files, and inspect Voronoi cells.
//!
//! Exit status (`docs/guide.md`): 0 on success, 1 when the environment fails (a file that
//! cannot be written), 2 for bad usage or input (one line naming what is wrong), 70 for an
//! internal error (a bug). Output files are written whole or not at all.
//!
//! A new subcommand is a variant of [`Command`] (its arguments a `clap::Args` struct in its
//! own module) and an arm of [`dispatch`].

mod swarm;

use clap::{Parser, Subcommand};
use ladybug_cli::progress::Progress;
use ladybug_cli::{cells, reproduce, run};
use ladybug_simulator::{BUILTIN_NAMES, ScenarioError, builtin};
use std::io::Write;
use std::process::ExitCode;

// The modules of the binary use `crate::CliError` like those of the library.
pub use ladybug_cli::{CliError, InternalError};

#[derive(Parser)]
#[command(
    name = "ladybug",
    version,
    about = "Distributed adaptive coverage control with ladybug exploration (Schwager et al., ICRA 2008)"
)]
struct Cli {
    /// No progress bar, and no summary at the end.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the paper's four experiments for several exploration-sign seeds and write the
    /// summary, the report and the figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Run one scenario (a TOML file or a built-in name).
    Run(run::RunArgs),
    /// List the built-in scenarios, or print one as TOML.
    Scenarios {
        #[command(subcommand)]
        action: Option<ScenariosAction>,
    },
    /// Voronoi cells, masses, centroids and costs of a configuration: JSON in (file or `-`), JSON out.
    Cells {
        /// Input JSON file, or `-` for standard input.
        input: String,
        /// Accuracy of the cell integrals: centroid error relative to the cell's size, and
        /// mass error relative (the accuracy-driven rule; below a cell's round-off floor,
        /// the floor, flagged `at_floor`).
        #[arg(long, default_value_t = ladybug_quadrature::DEFAULT_TOLERANCE)]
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

/// Write `text` to standard output (a closed pipe is an error of the environment, not a
/// panic as with `print!`).
fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(CliError::Stdout)
}

fn dispatch(cli: Cli) -> Result<(), CliError> {
    let progress = if cli.quiet {
        Progress::Hidden
    } else {
        Progress::on_terminal()
    };
    // What was done and where it went, unless --quiet.
    let done = |text: String, started: std::time::Instant| {
        if cli.quiet {
            return Ok(());
        }
        print(&format!(
            "{text}done in {:.1} s\n",
            started.elapsed().as_secs_f64()
        ))
    };
    let started = std::time::Instant::now();
    match cli.command {
        Command::Reproduce(args) => {
            let report = reproduce::reproduce(&args.out, args.seeds, args.figures, progress)?;
            done(report.headline(), started)
        }
        Command::Run(args) => {
            let (prepared, out) = run::prepare(&args)?;
            let report = run::run_one(&prepared, &out, args.figures, progress)?;
            done(report.headline(), started)
        }
        Command::Scenarios { action: None } => {
            let mut list = String::new();
            for name in BUILTIN_NAMES {
                if let Some(s) = builtin(name) {
                    list.push_str(&format!("{name:22} {}\n", s.description));
                }
            }
            print(&list)
        }
        Command::Scenarios {
            action: Some(ScenariosAction::Show { name }),
        } => match builtin(&name) {
            Some(s) => print(&s.to_toml()),
            None => Err(CliError::Scenario {
                origin: "scenarios show".into(),
                source: ScenarioError::UnknownBuiltin(name),
            }),
        },
        Command::Cells { input, tolerance } => {
            let text = cells::read_input(&input)?;
            print(&(cells::cells_json(&input, &text, tolerance)? + "\n"))
        }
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
                    ExitCode::from(ladybug_cli::EXIT_INPUT)
                } else {
                    ExitCode::SUCCESS
                };
            }
            let e = CliError::Usage(e);
            eprintln!("error: {e}");
            return ExitCode::from(e.exit_code());
        }
    };
    match ladybug_cli::error::guarded(|| dispatch(cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
