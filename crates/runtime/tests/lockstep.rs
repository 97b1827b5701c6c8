//! Lock-step equivalence without a network: every robot a `RobotNode` that hears the others
//! only through delivered messages, against the centralised `ladybug_simulator::run` of the
//! same scenario (the independent reference: one process, the global partition).

use ladybug_runtime::{LocalOptions, TelemetryMsg, run_local};
use ladybug_simulator::{Overrides, Prepared, builtin, run};

fn prepared(name: &str, duration: f64, robots: Option<usize>) -> Prepared {
    let o = Overrides {
        duration: Some(duration),
        robots,
        ..Overrides::default()
    };
    let mut s = builtin(name).unwrap().with_overrides(&o);
    s.integrator.record_every = 1;
    s.prepare().unwrap()
}

/// The largest distance between the swarm's and the centralised positions, over every
/// round and robot.
fn max_deviation(p: &Prepared, swarm: &[Vec<TelemetryMsg>]) -> f64 {
    let central = run(p, &|_| {}).unwrap();
    let mut worst: f64 = 0.0;
    for (k, row) in central.trajectory.iter().enumerate() {
        for (i, q) in row.iter().enumerate() {
            let t = &swarm[i][k];
            assert_eq!(t.round, k as u64);
            worst = worst.max((t.position.x - q[0]).abs().max((t.position.y - q[1]).abs()));
        }
    }
    worst
}

const OPTS: LocalOptions = LocalOptions {
    range: None,
    drop: 0.0,
    seed: 0,
};

/// The three cases (positions within 1e-9), and 32 robots: the per-robot cell
/// differs from the global partition's by rounding only (a few ulps of a vertex) and is
/// integrated over the same fan triangles (`adapter::step`), so the law differs by
/// rounding per step; 1e-9 leaves six orders of magnitude for its growth (the chaotic
/// f = 10 case only over t = 0.05). Measured: 0, 1e-16, 3e-18. Integrating the certified
/// cell from its own first vertex instead gives 8e-10 and 2e-8 (the degree-20 rule's
/// error on the large early cells depends on the fan), which this test rejects.
#[test]
fn lockstep_matches_the_centralised_run() {
    for (name, t, robots) in [
        ("nonadaptive-basic", 3.0, None),
        ("adaptive-basic", 2.0, None),
        ("nonadaptive-ladybug", 0.05, None),
        ("nonadaptive-basic", 1.0, Some(32)),
    ] {
        let p = prepared(name, t, robots);
        let swarm = run_local(&p, OPTS).unwrap();
        let d = max_deviation(&p, &swarm);
        eprintln!("{name} over t = {t}: max |Δp| = {d:e}");
        assert!(d <= 1e-9, "{name}: {d:e}");
    }
}

/// Lost messages are re-queried: the result does not change (bit for bit: the same
/// states reach the same robots, later).
#[test]
fn loss_slows_lockstep_but_does_not_change_it() {
    let p = prepared("nonadaptive-basic", 0.5, Some(8));
    let clean = run_local(&p, OPTS).unwrap();
    let lossy = run_local(
        &p,
        LocalOptions {
            drop: 0.3,
            seed: 9,
            ..OPTS
        },
    )
    .unwrap();
    for (a, b) in clean.iter().zip(&lossy) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.position, y.position);
        }
    }
    assert!(max_deviation(&p, &clean) <= 1e-9);
}

/// With a communication range the certificate is local: a range covering the cells
/// changes nothing; one far too short leaves cells uncertified, reported (the robot holds
/// still), never guessed.
#[test]
fn range_certifies_or_reports() {
    let p = prepared("nonadaptive-basic", 0.3, Some(16));
    let full = run_local(&p, OPTS).unwrap();
    let wide = run_local(
        &p,
        LocalOptions {
            range: Some(1.5),
            ..OPTS
        },
    )
    .unwrap();
    for (a, b) in full.iter().zip(&wide) {
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.position, y.position);
            assert!(y.certified);
        }
    }
    let short = run_local(
        &p,
        LocalOptions {
            range: Some(0.05),
            ..OPTS
        },
    )
    .unwrap();
    let uncertified = short.iter().flatten().filter(|t| !t.certified).count();
    assert!(uncertified > 0);
    for t in short.iter().flatten().filter(|t| !t.certified) {
        assert_eq!(t.own_cell_area.to_bits(), 0f64.to_bits());
    }
}
