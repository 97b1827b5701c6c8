//! The observer process: spawn the robots, start them, watch them, inflict deaths and freezes.

use super::{Event, NetConfig, open_session, start_key, subscribe_liveliness, transport};
use crate::observer::{EventKind, Observation, Observed, SwarmEvent, SwarmSettings};
use crate::payload::{StartMsg, TelemetryMsg};
use crate::supervisor::{ChildState, Supervisor};
use crate::{Mode, RuntimeError, wall_ns};
use ladybug_simulator::Prepared;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};
use zenoh::Wait;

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
