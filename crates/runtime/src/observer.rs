//! The observer's bookkeeping: the robots' telemetry, round by round, turned into the
//! outputs of `ladybug run` (computed from what was observed) and the swarm's own report.
//! The observer knows the whole scenario (the true φ and a, for the metrics); it never
//! sends the robots anything but the start signal.

use crate::adapter::min_eigenvalue;
use crate::payload::TelemetryMsg;
use crate::{Mode, RuntimeError};
use ladybug_control::network_coverage;
use ladybug_geometry::{Point, VoronoiPartition};
use ladybug_simulator::{Explored, PE_THRESHOLD, Prepared, Record, RunOutput};
use serde::Serialize;
use std::collections::BTreeMap;

/// The swarm's options, as run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwarmSettings {
    /// `lockstep` or `async`.
    pub mode: String,
    /// Wall time per step in asynchronous mode, ms.
    pub period_ms: Option<u64>,
    /// Robots started.
    pub robots: usize,
    /// Exploration-sign seed (and the loss shim's).
    pub seed: Option<u64>,
    /// Communication range.
    pub range: Option<f64>,
    /// Injected loss probability.
    pub drop: f64,
    /// Injected delay, ms.
    pub delay_ms: u64,
    /// Liveliness lease, ms.
    pub lease_ms: u64,
    /// First TCP port (the observer's; robot i listens on `port_base + 1 + i`).
    pub port_base: u16,
    /// Zenoh key space: `ladybug/<swarm_id>/…`.
    pub swarm_id: String,
}

/// A death or a freeze the swarm inflicted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// SIGKILL.
    Kill,
    /// SIGSTOP.
    Freeze,
}

/// One inflicted event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwarmEvent {
    /// SIGKILL or SIGSTOP.
    pub kind: EventKind,
    /// The robot.
    pub robot: usize,
    /// The simulated time asked for (`--kill I@T`).
    pub at_time: f64,
    /// The robot's last observed round when the signal was sent.
    pub round: u64,
    /// Wall clock of the signal (ns since the Unix epoch).
    pub wall_ns: u64,
}

/// How long a survivor took to notice an event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoticeReport {
    /// The survivor.
    pub robot: usize,
    /// Wall time from the signal to the survivor's notice, s.
    pub after_s: f64,
    /// The survivor's round then.
    pub round: u64,
}

/// An event with its notices.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventReport {
    /// The event.
    #[serde(flatten)]
    pub event: SwarmEvent,
    /// The survivors that noticed it.
    pub noticed: Vec<NoticeReport>,
    /// The survivors that did not (they ended first).
    pub not_noticed: Vec<usize>,
}

/// One robot's totals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotReport {
    /// Index.
    pub robot: usize,
    /// `finished`, `killed`, `frozen`, or how it ended otherwise.
    pub status: String,
    /// Its last reported round.
    pub last_round: Option<u64>,
    /// State messages sent (first sends and re-query answers).
    pub messages_sent: u64,
    /// Bytes of those.
    pub bytes_sent: u64,
    /// State messages received (before the shim).
    pub messages_received: u64,
    /// Bytes of those.
    pub bytes_received: u64,
    /// Of those, dropped by the injected loss.
    pub dropped: u64,
    /// Re-queries sent.
    pub queries_sent: u64,
    /// Re-queries answered.
    pub replies_sent: u64,
    /// Telemetry messages (observer only).
    pub telemetry_sent: u64,
    /// Bytes of those.
    pub telemetry_bytes: u64,
    /// Rounds whose cell could not be certified (the robot held still).
    pub uncertified_rounds: u64,
    /// Controller CPU (cell, law, update), s.
    pub controller_cpu_s: f64,
    /// Whole-process CPU, s.
    pub process_cpu_s: f64,
}

/// Percentiles of the wall time between a robot's consecutive rounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Latency {
    /// Samples (robot-rounds).
    pub samples: usize,
    /// Median, ms.
    pub p50_ms: f64,
    /// 99th percentile, ms.
    pub p99_ms: f64,
}

/// `swarm.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwarmReport {
    /// Scenario name.
    pub scenario: String,
    /// Options.
    pub settings: SwarmSettings,
    /// Rounds to run (duration / dt).
    pub rounds: u64,
    /// Rounds completed by the robots that finished (min, max).
    pub rounds_completed: (u64, u64),
    /// Wall time from the start signal to the last robot's last round, s.
    pub wall_time_s: f64,
    /// Per robot.
    pub robots: Vec<RobotReport>,
    /// Deaths and freezes, with who noticed them and when.
    pub events: Vec<EventReport>,
    /// Wall time per round.
    pub round_latency: Option<Latency>,
    /// Per robot-step: state messages sent and received, their bytes, telemetry bytes.
    pub per_robot_step: BTreeMap<String, f64>,
    /// CPU: controller and whole processes, s, and the share that is not the controller
    /// (transport, decoding, bookkeeping).
    pub cpu: BTreeMap<String, f64>,
}

/// The extra columns of `metrics.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExtraRow {
    /// Robots that reported this round.
    pub robots_alive: usize,
    /// Σ of the areas of the cells the robots computed themselves (area(Q) when their views
    /// agree).
    pub own_cells_area: f64,
}

/// What the observer makes of a run.
#[derive(Debug, Clone)]
pub struct Observed {
    /// As `ladybug run` (trajectories are NaN where a robot was gone: for figures only).
    pub run: RunOutput,
    /// Per record: alive robots and their own cells' area.
    pub extras: Vec<ExtraRow>,
    /// `swarm.json`.
    pub report: SwarmReport,
    /// Per record, which robots were alive (to write trajectories without the gone).
    pub alive: Vec<Vec<bool>>,
}

/// Telemetry collected so far.
#[derive(Debug, Clone)]
pub struct Observation {
    prepared: Prepared,
    telemetry: Vec<BTreeMap<u64, TelemetryMsg>>,
    events: Vec<SwarmEvent>,
}

fn to_xy(p: Point) -> [f64; 2] {
    [p.x, p.y]
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let k = ((sorted.len() as f64 - 1.0) * q).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

impl Observation {
    /// Nothing observed yet.
    pub fn new(prepared: Prepared) -> Self {
        let n = prepared.positions.len();
        Self {
            prepared,
            telemetry: vec![BTreeMap::new(); n],
            events: Vec::new(),
        }
    }

    /// Store a robot's telemetry (unknown robots ignored).
    pub fn record(&mut self, t: TelemetryMsg) {
        if let Some(m) = self.telemetry.get_mut(t.robot) {
            m.insert(t.round, t);
        }
    }

    /// Robot i's latest telemetry.
    pub fn latest(&self, i: usize) -> Option<&TelemetryMsg> {
        self.telemetry.get(i).and_then(|m| m.values().next_back())
    }

    /// Note an inflicted event.
    pub fn event(&mut self, e: SwarmEvent) {
        self.events.push(e);
    }

    /// The step dt.
    pub fn dt(&self) -> f64 {
        self.prepared.scenario.integrator.dt
    }

    /// The rounds to run.
    pub fn horizon(&self) -> u64 {
        let it = &self.prepared.scenario.integrator;
        (it.duration / it.dt).round() as u64
    }

    /// The outputs, from what was observed. `statuses[i]` says how robot i ended.
    ///
    /// # Errors
    /// [`RuntimeError::Observer`] when the observed positions cannot be partitioned or a
    /// metric is not finite.
    pub fn finish(
        &self,
        settings: SwarmSettings,
        statuses: &[String],
        wall_time_s: f64,
    ) -> Result<Observed, RuntimeError> {
        let p = &self.prepared;
        let n = p.positions.len();
        let horizon = self.horizon();
        let every = p.scenario.integrator.record_every as u64;
        let obs_err = |what: String| RuntimeError::Observer(what);
        let last = self
            .telemetry
            .iter()
            .filter_map(|m| m.keys().next_back().copied())
            .max()
            .unwrap_or(0);
        let starts: Vec<Point> = (0..n)
            .map(|i| {
                self.telemetry[i]
                    .get(&0)
                    .map_or(p.positions[i], |t| t.position)
            })
            .collect();
        let mut explored = Explored::new(&p.region, &starts);
        let mut records = Vec::new();
        let mut trajectory = Vec::new();
        let mut extras = Vec::new();
        let mut alive_rows = Vec::new();
        let mut final_alive: Vec<(usize, Point)> = Vec::new();
        let mut cells = Vec::with_capacity(n);
        for r in 0..=last.min(horizon) {
            if r > 0 {
                for (i, m) in self.telemetry.iter().enumerate() {
                    if let (Some(a), Some(b)) = (m.get(&(r - 1)), m.get(&r)) {
                        explored.add_segment(i, a.position, b.position);
                    }
                }
            }
            if !(r % every == 0 || r == horizon) {
                continue;
            }
            let here: Vec<&TelemetryMsg> =
                self.telemetry.iter().filter_map(|m| m.get(&r)).collect();
            if here.is_empty() {
                continue;
            }
            let positions: Vec<Point> = here.iter().map(|t| t.position).collect();
            let partition = VoronoiPartition::new(&p.region, &positions)
                .map_err(|e| obs_err(format!("round {r}: {e}")))?;
            let cost = network_coverage(&partition, &p.density, &p.rule, &mut cells)
                .map_err(|e| obs_err(format!("round {r}: {e}")))?;
            let count = here.len() as f64;
            let mean_true_error = cells.iter().map(|c| c.error.norm()).sum::<f64>() / count;
            let mut record = Record {
                time: here[0].time,
                cost,
                lyapunov: None,
                mean_true_error,
                mean_estimated_error: None,
                min_pe_eigenvalue: None,
                pe_robots: None,
                mean_parameter_error: None,
                min_explored_fraction: explored.min_fraction(),
            };
            if let Some(a) = &p.adaptive {
                let m = a.parameters.len();
                let mut quad = 0.0;
                let mut param = 0.0;
                let mut pe = f64::INFINITY;
                let mut pe_count = 0;
                for t in &here {
                    let (a_hat, lambda) = t.learner.as_ref().ok_or_else(|| {
                        obs_err(format!("robot {} sent no learner at round {r}", t.robot))
                    })?;
                    let mut q = 0.0;
                    let mut e2 = 0.0;
                    for ((ah, at), g) in a_hat.iter().zip(&a.parameters).zip(a.gains.gain()) {
                        let d = ah - at;
                        q += d * d / g;
                        e2 += d * d;
                    }
                    quad += 0.5 * q;
                    param += e2.sqrt();
                    let e = min_eigenvalue(m, lambda);
                    pe = pe.min(e);
                    pe_count += usize::from(e > PE_THRESHOLD);
                }
                record.lyapunov = Some(cost + quad);
                record.mean_estimated_error =
                    Some(here.iter().map(|t| t.error_norm).sum::<f64>() / count);
                record.min_pe_eigenvalue = Some(pe);
                record.pe_robots = Some(pe_count);
                record.mean_parameter_error = Some(param / count);
            }
            let finite = [
                Some(record.cost),
                record.lyapunov,
                Some(record.mean_true_error),
                record.mean_estimated_error,
                record.min_pe_eigenvalue,
                record.mean_parameter_error,
            ]
            .into_iter()
            .flatten()
            .all(f64::is_finite);
            if !finite {
                return Err(obs_err(format!("a metric is not finite at round {r}")));
            }
            records.push(record);
            let mut row = vec![[f64::NAN, f64::NAN]; n];
            let mut alive = vec![false; n];
            for t in &here {
                row[t.robot] = to_xy(t.position);
                alive[t.robot] = true;
            }
            trajectory.push(row);
            alive_rows.push(alive);
            extras.push(ExtraRow {
                robots_alive: here.len(),
                own_cells_area: here.iter().map(|t| t.own_cell_area).sum(),
            });
            final_alive = here.iter().map(|t| (t.robot, t.position)).collect();
        }
        if records.is_empty() {
            return Err(obs_err("no round was observed".into()));
        }
        let mut final_cells = vec![Vec::new(); n];
        let positions: Vec<Point> = final_alive.iter().map(|(_, q)| *q).collect();
        let partition = VoronoiPartition::new(&p.region, &positions)
            .map_err(|e| obs_err(format!("final cells: {e}")))?;
        for (k, (i, _)) in final_alive.iter().enumerate() {
            final_cells[*i] = partition
                .cell(k)
                .vertices()
                .iter()
                .map(|q| to_xy(*q))
                .collect();
        }
        let last_time = records.last().map_or(0.0, |r| r.time);
        // Every robot's last observed position (a dead robot's where it was last seen).
        let mut final_positions = vec![[f64::NAN, f64::NAN]; n];
        for row in &trajectory {
            for (f, q) in final_positions.iter_mut().zip(row) {
                if q[0].is_finite() {
                    *f = *q;
                }
            }
        }
        let run = RunOutput {
            scenario: p.scenario.name.clone(),
            adaptive: p.adaptive.is_some(),
            robots: n,
            steps: last.min(horizon) as usize,
            dt: p.scenario.integrator.dt,
            duration: last_time,
            exploration_gains: p.law.exploration_gains().to_vec(),
            region: p.region.vertices().iter().map(|q| to_xy(*q)).collect(),
            gaussian_centres: p.density.weighted_centres(),
            records,
            tracked: (0..n).collect(),
            final_positions,
            trajectory,
            final_cells,
        };
        let report = self.report(settings, statuses, wall_time_s, horizon);
        Ok(Observed {
            run,
            extras,
            report,
            alive: alive_rows,
        })
    }

    fn report(
        &self,
        settings: SwarmSettings,
        statuses: &[String],
        wall_time_s: f64,
        horizon: u64,
    ) -> SwarmReport {
        let n = self.telemetry.len();
        let robots: Vec<RobotReport> = (0..n)
            .map(|i| {
                let m = &self.telemetry[i];
                let c = m
                    .values()
                    .next_back()
                    .map(|t| t.counters)
                    .unwrap_or_default();
                RobotReport {
                    robot: i,
                    status: statuses.get(i).cloned().unwrap_or_else(|| "unknown".into()),
                    last_round: m.keys().next_back().copied(),
                    messages_sent: c.states_sent,
                    bytes_sent: c.state_bytes_sent,
                    messages_received: c.states_received,
                    bytes_received: c.state_bytes_received,
                    dropped: c.states_dropped,
                    queries_sent: c.queries_sent,
                    replies_sent: c.replies_sent,
                    telemetry_sent: c.telemetry_sent,
                    telemetry_bytes: c.telemetry_bytes_sent,
                    uncertified_rounds: m.values().filter(|t| !t.certified).count() as u64,
                    controller_cpu_s: c.controller_cpu_ns as f64 * 1e-9,
                    process_cpu_s: c.process_cpu_ns as f64 * 1e-9,
                }
            })
            .collect();
        let events = self
            .events
            .iter()
            .map(|e| {
                let mut noticed = Vec::new();
                let mut not_noticed = Vec::new();
                for (j, m) in self.telemetry.iter().enumerate() {
                    if j == e.robot
                        || self
                            .events
                            .iter()
                            .any(|o| o.robot == j && o.wall_ns <= e.wall_ns)
                    {
                        continue;
                    }
                    let found = m
                        .values()
                        .flat_map(|t| t.notices.iter())
                        .find(|x| x.robot == e.robot);
                    match found {
                        Some(x) => noticed.push(NoticeReport {
                            robot: j,
                            after_s: (x.wall_ns as f64 - e.wall_ns as f64) * 1e-9,
                            round: x.round,
                        }),
                        None => not_noticed.push(j),
                    }
                }
                EventReport {
                    event: e.clone(),
                    noticed,
                    not_noticed,
                }
            })
            .collect();
        let mut gaps: Vec<f64> = self
            .telemetry
            .iter()
            .flat_map(|m| {
                m.iter()
                    .zip(m.iter().skip(1))
                    .filter(|((a, _), (b, _))| **b == **a + 1)
                    .map(|((_, a), (_, b))| (b.wall_ns as f64 - a.wall_ns as f64) * 1e-6)
                    .collect::<Vec<_>>()
            })
            .collect();
        gaps.sort_by(f64::total_cmp);
        let round_latency = (!gaps.is_empty()).then(|| Latency {
            samples: gaps.len(),
            p50_ms: percentile(&gaps, 0.5),
            p99_ms: percentile(&gaps, 0.99),
        });
        let finished: Vec<u64> = robots
            .iter()
            .filter(|r| r.status == "finished")
            .filter_map(|r| r.last_round)
            .collect();
        let robot_steps: f64 = robots
            .iter()
            .filter_map(|r| r.last_round)
            .map(|r| r as f64)
            .sum::<f64>()
            .max(1.0);
        let sum = |f: &dyn Fn(&RobotReport) -> f64| robots.iter().map(f).sum::<f64>();
        let mut per_robot_step = BTreeMap::new();
        per_robot_step.insert(
            "state_messages_sent".into(),
            sum(&|r| r.messages_sent as f64) / robot_steps,
        );
        per_robot_step.insert(
            "state_bytes_sent".into(),
            sum(&|r| r.bytes_sent as f64) / robot_steps,
        );
        per_robot_step.insert(
            "state_messages_received".into(),
            sum(&|r| r.messages_received as f64) / robot_steps,
        );
        per_robot_step.insert(
            "state_bytes_received".into(),
            sum(&|r| r.bytes_received as f64) / robot_steps,
        );
        per_robot_step.insert(
            "telemetry_bytes_sent".into(),
            sum(&|r| r.telemetry_bytes as f64) / robot_steps,
        );
        let controller = sum(&|r| r.controller_cpu_s);
        let process = sum(&|r| r.process_cpu_s);
        let mut cpu = BTreeMap::new();
        cpu.insert("controller_s".into(), controller);
        cpu.insert("process_s".into(), process);
        cpu.insert(
            "not_controller_share".into(),
            if process > 0.0 {
                (process - controller) / process
            } else {
                0.0
            },
        );
        SwarmReport {
            scenario: self.prepared.scenario.name.clone(),
            settings,
            rounds: horizon,
            rounds_completed: (
                finished.iter().copied().min().unwrap_or(0),
                finished.iter().copied().max().unwrap_or(0),
            ),
            wall_time_s,
            robots,
            events,
            round_latency,
            per_robot_step,
            cpu,
        }
    }
}

impl SwarmSettings {
    /// The settings' mode name and period from a [`Mode`].
    pub fn mode_fields(mode: Mode) -> (String, Option<u64>) {
        match mode {
            Mode::Lockstep => ("lockstep".into(), None),
            Mode::Async { period_ms } => ("async".into(), Some(period_ms)),
        }
    }
}
