//! One robot's controller, independent of the transport: it is fed the states and
//! liveliness changes that arrive, and is asked to attempt its next round.

use crate::adapter::{self, Learner};
use crate::heard::{Gather, Heard, Liveness};
use crate::knowledge::{RobotKnowledge, RobotLaw};
use crate::payload::{Counters, Notice, StateMsg, TelemetryMsg};
use crate::{Mode, RuntimeError};
use ladybug_geometry::Point;
use std::collections::BTreeMap;

/// Own states kept to answer re-queries (a lock-step robot can lag its neighbours by at
/// most the dependency graph's diameter, below the number of robots).
pub const OWN_HISTORY: usize = 4096;

/// What [`RobotNode::attempt`] decided.
#[derive(Debug, Clone)]
pub enum Attempt {
    /// Lock-step: the cell is not certified yet. `needed` lists `(j, round)` whose state
    /// could still cut it (to re-query if it does not come).
    Wait {
        /// States still needed.
        needed: Vec<(usize, u64)>,
    },
    /// The round is done.
    Done(Box<RoundOutput>),
    /// The robot already reached its horizon.
    Finished,
}

/// What a finished round produces.
#[derive(Debug, Clone)]
pub struct RoundOutput {
    /// For the observer.
    pub telemetry: TelemetryMsg,
    /// The state after the step, to publish (`None` at the horizon).
    pub next_state: Option<StateMsg>,
}

/// Options of the distributed controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeOptions {
    /// Lock-step or asynchronous.
    pub mode: Mode,
    /// Use only states of robots within this distance.
    pub range: Option<f64>,
    /// Asynchronous mode: the oldest state (in rounds) still used as a candidate; older
    /// ones only bound the certificate.
    pub max_age: u64,
}

/// Robot i's controller: its knowledge, its own state, and what it has heard.
#[derive(Debug, Clone)]
pub struct RobotNode {
    know: RobotKnowledge,
    opts: NodeOptions,
    heard: Heard,
    round: u64,
    time: f64,
    position: Point,
    learner: Option<Learner>,
    history: BTreeMap<u64, StateMsg>,
    notices: Vec<Notice>,
    step: f64,
    finished: bool,
    /// Counters for the telemetry (the transport driver adds to them).
    pub counters: Counters,
}

impl RobotNode {
    /// A robot at its start, round 0, having heard nothing.
    pub fn new(know: RobotKnowledge, opts: NodeOptions) -> Self {
        let learner = match &know.law {
            RobotLaw::Known { .. } => None,
            RobotLaw::Learned { basis, gains, .. } => {
                Some(Learner::initial(basis.len(), gains.a_min()))
            }
        };
        let mut node = Self {
            heard: Heard::new(know.index, know.robots, opts.range),
            round: 0,
            time: 0.0,
            position: know.start,
            learner,
            history: BTreeMap::new(),
            notices: Vec::new(),
            step: know.max_step(),
            finished: false,
            counters: Counters::default(),
            know,
            opts,
        };
        let s = node.state();
        node.history.insert(0, s);
        node
    }

    /// The robot's knowledge.
    pub fn knowledge(&self) -> &RobotKnowledge {
        &self.know
    }

    /// The current round k (the state after k steps).
    pub fn round(&self) -> u64 {
        self.round
    }

    /// The current position.
    pub fn position(&self) -> Point {
        self.position
    }

    /// Whether the horizon's round is done.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// What it has heard.
    pub fn heard(&self) -> &Heard {
        &self.heard
    }

    /// The current state as a message.
    pub fn state(&self) -> StateMsg {
        StateMsg {
            robot: self.know.index,
            round: self.round,
            time: self.time,
            position: self.position,
            a_hat: self
                .learner
                .as_ref()
                .map_or(Vec::new(), |l| l.a_hat.clone()),
        }
    }

    /// Its own state of round `round`, if still kept (to answer a re-query).
    pub fn own_state(&self, round: u64) -> Option<&StateMsg> {
        self.history.get(&round)
    }

    /// A state arrived (after the loss and delay shim). Returns whether it was new.
    pub fn receive(&mut self, msg: StateMsg) -> bool {
        self.heard.store(msg)
    }

    /// A liveliness change of robot j to `now` at wall time `wall_ns`. Returns true when
    /// j is newly gone (a death or a freeze noticed).
    pub fn liveliness(&mut self, j: usize, now: Liveness, wall_ns: u64) -> bool {
        let before = self.heard.set_liveness(j, now);
        let newly_gone =
            now == Liveness::Gone && matches!(before, Some(Liveness::Alive | Liveness::Unknown));
        if newly_gone {
            self.notices.push(Notice {
                robot: j,
                wall_ns,
                round: self.round,
            });
        }
        newly_gone
    }

    /// Whether every other robot's liveliness token has been seen.
    pub fn all_known(&self) -> bool {
        self.heard.all_known()
    }

    /// Treat the robots whose token never appeared as gone.
    pub fn give_up_on_unknown(&mut self, wall_ns: u64) {
        for j in self.heard.give_up_on_unknown() {
            self.notices.push(Notice {
                robot: j,
                wall_ns,
                round: self.round,
            });
        }
    }

    /// Attempt the current round: the cell from what has been heard, then the law and the
    /// step. Lock-step waits for the round's states its certificate needs (and holds still,
    /// reporting an uncertified cell, only if every state of the round is in and the cell
    /// still cannot be certified: the communication range is too short for it);
    /// asynchronous mode always completes the round with the latest states, holding still
    /// when the cell cannot be certified.
    ///
    /// # Errors
    /// [`RuntimeError::Control`] when the cell or the law fails for another reason than
    /// the certificate (coincident robots, a failed integral).
    pub fn attempt(&mut self, wall_ns: u64) -> Result<Attempt, RuntimeError> {
        if self.finished {
            return Ok(Attempt::Finished);
        }
        let how = match self.opts.mode {
            Mode::Lockstep => Gather::Exact,
            Mode::Async { .. } => Gather::Latest {
                max_age: self.opts.max_age,
            },
        };
        let cpu0 = crate::cpu::thread_ns();
        let p = adapter::evaluation_position(&self.know.region, self.position);
        let g = self.heard.gather(self.round, p, how, self.step);
        let fail = |round, source| RuntimeError::Control {
            robot: self.know.index,
            round,
            source,
        };
        let cell = adapter::own_cell(
            &self.know.region,
            self.know.index,
            p,
            &g.candidates,
            g.unseen_distance,
        );
        let outcome = match cell {
            Ok(cell) => {
                let nb: Vec<(usize, &[f64])> =
                    g.a_hats.iter().map(|(j, a)| (*j, a.as_slice())).collect();
                let input = adapter::StepInput {
                    time: self.time,
                    position: self.position,
                    learner: self.learner.as_ref(),
                    cell: &cell,
                    candidates: &g.candidates,
                    neighbours: &nb,
                };
                let stepped = adapter::step(&self.know, &input).map_err(|e| fail(self.round, e))?;
                Some((cell.polygon().area(), stepped))
            }
            Err(e) => match adapter::uncertified_radius(&e) {
                Some(radius) => {
                    if self.opts.mode == Mode::Lockstep && !g.complete {
                        self.counters.controller_cpu_ns += crate::cpu::thread_ns() - cpu0;
                        let needed = g
                            .missing
                            .iter()
                            .filter(|(_, b)| *b < radius)
                            .map(|(j, _)| (*j, self.round))
                            .collect();
                        return Ok(Attempt::Wait { needed });
                    }
                    None
                }
                None => return Err(fail(self.round, e.into())),
            },
        };
        let record =
            self.round.is_multiple_of(self.know.record_every) || self.round == self.know.horizon;
        let (certified, area, error_norm, next) = match outcome {
            Some((area, s)) => (true, area, s.error_norm, Some(s)),
            None => (false, 0.0, 0.0, None),
        };
        self.counters.controller_cpu_ns += crate::cpu::thread_ns() - cpu0;
        self.counters.process_cpu_ns = crate::cpu::process_ns();
        let telemetry = TelemetryMsg {
            robot: self.know.index,
            round: self.round,
            time: self.time,
            position: self.position,
            certified,
            own_cell_area: area,
            error_norm,
            wall_ns,
            counters: self.counters,
            notices: std::mem::take(&mut self.notices),
            learner: if record {
                self.learner
                    .as_ref()
                    .map(|l| (l.a_hat.clone(), l.big_lambda.clone()))
            } else {
                None
            },
        };
        if self.round >= self.know.horizon {
            self.finished = true;
            return Ok(Attempt::Done(Box::new(RoundOutput {
                telemetry,
                next_state: None,
            })));
        }
        // Holding still (uncertified) keeps position and learner.
        if let Some(s) = next {
            self.position = s.position;
            self.learner = s.learner;
        }
        self.round += 1;
        self.time += self.know.dt;
        let state = self.state();
        self.history.insert(self.round, state.clone());
        if self.history.len() > OWN_HISTORY {
            self.history.pop_first();
        }
        self.heard.prune(self.round);
        Ok(Attempt::Done(Box::new(RoundOutput {
            telemetry,
            next_state: Some(state),
        })))
    }
}
