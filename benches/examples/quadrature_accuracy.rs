//! The accuracy-against-cost table of `docs/quadrature.md`:
//! `cargo run --release -p ladybug-benches --example quadrature_accuracy`.
//!
//! For every cell of a real 10-robot and a real 1000-robot partition (Lloyd-relaxed
//! under the paper's two-Gaussian density), each rule's centroid is compared with the
//! exact one (Owen's T / erf oracle, no quadrature). The centroid error is relative to
//! the cell's size (twice the largest distance from the robot to a vertex).

use ladybug_benches::{MEANS, SIGMA, lloyd_partition, paper_density};
use ladybug_geometry::{Point, Vector};
use ladybug_quadrature::{Rule, coverage_moments};
use ladybug_testkit::gaussian_exact;

fn exact_centroid(vertices: &[Point]) -> (f64, Point) {
    let norm = 100.0 / (SIGMA * (2.0 * std::f64::consts::PI).sqrt());
    let (mut m, mut l) = (0.0, Vector::zeros());
    for mu in MEANS {
        let mu = Point::new(mu[0], mu[1]);
        m += norm * gaussian_exact::mass(vertices, mu, SIGMA);
        l += norm * gaussian_exact::first_moment(vertices, mu, SIGMA);
    }
    (m, Point::from(l / m))
}

fn main() {
    let mut rules: Vec<(String, Rule)> = vec![("7×7 grid (paper)".into(), Rule::PaperGrid)];
    for d in [4, 6, 8, 10, 12, 15, 20, 25, 30] {
        rules.push((
            format!("triangle, degree {d}"),
            Rule::Triangle { degree: d },
        ));
    }
    for tol in [1e-6, 1e-10] {
        rules.push((
            format!("adaptive, {tol:e}"),
            Rule::Adaptive {
                tolerance: tol,
                max_evaluations: 10_000_000,
            },
        ));
    }
    for (n, iterations) in [(10, 60), (1000, 30)] {
        let (p, v) = lloyd_partition(n, 2008, iterations);
        let exact: Vec<(f64, Point)> = (0..n)
            .map(|i| exact_centroid(v.cell(i).vertices()))
            .collect();
        println!("\n### {n} robots ({iterations} Lloyd iterations from seed 2008)\n");
        println!(
            "| rule | evaluations per cell (mean) | centroid error / cell size: median | max | mass rel. error: max |"
        );
        println!("|---|---:|---:|---:|---:|");
        for (name, rule) in &rules {
            let (mut evals, mut errs, mut mass_err) = (0usize, Vec::with_capacity(n), 0.0f64);
            for (i, (&pi, &(mass, centroid))) in p.iter().zip(&exact).enumerate() {
                let m = coverage_moments(v.cell(i), pi, rule, paper_density).expect("valid rule");
                evals += m.report.evaluations;
                let size = 2.0 * v.cell(i).max_distance_from(pi);
                errs.push((m.centroid - centroid).norm() / size);
                mass_err = mass_err.max(((m.mass - mass) / mass).abs());
            }
            errs.sort_by(f64::total_cmp);
            println!(
                "| {name} | {:.1} | {:.1e} | {:.1e} | {:.1e} |",
                evals as f64 / n as f64,
                errs[n / 2],
                errs[n - 1],
                mass_err
            );
        }
    }
}
