//! Everything that ends the program with a message, and the exit status each kind gives.
//!
//! | status | meaning | variants |
//! |---:|---|---|
//! | 0 | success | |
//! | 1 | the environment failed: a file or directory that cannot be written, standard output closed, a swarm's transport or robot process, a build without the swarm commands | [`CliError::CreateDir`], [`CliError::Write`], [`CliError::Stdout`], [`CliError::SwarmNotBuilt`], [`CliError::Runtime`], [`CliError::Orphaned`], [`CliError::CurrentExe`] |
//! | 2 | bad input: the message names the argument, file or field and the value | [`CliError::Usage`] … [`CliError::RunInput`] |
//! | 70 | an internal error (a bug in ladybug; sysexits' `EX_SOFTWARE`): no valid input reaches it | [`CliError::Internal`] |

use crate::figures::FigureError;
use ladybug_control::StepBound;
use ladybug_geometry::GeometryError;
use ladybug_quadrature::QuadratureError;
use ladybug_simulator::{BUILTIN_NAMES, ScenarioError, SimError};
use std::path::PathBuf;
use thiserror::Error;

/// Exit status of a failure of the environment (a file that cannot be written, …).
pub const EXIT_ENVIRONMENT: u8 = 1;
/// Exit status of bad input (usage, a file, a field, a value).
pub const EXIT_INPUT: u8 = 2;
/// Exit status of an internal error, a bug (sysexits' `EX_SOFTWARE`).
pub const EXIT_INTERNAL: u8 = 70;

/// Everything that ends the program with a message. [`CliError::exit_code`] gives its status.
#[derive(Debug, Error)]
pub enum CliError {
    /// The command line does not parse: clap's message, joined into one line.
    #[error("{} (see `ladybug --help`)", one_line(.0))]
    Usage(#[source] clap::Error),
    /// The scenario argument is neither a file nor a built-in name.
    #[error("{arg}: neither a scenario file nor a built-in scenario (built-ins: {})", BUILTIN_NAMES.join(", "))]
    UnknownScenario {
        /// The argument as given.
        arg: String,
    },
    /// An input file (or standard input) cannot be read, or is not UTF-8.
    #[error("{path}: {source}")]
    ReadInput {
        /// The path as given (`-` for standard input).
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A scenario that does not parse or validate.
    #[error("{origin}: {source}")]
    Scenario {
        /// Where it came from: a file path or a built-in name.
        origin: String,
        /// The field and value at fault.
        source: ScenarioError,
    },
    /// The `cells` input is not the expected JSON.
    #[error("{input}: {source}")]
    CellsJson {
        /// The input as given.
        input: String,
        /// The parser's message (line, column, field).
        source: serde_json::Error,
    },
    /// A `cells` input field that is not valid geometry.
    #[error("{field}: {source}")]
    CellsGeometry {
        /// `region` or `positions`.
        field: &'static str,
        /// Why.
        source: GeometryError,
    },
    /// A command-line option or input field with an invalid value.
    #[error("{name} {value}: must be {requirement}")]
    Invalid {
        /// The option (`--seeds`) or field (`positions[3]`).
        name: String,
        /// The value given.
        value: String,
        /// What it must be.
        requirement: &'static str,
    },
    /// A run that stopped because of what its scenario asked for (an explicit adaptive
    /// step that became stiff, or a step allowed above the stability bound).
    #[error("{scenario}: {source}: {hint}")]
    RunInput {
        /// The scenario's name.
        scenario: String,
        /// Where and why the run stopped.
        source: SimError,
        /// Which field to change.
        hint: &'static str,
    },
    /// A directory cannot be created.
    #[error("cannot create {}: {source}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file cannot be written (or renamed into place).
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Standard output cannot be written (closed pipe, full disk).
    #[error("cannot write to standard output: {0}")]
    Stdout(#[source] std::io::Error),
    /// The swarm commands were asked for in a build without them.
    #[error(
        "this ladybug was built without the swarm transport (Zenoh); build it with `cargo build --release --features swarm` (or run `cargo run --release --features swarm -- swarm ...`)"
    )]
    SwarmNotBuilt,
    /// A scenario or option the distributed runtime cannot run as given.
    #[error("{0}")]
    RuntimeInput(#[source] ladybug_runtime::RuntimeError),
    /// The distributed runtime failed: the transport, a robot process, a timeout.
    #[error("{0}")]
    Runtime(#[source] ladybug_runtime::RuntimeError),
    /// A robot started by `ladybug swarm` whose swarm is already gone.
    #[error("robot {robot}: the swarm (process {parent}) is gone")]
    Orphaned {
        /// The robot.
        robot: usize,
        /// The swarm's process id.
        parent: u32,
    },
    /// The program cannot find its own executable (to start the robots).
    #[error("cannot find the ladybug program: {0}")]
    CurrentExe(#[source] std::io::Error),
    /// A bug in ladybug.
    #[error(
        "internal error: {0} (this is a bug in ladybug; please report it with the command line)"
    )]
    Internal(#[from] InternalError),
}

/// What a bug looks like from the outside: no valid input may reach one of these.
#[derive(Debug, Error)]
pub enum InternalError {
    /// A run of a valid scenario failed (within the stability bounds).
    #[error("{scenario}: {source}")]
    Run {
        /// The scenario's name.
        scenario: String,
        /// Where and why.
        source: SimError,
    },
    /// A `cells` integral of a valid configuration failed.
    #[error("cell {robot}: {source}")]
    Cells {
        /// The robot.
        robot: usize,
        /// Why.
        source: QuadratureError,
    },
    /// A figure could not be rendered (they are drawn in memory: nothing outside can fail).
    #[error("figure {name}: {source}")]
    Figure {
        /// The figure's file stem.
        name: String,
        /// Why.
        source: FigureError,
    },
    /// A value could not be serialised as JSON.
    #[error("cannot serialise: {0}")]
    Serialize(#[source] serde_json::Error),
    /// A panic, caught at the top: its message and location.
    #[error("{0}")]
    Panic(String),
}

impl CliError {
    /// The exit status: [`EXIT_INPUT`], [`EXIT_ENVIRONMENT`] or [`EXIT_INTERNAL`].
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_)
            | CliError::UnknownScenario { .. }
            | CliError::ReadInput { .. }
            | CliError::Scenario { .. }
            | CliError::CellsJson { .. }
            | CliError::CellsGeometry { .. }
            | CliError::Invalid { .. }
            | CliError::RunInput { .. }
            | CliError::RuntimeInput(_) => EXIT_INPUT,
            CliError::CreateDir { .. }
            | CliError::Write { .. }
            | CliError::Stdout(_)
            | CliError::SwarmNotBuilt
            | CliError::Runtime(_)
            | CliError::Orphaned { .. }
            | CliError::CurrentExe(_) => EXIT_ENVIRONMENT,
            CliError::Internal(_) => EXIT_INTERNAL,
        }
    }

    /// The error of a run that failed part-way: bad input when the scenario asked for it
    /// (`allow-unstable = true`, or an explicit adaptive step over the stiffness bound),
    /// otherwise a bug.
    pub fn run_failed(scenario: &str, step_bound: StepBound, source: SimError) -> Self {
        let stiff = matches!(
            &source,
            SimError::Step {
                source: ladybug_control::ControlError::AdaptationStiff { .. },
                ..
            }
        );
        let scenario = scenario.to_string();
        if stiff {
            CliError::RunInput {
                scenario,
                source,
                hint: "change integrator.dt or integrator.kind",
            }
        } else if step_bound == StepBound::Unchecked {
            CliError::RunInput {
                scenario,
                source,
                hint: "integrator.allow-unstable = true let the step exceed its stability bound",
            }
        } else {
            CliError::Internal(InternalError::Run { scenario, source })
        }
    }
}

/// The message and location of the first panic since [`guarded`] was entered.
static PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// Run `f`, turning a panic (on any thread it joins) into [`InternalError::Panic`] with the
/// panic's message and location on one line, instead of the default multi-line report.
///
/// # Errors
/// What `f` returns, or the panic as an internal error (exit status 70).
pub fn guarded(f: impl FnOnce() -> Result<(), CliError>) -> Result<(), CliError> {
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut slot) = PANIC.lock() {
            slot.get_or_insert_with(|| info.to_string().replace('\n', " "));
        }
    }));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    let _ = std::panic::take_hook();
    result.unwrap_or_else(|_| {
        let what = PANIC
            .lock()
            .ok()
            .and_then(|mut s| s.take())
            .unwrap_or_else(|| "a panic".into());
        Err(InternalError::Panic(what).into())
    })
}

/// clap's first paragraph, joined into one line (it names the argument on the line after
/// the message); the usage block and tips are left out.
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let first: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.is_empty())
        .collect();
    let joined = first.join(" ");
    joined
        .strip_prefix("error: ")
        .unwrap_or(&joined)
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind of error maps to its documented status.
    #[test]
    fn exit_codes_by_kind() {
        let io = || std::io::Error::other("x");
        assert_eq!(
            CliError::UnknownScenario { arg: "x".into() }.exit_code(),
            EXIT_INPUT
        );
        assert_eq!(
            CliError::Write {
                path: "p".into(),
                source: io()
            }
            .exit_code(),
            EXIT_ENVIRONMENT
        );
        assert_eq!(CliError::Stdout(io()).exit_code(), EXIT_ENVIRONMENT);
        let e = CliError::from(InternalError::Panic("boom".into()));
        assert_eq!(e.exit_code(), EXIT_INTERNAL);
        assert!(e.to_string().contains("bug"), "{e}");
        let nonfinite = || SimError::NonFinite { time: 1.0 };
        assert_eq!(
            CliError::run_failed("s", StepBound::Unchecked, nonfinite()).exit_code(),
            EXIT_INPUT
        );
        assert_eq!(
            CliError::run_failed("s", StepBound::Checked, nonfinite()).exit_code(),
            EXIT_INTERNAL
        );
        let stiff = SimError::Step {
            time: 0.5,
            source: ladybug_control::ControlError::AdaptationStiff {
                robot: 3,
                dt: 0.1,
                bound: 0.05,
            },
        };
        let e = CliError::run_failed("s", StepBound::Checked, stiff);
        assert_eq!(e.exit_code(), EXIT_INPUT);
        assert!(e.to_string().contains("integrator.dt"), "{e}");
    }

    /// A panic inside `guarded`, on the calling thread or a rayon worker, is an internal
    /// error (exit status 70) whose one-line message names the panic and asks for a report.
    #[test]
    fn panics_become_internal_errors() {
        let e = guarded(|| panic!("deliberate test panic")).unwrap_err();
        assert_eq!(e.exit_code(), EXIT_INTERNAL);
        let msg = e.to_string();
        assert!(msg.contains("deliberate test panic"), "{msg}");
        assert!(
            msg.contains("bug in ladybug") && !msg.contains('\n'),
            "{msg}"
        );
        let e = guarded(|| {
            rayon::join(|| (), || panic!("on a worker"));
            Ok(())
        })
        .unwrap_err();
        assert!(e.to_string().contains("on a worker"), "{e}");
        assert!(guarded(|| Ok(())).is_ok());
        assert_eq!(
            guarded(|| Err(CliError::Stdout(std::io::Error::other("x"))))
                .unwrap_err()
                .exit_code(),
            EXIT_ENVIRONMENT
        );
    }
}
