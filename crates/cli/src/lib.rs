//! The `ladybug` program, as a library: what each subcommand checks, computes and writes,
//! so that the benches and the tests can call it in-process. The binary (`src/main.rs`)
//! parses the command line, prints, and turns a [`CliError`] into its exit status.
//!
//! ```
//! use ladybug_cli::figures::Formats;
//! use ladybug_cli::progress::Progress;
//! use ladybug_cli::run::{RunArgs, prepare, run_one};
//! let out = tempfile::tempdir().unwrap();
//! let args = RunArgs {
//!     scenario: "nonadaptive-ladybug".into(),
//!     duration: Some(0.05),
//!     ..RunArgs::default()
//! };
//! let (prepared, _default_out) = prepare(&args).unwrap();
//! let done = run_one(&prepared, out.path(), Formats::None, Progress::Hidden).unwrap();
//! assert_eq!(done.summary.steps, 5);
//! assert!(out.path().join("summary.json").is_file());
//! // Bad input is exit status 2, with the field named.
//! let bad = RunArgs { dt: Some(f64::NAN), ..args };
//! let e = prepare(&bad).unwrap_err();
//! assert_eq!(e.exit_code(), ladybug_cli::EXIT_INPUT);
//! assert!(e.to_string().contains("integrator.dt"), "{e}");
//! ```

pub mod cells;
pub mod error;
pub mod figures;
pub mod outputs;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod run;

pub use error::{CliError, EXIT_ENVIRONMENT, EXIT_INPUT, EXIT_INTERNAL, InternalError, guarded};
