//! How much a cell changes from one step of a built-in run to the next, as a cache of
//! the accuracy-driven rule's choice would see it (issue 11: "stop recomputing the
//! choice"): `cargo run --release -p ladybug-benches --example choice_stability --
//! [SCENARIO] [N] [STEPS]` (defaults `nonadaptive-ladybug 1000 100`, the product's run).
//!
//! Per robot and step, against the previous step: whether the chosen (degree, levels)
//! changed, whether the cell's vertex count changed, and, where it did not, the largest
//! vertex displacement (in the partition's vertex order) over the fan's radius (the
//! largest distance of a fan triangle's vertex from that triangle's centroid, the `r` of
//! the a-priori bound, `spec/quadrature.md`). A choice certified for every cell within δ
//! of this one must bound `t = ρ(r + 2δ)/σ`, so the bound of degree d grows by about
//! `(1 + 2δ/r)^d`; the displacement per step says how many steps such a certificate lives.
//! The density is the known one (eq. 11); positions come from the scenario's own run.
use ladybug_benches::prepared;
use ladybug_control::{GaussianMixture, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point, PolygonView, VoronoiPartition};
use ladybug_quadrature::{DEFAULT_TOLERANCE, Rule};
use ladybug_simulator::Session;

/// The fan's radius: the largest distance of a fan triangle's vertex from its centroid.
fn fan_radius(v: &[Point]) -> f64 {
    let mut r: f64 = 0.0;
    for k in 1..v.len() - 1 {
        let c = Point::new(
            (v[0].x + v[k].x + v[k + 1].x) / 3.0,
            (v[0].y + v[k].y + v[k + 1].y) / 3.0,
        );
        for p in [v[0], v[k], v[k + 1]] {
            r = r.max((p - c).norm());
        }
    }
    r
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("nonadaptive-ladybug", String::as_str);
    let n: usize = args.get(1).map_or(1000, |a| a.parse().expect("integer"));
    let steps: usize = args.get(2).map_or(100, |a| a.parse().expect("integer"));
    let p = prepared(name, n, steps);
    let mut session = Session::start(&p).expect("start");
    let q = ConvexPolygon::unit_square();
    let phi = GaussianMixture::paper();
    let scale = phi.length_scales().expect("Gaussian terms");
    let auto = Rule::auto(DEFAULT_TOLERANCE).expect("valid");
    let choice = |cell: PolygonView<'_>| match auto.for_cell(cell, Some(&scale)) {
        Rule::Cell(r) => r.choice().map(|c| (c.degree(), c.levels())),
        _ => None,
    };
    let snapshot = |positions: &[Point]| {
        let cells = VoronoiPartition::new(&q, positions).expect("partition");
        (0..positions.len())
            .map(|i| (cells.cell(i).vertices().to_vec(), choice(cells.cell(i))))
            .collect::<Vec<_>>()
    };
    let mut before = snapshot(session.positions());
    let (mut changed_choice, mut changed_count, mut compared) = (0usize, 0usize, 0usize);
    let mut moved = Vec::new();
    for _ in 0..steps {
        session.step().expect("step");
        let now = snapshot(session.positions());
        for ((v0, c0), (v1, c1)) in before.iter().zip(&now) {
            compared += 1;
            changed_choice += usize::from(c0 != c1);
            if v0.len() == v1.len() {
                let d = v0
                    .iter()
                    .zip(v1)
                    .map(|(a, b)| (*a - *b).norm())
                    .fold(0.0f64, f64::max);
                moved.push(d / fan_radius(v0));
            } else {
                changed_count += 1;
            }
        }
        before = now;
    }
    let share = |k: usize| 100.0 * k as f64 / compared as f64;
    println!(
        "{name}, n = {n}, {steps} steps: choice changed in {:.1}% of robot-steps, vertex count in {:.1}%",
        share(changed_choice),
        share(changed_count)
    );
    println!(
        "  largest vertex displacement / fan radius (same count): median {:.3}, 10% {:.3}, 90% {:.3}",
        percentile(&mut moved, 0.5),
        percentile(&mut moved, 0.1),
        percentile(&mut moved, 0.9)
    );
}
