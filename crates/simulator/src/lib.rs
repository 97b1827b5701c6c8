//! Scenarios, runs and metrics for the four controllers of the paper (basic or ladybug,
//! known or learned density).
//!
//! ```
//! use ladybug_simulator::{builtin, run};
//! let mut s = builtin("nonadaptive-ladybug").unwrap();
//! s.integrator.duration = 0.5; // a short run for the example
//! let out = run(&s.prepare().unwrap(), &|_| {}).unwrap();
//! assert_eq!(out.robots, 10);
//! assert!(out.records.last().unwrap().cost < out.records[0].cost);
//! ```

mod builtins;
mod explore;
pub mod limits;
mod output;
mod run;
mod scenario;
mod session;

pub use builtins::{BUILTIN_NAMES, INITIAL_SEED, builtin};
pub use explore::{EXPLORE_GRID, Explored};
pub use output::{PE_THRESHOLD, Record, RunOutput};
pub use run::{RecordObserver, RunOptions, Simulation, Track, run, run_with, tracked_subset};
pub use scenario::{
    AdaptationSpec, ControllerSpec, DataWeightSpec, Density, DensitySpec, GainSpec, GaussianSpec,
    IntegratorKind, IntegratorSpec, Overrides, Prepared, PreparedAdaptation, QuadratureSpec,
    RobotsSpec, Scenario,
};
pub use session::{Measurement, Session, step_count};

use thiserror::Error;

/// A scenario that cannot be run as written.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// The file is not valid TOML or does not match the format (unknown key, wrong type).
    #[error("cannot read scenario: {0}")]
    Parse(String),
    /// A field has an invalid value.
    #[error("{field} = {value}: must be {requirement}")]
    Invalid {
        /// The field, as written in the file (e.g. `integrator.dt`, `robots.positions[3]`).
        field: String,
        /// The value found.
        value: String,
        /// What it must be.
        requirement: &'static str,
    },
    /// No built-in scenario has this name.
    #[error("no built-in scenario named {0:?} (see `ladybug scenarios`)")]
    UnknownBuiltin(String),
}

/// A run that failed part-way.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A step failed.
    #[error("at t = {time}: {source}")]
    Step {
        /// When.
        time: f64,
        /// Why.
        source: ladybug_control::ControlError,
    },
    /// A metric came out NaN or infinite.
    #[error("a metric is not finite at t = {time}")]
    NonFinite {
        /// When.
        time: f64,
    },
}

/// The library section of `docs/guide.md`, whose Rust examples run as doctests of this
/// crate (`cargo test -p ladybug-simulator --doc`): it builds on every crate up to this
/// one. Only under `cfg(doctest)`, so not part of the API.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/guide.md")]
pub struct Guide;
