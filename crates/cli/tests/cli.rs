//! The `ladybug` program as a user runs it: every subcommand, every documented error,
//! determinism (including across thread counts) and atomic output.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn ladybug(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ladybug"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit 2 with exactly one line on stderr that mentions `needle`.
fn assert_input_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let err = stderr(o);
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected, got: {err}"
    );
    assert!(err.contains(needle), "{err:?} should mention {needle:?}");
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn short_scenario(extra_robots: &str) -> String {
    format!(
        r#"name = "tiny"
region = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
[robots]
{extra_robots}
[density]
kind = "gaussian-mixture"
gaussians = [{{ mean = [0.3, 0.3], sigma = 0.2, weight = 1.0 }}]
[controller]
k = 1.0
f = 5.0
sign-seed = 3
[integrator]
kind = "euler"
dt = 0.01
duration = 0.2
record-every = 5
"#
    )
}

#[test]
fn scenarios_lists_and_shows_builtins() {
    let o = ladybug(&["scenarios"]);
    assert!(o.status.success());
    for name in [
        "nonadaptive-basic",
        "nonadaptive-ladybug",
        "adaptive-basic",
        "adaptive-ladybug",
    ] {
        assert!(stdout(&o).contains(name));
    }
    let o = ladybug(&["scenarios", "show", "adaptive-ladybug"]);
    assert!(o.status.success());
    // The printed TOML is a valid scenario: run it from a file, shortened.
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.toml", &stdout(&o));
    let out = dir.path().join("o");
    let r = ladybug(&[
        "run",
        &path,
        "--duration",
        "0.1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_input_error(&ladybug(&["scenarios", "show", "no-such"]), "no-such");
}

#[test]
fn run_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = ladybug(&[
        "run",
        "adaptive-ladybug",
        "--duration",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Not a terminal: no progress output at all.
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    for f in [
        "summary.json",
        "metrics.csv",
        "trajectories.csv",
        "configuration.svg",
        "configuration.png",
        "position-error.png",
        "lyapunov.png",
        "explored.png",
        "persistent-excitation.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let r = &s["adaptive-ladybug"];
    for key in [
        "robots",
        "steps",
        "dt",
        "duration",
        "exploration_gains",
        "final_cost",
        "final_mean_true_error",
        "min_explored_fraction",
        "final_lyapunov",
        "final_mean_estimated_error",
        "final_parameter_error",
        "min_pe_eigenvalue",
        "pe_robots",
    ] {
        assert!(!r[key].is_null(), "summary lacks {key}");
    }
    assert_eq!(r["robots"], 10);
    assert_eq!(r["steps"], 30);
    assert_eq!(r["exploration_gains"].as_array().unwrap().len(), 10);
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    // Records at t = 0 and every 10 steps: 0, 0.1, 0.2, 0.3.
    assert_eq!(csv.lines().count(), 1 + 4);
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
    let traj = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    assert_eq!(traj.lines().count(), 1 + 4 * 10);
    let png = std::fs::read(out.join("configuration.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn run_options_override_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = ladybug(&[
        "run",
        "nonadaptive-ladybug",
        "--robots",
        "25",
        "--dt",
        "0.005",
        "--duration",
        "0.1",
        "--integrator",
        "rk4",
        "--seed",
        "9",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["nonadaptive-ladybug"]["robots"], 25);
    assert_eq!(s["nonadaptive-ladybug"]["steps"], 20);
}

#[test]
fn runs_are_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "s.toml", &short_scenario("count = 6\nseed = 4"));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for out in [&a, &b] {
        let o = ladybug(&["run", &scenario, "--quiet", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for f in [
        "summary.json",
        "metrics.csv",
        "trajectories.csv",
        "configuration.svg",
        "configuration.png",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between identical runs"
        );
    }
}

#[test]
fn reproduce_is_identical_for_any_thread_count() {
    // Two runs: one thread with the figures, two threads with `--figures none`. Their
    // summaries must be the same bytes: that covers both the thread count and the figures
    // (neither may change a number); either difference alone fails the comparison.
    let dir = tempfile::tempdir().unwrap();
    // `ladybug reproduce --seeds 2 <extra> --out <out>` on `threads` threads.
    let reproduce = |out: &Path, threads: &str, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_ladybug"))
            .args(["reproduce", "--seeds", "2"])
            .args(extra)
            .args(["--out", out.to_str().unwrap()])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap()
    };
    let one = dir.path().join("1");
    let o = reproduce(&one, "1", &["--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = std::fs::read(one.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&summary).unwrap();
    for name in [
        "nonadaptive-basic",
        "nonadaptive-ladybug",
        "adaptive-basic",
        "adaptive-ladybug",
    ] {
        assert_eq!(v[name]["seeds"].as_array().unwrap().len(), 2);
    }
    assert!(one.join("report.md").is_file());
    assert!(
        one.join("figures/adaptive-ladybug-configuration.png")
            .is_file()
    );
    let report = std::fs::read_to_string(one.join("report.md")).unwrap();
    assert!(report.contains("## Figures"));
    assert!(stdout(&o).is_empty(), "--quiet printed: {}", stdout(&o));

    let two = dir.path().join("2");
    let o = reproduce(&two, "2", &["--figures", "none"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // No figures, a report without them, and the headline on stdout.
    assert!(!two.join("figures").exists());
    let report = std::fs::read_to_string(two.join("report.md")).unwrap();
    assert!(report.contains("| final cost H |") && !report.contains("## Figures"));
    for name in ["nonadaptive-basic", "adaptive-ladybug", "report.md"] {
        assert!(stdout(&o).contains(name), "{}", stdout(&o));
    }
    assert!(
        std::fs::read(two.join("summary.json")).unwrap() == summary,
        "summary.json differs between 1 thread with figures and 2 threads without"
    );
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_input_error(&ladybug(&["run", "no-such-scenario"]), "no-such-scenario");
    let p = write(
        d,
        "unknown.toml",
        &(short_scenario("count = 3") + "\nbogus = 1\n"),
    );
    assert_input_error(&ladybug(&["run", &p]), "bogus");
    assert_input_error(
        &ladybug(&["run", "nonadaptive-basic", "--dt=-0.1"]),
        "integrator.dt",
    );
    assert_input_error(
        &ladybug(&["run", "nonadaptive-ladybug", "--dt", "0.05"]),
        "integrator.dt",
    );
    assert_input_error(
        &ladybug(&["run", "nonadaptive-basic", "--duration", "0"]),
        "integrator.duration",
    );
    assert_input_error(
        &ladybug(&["run", "nonadaptive-basic", "--robots", "0"]),
        "robots",
    );
    let p = write(
        d,
        "outside.toml",
        &short_scenario("positions = [[0.5, 0.5], [1.5, 0.2]]"),
    );
    assert_input_error(&ladybug(&["run", &p]), "robots.positions[1]");
    let p = write(
        d,
        "same.toml",
        &short_scenario("positions = [[0.5, 0.5], [0.5, 0.5]]"),
    );
    assert_input_error(
        &ladybug(&["run", &p]),
        "robots.positions[0] and robots.positions[1]",
    );
    let p = write(
        d,
        "nan.toml",
        &short_scenario("positions = [[0.5, nan], [0.2, 0.2]]"),
    );
    assert_input_error(&ladybug(&["run", &p]), "robots.positions[0]");
    let p = write(
        d,
        "nonconvex.toml",
        &short_scenario("count = 3").replace(
            "[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]",
            "[[0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [1.0, 1.0], [0.0, 1.0]]",
        ),
    );
    assert_input_error(&ladybug(&["run", &p]), "region");
    let p = write(
        d,
        "sigma.toml",
        &short_scenario("count = 3").replace("sigma = 0.2", "sigma = -0.2"),
    );
    assert_input_error(&ladybug(&["run", &p]), "density.gaussians[0].sigma");
    let p = write(
        d,
        "k.toml",
        &short_scenario("count = 3").replace("k = 1.0", "k = 0.0"),
    );
    assert_input_error(&ladybug(&["run", &p]), "controller.k");
    // Adaptive: true parameters below a_min, non-positive gamma.
    let show = stdout(&ladybug(&["scenarios", "show", "adaptive-basic"]));
    let p = write(
        d,
        "amin.toml",
        &show.replace("parameters = [0.1,", "parameters = [0.05,"),
    );
    assert!(
        std::fs::read_to_string(&p).unwrap().contains("[0.05,"),
        "the edit must apply"
    );
    assert_input_error(&ladybug(&["run", &p]), "density.parameters[0]");
    let p = write(d, "gamma.toml", &show.replace("gamma = 5.0", "gamma = 0.0"));
    assert_input_error(&ladybug(&["run", &p]), "adaptation.gamma");
    // Usage errors: one line too, exit 2.
    assert_input_error(&ladybug(&["run"]), "SCENARIO");
    assert_input_error(&ladybug(&["frobnicate"]), "frobnicate");
    assert_input_error(
        &ladybug(&["run", "nonadaptive-basic", "--dt", "fast"]),
        "--dt",
    );
}

#[test]
fn cells_reports_the_partition() {
    let input = r#"{"region": [[0,0],[1,0],[1,1],[0,1]], "positions": [[0.2,0.2],[0.8,0.3],[0.4,0.9]],
        "density": {"kind": "gaussian-mixture", "offset": 0.5, "gaussians": [{"mean": [0.3, 0.4], "sigma": 0.18, "weight": 100}]}}"#;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ladybug"))
        .args(["cells", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(child.stdin.as_mut().unwrap(), input.as_bytes()).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 3);
    let mut area = 0.0;
    let mut cost = 0.0;
    let sigma: f64 = 0.18;
    let norm = 100.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    for c in cells {
        area += c["area"].as_f64().unwrap();
        cost += c["cost"].as_f64().unwrap();
        let verts: Vec<ladybug_geometry_point::P> = c["vertices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| ladybug_geometry_point::P::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
            .collect();
        // Counter-clockwise.
        let twice: f64 = (0..verts.len())
            .map(|k| {
                let (a, b) = (verts[k], verts[(k + 1) % verts.len()]);
                a.x * b.y - b.x * a.y
            })
            .sum();
        assert!(twice > 0.0);
        // Mass against the exact Gaussian oracle (offset · area + weight · exact Gaussian mass).
        let exact = 0.5 * c["area"].as_f64().unwrap()
            + norm
                * ladybug_testkit::gaussian_exact::mass(
                    &verts,
                    ladybug_geometry_point::P::new(0.3, 0.4),
                    sigma,
                );
        let mass = c["mass"].as_f64().unwrap();
        // "a relative accuracy of 1e-10 or better": the default tolerance (auto) is 1e-10.
        assert!(
            ((mass - exact) / exact).abs() < 1e-10,
            "mass {mass} vs exact {exact}"
        );
    }
    assert!((area - 1.0).abs() < 1e-14);
    assert!((cost - v["cost"].as_f64().unwrap()).abs() <= 1e-12 * cost);
    assert_eq!(cells[2]["neighbors"], serde_json::json!([0, 1]));
    // Bad input: a robot outside Q, malformed JSON.
    let p = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(p.path(), input.replace("[0.4,0.9]", "[1.4,0.9]")).unwrap();
    assert_input_error(
        &ladybug(&["cells", p.path().to_str().unwrap()]),
        "positions",
    );
    std::fs::write(p.path(), "{not json").unwrap();
    assert_input_error(&ladybug(&["cells", p.path().to_str().unwrap()]), "");
}

#[test]
fn output_is_written_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    std::fs::create_dir_all(out.join("summary.json")).unwrap(); // a directory where a file must go
    let scenario = write(dir.path(), "s.toml", &short_scenario("count = 4\nseed = 1"));
    let o = ladybug(&["run", &scenario, "--quiet", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    // Nothing half-written: only the blocking directory is there (no temporary files).
    let entries: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("summary.json")]);
}

/// Exit status 1 when the environment fails: an output directory that cannot be created,
/// standard output that cannot be written. The message is one line naming the path.
#[test]
fn environment_failures_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "plain-file", "x");
    let o = ladybug(&[
        "run",
        "nonadaptive-basic",
        "--duration",
        "0.02",
        "--quiet",
        "--out",
        &format!("{file}/sub"),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot create"), "{}", stderr(&o));
    #[cfg(target_os = "linux")]
    {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_ladybug"))
            .args(["scenarios", "show", "adaptive-ladybug"])
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("standard output"), "{}", stderr(&o));
    }
}

/// Output files get the mode of any new file under the caller's umask (`0666 & !umask`),
/// not the `0600` of the temporary file they are written to; directories likewise.
#[cfg(unix)]
#[test]
fn outputs_honour_the_umask() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    for (umask, file_mode, dir_mode) in [("022", 0o644, 0o755), ("027", 0o640, 0o750)] {
        let out = dir.path().join(umask);
        let o = Command::new("/bin/sh")
            .args(["-c", &format!("umask {umask} && exec \"$0\" \"$@\"")])
            .arg(env!("CARGO_BIN_EXE_ladybug"))
            .args(["run", "nonadaptive-basic", "--duration", "0.05", "--quiet"])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&out), dir_mode, "umask {umask}: the directory");
        let mut files = 0;
        for e in std::fs::read_dir(&out).unwrap() {
            let p = e.unwrap().path();
            assert_eq!(mode(&p), file_mode, "umask {umask}: {}", p.display());
            files += 1;
        }
        assert_eq!(files, 3 + 2 * 4, "summary, two CSVs, four figures twice");
    }
}

/// Unless --quiet, `run` and `reproduce` end by saying where the outputs went and the
/// headline numbers; --figures picks the figure files (none: no figure at all).
#[test]
fn runs_report_what_they_wrote_and_figures_choose_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let o = ladybug(&[
        "run",
        "adaptive-ladybug",
        "--duration",
        "0.2",
        "--figures",
        "png",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let s = &summary["adaptive-ladybug"];
    // The printed numbers are the summary's (to the printed precision).
    for needle in [
        out.to_str().unwrap().to_string(),
        format!("final H = {:.4e}", s["final_cost"].as_f64().unwrap()),
        format!("final V = {:.4e}", s["final_lyapunov"].as_f64().unwrap()),
        format!("PE robots {} of 10", s["pe_robots"].as_f64().unwrap()),
        format!(
            "least explored area {:.2}% of Q",
            100.0 * s["min_explored_fraction"].as_f64().unwrap()
        ),
    ] {
        assert!(text.contains(&needle), "{text:?} lacks {needle:?}");
    }
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let listed = names(&out);
    assert!(listed.iter().all(|f| !f.ends_with(".svg")), "{listed:?}");
    assert_eq!(listed.iter().filter(|f| f.ends_with(".png")).count(), 5);
    // --quiet: nothing on stdout; --figures none: only the data files.
    let bare = dir.path().join("b");
    let o = ladybug(&[
        "run",
        "nonadaptive-basic",
        "--duration",
        "0.05",
        "--figures",
        "none",
        "--quiet",
        "--out",
        bare.to_str().unwrap(),
    ]);
    assert!(o.status.success() && o.stdout.is_empty(), "{}", stdout(&o));
    assert_eq!(
        names(&bare),
        ["metrics.csv", "summary.json", "trajectories.csv"]
    );
    assert_input_error(
        &ladybug(&["run", "nonadaptive-basic", "--figures", "gif"]),
        "--figures",
    );
}

mod ladybug_geometry_point {
    pub type P = nalgebra::Point2<f64>;
}
