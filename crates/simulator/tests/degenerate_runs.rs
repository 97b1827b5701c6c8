//! Issue 15, third bullet: `ladybug run`'s code path (`Scenario::prepare` then
//! `run_with`, what `ladybug_cli::run::run_one` calls) from each degenerate start of the
//! issue's table, for the four laws of the built-in scenarios (basic and ladybug with the
//! paper's known density, adaptive basic and adaptive ladybug learning the basis network),
//! with dt a tenth of the stability bound: every run ends without error, every robot is in
//! Q at every step, H does not increase (known density) and V does not increase (learned).
//!
//! The starts, as scenario fields: robots drawn in a `box` of side 1e-6 (200 robots, and
//! 2000), 1e-9 (10 robots); robots on a horizontal line and on the diagonal as explicit
//! `positions` (the schema's box must have positive width and height). The line and the
//! diagonal are smaller than the 10⁴ and 3000 so that the whole file runs in under
//! a minute in release (the partition's speed at those sizes is the geometry's bench,
//! `benches/voronoi.rs`, `degenerate_layouts`). The line is the smallest: under the
//! adaptive basic law the robots stay on it (â = a_min everywhere makes φ̂ symmetric about
//! the line, so every centroid is on it) and every cell stays a 1/n × 1 strip, on which the
//! `auto` rule subdivides heavily: measured with `perf record` on `ladybug run` of 1000
//! robots on the line (adaptive-basic, dt = 0.1, 5 steps: 7.4 s), 55% of the time is in
//! `ladybug_quadrature::auto::{split, Sums::add_refined}`; 30 such steps took 60 s here
//! (against 2.8 s for the known density, whose asymmetry moves the robots off the line).

use ladybug_control::Integrator;
use ladybug_simulator::{BUILTIN_NAMES, RunOptions, RunOutput, Scenario, Track, builtin, run_with};

/// Steps per run, every one recorded.
const STEPS: usize = 20;

/// Relative slack for "does not increase", between two consecutive records.
///
/// Each record's H (and V's H part) is a sum of cell integrals by the built-ins' rule,
/// `auto` at `DEFAULT_TOLERANCE = 1e-10` (mass and centroid relative per cell; cells at the
/// round-off floor, the 1e-6 and 1e-9 clusters', carry at most ~1e-24 of H since their
/// cost scales with the fourth power of their size), so two records differ from the exact
/// values by at most ~2e-10 relative; the sums themselves round at ~n ε ≈ 1e-12. The
/// continuous-time rates are ≤ 0 (eq. 9 for H, eq. 29 for V); a step of dt adds an O(dt²)
/// term which at a tenth of the stability bound is at most ~0.2 of the O(dt) decrease
/// (ratio dt (k² + f²) / k), so it cannot make a record rise. 1e-9 is five times the
/// quadrature's budget.
const SLACK: f64 = 1e-9;

/// How the robots start.
#[derive(Debug, Clone, Copy)]
enum Start {
    /// `count` robots drawn in the box `[c, c + side]²`.
    Cluster { count: usize, side: f64 },
    /// `count` robots at `((i + ½)/count, ½)`.
    Line { count: usize },
    /// `count` robots at `((i + ½)/count, (i + ½)/count)`.
    Diagonal { count: usize },
}

/// Issue 15's table, as scenario fields.
const STARTS: [Start; 5] = [
    Start::Cluster {
        count: 200,
        side: 1e-6,
    },
    Start::Cluster {
        count: 2000,
        side: 1e-6,
    },
    Start::Cluster {
        count: 10,
        side: 1e-9,
    },
    Start::Line { count: 100 },
    Start::Diagonal { count: 500 },
];

/// The built-in scenario `name` from `start`, with dt a tenth of the stability bound and
/// [`STEPS`] steps, every one recorded.
fn scenario(name: &str, start: Start) -> Scenario {
    let mut s = builtin(name).expect("a built-in");
    let r = &mut s.robots;
    match start {
        Start::Cluster { count, side } => {
            // Off the Gaussians' centres and off Q's diagonal, in the region's interior.
            let c = [0.3, 0.4];
            r.count = Some(count);
            r.positions = None;
            r.draw_box = Some([c, [c[0] + side, c[1] + side]]);
        }
        Start::Line { count } | Start::Diagonal { count } => {
            let diagonal = matches!(start, Start::Diagonal { .. });
            let at = |i: usize| (i as f64 + 0.5) / count as f64;
            r.count = None;
            r.draw_box = None;
            r.positions = Some(
                (0..count)
                    .map(|i| [at(i), if diagonal { at(i) } else { 0.5 }])
                    .collect(),
            );
        }
    }
    let (k, f) = (s.controller.k, s.controller.f);
    // The bound `prepare` checks for either integrator of the built-ins (explicit Euler for
    // known densities, semi-implicit Euler, explicit in the positions, for learned ones):
    // Euler's 2k/(k² + f²), and dt k ≤ 1 for the boundary rule (as tests/control.rs).
    s.integrator.dt = 0.1 * Integrator::Euler.max_stable_step(k, f).min(1.0 / k);
    s.integrator.duration = STEPS as f64 * s.integrator.dt;
    s.integrator.record_every = 1;
    s
}

/// Run it as `ladybug run` does (every robot tracked, so that every position is checked).
fn run(s: &Scenario) -> RunOutput {
    let p = s
        .prepare()
        .unwrap_or_else(|e| panic!("{}: a valid configuration refused: {e}", s.name));
    run_with(
        &p,
        RunOptions {
            track: Track::All,
            ..RunOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: the run failed: {e}", s.name))
}

/// The checks of the module's doc on one run; `what` names it in failures.
fn check(s: &Scenario, out: &RunOutput, what: &str) {
    let region = ladybug_geometry::ConvexPolygon::new(
        &s.region
            .iter()
            .map(|p| ladybug_geometry::Point::new(p[0], p[1]))
            .collect::<Vec<_>>(),
    )
    .unwrap();
    assert_eq!(out.steps, STEPS, "{what}");
    assert_eq!(out.records.len(), STEPS + 1, "{what}");
    for (k, at) in out.trajectory.iter().enumerate() {
        assert_eq!(at.len(), out.robots, "{what}");
        for (i, p) in at.iter().enumerate() {
            let q = ladybug_geometry::Point::new(p[0], p[1]);
            assert!(
                region.contains(q),
                "{what}: record {k}: robot {i} at {p:?} outside Q"
            );
        }
    }
    let metric = |r: &ladybug_simulator::Record| {
        if out.adaptive {
            r.lyapunov.expect("an adaptive record has V")
        } else {
            r.cost
        }
    };
    let name = if out.adaptive { "V" } else { "H" };
    for w in out.records.windows(2) {
        let (before, after) = (metric(&w[0]), metric(&w[1]));
        assert!(
            before.is_finite() && after.is_finite() && after >= 0.0,
            "{what}: {name} = {before} then {after}"
        );
        assert!(
            after <= before * (1.0 + SLACK),
            "{what}: {name} rose from {before:e} to {after:e} at t = {} (relative {:e})",
            w[1].time,
            (after - before) / before
        );
    }
    // Not vacuous: the robots moved and the metric fell over the run.
    let (first, last) = (metric(&out.records[0]), metric(out.records.last().unwrap()));
    assert!(
        last < first,
        "{what}: {name} did not fall ({first} -> {last})"
    );
}

#[test]
fn degenerate_starts_run_and_keep_their_invariants() {
    for start in STARTS {
        for name in BUILTIN_NAMES {
            let s = scenario(name, start);
            let t = std::time::Instant::now();
            let out = run(&s);
            let what = format!("{name} from {start:?}");
            check(&s, &out, &what);
            eprintln!(
                "{what}: {} steps of dt = {:.3e} in {:.2} s",
                out.steps,
                out.dt,
                t.elapsed().as_secs_f64()
            );
        }
    }
}
