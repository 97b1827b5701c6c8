//! One robot process: its Zenoh peer, its subscriptions and queryable, its rounds.

use super::{
    Event, NetConfig, alive_key, last_index, open_session, start_key, state_key,
    subscribe_liveliness, telemetry_key, transport,
};
use crate::node::{Attempt, NodeOptions, RobotNode};
use crate::payload::{StartMsg, StateMsg, TelemetryMsg};
use crate::shim::Shim;
use crate::{Liveness, Mode, RobotKnowledge, RuntimeError, wall_ns};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, Sender, channel};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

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
