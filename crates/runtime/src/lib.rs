//! Robots as processes: the paper's distributed controller run the way a swarm runs it.
//! Each robot knows the scenario (Q, its own start, the gains, its own `f_i`, and φ or its
//! own measurement `φ(p_i)`), computes its own certified Voronoi cell (Cortés et al.'s
//! distributed form, sec. III: "by communicating their location among their Voronoi
//! neighbors") from the states it has heard, and steps its own law (eq. 7, 10; eq. 18–24).
//!
//! ```
//! use ladybug_runtime::{LocalOptions, run_local};
//! use ladybug_simulator::{Overrides, builtin, run};
//!
//! // Five robots of the basic controller, one second, in lock-step in one process.
//! let o = Overrides { robots: Some(5), duration: Some(1.0), ..Overrides::default() };
//! let p = builtin("nonadaptive-basic").unwrap().with_overrides(&o).prepare().unwrap();
//! let swarm = run_local(&p, LocalOptions { range: None, drop: 0.2, seed: 1 }).unwrap();
//! // The same trajectories as the centralised run, lost messages notwithstanding.
//! let central = run(&p, &|_| {}).unwrap();
//! for (i, robot) in swarm.iter().enumerate() {
//!     let last = robot.last().unwrap();
//!     let q = central.trajectory.last().unwrap()[i];
//!     assert!((last.position.x - q[0]).abs() < 1e-9 && (last.position.y - q[1]).abs() < 1e-9);
//! }
//! ```
//!
//! # Map of the crate
//! - [`RobotKnowledge`], [`Sensor`]: what one robot knows, and nothing more.
//! - [`RobotNode`]: one robot's controller, fed what arrives; [`Heard`] and the
//!   certificate with stale states (a state of age a may have moved by `a` maximal steps).
//! - [`StateMsg`]: the versioned little-endian state payload (`docs/distributed.md`);
//!   [`TelemetryMsg`] (observer only), [`StartMsg`].
//! - [`Shim`]: the seeded loss and delay between the transport and the controller.
//! - [`run_local`]: an in-process lock-step swarm (no transport).
//! - [`Observation`]: the observer's bookkeeping, from telemetry to the outputs of a run.
//! - [`Supervisor`]: the robot processes, their signals and their cleanup.
//! - `zenoh` feature: [`net::run_robot`] and [`net::run_swarm`] over Zenoh (peer mode,
//!   TCP, multicast scouting off, gossip on).
//!
//! # Paper mapping
//! | paper | item |
//! |---|---|
//! | "robots compute their own Voronoi cell by communicating with their Voronoi neighbors" (sec. III) | [`RobotNode::attempt`], [`Heard::gather`] |
//! | `ṗ_i = u_i` (eq. 6), `u_i = K e_i` (eq. 7), boundary rule (eq. 10) | [`adapter::step`] (known density) |
//! | `u_i = K ê_i` (eq. 18), adaptation law (eq. 19–24) | [`adapter::step`] (learned density) |
//! | Assumption 2, `φ(p_i)` measured | [`Sensor::measure`] |

pub mod adapter;
mod cpu;
mod error;
mod heard;
mod knowledge;
mod local;
mod node;
mod observer;
mod payload;
mod shim;
mod supervisor;

#[cfg(feature = "zenoh")]
pub mod net;

pub use cpu::{process_ns, thread_ns, wall_ns};
pub use error::RuntimeError;
pub use heard::{Gather, Gathered, Heard, Liveness};
pub use knowledge::{RobotKnowledge, RobotLaw, Sensor};
pub use local::{LocalOptions, run_local};
pub use node::{Attempt, NodeOptions, OWN_HISTORY, RobotNode, RoundOutput};
pub use observer::{
    EventKind, EventReport, ExtraRow, Latency, NoticeReport, Observation, Observed, RobotReport,
    SwarmEvent, SwarmReport, SwarmSettings,
};
pub use payload::{
    Counters, Notice, STATE_HEADER, STATE_VERSION, StartMsg, StateMsg, TelemetryMsg,
};
pub use shim::Shim;
pub use supervisor::{ChildState, Supervisor, die_with_parent, install_signal_flags};

/// Whether the `zenoh` transport was compiled in.
pub const TRANSPORT_ENABLED: bool = cfg!(feature = "zenoh");

/// How the robots are scheduled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A robot starts round k when it holds the round-(k−1) states its certificate needs.
    Lockstep,
    /// Each robot steps every `period_ms` of wall time with the latest states it has.
    Async {
        /// The period, ms.
        period_ms: u64,
    },
}

impl Mode {
    /// `lockstep` or `async`.
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Lockstep => "lockstep",
            Mode::Async { .. } => "async",
        }
    }
}
