//! `ladybug cells` on the clustered configurations of issue 15 (robots launched from one
//! spot): each answers (exit 0), flags the cells whose tolerance is below the round-off
//! floor, and its masses add up to the exact integral over Q; robots closer than the
//! geometry's coincidence tolerance keep their error naming both.

use std::process::{Command, Output, Stdio};

fn cells(input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ladybug"))
        .args(["cells", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    std::io::Write::write_all(child.stdin.as_mut().unwrap(), input.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

/// `n` robots in the box `[x0, x0 + side]²`, from a fixed xorshift stream.
fn clustered(n: usize, x0: f64, side: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut s = seed;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| [x0 + side * next(), x0 + side * next()])
        .collect()
}

fn input(positions: &[[f64; 2]], density: &str) -> String {
    let p: Vec<String> = positions
        .iter()
        .map(|p| format!("[{:e}, {:e}]", p[0], p[1]))
        .collect();
    format!(
        r#"{{"region": [[0,0],[1,0],[1,1],[0,1]], "positions": [{}], "density": {density}}}"#,
        p.join(",")
    )
}

const ONE_GAUSSIAN: &str = r#"{"kind": "gaussian-mixture", "offset": 0.5, "gaussians": [{"mean": [0.3, 0.4], "sigma": 0.18, "weight": 100}]}"#;
const PAPER: &str = r#"{"kind": "gaussian-mixture", "gaussians": [{"mean": [0.16666666666666666, 0.16666666666666666], "sigma": 0.18, "weight": 100}, {"mean": [0.8333333333333334, 0.8333333333333334], "sigma": 0.18, "weight": 100}]}"#;

/// The exact mass of the density over the unit square (Owen's T, no quadrature).
fn exact_total(offset: f64, gaussians: &[([f64; 2], f64)]) -> f64 {
    use nalgebra::Point2;
    let sigma: f64 = 0.18;
    let square = [
        Point2::new(0.0, 0.0),
        Point2::new(1.0, 0.0),
        Point2::new(1.0, 1.0),
        Point2::new(0.0, 1.0),
    ];
    let norm = 1.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    offset
        + gaussians
            .iter()
            .map(|&(m, w)| {
                w * norm
                    * ladybug_testkit::gaussian_exact::mass(&square, Point2::new(m[0], m[1]), sigma)
            })
            .sum::<f64>()
}

#[test]
fn clustered_robots_get_an_answer_at_the_floor() {
    // The three rows of issue 15 (baseline: exit 1, "adaptive quadrature did not reach
    // relative tolerance 1e-11 within 999740 evaluations"), with the old tolerance.
    let sixth = 1.0 / 6.0;
    let rows = [
        (
            clustered(200, 0.3, 1e-6, 1),
            ONE_GAUSSIAN,
            exact_total(0.5, &[([0.3, 0.4], 100.0)]),
        ),
        (
            clustered(2000, 0.3, 1e-6, 2),
            PAPER,
            exact_total(
                0.0,
                &[([sixth, sixth], 100.0), ([1.0 - sixth, 1.0 - sixth], 100.0)],
            ),
        ),
        (
            clustered(10, 0.5, 1e-9, 3),
            ONE_GAUSSIAN,
            exact_total(0.5, &[([0.3, 0.4], 100.0)]),
        ),
    ];
    for (k, (positions, density, total)) in rows.iter().enumerate() {
        let text = input(positions, density);
        let o = cells(&text);
        assert!(
            o.status.success(),
            "row {k}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let cells = v["cells"].as_array().unwrap();
        assert_eq!(cells.len(), positions.len());
        let (mut mass, mut flagged) = (0.0, 0);
        for c in cells {
            let estimate = c["error_estimate"].as_f64().expect("an estimate per cell");
            let at_floor = c["at_floor"].as_bool().expect("a floor flag per cell");
            // The default tolerance (1e-10) is met exactly where the cell is above its floor.
            assert_eq!(at_floor, estimate > 1e-10, "row {k}: {c}");
            flagged += usize::from(at_floor);
            mass += c["mass"].as_f64().unwrap();
        }
        // The inner cells (size ~1e-7 at coordinates ~0.3) are below the floor.
        assert!(flagged > 0, "row {k}: no cell at the floor");
        // The cells tile Q: their masses add up to φ's exact integral over Q (each within
        // its estimate, at most 1e-6 for the 1e-9 box's cells, which carry a tiny share of
        // the mass; 1e-10 of the total bounds the sum).
        assert!(
            ((mass - total) / total).abs() < 1e-10,
            "row {k}: {mass} vs {total}"
        );
    }
    // Closer than the coincidence tolerance (1e-12 of Q's size): the geometry's error,
    // naming both robots, exit 2.
    let o = cells(&input(
        &[[0.3, 0.3], [0.3, 0.3 + 1e-16], [0.5, 0.5]],
        ONE_GAUSSIAN,
    ));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("generators 0 and 1 coincide"), "{err}");
}
