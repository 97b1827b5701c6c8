//! The runtime's typed errors.

use thiserror::Error;

/// Everything that can stop a robot, the observer or the supervisor.
#[derive(Debug, Error)]
pub enum RuntimeError {
    /// The scenario cannot run distributed as written (e.g. an RK4 integrator, whose
    /// stages would need every neighbour's intermediate positions).
    #[error("{field} = {value}: {requirement}")]
    Unsupported {
        /// The scenario field or option.
        field: &'static str,
        /// Its value.
        value: String,
        /// What the distributed runtime needs.
        requirement: &'static str,
    },
    /// An option has an invalid value.
    #[error("{option} = {value}: must be {requirement}")]
    InvalidOption {
        /// The option, as on the command line (`--drop`).
        option: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        requirement: &'static str,
    },
    /// The scenario does not validate.
    #[error(transparent)]
    Scenario(#[from] ladybug_simulator::ScenarioError),
    /// A state payload does not decode.
    #[error("bad {what} payload: {reason}")]
    Payload {
        /// `state`, `telemetry` or `start`.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// The robot's own cell, control or update failed.
    #[error("robot {robot} at round {round}: {source}")]
    Control {
        /// The robot.
        robot: usize,
        /// The round.
        round: u64,
        /// Why.
        source: ladybug_control::ControlError,
    },
    /// The transport failed (session, declaration, publication).
    #[error("transport: {0}")]
    Transport(String),
    /// A child process could not be started, signalled or reaped, or died.
    #[error("process: {0}")]
    Process(String),
    /// The run was interrupted by SIGINT or SIGTERM.
    #[error("interrupted by a signal")]
    Interrupted,
    /// Something did not happen in time (the robots did not all appear, a round never came).
    #[error("timed out: {0}")]
    Timeout(String),
    /// The observer could not compute an output (a metric that is not finite, a failed
    /// partition of the observed positions).
    #[error("observer: {0}")]
    Observer(String),
}
