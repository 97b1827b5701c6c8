//! The accuracy-against-cost tables of `docs/quadrature.md`:
//! `cargo run --release -p ladybug-benches --example quadrature_accuracy
//! [fixed|auto|bound|floor] [max robots]` (every table and size by default; the 10⁵-robot
//! partition and its oracle take a few minutes).
//!
//! `fixed`: for every cell of a real 10-robot and a real 1000-robot partition
//! (Lloyd-relaxed under the paper's two-Gaussian density), each fixed rule's centroid is
//! compared with the exact one (Owen's T / erf oracle, no quadrature). The centroid error
//! is relative to the cell's size (twice the largest distance from the robot to a vertex).
//!
//! `auto`: the accuracy-driven rule (`Rule::Auto`) at several tolerances on real 10-,
//! 1000- and 10⁵-robot partitions, for the paper's two densities (eq. 11; eq. 35 with the
//! paper's a): the degrees it chose, evaluations per cell, the worst measured errors
//! against the oracle, and how many cells exceed the tolerance (must be 0).
//!
//! `bound`: the a-priori bound's error / estimate over random cells against the oracle.
//! `floor`: clustered robots in boxes of side 1e-3 … 1e-9, both rules at 1e-11.
//! `rows K`: print the K-th configuration of issue 15 as `ladybug cells` input.

use ladybug_benches::{MEANS, SIGMA, lloyd_partition, paper_density};
use ladybug_geometry::{Point, PolygonView, VoronoiPartition};
use ladybug_quadrature::exact::polygon_moments;
use ladybug_quadrature::{DensityScale, GaussianTerm, Rule, coverage_moments};
use ladybug_testkit::gaussian_exact;

fn norm() -> f64 {
    1.0 / (SIGMA * (2.0 * std::f64::consts::PI).sqrt())
}

/// A density of the paper: constant + Gaussians `(mean, weight)` of width σ = 0.18 with
/// the paper's normalisation `weight / (σ √(2π))`.
struct Paper {
    name: &'static str,
    offset: f64,
    gaussians: Vec<(Point, f64)>,
    terms: Vec<GaussianTerm>,
}

impl Paper {
    fn new(name: &'static str, offset: f64, gaussians: Vec<(Point, f64)>) -> Self {
        let terms = gaussians
            .iter()
            .map(|&(mean, w)| GaussianTerm {
                mean,
                sigma: SIGMA,
                peak: w * norm(),
            })
            .collect();
        Self {
            name,
            offset,
            gaussians,
            terms,
        }
    }

    /// Eq. 11: weights 100 at (1/6, 1/6) and (5/6, 5/6).
    fn mixture() -> Self {
        let g = MEANS
            .iter()
            .map(|m| (Point::new(m[0], m[1]), 100.0))
            .collect();
        Self::new("eq. 11 mixture", 0.0, g)
    }

    /// Eq. 35 with the paper's a = [a_min, 100, a_min, …, a_min, 100], a_min = 0.1: a
    /// constant and a 3 × 3 grid, row by row from the lower left.
    fn basis() -> Self {
        let mut g = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                let w = if (i, j) == (0, 0) || (i, j) == (2, 2) {
                    100.0
                } else {
                    0.1
                };
                let c = |k: usize| (k as f64 + 0.5) / 3.0;
                g.push((Point::new(c(i), c(j)), w));
            }
        }
        Self::new("eq. 35 basis, paper's a", 0.1, g)
    }

    fn value(&self, q: Point) -> f64 {
        let s2 = 2.0 * SIGMA * SIGMA;
        self.offset
            + self
                .gaussians
                .iter()
                .map(|&(m, w)| w * norm() * (-(q - m).norm_squared() / s2).exp())
                .sum::<f64>()
    }

    fn scale(&self) -> DensityScale<'_> {
        DensityScale {
            offset: self.offset,
            terms: &self.terms,
        }
    }

    /// Exact mass and centroid (oracle: no quadrature).
    fn exact(&self, cell: PolygonView<'_>) -> (f64, Point) {
        // The constant's moments about a vertex (about the origin a tiny cell far from it
        // would lose digits to cancellation).
        let o = cell.vertices()[0];
        let pm = polygon_moments(cell, o);
        let (mut m, mut l) = (
            self.offset * pm.area,
            (pm.first + o.coords * pm.area) * self.offset,
        );
        for &(mu, w) in &self.gaussians {
            m += w * norm() * gaussian_exact::mass(cell.vertices(), mu, SIGMA);
            l += gaussian_exact::first_moment(cell.vertices(), mu, SIGMA) * (w * norm());
        }
        (m, Point::from(l / m))
    }
}

fn fixed_tables() {
    let paper = Paper::mixture();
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
        let exact: Vec<(f64, Point)> = (0..n).map(|i| paper.exact(v.cell(i))).collect();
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

/// Degrees chosen, as `d (share%)` for the three most frequent, plus the range.
fn degree_summary(counts: &[usize; 31], subdivided: usize, n: usize) -> String {
    let mut by: Vec<(usize, usize)> = counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(d, c)| (d, *c))
        .collect();
    let (lo, hi) = (by.first().map_or(0, |x| x.0), by.last().map_or(0, |x| x.0));
    by.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let top: Vec<String> = by
        .iter()
        .take(3)
        .map(|(d, c)| format!("{d} ({:.0}%)", 100.0 * *c as f64 / n as f64))
        .collect();
    let mut s = format!("{lo}–{hi}: {}", top.join(", "));
    if subdivided > 0 {
        s += &format!("; {subdivided} subdivided");
    }
    s
}

fn auto_tables(max_robots: usize) {
    let densities = [Paper::mixture(), Paper::basis()];
    let partitions: Vec<(usize, usize, Vec<Point>, VoronoiPartition)> =
        [(10usize, 60usize), (1000, 30), (100_000, 5)]
            .into_iter()
            .filter(|&(n, _)| n <= max_robots)
            .map(|(n, it)| {
                let (p, v) = lloyd_partition(n, 2008, it);
                (n, it, p, v)
            })
            .collect();
    for paper in &densities {
        println!("\n### `Rule::Auto`, {}\n", paper.name);
        println!(
            "| robots | tolerance | degrees chosen | evaluations per cell (mean) | centroid error / cell size: max | mass rel. error: max | cells above tolerance |"
        );
        println!("|---:|---:|---|---:|---:|---:|---:|");
        let scale = paper.scale();
        for (n, _, p, v) in &partitions {
            let exact: Vec<(f64, Point)> = (0..*n).map(|i| paper.exact(v.cell(i))).collect();
            for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
                let rule = Rule::auto(tol).expect("valid tolerance");
                let (mut evals, mut cerr, mut merr, mut above) = (0usize, 0.0f64, 0.0f64, 0);
                let (mut counts, mut subdivided, mut adaptive) = ([0usize; 31], 0, 0);
                for (i, (&pi, &(mass, centroid))) in p.iter().zip(&exact).enumerate() {
                    let cell = v.cell(i);
                    let r = rule.for_cell(cell, Some(&scale));
                    match r {
                        Rule::Cell(c) => match c.choice() {
                            Some(ch) => {
                                counts[ch.degree() as usize] += 1;
                                subdivided += usize::from(ch.levels() > 0);
                            }
                            None => adaptive += 1,
                        },
                        _ => adaptive += 1,
                    }
                    let m = coverage_moments(cell, pi, &r, |q| paper.value(q)).expect("rule");
                    evals += m.report.evaluations;
                    let size = 2.0 * cell.max_distance_from(pi);
                    let (ce, me) = (
                        (m.centroid - centroid).norm() / size,
                        ((m.mass - mass) / mass).abs(),
                    );
                    cerr = cerr.max(ce);
                    merr = merr.max(me);
                    above += usize::from(ce > tol || me > tol);
                }
                let mut degrees = degree_summary(&counts, subdivided, *n);
                if adaptive > 0 {
                    degrees += &format!("; {adaptive} adaptive");
                }
                println!(
                    "| {n} | {tol:.0e} | {degrees} | {:.1} | {cerr:.1e} | {merr:.1e} | {above} |",
                    evals as f64 / *n as f64
                );
            }
        }
    }
}

/// `bound`: the a-priori bound against the exact oracle on random cells (the experiment
/// of `tests/quadrature.rs::the_a_priori_bound_holds`, more cases): the distribution of
/// error / estimate (must be ≤ 1; how far below says how pessimistic the bound is).
fn bound_table() {
    let mut s = 0x5eed_u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut ratios = Vec::new();
    for case in 0..2000 {
        let sigma = 0.05 + next();
        let r = sigma * 10f64.powf(-1.7 + 2.3 * next());
        let d = sigma * 6.0 * next();
        let a = std::f64::consts::TAU * next();
        let centre = Point::new(0.5 + d * a.cos(), 0.5 + d * a.sin());
        let thin = if case % 3 == 0 {
            0.03 + 0.2 * next()
        } else {
            0.3 + 0.7 * next()
        };
        let rot = std::f64::consts::TAU * next();
        let mut angles: Vec<f64> = (0..3 + case % 2)
            .map(|_| std::f64::consts::TAU * next())
            .collect();
        angles.sort_by(f64::total_cmp);
        let pts: Vec<Point> = angles
            .iter()
            .map(|&t| {
                let (x, y) = (r * t.cos(), r * thin * t.sin());
                Point::new(
                    centre.x + x * rot.cos() - y * rot.sin(),
                    centre.y + x * rot.sin() + y * rot.cos(),
                )
            })
            .collect();
        let Ok(cell) = ladybug_geometry::ConvexPolygon::new(&pts) else {
            continue;
        };
        let terms = [GaussianTerm {
            mean: Point::new(0.5, 0.5),
            sigma,
            peak: 1.0,
        }];
        let scale = DensityScale {
            offset: 0.0,
            terms: &terms,
        };
        let phi = |q: Point| (-(q - terms[0].mean).norm_squared() / (2.0 * sigma * sigma)).exp();
        let v = cell.vertices();
        let m = gaussian_exact::mass(v, terms[0].mean, sigma);
        let c = Point::from(gaussian_exact::first_moment(v, terms[0].mean, sigma) / m);
        let p = v[0];
        let size = 2.0 * cell.view().max_distance_from(p);
        for tol in [1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-12] {
            let rule = Rule::auto(tol)
                .expect("valid")
                .for_cell(cell.view(), Some(&scale));
            let Some(estimate) = (match rule {
                Rule::Cell(r) => r.choice().map(|c| c.estimate()),
                _ => None,
            }) else {
                continue;
            };
            if estimate < 1e-12 {
                continue;
            }
            let g = coverage_moments(cell.view(), p, &rule, phi).expect("rule");
            let err = ((g.centroid - c).norm() / size).max(((g.mass - m) / m).abs());
            ratios.push(err / estimate);
        }
    }
    ratios.sort_by(f64::total_cmp);
    let q = |f: f64| ratios[((ratios.len() - 1) as f64 * f) as usize];
    println!("\n### The a-priori bound against the exact oracle\n");
    println!("| comparisons | error / estimate: max | 99% | 90% | median |");
    println!("|---:|---:|---:|---:|---:|");
    println!(
        "| {} | {:.2} | {:.1e} | {:.1e} | {:.1e} |",
        ratios.len(),
        q(1.0),
        q(0.99),
        q(0.9),
        q(0.5)
    );
}

/// `floor`: robots clustered in boxes of side 1e-3 … 1e-9 at (0.3, 0.3) under the paper's
/// mixture, tolerance 1e-11: how many cells are below their floor, the estimates, the
/// errors against a reference accurate relative to the cell (the cell about its robot,
/// degree 30) over the rule's bound (auto: the estimate, for centroid / size and mass;
/// adaptive: the estimate for the mass and twice it for the centroid, its estimate being
/// per component relative to `∫|f_c|`), and evaluations per cell, for both rules.
fn floor_table() {
    let paper = Paper::mixture();
    let scale = paper.scale();
    let q = ladybug_geometry::ConvexPolygon::unit_square();
    println!("\n### Clustered robots, tolerance 1e-11 (eq. 11)\n");
    println!(
        "| box side | rule | cells at the floor | estimate: median | error / bound: max | evaluations per cell |"
    );
    println!("|---:|---|---:|---:|---:|---:|");
    for side in [1e-3, 1e-5, 1e-7, 1e-9] {
        let n = 200;
        let mut s = 0x1357_u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let p: Vec<Point> = (0..n)
            .map(|_| Point::new(0.3 + side * next(), 0.3 + side * next()))
            .collect();
        let v = VoronoiPartition::new(&q, &p).expect("distinct robots");
        let reference: Vec<(f64, ladybug_geometry::Vector)> = (0..n)
            .map(|i| local_reference(v.cell(i), p[i], &paper))
            .collect();
        for (name, rule, centroid_factor) in [
            ("adaptive", Rule::adaptive(1e-11).expect("valid"), 2.0),
            ("auto", Rule::auto(1e-11).expect("valid"), 1.0),
        ] {
            let (mut floor, mut evals, mut worst, mut est) = (0, 0usize, 0.0f64, Vec::new());
            for (i, &pi) in p.iter().enumerate() {
                let r = rule.for_cell(v.cell(i), Some(&scale));
                let g = coverage_moments(v.cell(i), pi, &r, |x| paper.value(x)).expect("rule");
                let e = g.report.error_estimate.expect("an estimate");
                let (m, c) = reference[i];
                let size = 2.0 * v.cell(i).max_distance_from(pi);
                let ce = ((g.centroid - pi) - c).norm() / size;
                let err = (ce / centroid_factor).max(((g.mass - m) / m).abs());
                worst = worst.max(err / e);
                floor += usize::from(g.report.at_floor);
                evals += g.report.evaluations;
                est.push(e);
            }
            est.sort_by(f64::total_cmp);
            println!(
                "| {side:.0e} | {name} | {floor} of {n} | {:.1e} | {worst:.2} | {:.0} |",
                est[n / 2],
                evals as f64 / n as f64
            );
        }
    }
}

/// The cell about its robot `p` (differences of nearby doubles are exact), the density
/// there as `Σ peak exp(−|(p − μ) + x|²/(2σ²))`, degree 30 on the fan split 3 times for
/// large cells: mass and centroid − p, accurate relative to the cell.
fn local_reference(
    cell: PolygonView<'_>,
    p: Point,
    paper: &Paper,
) -> (f64, ladybug_geometry::Vector) {
    let local: Vec<Point> = cell.vertices().iter().map(|v| Point::from(v - p)).collect();
    let levels = if 2.0 * cell.max_distance_from(p) > 0.05 {
        3
    } else {
        0
    };
    let mut tris: Vec<[Point; 3]> = (1..local.len() - 1)
        .map(|k| [local[0], local[k], local[k + 1]])
        .collect();
    for _ in 0..levels {
        let mid = |a: Point, b: Point| Point::from((a.coords + b.coords) * 0.5);
        tris = tris
            .into_iter()
            .flat_map(|[a, b, c]| {
                let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    let shifts: Vec<_> = paper
        .gaussians
        .iter()
        .map(|&(m, w)| (p - m, w * norm()))
        .collect();
    let s2 = 2.0 * SIGMA * SIGMA;
    let (mut m, mut l) = (0.0, ladybug_geometry::Vector::zeros());
    for tri in tris {
        let Ok(t) = ladybug_geometry::ConvexPolygon::new(&tri) else {
            continue;
        };
        let mut acc = [0.0; 3];
        ladybug_quadrature::integrate(
            t.view(),
            &Rule::Triangle { degree: 30 },
            &mut acc,
            |x, w, out: &mut [f64]| {
                let mut phi = paper.offset;
                for &(s, peak) in &shifts {
                    phi += peak * (-(s + x.coords).norm_squared() / s2).exp();
                }
                out[0] += w * phi;
                out[1] += w * phi * x.x;
                out[2] += w * phi * x.y;
            },
        )
        .expect("degree 30");
        m += acc[0];
        l += ladybug_geometry::Vector::new(acc[1], acc[2]);
    }
    (m, l / m)
}

/// `rows K` (K = 1, 2, 3): the K-th clustered configuration of issue 15 as `ladybug
/// cells` input (the generator and seeds of `crates/cli/tests/cells_floor.rs`): 200 robots
/// in a 1e-6 box at (0.3, 0.3) with an offset and one Gaussian, 2000 in a 1e-6 box with
/// the paper's density, 10 in a 1e-9 box at (0.5, 0.5) with the offset and Gaussian.
fn print_row(k: usize) {
    let (n, x0, side, seed, density) = match k {
        1 => (200, 0.3, 1e-6, 1, ONE_GAUSSIAN),
        2 => (2000, 0.3, 1e-6, 2, PAPER),
        3 => (10, 0.5, 1e-9, 3, ONE_GAUSSIAN),
        _ => panic!("rows 1, 2 or 3"),
    };
    let mut s: u64 = seed;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let p: Vec<String> = (0..n)
        .map(|_| format!("[{:e}, {:e}]", x0 + side * next(), x0 + side * next()))
        .collect();
    println!(
        r#"{{"region": [[0,0],[1,0],[1,1],[0,1]], "positions": [{}], "density": {density}}}"#,
        p.join(",")
    );
}

const ONE_GAUSSIAN: &str = r#"{"kind": "gaussian-mixture", "offset": 0.5, "gaussians": [{"mean": [0.3, 0.4], "sigma": 0.18, "weight": 100}]}"#;
const PAPER: &str = r#"{"kind": "gaussian-mixture", "gaussians": [{"mean": [0.16666666666666666, 0.16666666666666666], "sigma": 0.18, "weight": 100}, {"mean": [0.8333333333333334, 0.8333333333333334], "sigma": 0.18, "weight": 100}]}"#;

fn main() {
    let what = std::env::args().nth(1).unwrap_or_default();
    if what == "rows" {
        print_row(
            std::env::args()
                .nth(2)
                .and_then(|k| k.parse().ok())
                .unwrap_or(1),
        );
        return;
    }
    let max_robots = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX);
    if what.is_empty() || what == "fixed" {
        fixed_tables();
    }
    if what.is_empty() || what == "auto" {
        auto_tables(max_robots);
    }
    if what.is_empty() || what == "bound" {
        bound_table();
    }
    if what.is_empty() || what == "floor" {
        floor_table();
    }
}
