//! An in-process lock-step swarm: the same [`RobotNode`]s, with messages passed through
//! queues instead of a network, scheduled deterministically. For tests, examples and a
//! check of the controller that does not depend on the transport.

use crate::node::{Attempt, NodeOptions, RobotNode};
use crate::payload::{StateMsg, TelemetryMsg};
use crate::shim::Shim;
use crate::{Liveness, Mode, RobotKnowledge, RuntimeError};
use ladybug_simulator::Prepared;
use std::time::{Duration, Instant};

/// Options of [`run_local`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalOptions {
    /// Communication range.
    pub range: Option<f64>,
    /// Injected loss probability per delivered message (lost states are re-queried).
    pub drop: f64,
    /// Seed of the loss.
    pub seed: u64,
}

/// Run every robot of `prepared` to its horizon in lock-step, in one process: each robot a
/// [`RobotNode`] that hears the others only through the delivered messages. Returns every
/// robot's telemetry, round by round.
///
/// # Errors
/// As [`RobotNode::attempt`], and [`RuntimeError::Timeout`] if the swarm stops making
/// progress (a bug: lock-step always progresses while messages are recovered).
pub fn run_local(
    prepared: &Prepared,
    opts: LocalOptions,
) -> Result<Vec<Vec<TelemetryMsg>>, RuntimeError> {
    let n = prepared.positions.len();
    let node_opts = NodeOptions {
        mode: Mode::Lockstep,
        range: opts.range,
        max_age: 0,
    };
    let mut nodes = (0..n)
        .map(|i| {
            Ok(RobotNode::new(
                RobotKnowledge::from_prepared(prepared, i)?,
                node_opts,
            ))
        })
        .collect::<Result<Vec<_>, RuntimeError>>()?;
    let t0 = Instant::now();
    let mut shims: Vec<Shim<StateMsg>> = (0..n)
        .map(|i| Shim::new(opts.drop, Duration::ZERO, opts.seed, i))
        .collect();
    for node in &mut nodes {
        for j in 0..n {
            node.liveliness(j, Liveness::Alive, 0);
        }
    }
    let mut out = vec![Vec::new(); n];
    let mut outbox: Vec<StateMsg> = nodes.iter().map(RobotNode::state).collect();
    let horizon = nodes.first().map_or(0, |n| n.knowledge().horizon);
    // Every sweep either completes a round somewhere or re-queries; with loss below 1 the
    // re-queries get through, so a bounded number of idle sweeps means a bug.
    let mut idle = 0usize;
    while nodes.iter().any(|n| !n.finished()) {
        for msg in outbox.drain(..) {
            for (i, node) in nodes.iter_mut().enumerate() {
                if i != msg.robot
                    && shims[i].arrive(msg.clone(), t0)
                    && let Some(m) = shims[i].due(t0)
                {
                    node.receive(m);
                }
            }
        }
        let mut progressed = false;
        let mut requeries = Vec::new();
        for (i, node) in nodes.iter_mut().enumerate() {
            match node.attempt(0)? {
                Attempt::Done(r) => {
                    out[i].push(r.telemetry);
                    if let Some(s) = r.next_state {
                        outbox.push(s);
                    }
                    progressed = true;
                }
                Attempt::Wait { needed } => requeries.extend(needed.into_iter().map(|w| (i, w))),
                Attempt::Finished => {}
            }
        }
        if progressed {
            idle = 0;
            continue;
        }
        idle += 1;
        if idle > 1000 + 10 * n {
            return Err(RuntimeError::Timeout(format!(
                "the in-process swarm stopped progressing (horizon {horizon})"
            )));
        }
        // Re-queries: the answer passes through the asker's shim too.
        for (i, (j, round)) in requeries {
            if let Some(s) = nodes[j].own_state(round).cloned()
                && shims[i].arrive(s, t0)
                && let Some(m) = shims[i].due(t0)
            {
                nodes[i].receive(m);
            }
        }
    }
    Ok(out)
}
