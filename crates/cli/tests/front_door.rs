//! The front door, fuzzed: arbitrary bytes, arbitrary JSON values and TOML documents, and
//! structured near-valid inputs (wrong types, huge and tiny numbers, NaN and infinity
//! spelled every way, empty arrays, oversized arrays) fed to the `cells` parser, the
//! scenario parser and validation (`ladybug run FILE`), and `run`'s overrides.
//!
//! Every case must end, within [`LIMIT`], in either an answer or a bad-input error (exit
//! status 2) with a one-line message — never a panic, never an internal error — and bad
//! input must write nothing. Most cases run in-process through the library entry points
//! (`ladybug_cli::cells::cells_json`, `ladybug_cli::run::prepare`); a smaller number go
//! through the real binary. Seeded (`ladybug_testkit::strategies::config`); failures found
//! are kept in `tests/proptest-regressions/` and replayed first.

use ladybug_cli::cells::cells_json;
use ladybug_cli::figures::Formats;
use ladybug_cli::progress::Progress;
use ladybug_cli::run::{IntegratorArg, RunArgs, prepare, run_one};
use ladybug_cli::{CliError, EXIT_INPUT, EXIT_INTERNAL};
use ladybug_simulator::{BUILTIN_NAMES, builtin};
use ladybug_testkit::strategies::config;
use proptest::prelude::*;
use serde_json::{Value, json};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The longest any one case may take (in-process or through the binary). Validation of
/// the largest inputs generated here takes milliseconds; a case that reaches this bound
/// is a hang.
const LIMIT: Duration = Duration::from_secs(20);

/// Run `f` on its own thread and wait at most [`LIMIT`]: a panic or a hang fails the case.
fn bounded<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
    });
    match rx.recv_timeout(LIMIT) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(_)) => Err("panicked".into()),
        Err(_) => Err(format!("no answer within {LIMIT:?}")),
    }
}

/// A bad-input error: exit status 2, a message on one line.
fn assert_bad_input(e: &CliError) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert_eq!(e.exit_code(), EXIT_INPUT, "{}", msg);
    prop_assert!(!msg.trim().is_empty() && !msg.contains('\n'), "{:?}", msg);
    Ok(())
}

/// `cells` on `text`: valid JSON with finite numbers only, or bad input.
fn check_cells(text: String) -> Result<(), TestCaseError> {
    let result =
        bounded(move || cells_json("input.json", &text, 1e-11)).map_err(TestCaseError::fail)?;
    match result {
        // serde_json writes a non-finite number as null: none may appear.
        Ok(out) => prop_assert!(!out.contains("null"), "{}", out),
        Err(e) => assert_bad_input(&e)?,
    }
    Ok(())
}

/// `ladybug run FILE` up to the first output: parse and validate `text` as a scenario
/// file (with `args`' overrides), in-process.
fn check_scenario(dir: &Path, text: &str, args: RunArgs) -> Result<(), TestCaseError> {
    // A folder of its own: a valid case's run writes its outputs there.
    let dir = tempfile::tempdir_in(dir).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let dir = dir.path();
    let path = dir.join("scenario.toml");
    std::fs::write(&path, text).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let args = RunArgs {
        scenario: path.to_string_lossy().into_owned(),
        out: Some(dir.join("out")),
        ..args
    };
    check_overrides(args)
}

/// `ladybug run` with `args`, in-process: bad input that writes nothing, or a valid
/// scenario — which then runs (two steps, metrics at each, when it has at most 200
/// robots) to an answer or to a bad-input error, never an internal one.
fn check_overrides(args: RunArgs) -> Result<(), TestCaseError> {
    let out = args.out.clone();
    let result = bounded(move || match prepare(&args) {
        Err(e) => Err(e),
        Ok((mut p, out)) => {
            let it = &mut p.scenario.integrator;
            // Any tolerance: one below round-off stops at the quadrature's floor (issue 15).
            if p.positions.len() <= 200 {
                it.duration = 2.0 * it.dt;
                it.record_every = 1;
                let done = run_one(&p, &out, Formats::None, Progress::Hidden).map(|_| ());
                Ok(Some(done))
            } else {
                Ok(None)
            }
        }
    })
    .map_err(TestCaseError::fail)?;
    match result {
        Err(e) => {
            assert_bad_input(&e)?;
            if let Some(out) = out {
                prop_assert!(!out.exists(), "validation wrote {}", out.display());
            }
        }
        Ok(Some(Err(e))) => {
            prop_assert_ne!(e.exit_code(), EXIT_INTERNAL, "a validated scenario: {}", e)
        }
        Ok(_) => {}
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------
// Values
// ----------------------------------------------------------------------------------------

/// Numbers at the edges: zero of both signs, subnormals, the extremes, NaN and infinities
/// (which JSON cannot carry: serde_json makes them null), and ordinary ones.
fn edge_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(5e-324),
        Just(f64::MIN_POSITIVE),
        Just(1e-300),
        Just(1e-12),
        Just(1.0),
        Just(1e12),
        Just(1e300),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        -2.0f64..2.0,
        any::<f64>(),
    ]
}

/// Keys the formats use, and some they do not.
fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(vec![
            "region", "positions", "density", "kind", "gaussians", "mean", "sigma", "weight",
            "offset", "grid", "centres", "parameters", "constant", "a_min", "a-min", "name",
            "robots", "count", "box", "seed", "controller", "k", "f", "sign-seed",
            "adaptation", "gamma", "gain", "data-weight", "consensus", "integrator", "dt",
            "duration", "record-every", "allow-unstable", "quadrature", "rule", "degree",
            "tolerance", "gaussian-mixture", "basis-network", "euler", "rk4",
        ])
        .prop_map(str::to_string),
        1 => "[a-zA-Z_-]{0,10}",
    ]
}

fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        edge_f64().prop_map(|x| json!(x)),
        any::<i64>().prop_map(|i| json!(i)),
        any::<u64>().prop_map(|i| json!(i)),
        key().prop_map(Value::String),
    ];
    leaf.prop_recursive(5, 96, 8, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..8).prop_map(Value::Array),
            prop::collection::vec((key(), inner), 0..8)
                .prop_map(|kv| Value::Object(kv.into_iter().collect())),
        ]
    })
}

fn toml_value() -> impl Strategy<Value = toml::Value> {
    let leaf = prop_oneof![
        any::<bool>().prop_map(toml::Value::Boolean),
        edge_f64().prop_map(toml::Value::Float),
        any::<i64>().prop_map(toml::Value::Integer),
        key().prop_map(toml::Value::String),
    ];
    leaf.prop_recursive(4, 64, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(toml::Value::Array),
            prop::collection::vec((key(), inner), 0..6)
                .prop_map(|kv| toml::Value::Table(kv.into_iter().collect())),
        ]
    })
}

/// A replacement for any field: the wrong type, an edge number, an empty or an
/// oversized array, a nested structure.
fn weird_json() -> impl Strategy<Value = Value> {
    prop_oneof![
        edge_f64().prop_map(|x| json!(x)),
        Just(json!([])),
        Just(json!({})),
        Just(json!("1.0")),
        Just(json!(true)),
        Just(json!(null)),
        Just(json!([[]])),
        Just(json!([[0.5]])),
        Just(json!([[0.5, 0.5, 0.5]])),
        Just(json!(u64::MAX)),
        Just(json!(i64::MIN)),
        (1001usize..1300).prop_map(|n| json!(vec![[0.5, 0.5]; n])),
        json_value(),
    ]
}

/// Textual spellings of numbers JSON or TOML may or may not accept.
fn weird_token() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "NaN",
        "nan",
        "+nan",
        "-nan",
        "Infinity",
        "-Infinity",
        "inf",
        "+inf",
        "-inf",
        "1e400",
        "-1e400",
        "1e-400",
        "0x10",
        "1_000",
        "+1",
        ".5",
        "5.",
        "-0.0",
        "1e",
        "--1",
        "0.0.0",
        "",
        "\"0.5\"",
        "[]",
        "{}",
        "true",
        "null",
    ])
}

/// Replace the `k`-th number token of `text` (a run of digits, signs, points and
/// exponents) by `token`.
fn replace_number(text: &str, k: usize, token: &str) -> String {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_alphabetic()) {
            let mut start = i;
            if start > 0 && bytes[start - 1] == b'-' {
                start -= 1;
            }
            let mut end = i;
            while end < bytes.len()
                && (bytes[end].is_ascii_digit()
                    || matches!(bytes[end], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                end += 1;
            }
            spans.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    if spans.is_empty() {
        return text.to_string();
    }
    let (a, b) = spans[k % spans.len()];
    format!("{}{token}{}", &text[..a], &text[b..])
}

/// One step of a path into a JSON or TOML document.
#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every path of `v` (its nodes, interior and leaves, the root excluded).
fn json_paths(v: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    let children: Vec<(Seg, &Value)> = match v {
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, c)| (Seg::Index(i), c))
            .collect(),
        Value::Object(m) => m.iter().map(|(k, c)| (Seg::Key(k.clone()), c)).collect(),
        _ => Vec::new(),
    };
    for (seg, child) in children {
        prefix.push(seg);
        out.push(prefix.clone());
        json_paths(child, prefix, out);
        prefix.pop();
    }
}

fn json_at<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, seg| match (seg, v) {
        (Seg::Index(i), Value::Array(a)) => a.get_mut(*i),
        (Seg::Key(k), Value::Object(m)) => m.get_mut(k),
        _ => None,
    })
}

fn toml_paths(v: &toml::Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    let children: Vec<(Seg, &toml::Value)> = match v {
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, c)| (Seg::Index(i), c))
            .collect(),
        toml::Value::Table(m) => m.iter().map(|(k, c)| (Seg::Key(k.clone()), c)).collect(),
        _ => Vec::new(),
    };
    for (seg, child) in children {
        prefix.push(seg);
        out.push(prefix.clone());
        toml_paths(child, prefix, out);
        prefix.pop();
    }
}

fn toml_at<'a>(v: &'a mut toml::Value, path: &[Seg]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(v, |v, seg| match (seg, v) {
        (Seg::Index(i), toml::Value::Array(a)) => a.get_mut(*i),
        (Seg::Key(k), toml::Value::Table(m)) => m.get_mut(k),
        _ => None,
    })
}

/// A valid `cells` input: a convex quadrilateral or the unit square, robots inside, a
/// Gaussian mixture or a basis network.
fn valid_cells() -> impl Strategy<Value = Value> {
    (
        prop::collection::vec((0.05f64..0.95, 0.05f64..0.95), 1..12),
        any::<bool>(),
        0.05f64..0.5,
    )
        .prop_map(|(pts, mixture, sigma)| {
            let density = if mixture {
                json!({"kind": "gaussian-mixture", "offset": 0.1,
                       "gaussians": [{"mean": [0.3, 0.4], "sigma": sigma, "weight": 10.0}]})
            } else {
                json!({"kind": "basis-network", "grid": [2, 2], "sigma": sigma,
                       "parameters": [1.0, 2.0, 3.0, 4.0, 5.0]})
            };
            json!({
                "region": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
                "positions": pts.iter().map(|&(x, y)| [x, y]).collect::<Vec<_>>(),
                "density": density,
            })
        })
}

/// A valid input with one to three of its nodes (any field, any element, chosen
/// uniformly) replaced, and possibly one number token respelled.
fn near_valid_cells() -> impl Strategy<Value = String> {
    (
        valid_cells(),
        prop::collection::vec((any::<prop::sample::Index>(), weird_json()), 1..4),
        proptest::option::of((any::<usize>(), weird_token())),
    )
        .prop_map(|(mut v, edits, token)| {
            for (at, new) in edits {
                let mut paths = Vec::new();
                json_paths(&v, &mut Vec::new(), &mut paths);
                if paths.is_empty() {
                    break;
                }
                if let Some(slot) = json_at(&mut v, &paths[at.index(paths.len())]) {
                    *slot = new;
                }
            }
            let text = v.to_string();
            match token {
                Some((k, t)) => replace_number(&text, k, t),
                None => text,
            }
        })
}

/// A replacement for a scenario's node: the wrong type, an edge number, an edge integer,
/// an empty or an oversized array, a nested structure.
fn weird_toml() -> impl Strategy<Value = toml::Value> {
    prop_oneof![
        3 => edge_f64().prop_map(toml::Value::Float),
        1 => any::<i64>().prop_map(toml::Value::Integer),
        1 => prop::sample::select(vec![i64::MAX, i64::MIN, 0, -1, 1, 1_000_001, 999_999])
            .prop_map(toml::Value::Integer),
        1 => Just(toml::Value::Array(vec![])),
        1 => Just(toml::Value::String("1.0".into())),
        1 => Just(toml::Value::Boolean(true)),
        1 => (1001usize..1300).prop_map(|n| toml::Value::Array(vec![
            toml::Value::Array(vec![
                toml::Value::Float(0.5),
                toml::Value::Float(0.5)
            ]);
            n
        ])),
        1 => toml_value(),
    ]
}

/// A built-in scenario with one to three of its nodes replaced (through a TOML document,
/// so that NaN and infinities are written as TOML spells them), and possibly one number
/// token respelled.
fn near_valid_scenario() -> impl Strategy<Value = String> {
    (
        prop::sample::select(BUILTIN_NAMES.to_vec()),
        prop::collection::vec((any::<prop::sample::Index>(), weird_toml()), 1..4),
        proptest::option::of((any::<usize>(), weird_token())),
    )
        .prop_map(|(name, edits, token)| {
            let text = builtin(name).expect("a built-in").to_toml();
            let mut doc: toml::Value = toml::from_str(&text).expect("the built-in parses");
            for (at, new) in edits {
                let mut paths = Vec::new();
                toml_paths(&doc, &mut Vec::new(), &mut paths);
                if paths.is_empty() {
                    break;
                }
                if let Some(slot) = toml_at(&mut doc, &paths[at.index(paths.len())]) {
                    *slot = new;
                }
            }
            let text = toml::to_string(&doc).unwrap_or(text);
            match token {
                Some((k, t)) => replace_number(&text, k, t),
                None => text,
            }
        })
}

/// Override values: every edge number for dt and duration, robot counts from 0 past
/// the limit, every integrator.
fn overrides() -> impl Strategy<Value = RunArgs> {
    let robots = prop_oneof![
        Just(0usize),
        1usize..300,
        Just(1_000_001),
        Just(usize::MAX),
        any::<usize>(),
    ];
    let integrator = prop::sample::select(vec![
        IntegratorArg::Euler,
        IntegratorArg::Rk4,
        IntegratorArg::SemiImplicitEuler,
    ]);
    (
        prop::sample::select(BUILTIN_NAMES.to_vec()),
        proptest::option::of(any::<u64>()),
        proptest::option::of(robots),
        proptest::option::of(edge_f64()),
        proptest::option::of(edge_f64()),
        proptest::option::of(integrator),
    )
        .prop_map(|(name, seed, robots, dt, duration, integrator)| RunArgs {
            scenario: name.to_string(),
            seed,
            robots,
            dt,
            duration,
            integrator,
            ..RunArgs::default()
        })
}

// ----------------------------------------------------------------------------------------
// In-process suites
// ----------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(256, 0x646f_6f72_0001, "tests/proptest-regressions/front-door-cells.txt"))]

    #[test]
    fn cells_take_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        check_cells(String::from_utf8_lossy(&bytes).into_owned())?;
    }

    #[test]
    fn cells_take_arbitrary_json(v in json_value()) {
        check_cells(v.to_string())?;
    }
}

proptest! {
    #![proptest_config(config(512, 0x646f_6f72_0004, "tests/proptest-regressions/front-door-near-valid.txt"))]

    #[test]
    fn cells_take_near_valid_input(text in near_valid_cells()) {
        check_cells(text)?;
    }

    #[test]
    fn scenarios_take_near_valid_files(text in near_valid_scenario(), args in overrides()) {
        let dir = tempfile::tempdir().unwrap();
        // Alone, and with overrides on top.
        check_scenario(dir.path(), &text, RunArgs::default())?;
        check_scenario(dir.path(), &text, args)?;
    }
}

proptest! {
    #![proptest_config(config(256, 0x646f_6f72_0002, "tests/proptest-regressions/front-door-scenario.txt"))]

    #[test]
    fn scenarios_take_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let dir = tempfile::tempdir().unwrap();
        check_scenario(dir.path(), &String::from_utf8_lossy(&bytes), RunArgs::default())?;
    }

    #[test]
    fn scenarios_take_arbitrary_toml(doc in prop::collection::vec((key(), toml_value()), 0..10)) {
        let table: toml::Table = doc.into_iter().collect();
        if let Ok(text) = toml::to_string(&table) {
            let dir = tempfile::tempdir().unwrap();
            check_scenario(dir.path(), &text, RunArgs::default())?;
        }
    }

    #[test]
    fn run_takes_any_overrides(args in overrides()) {
        let dir = tempfile::tempdir().unwrap();
        check_overrides(RunArgs { out: Some(dir.path().join("out")), ..args })?;
    }
}

/// The largest inputs of the issue: a 10⁶-vertex region, for `cells` (JSON) and a
/// scenario (TOML), and 10⁶ + 1 robots: bad input (the size limits), answered at once.
#[test]
fn million_vertex_regions_are_refused_quickly() {
    let n = 1_000_000;
    let circle: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [0.5 + 0.5 * a.cos(), 0.5 + 0.5 * a.sin()]
        })
        .collect();
    let input = json!({
        "region": circle,
        "positions": [[0.5, 0.5]],
        "density": {"kind": "gaussian-mixture", "gaussians": [{"mean": [0.5, 0.5], "sigma": 0.2, "weight": 1.0}]},
    });
    let start = Instant::now();
    let e = cells_json("big.json", &input.to_string(), 1e-11).unwrap_err();
    assert_eq!(e.exit_code(), EXIT_INPUT, "{e}");
    assert!(e.to_string().contains("region"), "{e}");
    let mut s = builtin("nonadaptive-basic").unwrap();
    s.region = circle;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.toml");
    std::fs::write(&path, s.to_toml()).unwrap();
    let args = RunArgs {
        scenario: path.to_string_lossy().into_owned(),
        ..RunArgs::default()
    };
    let e = prepare(&args).unwrap_err();
    assert_eq!(e.exit_code(), EXIT_INPUT, "{e}");
    assert!(e.to_string().contains("region"), "{e}");
    let e = prepare(&RunArgs {
        scenario: "adaptive-basic".into(),
        robots: Some(1_000_001),
        ..RunArgs::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("robots"), "{e}");
    // Parsing 40 MB of JSON and 30 MB of TOML, then refusing: about 10 s of this loaded
    // machine alongside the other suites, where the region's validation alone took
    // minutes at 10⁵ vertices before the limit. A bound against a hang, not a speed
    // target: six times the per-case limit.
    assert!(start.elapsed() < 6 * LIMIT, "{:?}", start.elapsed());
}

// ----------------------------------------------------------------------------------------
// Through the binary
// ----------------------------------------------------------------------------------------

/// Run the binary with `stdin`, waiting at most [`LIMIT`] (then it is killed and the case
/// fails): (status, stdout, stderr).
fn binary(args: &[&str], stdin: &str) -> Result<(Option<i32>, String, String), TestCaseError> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ladybug"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut input = child.stdin.take().expect("piped");
    let text = stdin.to_string();
    let feeder = std::thread::spawn(move || {
        // The program may exit before reading everything: a broken pipe is fine.
        let _ = std::io::Write::write_all(&mut input, text.as_bytes());
    });
    let start = Instant::now();
    while child
        .try_wait()
        .map_err(|e| TestCaseError::fail(e.to_string()))?
        .is_none()
    {
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!(
                "{args:?}: no exit within {LIMIT:?}"
            )));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = feeder.join();
    let o = child
        .wait_with_output()
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    Ok((
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    ))
}

/// Exit status 2, one line on stderr, nothing on stdout, nothing written to `out`.
fn assert_refused(
    (code, out, err): &(Option<i32>, String, String),
    written: &Path,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(*code, Some(2), "stderr: {}", err);
    prop_assert_eq!(err.trim_end().lines().count(), 1, "{:?}", err);
    prop_assert!(out.is_empty(), "stdout: {:?}", out);
    prop_assert!(!written.exists(), "wrote {}", written.display());
    Ok(())
}

/// Spellings of an override value on the command line that are not valid for `--dt` or
/// `--duration` (not a number, or a number that is not positive and finite).
fn bad_number_text() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "nan", "NaN", "-nan", "inf", "-inf", "+inf", "infinity", "1e400", "-1", "0", "-0",
        "1e-400", "", " ", "0x1", "1,5", "one", "--1", "1e", "5e-324e",
    ])
}

proptest! {
    #![proptest_config(config(12, 0x646f_6f72_0003, "tests/proptest-regressions/front-door-binary.txt"))]

    #[test]
    fn the_binary_refuses_bad_cells_input(text in near_valid_cells()) {
        // Only the invalid ones (the in-process check says which).
        prop_assume!(cells_json("-", &text, 1e-11).is_err());
        let dir = tempfile::tempdir().unwrap();
        let r = binary(&["cells", "-"], &text)?;
        assert_refused(&r, &dir.path().join("nothing"))?;
    }

    #[test]
    fn the_binary_refuses_bad_scenarios(text in near_valid_scenario()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(&path, &text).unwrap();
        let out = dir.path().join("out");
        let args = RunArgs {
            scenario: path.to_string_lossy().into_owned(),
            ..RunArgs::default()
        };
        prop_assume!(prepare(&args).is_err());
        let r = binary(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()], "")?;
        assert_refused(&r, &out)?;
    }

    #[test]
    fn the_binary_refuses_bad_overrides(
        name in prop::sample::select(BUILTIN_NAMES.to_vec()),
        flag in prop::sample::select(vec!["--dt", "--duration", "--robots", "--seed"]),
        value in bad_number_text(),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        // `--seed 0` and `--robots 5` style values are valid; every text here is not, for
        // every flag (a negative or fractional or empty seed or count does not parse).
        let r = binary(&["run", name, flag, value, "--out", out.to_str().unwrap()], "")?;
        assert_refused(&r, &out)?;
    }
}
