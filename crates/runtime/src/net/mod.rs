//! The Zenoh transport (feature `zenoh`): every robot and the observer a Zenoh peer, TCP
//! only, multicast scouting off, gossip on (a peer that dials one seed learns the others).
//!
//! Key expressions, under `ladybug/<swarm-id>/`:
//! - `state/<i>`: robot i's state ([`StateMsg`](crate::payload::StateMsg)), published after every step, and a
//!   queryable answering `state/<i>?round=K` from its history (lost states are re-queried);
//! - `alive/<i>`: robot i's liveliness token (deleted at once on SIGKILL, after the lease
//!   on SIGSTOP);
//! - `telemetry/<i>`: what the observer needs beyond the state ([`TelemetryMsg`](crate::payload::TelemetryMsg)); robots
//!   never subscribe to it;
//! - `start`: the observer's start signal, the only thing it sends.
//!
//! Callbacks only move what arrives into a channel; the robot's own thread does the rest.

use crate::RuntimeError;
use std::sync::mpsc::Sender;
use zenoh::Wait;
use zenoh::query::Query;
use zenoh::sample::SampleKind;

mod robot;
mod swarm;
pub use robot::{RobotOptions, run_robot};
pub use swarm::{SwarmOptions, run_swarm};

/// Where a peer listens and whom it dials.
#[derive(Debug, Clone, PartialEq)]
pub struct NetConfig {
    /// `ladybug/<swarm_id>/…`.
    pub swarm_id: String,
    /// Endpoints to listen on (`tcp/127.0.0.1:7447`).
    pub listen: Vec<String>,
    /// Endpoints to dial.
    pub connect: Vec<String>,
    /// The link lease, ms (a frozen peer is dropped after it).
    pub lease_ms: u64,
}

/// A transport error on one line (Zenoh's messages may span several).
fn transport(e: impl std::fmt::Display) -> RuntimeError {
    RuntimeError::Transport(one_line(&e.to_string()))
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn json_list(v: &[String]) -> String {
    let items: Vec<String> = v.iter().map(|e| format!("{e:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// Open a peer session: TCP, multicast scouting off, gossip on, the given lease.
///
/// # Errors
/// [`RuntimeError::Transport`] (e.g. the listening port is in use).
pub fn open_session(cfg: &NetConfig) -> Result<zenoh::Session, RuntimeError> {
    let json = format!(
        r#"{{
  mode: "peer",
  listen: {{ endpoints: {listen} }},
  connect: {{ endpoints: {connect}, retry: {{ period_init_ms: 50, period_max_ms: 1000, period_increase_factor: 2 }} }},
  scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: true }} }},
  transport: {{ link: {{ tx: {{ lease: {lease}, keep_alive: 4 }} }} }},
}}"#,
        listen = json_list(&cfg.listen),
        connect = json_list(&cfg.connect),
        lease = cfg.lease_ms,
    );
    let config = zenoh::Config::from_json5(&json).map_err(transport)?;
    zenoh::open(config).wait().map_err(|e| {
        RuntimeError::Transport(format!("cannot open a session on {:?}: {e}", cfg.listen))
    })
}

/// The key of robot i's state.
pub fn state_key(id: &str, i: usize) -> String {
    format!("ladybug/{id}/state/{i}")
}

/// The key of robot i's liveliness token.
pub fn alive_key(id: &str, i: usize) -> String {
    format!("ladybug/{id}/alive/{i}")
}

/// The key of robot i's telemetry.
pub fn telemetry_key(id: &str, i: usize) -> String {
    format!("ladybug/{id}/telemetry/{i}")
}

/// The key of the start signal.
pub fn start_key(id: &str) -> String {
    format!("ladybug/{id}/start")
}

fn last_index(key: &str) -> Option<usize> {
    key.rsplit('/').next().and_then(|s| s.parse().ok())
}

enum Event {
    Start(Vec<u8>),
    State(Vec<u8>),
    Alive(usize, bool),
    Query(Query),
    Telemetry(Vec<u8>),
}

fn subscribe_liveliness(
    session: &zenoh::Session,
    id: &str,
    tx: &Sender<Event>,
) -> Result<zenoh::pubsub::Subscriber<()>, RuntimeError> {
    let tx = tx.clone();
    session
        .liveliness()
        .declare_subscriber(format!("ladybug/{id}/alive/*"))
        .history(true)
        .callback(move |s| {
            if let Some(i) = last_index(s.key_expr().as_str()) {
                let _ = tx.send(Event::Alive(i, s.kind() == SampleKind::Put));
            }
        })
        .wait()
        .map_err(transport)
}
