//! `ladybug robot` (one robot process) and `ladybug swarm` (N robot processes on
//! 127.0.0.1, observed, with deaths and freezes), over Zenoh. Built with the `swarm`
//! feature; without it both commands say how to build them.

use crate::CliError;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Scheduling of the robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Round k starts when the round-(k−1) states the cell's certificate needs are in.
    Lockstep,
    /// Every robot steps every --period-ms with the latest states it has.
    Async,
}

/// `ladybug robot`.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// A scenario file or a built-in name (every robot of a swarm must be given the same).
    pub scenario: String,
    /// This robot's index i (0-based).
    #[arg(long)]
    pub index: usize,
    /// Robots in the swarm (drawn uniformly in Q from the scenario's robot seed, as `run`).
    #[arg(long)]
    pub robots: Option<usize>,
    /// Exploration-sign seed (and the loss shim's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated time to run (default: the scenario's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Key space: ladybug/<ID>/...
    #[arg(long, default_value = "ladybug")]
    pub swarm_id: String,
    /// Lock-step or asynchronous.
    #[arg(long, value_enum, default_value_t = ModeArg::Lockstep)]
    pub mode: ModeArg,
    /// Asynchronous mode: wall time per step, ms.
    #[arg(long, default_value_t = 20)]
    pub period_ms: u64,
    /// Use only the states of robots within this distance (communication range).
    #[arg(long, allow_negative_numbers = true)]
    pub range: Option<f64>,
    /// Liveliness lease, ms: a frozen robot is dropped after at most two.
    #[arg(long, default_value_t = 1000)]
    pub lease_ms: u64,
    /// Zenoh endpoint to listen on.
    #[arg(long, default_value = "tcp/127.0.0.1:0")]
    pub listen: String,
    /// Zenoh endpoints to dial (one is enough: gossip finds the others).
    #[arg(long)]
    pub connect: Vec<String>,
    /// Injected loss probability of every state message received (seeded shim).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub drop: f64,
    /// Injected delay of every state message received, ms.
    #[arg(long, default_value_t = 0)]
    pub delay_ms: u64,
    /// Started by `ladybug swarm` with this process id: die with it.
    #[arg(long, hide = true)]
    pub supervised: Option<u32>,
}

/// `ladybug swarm`.
#[derive(Debug, Args)]
pub struct SwarmArgs {
    /// A scenario file or a built-in name.
    pub scenario: String,
    /// Robots (processes), drawn uniformly in Q from the scenario's robot seed.
    #[arg(long)]
    pub robots: Option<usize>,
    /// Exploration-sign seed (and the loss shim's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated time.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Output directory (default: out/swarm-<scenario name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Lock-step or asynchronous.
    #[arg(long, value_enum, default_value_t = ModeArg::Lockstep)]
    pub mode: ModeArg,
    /// Asynchronous mode: wall time per step, ms.
    #[arg(long, default_value_t = 20)]
    pub period_ms: u64,
    /// Communication range.
    #[arg(long, allow_negative_numbers = true)]
    pub range: Option<f64>,
    /// Injected loss probability (per state message received).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub drop: f64,
    /// Injected delay, ms.
    #[arg(long, default_value_t = 0)]
    pub delay_ms: u64,
    /// SIGKILL robot I at simulated time T (repeatable): `--kill 3@1.5`.
    #[arg(long, value_name = "I@T")]
    pub kill: Vec<String>,
    /// SIGSTOP robot I at simulated time T (repeatable).
    #[arg(long, value_name = "I@T")]
    pub freeze: Vec<String>,
    /// Liveliness lease, ms.
    #[arg(long, default_value_t = 1000)]
    pub lease_ms: u64,
    /// The observer listens on this TCP port of 127.0.0.1, robot i on PORT + 1 + i.
    #[arg(long, default_value_t = 7447)]
    pub port_base: u16,
    /// Key space: ladybug/<ID>/... (default: swarm-<process id>).
    #[arg(long)]
    pub swarm_id: Option<String>,
    /// Give up after this many seconds of wall time.
    #[arg(long, default_value_t = 600)]
    pub timeout_s: u64,
}

/// Parse `I@T`.
#[cfg_attr(not(feature = "swarm"), allow(dead_code))]
fn parse_event(option: &str, v: &str, robots: usize) -> Result<(usize, f64), CliError> {
    let bad = || CliError::Invalid {
        name: option.to_string(),
        value: v.to_string(),
        requirement: "I@T: a robot index below the robot count, a simulated time >= 0",
    };
    let (i, t) = v.split_once('@').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let t: f64 = t.trim().parse().map_err(|_| bad())?;
    if i >= robots || !(t.is_finite() && t >= 0.0) {
        return Err(bad());
    }
    Ok((i, t))
}

fn invalid(name: &str, value: impl std::fmt::Display, requirement: &'static str) -> CliError {
    CliError::Invalid {
        name: name.to_string(),
        value: value.to_string(),
        requirement,
    }
}

fn check_common(
    robots: Option<usize>,
    drop: f64,
    range: Option<f64>,
    period_ms: u64,
    lease_ms: u64,
) -> Result<(), CliError> {
    if robots == Some(0) {
        return Err(invalid("--robots", 0, "at least 1"));
    }
    if !(0.0..1.0).contains(&drop) {
        return Err(invalid("--drop", drop, "a probability in [0, 1)"));
    }
    if let Some(r) = range
        && !(r.is_finite() && r > 0.0)
    {
        return Err(invalid("--range", r, "positive and finite"));
    }
    if period_ms == 0 {
        return Err(invalid("--period-ms", 0, "at least 1"));
    }
    if lease_ms < 100 {
        return Err(invalid("--lease-ms", lease_ms, "at least 100"));
    }
    Ok(())
}

/// `ladybug robot`.
#[cfg(not(feature = "swarm"))]
pub fn robot(a: RobotArgs) -> Result<(), CliError> {
    check_common(a.robots, a.drop, a.range, a.period_ms, a.lease_ms)?;
    Err(CliError::SwarmNotBuilt)
}

/// `ladybug swarm`.
#[cfg(not(feature = "swarm"))]
pub fn swarm(a: SwarmArgs) -> Result<(), CliError> {
    check_common(a.robots, a.drop, a.range, a.period_ms, a.lease_ms)?;
    Err(CliError::SwarmNotBuilt)
}

#[cfg(feature = "swarm")]
pub use with_transport::{robot, swarm};

#[cfg(feature = "swarm")]
mod with_transport {
    use super::invalid;
    use super::{ModeArg, RobotArgs, SwarmArgs, check_common, parse_event};
    use crate::CliError;
    use ladybug_cli::InternalError;
    use ladybug_cli::figures::{self, FigureError, Formats, YAxis};
    use ladybug_cli::outputs::{RunSummary, metrics_csv, to_json, write_atomic, write_figure};
    use ladybug_cli::run::load_scenario;
    use ladybug_runtime::net::{NetConfig, RobotOptions, SwarmOptions, run_robot, run_swarm};
    use ladybug_runtime::{
        Mode, NodeOptions, Observed, RobotKnowledge, RuntimeError, SwarmSettings,
        install_signal_flags,
    };
    use ladybug_simulator::{Overrides, Prepared};
    use serde_json::Map;
    use std::path::{Path, PathBuf};
    use std::process::{Command, Stdio};
    use std::time::Duration;

    fn failure(e: RuntimeError) -> CliError {
        match e {
            RuntimeError::Unsupported { .. }
            | RuntimeError::InvalidOption { .. }
            | RuntimeError::Scenario(_) => CliError::RuntimeInput(e),
            other => CliError::Runtime(other),
        }
    }

    fn prepare(
        scenario: &str,
        robots: Option<usize>,
        seed: Option<u64>,
        duration: Option<f64>,
    ) -> Result<Prepared, CliError> {
        let o = Overrides {
            seed,
            robots,
            duration,
            ..Overrides::default()
        };
        load_scenario(scenario)?
            .with_overrides(&o)
            .prepare()
            .map_err(|source| CliError::Scenario {
                origin: scenario.to_string(),
                source,
            })
    }

    fn mode(m: ModeArg, period_ms: u64) -> Mode {
        match m {
            ModeArg::Lockstep => Mode::Lockstep,
            ModeArg::Async => Mode::Async { period_ms },
        }
    }

    /// `ladybug robot`: one robot, its own share of the scenario, the rest over Zenoh.
    pub fn robot(a: RobotArgs) -> Result<(), CliError> {
        check_common(a.robots, a.drop, a.range, a.period_ms, a.lease_ms)?;
        if let Some(parent) = a.supervised
            && !ladybug_runtime::die_with_parent(parent)
        {
            return Err(CliError::Orphaned {
                robot: a.index,
                parent,
            });
        }
        let stop = install_signal_flags().map_err(failure)?;
        let p = prepare(&a.scenario, a.robots, a.seed, a.duration)?;
        let know = RobotKnowledge::from_prepared(&p, a.index).map_err(failure)?;
        let m = mode(a.mode, a.period_ms);
        // Asynchronous mode trusts a state for one lease as a candidate, then only as a
        // bound (a frozen robot is dropped by liveliness within two leases).
        let max_age = (a.lease_ms / a.period_ms).max(1);
        let opts = RobotOptions {
            node: NodeOptions {
                mode: m,
                range: a.range,
                max_age,
            },
            net: NetConfig {
                swarm_id: a.swarm_id,
                listen: vec![a.listen],
                connect: a.connect,
                lease_ms: a.lease_ms,
            },
            drop: a.drop,
            delay: Duration::from_millis(a.delay_ms),
            seed: a.seed.unwrap_or(p.scenario.controller.sign_seed),
            startup: Duration::from_secs(60),
        };
        run_robot(know, &opts, &stop).map_err(failure)
    }

    /// `ladybug swarm`.
    pub fn swarm(a: SwarmArgs) -> Result<(), CliError> {
        check_common(a.robots, a.drop, a.range, a.period_ms, a.lease_ms)?;
        let p = prepare(&a.scenario, a.robots, a.seed, a.duration)?;
        let n = p.positions.len();
        let kills = a
            .kill
            .iter()
            .map(|v| parse_event("--kill", v, n))
            .collect::<Result<Vec<_>, _>>()?;
        let freezes = a
            .freeze
            .iter()
            .map(|v| parse_event("--freeze", v, n))
            .collect::<Result<Vec<_>, _>>()?;
        if usize::from(a.port_base) + n >= 65536 {
            return Err(invalid(
                "--port-base",
                a.port_base,
                "low enough for a port per robot below 65536",
            ));
        }
        // Check the robots can mirror this scenario before starting any.
        RobotKnowledge::from_prepared(&p, 0).map_err(failure)?;
        let stop = install_signal_flags().map_err(failure)?;
        let exe = std::env::current_exe().map_err(CliError::CurrentExe)?;
        let id = a
            .swarm_id
            .clone()
            .unwrap_or_else(|| format!("swarm-{}", std::process::id()));
        let m = mode(a.mode, a.period_ms);
        let (mode_name, period) = SwarmSettings::mode_fields(m);
        let settings = SwarmSettings {
            mode: mode_name,
            period_ms: period,
            robots: n,
            seed: a.seed,
            range: a.range,
            drop: a.drop,
            delay_ms: a.delay_ms,
            lease_ms: a.lease_ms,
            port_base: a.port_base,
            swarm_id: id.clone(),
        };
        let robot_command = {
            let (scenario, id) = (a.scenario.clone(), id.clone());
            let (robots, seed, duration) = (a.robots, a.seed, a.duration);
            let (range, drop, delay, lease, period_ms, port) = (
                a.range,
                a.drop,
                a.delay_ms,
                a.lease_ms,
                a.period_ms,
                a.port_base,
            );
            let mode_arg = match a.mode {
                ModeArg::Lockstep => "lockstep",
                ModeArg::Async => "async",
            };
            Box::new(move |i: usize| {
                let mut c = Command::new(&exe);
                c.arg("robot")
                    .arg(&scenario)
                    .arg("--index")
                    .arg(i.to_string());
                if let Some(r) = robots {
                    c.arg("--robots").arg(r.to_string());
                }
                if let Some(s) = seed {
                    c.arg("--seed").arg(s.to_string());
                }
                if let Some(d) = duration {
                    c.arg("--duration").arg(d.to_string());
                }
                if let Some(r) = range {
                    c.arg("--range").arg(r.to_string());
                }
                c.args(["--swarm-id", &id, "--mode", mode_arg])
                    .args(["--period-ms", &period_ms.to_string()])
                    .args(["--lease-ms", &lease.to_string()])
                    .args(["--drop", &drop.to_string()])
                    .args(["--delay-ms", &delay.to_string()])
                    .arg("--listen")
                    .arg(format!("tcp/127.0.0.1:{}", u32::from(port) + 1 + i as u32))
                    .arg("--connect")
                    .arg(format!("tcp/127.0.0.1:{port}"));
                // Robot i dials the observer and every robot started before it: a full
                // mesh by construction (gossip alone left some pairs unlinked on a loaded
                // machine, and peers do not relay for each other).
                for j in 0..i {
                    c.arg("--connect")
                        .arg(format!("tcp/127.0.0.1:{}", u32::from(port) + 1 + j as u32));
                }
                c.arg("--supervised")
                    .arg(std::process::id().to_string())
                    .stdin(Stdio::null())
                    .stdout(Stdio::null());
                c
            })
        };
        let opts = SwarmOptions {
            settings,
            mode: m,
            kills,
            freezes,
            robot_command,
            startup: Duration::from_secs(30 + n as u64),
            timeout: Duration::from_secs(a.timeout_s),
        };
        let name = p.scenario.name.clone();
        let observed = run_swarm(p, opts, &stop).map_err(failure)?;
        let out = a
            .out
            .unwrap_or_else(|| PathBuf::from("out").join(format!("swarm-{name}")));
        write_outputs(&observed, &out)
    }

    fn fig_err(name: &str) -> impl FnOnce(FigureError) -> CliError + '_ {
        move |source| {
            CliError::Internal(InternalError::Figure {
                name: name.to_string(),
                source,
            })
        }
    }

    /// The outputs of `ladybug run` from what was observed, `metrics.csv` with two more
    /// columns, and `swarm.json`.
    fn write_outputs(o: &Observed, out: &Path) -> Result<(), CliError> {
        let run = &o.run;
        let mut summary = Map::new();
        summary.insert(
            run.scenario.clone(),
            serde_json::to_value(RunSummary::of(run))
                .map_err(|e| CliError::Internal(InternalError::Serialize(e)))?,
        );
        write_atomic(&out.join("summary.json"), to_json(&summary)?.as_bytes())?;
        // `run`'s columns, then robots_alive and own_cells_area.
        let base = metrics_csv(run);
        let mut csv = String::with_capacity(base.len() + 40 * o.extras.len());
        for (k, line) in base.lines().enumerate() {
            csv.push_str(line);
            if k == 0 {
                csv.push_str(",robots_alive,own_cells_area\n");
            } else {
                let e = &o.extras[k - 1];
                csv.push_str(&format!(",{},{:e}\n", e.robots_alive, e.own_cells_area));
            }
        }
        write_atomic(&out.join("metrics.csv"), csv.as_bytes())?;
        let mut traj = String::from("time,robot,x,y\n");
        for ((r, row), alive) in run.records.iter().zip(&run.trajectory).zip(&o.alive) {
            for (i, q) in row.iter().enumerate() {
                if alive[i] {
                    traj.push_str(&format!("{},{},{},{}\n", r.time, i, q[0], q[1]));
                }
            }
        }
        write_atomic(&out.join("trajectories.csv"), traj.as_bytes())?;
        write_atomic(&out.join("swarm.json"), to_json(&o.report)?.as_bytes())?;
        let title = format!(
            "{} ({} robots, {})",
            run.scenario, run.robots, o.report.settings.mode
        );
        write_figure(
            out,
            "configuration",
            &figures::configuration(run, &title, Formats::All).map_err(fig_err("configuration"))?,
            Formats::All,
        )?;
        let series = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            run.records
                .iter()
                .enumerate()
                .map(|(k, r)| (r.time, f(k)))
                .collect()
        };
        let cost = series(&|k| run.records[k].cost);
        write_figure(
            out,
            "cost",
            &figures::time_series(
                "Cost H (observed)",
                "H",
                &[("H".into(), cost)],
                YAxis::Log,
                Formats::All,
            )
            .map_err(fig_err("cost"))?,
            Formats::All,
        )?;
        let area = series(&|k| o.extras[k].own_cells_area);
        write_figure(
            out,
            "own-cells-area",
            &figures::time_series(
                "Sum of the areas of the cells the robots computed themselves",
                "area",
                &[("own cells".into(), area)],
                YAxis::Linear,
                Formats::All,
            )
            .map_err(fig_err("own-cells-area"))?,
            Formats::All,
        )?;
        Ok(())
    }
}
