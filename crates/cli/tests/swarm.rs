//! `ladybug swarm` and `ladybug robot` as real processes on 127.0.0.1: lock-step against
//! `ladybug run`, loss and delay, asynchronous mode, deaths and freezes, interruption.
//!
//! Every test uses its own fixed port range, runs one swarm at a time (a lock: the
//! machine has two cores), bounds every wait, and kills what it started even when it
//! fails (the guard's `Drop`; the robots die with their swarm by `PR_SET_PDEATHSIG`);
//! each ends by checking that no process of its swarm id is left.
#![cfg(feature = "swarm")]
// `robots_alive` is read from the CSV as f64: small integers, compared exactly.
#![allow(clippy::float_cmp)]

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

/// A spawned swarm, SIGKILLed on drop if still running (its robots then die with it).
struct Guard(Option<Child>);

impl Guard {
    fn child(&mut self) -> &mut Child {
        self.0
            .as_mut()
            .expect("the child is held until the guard is dropped")
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(c) = &mut self.0 {
            if let Ok(None) = c.try_wait() {
                let _ = c.kill();
            }
            let _ = c.wait();
        }
    }
}

/// Processes whose command line holds `needle` (the swarm id), from /proc.
fn processes_with(needle: &str) -> Vec<u32> {
    let mut out = Vec::new();
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return out;
    };
    for e in dir.flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else {
            continue;
        };
        if pid == std::process::id() {
            continue;
        }
        if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd);
            let args: Vec<&str> = cmd.split('\0').collect();
            // `ladybug robot … --swarm-id <needle> …`
            if args.get(1) == Some(&"robot") && args.contains(&needle) {
                out.push(pid);
            }
        }
    }
    out
}

/// No robot of `id` is left (they may take a moment to be reaped by the kernel).
fn assert_no_robots_left(id: &str) {
    let t0 = Instant::now();
    while !processes_with(id).is_empty() && t0.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(
        processes_with(id).is_empty(),
        "robot processes left behind: {:?}",
        processes_with(id)
    );
}

/// Run `ladybug swarm …` (with its own swarm id), bounded by `limit`.
fn swarm(id: &str, args: &[&str], limit: Duration) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_ladybug"))
        .arg("swarm")
        .args(args)
        .args(["--swarm-id", id, "--timeout-s", "25"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut g = Guard(Some(child));
    let t0 = Instant::now();
    while g.child().try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < limit, "ladybug swarm took over {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = g.0.take().unwrap().wait_with_output().unwrap();
    assert_no_robots_left(id);
    out
}

fn ladybug(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ladybug"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "status {:?}, stderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `trajectories.csv` as (time bits, robot) -> (x, y).
fn trajectories(dir: &Path) -> BTreeMap<(u64, usize), (f64, f64)> {
    let text = std::fs::read_to_string(dir.join("trajectories.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let t: f64 = f[0].parse().unwrap();
            (
                ((t * 1e6).round() as u64, f[1].parse().unwrap()),
                (f[2].parse().unwrap(), f[3].parse().unwrap()),
            )
        })
        .collect()
}

/// `metrics.csv` as column name -> values.
fn metrics(dir: &Path) -> BTreeMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: BTreeMap<String, Vec<f64>> = names.iter().map(|n| (n.clone(), vec![])).collect();
    for l in lines {
        for (n, v) in names.iter().zip(l.split(',')) {
            cols.get_mut(n).unwrap().push(v.parse().unwrap_or(f64::NAN));
        }
    }
    cols
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The lock-step cases as processes: the trajectories of `ladybug run`, within
/// 1e-9 (measured: rounding level; see crates/runtime/tests/lockstep.rs for why).
#[test]
fn lockstep_processes_match_run() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    for (k, (name, t)) in [
        ("nonadaptive-basic", "3"),
        ("adaptive-basic", "2"),
        ("nonadaptive-ladybug", "0.05"),
    ]
    .into_iter()
    .enumerate()
    {
        let (a, b) = (
            dir.path().join(format!("s{k}")),
            dir.path().join(format!("r{k}")),
        );
        let port = (17400 + 20 * k).to_string();
        let o = swarm(
            &format!("t-lockstep-{k}-{}", std::process::id()),
            &[
                name,
                "--duration",
                t,
                "--port-base",
                &port,
                "--out",
                a.to_str().unwrap(),
            ],
            Duration::from_secs(30),
        );
        ok(&o);
        ok(&ladybug(&[
            "run",
            name,
            "--duration",
            t,
            "--out",
            b.to_str().unwrap(),
            "--quiet",
        ]));
        let (sw, run) = (trajectories(&a), trajectories(&b));
        assert_eq!(sw.len(), run.len(), "{name}");
        let worst = sw
            .iter()
            .map(|(key, p)| {
                let q = run[key];
                (p.0 - q.0).abs().max((p.1 - q.1).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst <= 1e-9, "{name}: {worst:e}");
        for f in [
            "summary.json",
            "metrics.csv",
            "swarm.json",
            "configuration.png",
        ] {
            assert!(a.join(f).exists(), "{f}");
        }
        let s = json(&a.join("swarm.json"));
        assert_eq!(s["robots"].as_array().unwrap().len(), 10);
    }
}

/// Loss and delay slow lock-step down but do not change it (re-queries recover every
/// lost state).
#[test]
fn loss_and_delay_do_not_change_lockstep() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("clean"), dir.path().join("lossy"));
    let common = ["nonadaptive-basic", "--robots", "8", "--duration", "0.5"];
    let clean_id = format!("t-clean-{}", std::process::id());
    let o = swarm(
        &clean_id,
        &[
            &common[..],
            &["--port-base", "17500", "--out", a.to_str().unwrap()],
        ]
        .concat(),
        Duration::from_secs(30),
    );
    ok(&o);
    let lossy_id = format!("t-lossy-{}", std::process::id());
    let o = swarm(
        &lossy_id,
        &[
            &common[..],
            &["--drop", "0.3", "--delay-ms", "5", "--port-base", "17520"],
            &["--out", b.to_str().unwrap()],
        ]
        .concat(),
        Duration::from_secs(30),
    );
    ok(&o);
    assert_eq!(trajectories(&a), trajectories(&b));
    let s = json(&b.join("swarm.json"));
    let robots = s["robots"].as_array().unwrap();
    let dropped: u64 = robots.iter().map(|r| r["dropped"].as_u64().unwrap()).sum();
    let queries: u64 = robots
        .iter()
        .map(|r| r["queries_sent"].as_u64().unwrap())
        .sum();
    let received: u64 = robots
        .iter()
        .map(|r| r["messages_received"].as_u64().unwrap())
        .sum();
    assert!(
        dropped > 0 && queries > 0,
        "dropped {dropped}, queries {queries}"
    );
    // 30% of the received states dropped, within 5 standard deviations of Binomial(n, 0.3).
    let rate = dropped as f64 / received as f64;
    let sd = (0.21 / received as f64).sqrt();
    assert!((rate - 0.3).abs() < 5.0 * sd, "drop rate {rate}");
}

/// The asynchronous case: 8 robots, 30% loss, a delay of three periods; the final
/// H within 2% of the lock-step run's (= `ladybug run`'s) at the same duration (t = 5,
/// as the done-means command).
#[test]
fn async_with_loss_and_delay_ends_near_lockstep() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("async"), dir.path().join("run"));
    let id = format!("t-async-{}", std::process::id());
    let o = swarm(
        &id,
        &[
            "nonadaptive-basic",
            "--robots",
            "8",
            "--duration",
            "5",
            "--mode",
            "async",
            "--period-ms",
            "10",
            "--drop",
            "0.3",
            "--delay-ms",
            "30",
            "--port-base",
            "17540",
            "--out",
            a.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    ok(&o);
    ok(&ladybug(&[
        "run",
        "nonadaptive-basic",
        "--robots",
        "8",
        "--duration",
        "5",
        "--quiet",
        "--out",
        b.to_str().unwrap(),
    ]));
    let h = |d: &Path| {
        json(&d.join("summary.json"))["nonadaptive-basic"]["final_cost"]
            .as_f64()
            .unwrap()
    };
    let (ha, hl) = (h(&a), h(&b));
    assert!(
        ((ha - hl) / hl).abs() < 0.02,
        "async H {ha} vs lock-step {hl}"
    );
    let m = metrics(&a);
    assert!(m["robots_alive"].iter().all(|&n| n == 8.0));
}

/// A SIGKILL in lock-step: every survivor notices within 0.5 s; from the round after the
/// survivors' first round without the dead robot, H never increases (Theorem 1 for n − 1
/// robots) and the cells the robots computed tile Q (own_cells_area = area(Q) = 1).
#[test]
fn a_death_in_lockstep_is_noticed_and_recovered() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("basic.toml");
    let text = String::from_utf8(ladybug(&["scenarios", "show", "nonadaptive-basic"]).stdout)
        .unwrap()
        .replace("record-every = 10", "record-every = 1");
    assert!(text.contains("record-every = 1\n"));
    std::fs::write(&scenario, text).unwrap();
    let out = dir.path().join("kill");
    let id = format!("t-kill-{}", std::process::id());
    let o = swarm(
        &id,
        &[
            scenario.to_str().unwrap(),
            "--robots",
            "8",
            "--duration",
            "1",
            "--kill",
            "3@0.3",
            "--port-base",
            "17560",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    ok(&o);
    let s = json(&out.join("swarm.json"));
    let ev = &s["events"][0];
    assert_eq!(ev["kind"], "kill");
    let noticed = ev["noticed"].as_array().unwrap();
    assert_eq!(
        noticed.len() + ev["not_noticed"].as_array().unwrap().len(),
        7
    );
    assert_eq!(noticed.len(), 7, "{ev}");
    for n in noticed {
        assert!(n["after_s"].as_f64().unwrap() < 0.5, "{n}");
    }
    let m = metrics(&out);
    let alive = &m["robots_alive"];
    let first = alive
        .iter()
        .position(|&n| n == 7.0)
        .expect("a round with 7 robots");
    assert!(
        alive[first..].iter().all(|&n| n == 7.0),
        "robots alive from round {first}: {:?}",
        &alive[first..]
    );
    let (h, area) = (&m["cost"], &m["own_cells_area"]);
    // Before the round of the kill the 8 cells tile Q too. From that round to the round
    // before the survivors' first without the dead robot, the dead robot still reported
    // its cell, but a survivor may have dropped its last state while it was still in
    // flight (Zenoh orders the liveliness token's deletion against no publication: seen
    // under load in 2 runs of 30, sums of 1.03 and 1.05; docs/distributed.md) and
    // computed a larger cell than the others: the cells may overlap, but a cell from a
    // subset of the states contains the true one, so they never leave a gap. (At `first` the dead robot no longer
    // reports, and survivors that still used its last state leave its cell uncovered: a
    // gap there is expected, and that round is checked by neither assertion.)
    let killed = usize::try_from(ev["round"].as_u64().expect("the kill's round")).unwrap();
    assert!(
        killed <= first,
        "killed at round {killed}, first without it {first}"
    );
    assert!(
        area[..killed].iter().all(|a| (a - 1.0).abs() < 1e-9),
        "before the kill round {killed}: {:?}",
        &area[..killed]
    );
    assert!(
        area[killed..first].iter().all(|&a| a >= 1.0 - 1e-9),
        "a gap while the dead robot still reported: {:?}",
        &area[killed..first]
    );
    for k in first + 1..h.len() {
        // One Euler step of dt = 0.01 lowers H by about dt Σ M k |e|^2 (eq. 9); the
        // relative 1e-12 allows for the rounding of H's quadrature (1e-16 per cell term).
        assert!(
            h[k] <= h[k - 1] * (1.0 + 1e-12),
            "H rose at row {k}: {} -> {}",
            h[k - 1],
            h[k]
        );
        assert!(
            (area[k] - 1.0).abs() < 1e-9,
            "own_cells_area {} at row {k}",
            area[k]
        );
    }
    assert!(first + 10 < h.len());
}

/// A SIGSTOP in asynchronous mode: the survivors notice within two leases and finish.
#[test]
fn a_freeze_in_async_is_noticed_within_two_leases() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("freeze");
    let id = format!("t-freeze-{}", std::process::id());
    let o = swarm(
        &id,
        &[
            "nonadaptive-basic",
            "--robots",
            "6",
            "--duration",
            "1.5",
            "--mode",
            "async",
            "--period-ms",
            "10",
            "--freeze",
            "2@0.2",
            "--lease-ms",
            "400",
            "--port-base",
            "17580",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    ok(&o);
    let s = json(&out.join("swarm.json"));
    let ev = &s["events"][0];
    assert_eq!(ev["kind"], "freeze");
    let noticed = ev["noticed"].as_array().unwrap();
    assert_eq!(noticed.len(), 5, "{ev}");
    for n in noticed {
        assert!(n["after_s"].as_f64().unwrap() < 0.8, "{n}");
    }
    assert_eq!(s["robots"][2]["status"], "frozen");
    let m = metrics(&out);
    assert_eq!(*m["robots_alive"].last().unwrap(), 5.0);
}

/// SIGTERM to the swarm ends it and every robot; SIGKILL to the swarm ends every robot too
/// (the parent-death signal). The exit status is 1 (not a success, not bad input).
#[test]
fn interrupted_swarms_leave_no_robots() {
    let _s = serial();
    for (k, sig) in [("term", "-TERM"), ("kill", "-KILL")] {
        let id = format!("t-int-{k}-{}", std::process::id());
        let dir = tempfile::tempdir().unwrap();
        let port = if k == "term" { "17600" } else { "17620" };
        let child = Command::new(env!("CARGO_BIN_EXE_ladybug"))
            .args([
                "swarm",
                "nonadaptive-basic",
                "--robots",
                "4",
                "--duration",
                "1000",
            ])
            .args(["--port-base", port, "--swarm-id", &id, "--timeout-s", "25"])
            .arg("--out")
            .arg(dir.path())
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut g = Guard(Some(child));
        let t0 = Instant::now();
        while processes_with(&id).len() < 4 {
            assert!(
                t0.elapsed() < Duration::from_secs(15),
                "the robots did not start"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_millis(500));
        let st = Command::new("kill")
            .args([sig, &g.child().id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let t0 = Instant::now();
        while g.child().try_wait().unwrap().is_none() {
            assert!(
                t0.elapsed() < Duration::from_secs(10),
                "the swarm did not end"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        let status = g.child().try_wait().unwrap().unwrap();
        if k == "term" {
            assert_eq!(status.code(), Some(1));
        }
        drop(g);
        assert_no_robots_left(&id);
        assert!(!dir.path().join("summary.json").exists());
    }
}

/// A port in use is an environment failure: exit 1, one line naming it, nothing left.
#[test]
fn a_port_in_use_fails_cleanly() {
    let _s = serial();
    let _held = std::net::TcpListener::bind("127.0.0.1:17640").unwrap();
    let id = format!("t-port-{}", std::process::id());
    let dir = tempfile::tempdir().unwrap();
    let o = swarm(
        &id,
        &[
            "nonadaptive-basic",
            "--robots",
            "3",
            "--duration",
            "0.1",
            "--port-base",
            "17640",
            "--out",
            dir.path().to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("17640"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

#[test]
fn bad_swarm_options_are_input_errors() {
    for (args, needle) in [
        (vec!["--kill", "12@1"], "--kill"),
        (vec!["--freeze", "1"], "--freeze"),
        (vec!["--drop", "1.5"], "--drop"),
        (vec!["--range", "-1"], "--range"),
        (vec!["--robots", "0"], "--robots"),
    ] {
        let o = ladybug(
            &[
                &["swarm", "nonadaptive-basic", "--port-base", "17660"],
                &args[..],
            ]
            .concat(),
        );
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{err}");
    }
    // RK4 cannot be distributed (its stages need the neighbours' stage positions).
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("rk4.toml");
    let text = String::from_utf8(ladybug(&["scenarios", "show", "nonadaptive-basic"]).stdout)
        .unwrap()
        .replace("kind = \"euler\"", "kind = \"rk4\"");
    std::fs::write(&s, text).unwrap();
    let o = ladybug(&["swarm", s.to_str().unwrap(), "--port-base", "17660"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("integrator.kind"));
}
