//! The Zenoh transport (feature `zenoh`): every robot and the observer a Zenoh peer, TCP
//! only, multicast scouting off, gossip on (a peer that dials one seed learns the others).
//!
//! Key expressions, under `ladybug/<swarm-id>/`:
//! - `state/<i>`: robot i's state ([`StateMsg`]), published after every step, and a
//!   queryable answering `state/<i>?round=K` from its history (lost states are re-queried);
//! - `alive/<i>`: robot i's liveliness token (deleted at once on SIGKILL, after the lease
//!   on SIGSTOP);
//! - `telemetry/<i>`: what the observer needs beyond the state ([`TelemetryMsg`]); robots
//!   never subscribe to it;
//! - `start`: the observer's start signal, the only thing it sends.
//!
//! Callbacks only move what arrives into a channel; the robot's own thread does the rest.

use crate::node::{Attempt, NodeOptions, RobotNode};
use crate::observer::{EventKind, Observation, Observed, SwarmEvent, SwarmSettings};
use crate::payload::{StartMsg, StateMsg, TelemetryMsg};
use crate::shim::Shim;
use crate::supervisor::{ChildState, Supervisor};
use crate::{Liveness, Mode, RobotKnowledge, RuntimeError, wall_ns};
use ladybug_simulator::Prepared;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::qos::CongestionControl;
use zenoh::query::Query;
use zenoh::sample::SampleKind;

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

/// Options of one robot process.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotOptions {
    /// The controller's options.
    pub node: NodeOptions,
    /// The transport.
    pub net: NetConfig,
    /// Injected loss probability.
    pub drop: f64,
    /// Injected delay.
    pub delay: Duration,
    /// Seed of the loss.
    pub seed: u64,
    /// How long to wait for the start signal and the other robots' tokens.
    pub startup: Duration,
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

/// Run robot `know.index` until its horizon, then keep answering re-queries until `stop`
/// is set (SIGTERM from the swarm, or SIGINT).
///
/// # Errors
/// [`RuntimeError::Transport`], [`RuntimeError::Timeout`] (no start signal),
/// [`RuntimeError::Control`], [`RuntimeError::Interrupted`] before the start.
pub fn run_robot(
    know: RobotKnowledge,
    opts: &RobotOptions,
    stop: &AtomicBool,
) -> Result<(), RuntimeError> {
    let me = know.index;
    let id = opts.net.swarm_id.clone();
    let session = open_session(&opts.net)?;
    let (tx, rx) = channel::<Event>();
    let txs = tx.clone();
    let _start_sub = session
        .declare_subscriber(start_key(&id))
        .callback(move |s| {
            let _ = txs.send(Event::Start(s.payload().to_bytes().into_owned()));
        })
        .wait()
        .map_err(transport)?;
    let txs = tx.clone();
    let _state_sub = session
        .declare_subscriber(format!("ladybug/{id}/state/*"))
        .callback(move |s| {
            if last_index(s.key_expr().as_str()) != Some(me) {
                let _ = txs.send(Event::State(s.payload().to_bytes().into_owned()));
            }
        })
        .wait()
        .map_err(transport)?;
    let _alive_sub = subscribe_liveliness(&session, &id, &tx)?;
    let txq = tx.clone();
    let _queryable = session
        .declare_queryable(state_key(&id, me))
        .callback(move |q| {
            let _ = txq.send(Event::Query(q));
        })
        .wait()
        .map_err(transport)?;
    let state_pub = session
        .declare_publisher(state_key(&id, me))
        .congestion_control(CongestionControl::Drop)
        .express(true)
        .wait()
        .map_err(transport)?;
    let telemetry_pub = session
        .declare_publisher(telemetry_key(&id, me))
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(transport)?;
    // Declared last: whoever sees the token also has the subscriptions above.
    let _token = session
        .liveliness()
        .declare_token(alive_key(&id, me))
        .wait()
        .map_err(transport)?;

    let mut robot = Robot {
        node: RobotNode::new(know, opts.node),
        shim: Shim::new(opts.drop, opts.delay, opts.seed, me),
        session: &session,
        id: &id,
        tx: &tx,
    };
    let retry = Duration::from_millis(20).max(opts.delay * 2);

    // The start signal and the others' tokens, serving whatever arrives meanwhile.
    let t0 = Instant::now();
    let mut epoch = None;
    while epoch.is_none() || !robot.node.all_known() {
        if stop.load(Ordering::Relaxed) {
            return Err(RuntimeError::Interrupted);
        }
        if t0.elapsed() > opts.startup {
            if epoch.is_none() {
                return Err(RuntimeError::Timeout(format!(
                    "robot {me}: no start signal within {:?}",
                    opts.startup
                )));
            }
            robot.node.give_up_on_unknown(wall_ns());
            break;
        }
        match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(Event::Start(b)) => epoch = Some(StartMsg::decode(&b)?.epoch_ns),
            Ok(e) => {
                robot.handle(e)?;
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    let epoch_ns = epoch.unwrap_or_else(wall_ns);
    let now_ns = wall_ns();
    let epoch_at = Instant::now() + Duration::from_nanos(epoch_ns.saturating_sub(now_ns));
    let first = robot.node.state();
    robot.publish_state(&state_pub, &first)?;

    let mut dirty = true;
    let mut waiting: Option<Waiting> = None;
    while !stop.load(Ordering::Relaxed) {
        // What arrived first, even when the robot runs behind its ticks.
        while let Ok(e) = rx.try_recv() {
            if !matches!(e, Event::Start(_)) {
                dirty |= robot.handle(e)?;
            }
        }
        let now = Instant::now();
        while let Some(m) = robot.shim.due(now) {
            dirty |= robot.node.receive(m);
        }
        let mut next_wake = now + Duration::from_millis(50);
        if !robot.node.finished() {
            let due = match opts.node.mode {
                Mode::Lockstep => dirty,
                Mode::Async { period_ms } => {
                    let tick = epoch_at
                        + Duration::from_millis(period_ms) * (robot.node.round() as u32 + 1);
                    next_wake = next_wake.min(tick);
                    now >= tick
                }
            };
            if due {
                dirty = false;
                match robot.node.attempt(wall_ns())? {
                    Attempt::Done(out) => {
                        waiting = None;
                        robot.publish_telemetry(&telemetry_pub, &out.telemetry)?;
                        if let Some(s) = &out.next_state {
                            robot.publish_state(&state_pub, s)?;
                        }
                        // The next round may be ready already.
                        dirty = true;
                        continue;
                    }
                    Attempt::Wait { needed } => {
                        let (since, pause) = match waiting.take() {
                            // Progress (fewer states missing): the short pause again, so
                            // that loss alone (every state arriving, some late) does not
                            // climb the back-off meant for a round that gets nothing.
                            Some(w) if needed.len() < w.1.len() => (w.0, retry),
                            Some(w) => (w.0, w.2),
                            None => (now, retry),
                        };
                        waiting = Some((since, needed, pause));
                    }
                    Attempt::Finished => {}
                }
            }
            // Re-query what is still missing, backing off while nothing arrives (20 ms,
            // 40 ms, ... up to MAX_REQUERY_PAUSE) so that a slow round on a loaded machine
            // does not become a storm of queries.
            if let Some((since, needed, pause)) = &mut waiting {
                if now.duration_since(*since) >= *pause {
                    for &(j, r) in needed.iter() {
                        robot.query(j, r)?;
                    }
                    *since = now;
                    *pause = (*pause * 2).min(MAX_REQUERY_PAUSE);
                }
                next_wake = next_wake.min(*since + *pause);
            }
        }
        if let Some(t) = robot.shim.next_due() {
            next_wake = next_wake.min(t);
        }
        let wait = next_wake.saturating_duration_since(Instant::now());
        match rx.recv_timeout(wait) {
            Ok(Event::Start(_)) => {}
            Ok(e) => dirty |= robot.handle(e)?,
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    drop(robot);
    let _ = session.close().wait();
    Ok(())
}

/// The longest pause between re-queries of a waiting lock-step round. With 1 s, 8 robots
/// under 30% loss needed 42 s for 50 rounds (round p50 509 ms, the processes idle): a
/// lost reply cost up to a second. 250 ms keeps a slow neighbour's round from being
/// queried more than four times a second.
const MAX_REQUERY_PAUSE: Duration = Duration::from_millis(250);

/// Since when a lock-step round waits, the states it needs, and the re-query pause.
type Waiting = (Instant, Vec<(usize, u64)>, Duration);

struct Robot<'a> {
    node: RobotNode,
    shim: Shim<StateMsg>,
    session: &'a zenoh::Session,
    id: &'a str,
    tx: &'a Sender<Event>,
}

impl Robot<'_> {
    /// Returns whether something changed for the controller.
    fn handle(&mut self, e: Event) -> Result<bool, RuntimeError> {
        match e {
            Event::State(bytes) => {
                let c = &mut self.node.counters;
                c.states_received += 1;
                c.state_bytes_received += bytes.len() as u64;
                // A malformed state is dropped (and counted as received), never fatal.
                let Ok(msg) = StateMsg::decode(&bytes) else {
                    return Ok(false);
                };
                if !self.shim.arrive(msg, Instant::now()) {
                    self.node.counters.states_dropped += 1;
                }
                Ok(false)
            }
            Event::Alive(j, alive) => {
                let now = if alive {
                    Liveness::Alive
                } else {
                    Liveness::Gone
                };
                Ok(self.node.liveliness(j, now, wall_ns()))
            }
            Event::Query(q) => {
                let round = q
                    .parameters()
                    .get("round")
                    .and_then(|r| r.parse::<u64>().ok());
                if let Some(s) = round.and_then(|r| self.node.own_state(r)) {
                    let bytes = s.encode();
                    let len = bytes.len() as u64;
                    q.reply(q.key_expr().clone(), bytes)
                        .wait()
                        .map_err(transport)?;
                    let c = &mut self.node.counters;
                    c.replies_sent += 1;
                    c.states_sent += 1;
                    c.state_bytes_sent += len;
                }
                Ok(false)
            }
            Event::Start(_) | Event::Telemetry(_) => Ok(false),
        }
    }

    fn publish_state(
        &mut self,
        publisher: &zenoh::pubsub::Publisher<'_>,
        s: &StateMsg,
    ) -> Result<(), RuntimeError> {
        let bytes = s.encode();
        let len = bytes.len() as u64;
        publisher.put(bytes).wait().map_err(transport)?;
        let c = &mut self.node.counters;
        c.states_sent += 1;
        c.state_bytes_sent += len;
        Ok(())
    }

    fn publish_telemetry(
        &mut self,
        publisher: &zenoh::pubsub::Publisher<'_>,
        t: &TelemetryMsg,
    ) -> Result<(), RuntimeError> {
        let bytes = t.encode();
        let len = bytes.len() as u64;
        publisher.put(bytes).wait().map_err(transport)?;
        let c = &mut self.node.counters;
        c.telemetry_sent += 1;
        c.telemetry_bytes_sent += len;
        Ok(())
    }

    /// Ask robot j for its state of round r; the reply comes back as a state event.
    fn query(&mut self, j: usize, r: u64) -> Result<(), RuntimeError> {
        let tx = self.tx.clone();
        self.session
            .get(format!("{}?round={r}", state_key(self.id, j)))
            .timeout(Duration::from_secs(1))
            .callback(move |reply| {
                if let Ok(s) = reply.result() {
                    let _ = tx.send(Event::State(s.payload().to_bytes().into_owned()));
                }
            })
            .wait()
            .map_err(transport)?;
        self.node.counters.queries_sent += 1;
        Ok(())
    }
}

/// What the swarm does, and to whom.
pub struct SwarmOptions {
    /// Settings recorded in `swarm.json` (mode, ports, loss, ...).
    pub settings: SwarmSettings,
    /// The robots' scheduling.
    pub mode: Mode,
    /// `(robot, simulated time)`: SIGKILL.
    pub kills: Vec<(usize, f64)>,
    /// `(robot, simulated time)`: SIGSTOP.
    pub freezes: Vec<(usize, f64)>,
    /// The command that starts robot i (the caller's program with `robot …`).
    pub robot_command: Box<dyn Fn(usize) -> Command>,
    /// How long the robots may take to appear.
    pub startup: Duration,
    /// The longest the whole run may take.
    pub timeout: Duration,
}

/// Spawn the robots, start them, observe them, inflict the deaths and freezes, end them,
/// and compute the outputs from what was observed.
///
/// # Errors
/// [`RuntimeError::Transport`] (the observer's port in use), [`RuntimeError::Process`]
/// (a robot could not start or died by itself), [`RuntimeError::Timeout`],
/// [`RuntimeError::Interrupted`] (SIGINT/SIGTERM: every child is ended first),
/// [`RuntimeError::Observer`].
pub fn run_swarm(
    prepared: Prepared,
    opts: SwarmOptions,
    stop: &AtomicBool,
) -> Result<Observed, RuntimeError> {
    let n = prepared.positions.len();
    let s = &opts.settings;
    let id = s.swarm_id.clone();
    let net = NetConfig {
        swarm_id: id.clone(),
        listen: vec![format!("tcp/127.0.0.1:{}", s.port_base)],
        connect: Vec::new(),
        lease_ms: s.lease_ms,
    };
    let session = open_session(&net)?;
    let (tx, rx): (Sender<Event>, Receiver<Event>) = channel();
    let txt = tx.clone();
    let _telemetry_sub = session
        .declare_subscriber(format!("ladybug/{id}/telemetry/*"))
        .callback(move |s| {
            let _ = txt.send(Event::Telemetry(s.payload().to_bytes().into_owned()));
        })
        .wait()
        .map_err(transport)?;
    let _alive_sub = subscribe_liveliness(&session, &id, &tx)?;
    let start_pub = session
        .declare_publisher(start_key(&id))
        .wait()
        .map_err(transport)?;

    let mut sup = Supervisor::spawn((0..n).map(|i| (opts.robot_command)(i)).collect())?;
    let mut obs = Observation::new(prepared);
    let horizon = obs.horizon();
    let mut alive = vec![false; n];
    let mut gone = vec![false; n];
    let t0 = Instant::now();
    let check = |sup: &mut Supervisor| -> Result<(), RuntimeError> {
        if stop.load(Ordering::Relaxed) {
            return Err(RuntimeError::Interrupted);
        }
        if let Some((i, code)) = sup.poll_exits().into_iter().next() {
            return Err(RuntimeError::Process(format!(
                "robot {i} ended by itself ({}) before the run was over",
                code.map_or("killed by a signal".into(), |c| format!("exit status {c}"))
            )));
        }
        Ok(())
    };
    // 1. Every robot's token.
    while alive.iter().any(|a| !a) {
        check(&mut sup)?;
        if t0.elapsed() > opts.startup {
            let missing: Vec<usize> = (0..n).filter(|&i| !alive[i]).collect();
            return Err(RuntimeError::Timeout(format!(
                "robots {missing:?} did not appear within {:?}",
                opts.startup
            )));
        }
        if let Ok(Event::Alive(i, a)) = rx.recv_timeout(Duration::from_millis(20))
            && i < n
        {
            alive[i] = a;
        }
    }
    // 2. The start signal, repeated until every robot has reported (a robot whose
    //    subscription was not yet known to us would miss a single one).
    let lead = match opts.mode {
        Mode::Lockstep => 0,
        Mode::Async { .. } => 300_000_000,
    };
    let start = StartMsg {
        epoch_ns: wall_ns() + lead,
    };
    let start_wall = start.epoch_ns;
    let mut last_start = None::<Instant>;
    let mut kills = opts.kills.clone();
    let mut freezes = opts.freezes.clone();
    let dt = obs.dt();
    let run_start = Instant::now();
    loop {
        check(&mut sup)?;
        if run_start.elapsed() > opts.timeout {
            return Err(RuntimeError::Timeout(format!(
                "the swarm did not finish within {:?}",
                opts.timeout
            )));
        }
        let reported = (0..n).all(|i| obs.latest(i).is_some() || gone[i]);
        if !reported && last_start.is_none_or(|t| t.elapsed() > Duration::from_millis(100)) {
            start_pub.put(start.encode()).wait().map_err(transport)?;
            last_start = Some(Instant::now());
        }
        match rx.recv_timeout(Duration::from_millis(10)) {
            Ok(Event::Telemetry(b)) => obs.record(TelemetryMsg::decode(&b)?),
            Ok(Event::Alive(i, false)) if i < n => gone[i] = true,
            _ => {}
        }
        while let Ok(e) = rx.try_recv() {
            match e {
                Event::Telemetry(b) => obs.record(TelemetryMsg::decode(&b)?),
                Event::Alive(i, false) if i < n => gone[i] = true,
                _ => {}
            }
        }
        // 3. Deaths and freezes at their simulated times.
        for (list, kind) in [
            (&mut kills, EventKind::Kill),
            (&mut freezes, EventKind::Freeze),
        ] {
            let mut k = 0;
            while k < list.len() {
                let (i, at) = list[k];
                let reached = obs.latest(i).is_some_and(|t| t.time >= at - 0.5 * dt);
                if reached && sup.state(i) == ChildState::Running {
                    let round = obs.latest(i).map_or(0, |t| t.round);
                    match kind {
                        EventKind::Kill => sup.kill(i)?,
                        EventKind::Freeze => sup.freeze(i)?,
                    }
                    obs.event(SwarmEvent {
                        kind,
                        robot: i,
                        at_time: at,
                        round,
                        wall_ns: wall_ns(),
                    });
                    list.swap_remove(k);
                } else {
                    k += 1;
                }
            }
        }
        // 4. Done when every robot finished or is gone (killed, frozen, or its token lost).
        let done = (0..n).all(|i| {
            obs.latest(i).is_some_and(|t| t.round >= horizon)
                || matches!(sup.state(i), ChildState::Killed | ChildState::Frozen)
                || gone[i]
        });
        if done && kills.is_empty() && freezes.is_empty()
            || done && all_pending_unreachable(&kills, &freezes, &obs)
        {
            break;
        }
    }
    let last_wall = (0..n)
        .filter_map(|i| obs.latest(i).map(|t| t.wall_ns))
        .max()
        .unwrap_or(start_wall);
    let wall_time_s = last_wall.saturating_sub(start_wall) as f64 * 1e-9;
    sup.shutdown();
    let statuses: Vec<String> = (0..n)
        .map(|i| match sup.state(i) {
            ChildState::Killed => "killed".into(),
            ChildState::Frozen => "frozen".into(),
            _ if obs.latest(i).is_some_and(|t| t.round >= horizon) => "finished".into(),
            _ if gone[i] => "lost".into(),
            _ => "unfinished".into(),
        })
        .collect();
    drop(session);
    obs.finish(opts.settings, &statuses, wall_time_s)
}

/// Events whose robot already finished (its time will never reach theirs).
fn all_pending_unreachable(
    kills: &[(usize, f64)],
    freezes: &[(usize, f64)],
    obs: &Observation,
) -> bool {
    let horizon = obs.horizon();
    kills
        .iter()
        .chain(freezes)
        .all(|(i, _)| obs.latest(*i).is_some_and(|t| t.round >= horizon))
}
