//! Property tests of the quadrature crate, against independent references: exact
//! polygon moments (Green's theorem, `ladybug_quadrature::exact`, itself checked against
//! closed forms below) and exact Gaussian integrals (`ladybug_testkit::gaussian_exact`,
//! Owen's T and erf, no quadrature).

use ladybug_geometry::{ConvexPolygon, Point, PolygonView, Vector, VoronoiPartition};
use ladybug_quadrature::exact::{monomial_moment, polygon_moments};
use ladybug_quadrature::{QuadratureError, Rule, coverage_moments, integrate};
use ladybug_testkit::gaussian_exact;
use ladybug_testkit::strategies::{config, convex_polygon, generators_in, point_in};
use proptest::prelude::*;

const SIGMA: f64 = 0.18;

/// The paper's density (eq. 11), normalisation exactly as printed.
fn paper_phi(q: Point) -> f64 {
    let norm = 100.0 / (SIGMA * (2.0 * std::f64::consts::PI).sqrt());
    paper_means()
        .iter()
        .map(|mu| norm * (-(q - mu).norm_squared() / (2.0 * SIGMA * SIGMA)).exp())
        .sum()
}

fn paper_means() -> [Point; 2] {
    [
        Point::new(1.0 / 6.0, 1.0 / 6.0),
        Point::new(5.0 / 6.0, 5.0 / 6.0),
    ]
}

/// Exact mass, centroid and cost of the paper's density on a cell (the oracle).
fn paper_exact(cell: PolygonView<'_>, p: Point) -> (f64, Point, f64) {
    let norm = 100.0 / (SIGMA * (2.0 * std::f64::consts::PI).sqrt());
    let (mut m, mut l, mut c) = (0.0, Vector::zeros(), 0.0);
    for mu in paper_means() {
        let g = gaussian_exact::moments(cell.vertices(), mu, SIGMA, p);
        m += norm * g.mass;
        l += norm * g.first;
        c += norm * 0.5 * g.second_about_p;
    }
    (m, Point::from(l / m), c)
}

/// The monomials `(x − o_x)^a (y − o_y)^b` with `a + b ≤ degree` (in the order of
/// [`monomials`]) integrated by `rule`, all in one pass over its points: each
/// accumulator receives `w · (x − o_x)^a · (y − o_y)^b` point by point, the same
/// operations in the same order as a pass per monomial, so the same sums.
fn monomials_by_rule(cell: PolygonView<'_>, rule: &Rule, o: Point, degree: u32) -> Vec<f64> {
    let exponents = monomials(degree);
    let mut out = vec![0.0; exponents.len()];
    integrate(cell, rule, &mut out, |q, w, acc: &mut [f64]| {
        let (mut xp, mut yp) = ([0.0f64; 31], [0.0f64; 31]);
        for k in 0..=degree as usize {
            xp[k] = (q.x - o.x).powi(k as i32);
            yp[k] = (q.y - o.y).powi(k as i32);
        }
        for (s, &(a, b)) in acc.iter_mut().zip(&exponents) {
            *s += w * xp[a as usize] * yp[b as usize];
        }
    })
    .unwrap();
    out
}

/// The exponents `(a, b)` with `a + b ≤ degree`, `a` outer, `b` inner.
fn monomials(degree: u32) -> Vec<(u32, u32)> {
    (0..=degree)
        .flat_map(|a| (0..=degree - a).map(move |b| (a, b)))
        .collect()
}

/// Monomials about the polygon's centroid `o` are bounded by `R^(a+b)` with R the largest
/// vertex distance from `o`, so `∫|m| <= area · R^(a+b)`. Each rule sums ~N positive
/// weights times values of that size, each with relative rounding ~1e-16, plus the
/// affine map's rounding: 1e-13 of `area · R^(a+b)` bounds the error with margin (the
/// measured worst is ~1e-15). Relative to the value itself would be wrong for odd
/// monomials, whose integral about the centroid can be ~0.
fn monomial_tolerance(cell: PolygonView<'_>, o: Point, a: i32, b: i32) -> f64 {
    1e-13 * cell.area() * cell.max_distance_from(o).powi(a + b)
}

proptest! {
    #![proptest_config(config(64, 0x7175_6164_7261_7475, "proptest-regressions/quadrature.txt"))]

    /// Every triangle rule integrates every monomial up to its degree exactly on random
    /// convex polygons (fan of random triangles), against Green's theorem.
    #[test]
    fn triangle_rules_are_exact_to_their_degree(q in convex_polygon()) {
        let cell = q.view();
        let o = cell.centroid();
        // Green's theorem once per monomial (it does not depend on the rule).
        let exact: std::collections::HashMap<(u32, u32), f64> = monomials(30)
            .into_iter()
            .map(|(a, b)| ((a, b), monomial_moment(cell, o, a, b)))
            .collect();
        for degree in 1..=30u32 {
            let rule = Rule::triangle(degree).unwrap();
            let got = monomials_by_rule(cell, &rule, o, degree);
            for (&(a, b), got) in monomials(degree).iter().zip(got) {
                let exact = exact[&(a, b)];
                let tolerance = monomial_tolerance(cell, o, a as i32, b as i32);
                prop_assert!((got - exact).abs() <= tolerance,
                    "degree {} monomial x^{} y^{}: {} vs {}", degree, a, b, got, exact);
            }
        }
    }

    /// The fan's apex (which vertex the fan starts from) does not change the result
    /// beyond rounding, for the paper's density and a high-degree rule.
    #[test]
    fn results_do_not_depend_on_the_fan_apex(q in convex_polygon(), shift in 1usize..12) {
        let v = q.vertices();
        let rotated: Vec<Point> = (0..v.len()).map(|k| v[(k + shift) % v.len()]).collect();
        let r = ConvexPolygon::new(&rotated).unwrap();
        let p = q.centroid();
        let rule = Rule::triangle(25).unwrap();
        let phi = |x: Point| paper_phi(x + Vector::new(0.5, 0.5));
        let a = coverage_moments(q.view(), p, &rule, phi).unwrap();
        let b = coverage_moments(r.view(), p, &rule, phi).unwrap();
        // Different fans: both are exact to ~1e-13 here (degree 25 on cells of size 1 vs
        // sigma 0.18 is not exact, so compare to the oracle instead of to each other).
        let shifted: Vec<Point> = v.iter().map(|x| x + Vector::new(0.5, 0.5)).collect();
        let qs = ConvexPolygon::new(&shifted).unwrap();
        let (m, c, _) = paper_exact(qs.view(), p + Vector::new(0.5, 0.5));
        let scale = q.scale();
        for got in [a, b] {
            // Degree 25 on a unit-size polygon and sigma = 0.18: the notes measure ~1e-10
            // relative; 1e-8 is the bound for this test's larger polygons.
            prop_assert!(((got.mass - m) / m).abs() < 1e-8, "{} vs {}", got.mass, m);
            prop_assert!((got.centroid + Vector::new(0.5, 0.5) - c).norm() < 1e-8 * scale);
        }
        // And the two fans agree with each other at least as well as each with the truth.
        prop_assert!(((a.mass - b.mass) / m).abs() < 2e-8);
    }

    /// Polynomial densities: quadrature of degree ≥ the density's degree + 2 (the cost
    /// integrand ½|q−p|² φ adds 2) equals the exact moments.
    #[test]
    fn exact_moments_agree_with_quadrature_for_polynomial_densities(
        q in convex_polygon(), c in proptest::collection::vec(-1.0f64..1.0, 6)
    ) {
        let cell = q.view();
        let o = cell.centroid();
        // phi = 3 + c0 x + c1 y + c2 x^2 + c3 xy + c4 y^2 about o; positive on the polygon
        // (|x|,|y| <= 0.5 so the variable part is at most 5 × 0.5 < 3).
        let phi = |x: Point| {
            let d = x - o;
            3.0 + c[0] * d.x + c[1] * d.y + c[2] * d.x * d.x + c[3] * d.x * d.y + c[4] * d.y * d.y
        };
        let m = coverage_moments(cell, o, &Rule::triangle(4).unwrap(), phi).unwrap();
        let mm = |a, b| monomial_moment(cell, o, a, b);
        let mass = 3.0 * mm(0, 0) + c[0] * mm(1, 0) + c[1] * mm(0, 1) + c[2] * mm(2, 0) + c[3] * mm(1, 1) + c[4] * mm(0, 2);
        let lx = 3.0 * mm(1, 0) + c[0] * mm(2, 0) + c[1] * mm(1, 1) + c[2] * mm(3, 0) + c[3] * mm(2, 1) + c[4] * mm(1, 2);
        let cost = 0.5 * (3.0 * (mm(2, 0) + mm(0, 2))
            + c[0] * (mm(3, 0) + mm(1, 2)) + c[1] * (mm(2, 1) + mm(0, 3))
            + c[2] * (mm(4, 0) + mm(2, 2)) + c[3] * (mm(3, 1) + mm(1, 3)) + c[4] * (mm(2, 2) + mm(0, 4)));
        // Sums of O(10) exact terms of size <= 3 area: 1e-13 relative to 3·area.
        let tol = 1e-13 * 3.0 * cell.area();
        prop_assert!((m.mass - mass).abs() < tol);
        prop_assert!(((m.centroid.x - o.x) * m.mass - lx).abs() < tol);
        prop_assert!((m.cost - cost).abs() < tol);
    }
}

#[test]
fn exact_moments_match_closed_forms() {
    // Rectangle [0, a] × [0, b]: ∫x^p y^q = a^(p+1) b^(q+1) / ((p+1)(q+1)).
    let (a, b) = (2.0, 0.5);
    let r = ConvexPolygon::rectangle(0.0, 0.0, a, b).unwrap();
    for p in 0..6u32 {
        for q in 0..6u32 {
            let exact = a.powi(p as i32 + 1) * b.powi(q as i32 + 1) / f64::from((p + 1) * (q + 1));
            let got = monomial_moment(r.view(), Point::origin(), p, q);
            assert!(
                (got - exact).abs() <= 1e-14 * exact,
                "x^{p} y^{q}: {got} vs {exact}"
            );
        }
    }
    // Triangle (0,0), (1,0), (0,1): ∫x^p y^q = p! q! / (p+q+2)!.
    let t = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(1.0, 0.0),
        Point::new(0.0, 1.0),
    ])
    .unwrap();
    let f = |n: u32| (1..=n).map(f64::from).product::<f64>();
    for p in 0..8u32 {
        for q in 0..8u32 {
            let exact = f(p) * f(q) / f(p + q + 2);
            let got = monomial_moment(t.view(), Point::origin(), p, q);
            assert!(
                (got - exact).abs() <= 1e-14 * exact,
                "x^{p} y^{q}: {got} vs {exact}"
            );
        }
    }
    let m = polygon_moments(r.view(), Point::new(1.0, 0.25));
    assert!((m.area - 1.0).abs() < 1e-15 && m.first.norm() < 1e-15);
    assert!((m.second[0] - a * a * a * b / 12.0).abs() < 1e-15 && m.second[1].abs() < 1e-15);
}

/// Cells of a real partition: 10 and 200 robots drawn uniformly (seeded) in the unit square.
fn partition_cells(n: usize, seed: u64) -> (Vec<Point>, VoronoiPartition) {
    let q = ConvexPolygon::unit_square();
    let mut s = seed;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let g: Vec<Point> = (0..n)
        .map(|_| point_in(&q, next(), next(), next()))
        .collect();
    let v = VoronoiPartition::new(&q, &g).unwrap();
    (g, v)
}

#[test]
fn adaptive_meets_its_tolerance_on_real_cells() {
    for (n, seed) in [(10, 1), (10, 2), (200, 3)] {
        let (g, v) = partition_cells(n, seed);
        for tol in [1e-6, 1e-10] {
            let rule = Rule::adaptive(tol).unwrap();
            for (i, &gi) in g.iter().enumerate() {
                let cell = v.cell(i);
                let got = coverage_moments(cell, gi, &rule, paper_phi).unwrap();
                let (m, c, cost) = paper_exact(cell, gi);
                let estimate = got.report.error_estimate.unwrap();
                assert!(estimate <= tol);
                // The mass and cost integrands are positive, so the rule's relative
                // tolerance is a bound on their relative error; the estimate is the
                // degree-10 error, pessimistic for the degree-15 value returned.
                assert!(
                    ((got.mass - m) / m).abs() <= tol,
                    "n={n} cell {i}: mass rel err {:e} > {tol:e}",
                    ((got.mass - m) / m).abs()
                );
                assert!(
                    ((got.cost - cost) / cost).abs() <= tol,
                    "cost rel err {:e}",
                    ((got.cost - cost) / cost).abs()
                );
                // Centroid: |δC| <= (|δ∫(q−p)φ| + |C−p| |δM|)/M <= 2 tol · diam(cell).
                let diam = 2.0 * cell.max_distance_from(gi);
                assert!(
                    (got.centroid - c).norm() <= 2.0 * tol * diam,
                    "centroid err {:e}",
                    (got.centroid - c).norm()
                );
            }
        }
    }
}

#[test]
fn highest_degree_matches_the_exact_gaussian_oracle() {
    // Degree 30 on 200-robot cells (size ~0.07 ≪ sigma): quadrature error far below
    // rounding, so the two independent routes must agree to rounding.
    let (g, v) = partition_cells(200, 9);
    let rule = Rule::triangle(30).unwrap();
    let rule25 = Rule::triangle(25).unwrap();
    let mut cost_checked = 0;
    for (i, &gi) in g.iter().enumerate() {
        let cell = v.cell(i);
        let got = coverage_moments(cell, gi, &rule, paper_phi).unwrap();
        let (m, c, cost) = paper_exact(cell, gi);
        let r = cell.max_distance_from(gi);
        // Mass and centroid: both routes are accurate to ~1e-14; measured worst 1.6e-14
        // (mass) and 9e-14 of the cell size (centroid).
        assert!(
            ((got.mass - m) / m).abs() < 1e-12,
            "cell {i}: {} vs {m}",
            got.mass
        );
        assert!((got.centroid - c).norm() < 1e-12 * r);
        // Cost: the oracle forms ∫|q−p|²G as ∫|q−μ|²G + 2(μ−p)·∫(q−μ)G + |μ−p|²∫G, whose
        // terms can be much larger than the result; κ below is exactly that ratio (the
        // condition number of the oracle's formula; measured up to ~1.3e3 on these cells),
        // so the oracle's relative accuracy is about ε κ with ε the accuracy of each term
        // (~2e-14, cf. the mass agreement above). The comparison is made only where the
        // oracle is well conditioned (κ <= 100); the cost is also checked exactly for
        // polynomial densities and against the oracle on 10-robot cells (adaptive test),
        // and below against degree 25. Quadrature integrates ½|q−p|²φ directly.
        let mut terms = 0.0;
        for mu in paper_means() {
            let d = (mu - gi).norm();
            let mass = gaussian_exact::mass(cell.vertices(), mu, SIGMA);
            let first = gaussian_exact::first_moment(cell.vertices(), mu, SIGMA) - mu.coords * mass;
            terms += gaussian_exact::second_moment_about(cell.vertices(), mu, SIGMA, mu)
                + 2.0 * d * first.norm()
                + d * d * mass;
        }
        let direct: f64 = paper_means()
            .iter()
            .map(|&mu| gaussian_exact::second_moment_about(cell.vertices(), mu, SIGMA, gi))
            .sum();
        let kappa = terms / direct;
        cost_checked += usize::from(kappa <= 100.0);
        assert!(
            kappa > 100.0 || ((got.cost - cost) / cost).abs() < 2e-12,
            "cell {i}: cost rel err {:e}, kappa {kappa:e}",
            ((got.cost - cost) / cost).abs()
        );
        // Quadrature against itself at degree 25: a positive integrand, no cancellation.
        let lower = coverage_moments(cell, gi, &rule25, paper_phi).unwrap();
        assert!(((got.cost - lower.cost) / got.cost).abs() < 1e-14);
    }
    // The conditional comparison is not vacuous (40 of the 200 cells measured).
    assert!(
        cost_checked >= g.len() / 10,
        "only {cost_checked} cells well conditioned"
    );
}

#[test]
fn paper_grid_interpretation() {
    // A rectangle: 49 midpoint samples; exact mass and centroid for linear densities.
    let r = ConvexPolygon::rectangle(0.0, 0.0, 0.7, 0.35).unwrap();
    let m = coverage_moments(r.view(), Point::origin(), &Rule::PaperGrid, |q| 1.0 + q.x).unwrap();
    assert_eq!(m.report.evaluations, 49);
    let exact_mass = 0.7 * 0.35 + 0.35 * 0.7 * 0.7 / 2.0;
    assert!((m.mass - exact_mass).abs() < 1e-14);
    // A triangle (0,0), (1,0), (0.3,1): only centres inside count. Centre (i, j) is
    // ((2i+1)/14, (2j+1)/14); it is inside iff x + 0.7 y <= 1 and x >= 0.3 y, i.e. in
    // integers 10(2i+1) + 7(2j+1) <= 140 and 10(2i+1) >= 3(2j+1) (no ties: parities differ).
    let t = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(1.0, 0.0),
        Point::new(0.3, 1.0),
    ])
    .unwrap();
    let m = coverage_moments(t.view(), Point::origin(), &Rule::PaperGrid, |_| 1.0).unwrap();
    let inside = (0..7i32)
        .flat_map(|i| (0..7i32).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            10 * (2 * i + 1) + 7 * (2 * j + 1) <= 140 && 10 * (2 * i + 1) >= 3 * (2 * j + 1)
        })
        .count();
    assert_eq!(m.report.evaluations, inside);
    // Each counted square has area 1/49: the mass is a masked sum, first-order wrong.
    assert!((m.mass - inside as f64 / 49.0).abs() < 1e-15);
    assert!((m.mass - 0.5).abs() > 1e-3);
    // A sliver with no centre inside falls back to the centroid, keeping the mass positive.
    let s = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(1.0, 0.0),
        Point::new(1.0, 0.01),
    ])
    .unwrap();
    let m = coverage_moments(s.view(), Point::origin(), &Rule::PaperGrid, |_| 2.0).unwrap();
    assert!(m.mass > 0.0);
}

/// `Report::evaluations` is what it says, the number of integrand evaluations: counted
/// here by the integrand itself, for triangle rules of every degree, the paper's grid,
/// the adaptive rule and the accuracy-driven rule, on polygons of 3 to 8 vertices.
#[test]
fn reports_count_the_integrand_evaluations() {
    let polygons: Vec<ConvexPolygon> = (3..=8)
        .map(|k| {
            let v: Vec<Point> = (0..k)
                .map(|j| {
                    let t = std::f64::consts::TAU * (j as f64 + 0.3) / k as f64;
                    Point::new(0.4 + 0.3 * t.cos(), 0.5 + 0.25 * t.sin())
                })
                .collect();
            ConvexPolygon::new(&v).unwrap()
        })
        .collect();
    let mut rules: Vec<Rule> = (1..=30).map(|d| Rule::triangle(d).unwrap()).collect();
    rules.push(Rule::PaperGrid);
    rules.push(Rule::adaptive(1e-9).unwrap());
    rules.push(Rule::auto(1e-10).unwrap());
    for q in &polygons {
        for rule in &rules {
            let mut calls = 0usize;
            let mut out = [0.0];
            let report = integrate(q.view(), rule, &mut out, |p, w, acc: &mut [f64]| {
                calls += 1;
                acc[0] += w * paper_phi(p);
            })
            .unwrap();
            assert_eq!(
                report.evaluations,
                calls,
                "{rule:?} on {} vertices",
                q.vertices().len()
            );
        }
    }
}

#[test]
fn errors_are_typed() {
    let q = ConvexPolygon::unit_square();
    assert!(matches!(
        Rule::triangle(0),
        Err(QuadratureError::UnknownDegree { degree: 0, .. })
    ));
    assert!(matches!(
        Rule::triangle(31),
        Err(QuadratureError::UnknownDegree {
            degree: 31,
            max: 30
        })
    ));
    assert!(matches!(
        Rule::adaptive(0.0),
        Err(QuadratureError::InvalidTolerance { .. })
    ));
    assert!(matches!(
        Rule::adaptive(f64::NAN),
        Err(QuadratureError::InvalidTolerance { .. })
    ));
    let zero = coverage_moments(q.view(), Point::origin(), &Rule::default(), |_| 0.0);
    assert!(
        matches!(zero, Err(QuadratureError::NonPositiveMass { .. })),
        "{zero:?}"
    );
    let nan = coverage_moments(q.view(), Point::origin(), &Rule::default(), |_| f64::NAN);
    assert!(
        matches!(nan, Err(QuadratureError::NonFinite { .. })),
        "{nan:?}"
    );
    let tiny_budget = Rule::Adaptive {
        tolerance: 1e-14,
        max_evaluations: 500,
    };
    let r = coverage_moments(q.view(), Point::origin(), &tiny_budget, paper_phi);
    assert!(
        matches!(r, Err(QuadratureError::ToleranceNotMet { .. })),
        "{r:?}"
    );
}

proptest! {
    #![proptest_config(config(32, 0x7175_6164_0002, "proptest-regressions/quadrature-cells.txt"))]

    /// On random real cells the default rule's mass and centroid agree with the oracle
    /// to the accuracy documented in `docs/quadrature.md` for cells small against σ:
    /// 1e-6 relative for cells within 0.15 of their robot (≈ σ). The rule's error grows
    /// with the cell's size over σ (larger cells: see the 10-robot table), which is why
    /// the bound is conditioned on size, not on the number of robots: a 30-robot
    /// partition can contain a long sliver (proptest found one 0.45 long, error 1.6e-6).
    #[test]
    fn default_rule_accuracy_on_random_cells(g in generators_in(ConvexPolygon::unit_square(), 30)) {
        let q = ConvexPolygon::unit_square();
        let v = match VoronoiPartition::new(&q, &g) { Ok(v) => v, Err(_) => return Err(TestCaseError::reject("coincident")) };
        let mut checked = 0;
        for (i, &gi) in g.iter().enumerate() {
            let r = v.cell(i).max_distance_from(gi);
            if r > 0.15 {
                continue;
            }
            checked += 1;
            let got = coverage_moments(v.cell(i), gi, &Rule::default(), paper_phi).unwrap();
            let (m, c, _) = paper_exact(v.cell(i), gi);
            prop_assert!(((got.mass - m) / m).abs() < 1e-6);
            prop_assert!((got.centroid - c).norm() < 1e-6 * r);
        }
        // Most cells of a random 30-robot partition are that small; cases where they are
        // not (shrinking collapses points) are rejected, and proptest fails the test if it
        // must reject too many, so the property cannot pass vacuously.
        if checked < 10 {
            return Err(TestCaseError::reject("fewer than 10 small cells"));
        }
    }
}

// ---------------------------------------------------------------------------------------
// The accuracy-driven rule (`Rule::Auto`) and the round-off floor (issues 11 and 15).
// ---------------------------------------------------------------------------------------

mod auto_rule {
    use super::*;
    use ladybug_control::{BasisNetwork, GaussianMixture, SensoryFunction, cell_coverage};
    use ladybug_quadrature::{
        CoverageMoments, DEFAULT_TOLERANCE, DensityScale, GaussianTerm, coverage_moments_batched,
    };
    use ladybug_testkit::strategies::seeded_points;

    /// The controllers' route: `Rule::for_cell` with the density's scale, then the batched
    /// moments (what `cell_coverage` does, keeping the report).
    fn moments(
        cell: PolygonView<'_>,
        p: Point,
        rule: &Rule,
        phi: &dyn SensoryFunction,
    ) -> CoverageMoments {
        let r = rule.for_cell(cell, phi.length_scales().as_ref());
        coverage_moments_batched(cell, p, &r, |b, out| phi.values_chunk(b, out)).unwrap()
    }

    /// Exact mass and centroid of `offset + Σ peak_j G_j` over a polygon (the oracle: Owen's
    /// T and erf, no quadrature; the constant's moments about a vertex by Green's theorem).
    fn exact(vertices: &[Point], scale: &DensityScale<'_>) -> (f64, Point) {
        let terms = scale.terms.iter().map(|t| (t.mean, t.sigma, t.peak));
        gaussian_exact::mixture_mass_centroid(vertices, scale.offset, terms)
    }

    /// The paper's two densities on the unit square: eq. 11, and eq. 35 with the paper's
    /// a = [a_min, 100, a_min, …, a_min, 100], a_min = 0.1.
    fn paper_densities() -> Vec<(&'static str, Box<dyn SensoryFunction>)> {
        let mut a = vec![0.1; 10];
        a[1] = 100.0;
        a[9] = 100.0;
        let basis = BasisNetwork::paper().with_parameters(a, 0.1).unwrap();
        vec![
            ("eq. 11", Box::new(GaussianMixture::paper())),
            ("eq. 35", Box::new(basis)),
        ]
    }

    /// `n` robots uniform in the unit square (seeded), then `iterations` Lloyd steps under
    /// the paper's mixture (each robot to its centroid, degree 20): a "real" partition,
    /// near the centroidal configurations the controllers converge to.
    fn lloyd(n: usize, seed: u64, iterations: usize) -> (Vec<Point>, VoronoiPartition) {
        let q = ConvexPolygon::unit_square();
        let mut p = seeded_points(&q, n, seed);
        let mut v = VoronoiPartition::new(&q, &p).unwrap();
        let rule = Rule::triangle(20).unwrap();
        for _ in 0..iterations {
            for (i, pi) in p.iter_mut().enumerate() {
                *pi = coverage_moments(v.cell(i), *pi, &rule, paper_phi)
                    .unwrap()
                    .centroid;
            }
            v.recompute(&q, &p).unwrap();
        }
        (p, v)
    }

    /// Every cell of real 10- and 1000-robot partitions (Lloyd-relaxed), and of a
    /// 10⁵-robot one (uniform: the start of a large run), meets the tolerance in centroid
    /// (relative to the cell's size, twice the largest robot-to-vertex distance, as
    /// `docs/quadrature.md` measures it) and in relative mass, for both paper densities.
    /// The reference is the exact oracle (Owen's T and erf, accurate to ~1e-15 relative,
    /// 1e-14 for the first moment of the smallest cells) for every cell up to 1000 robots
    /// and every 997th of the 10⁵; the other 10⁵ cells (radius ≈ 0.015σ) are compared with
    /// degree 15, whose error there is below 1e-30 of the mass (the bound of
    /// `spec/quadrature.md`), i.e. exact to rounding.
    #[test]
    fn auto_meets_its_tolerance_on_real_partitions() {
        let partitions = [
            lloyd(10, 2008, 60),
            lloyd(1000, 2008, 10),
            lloyd(100_000, 7, 0),
        ];
        let rules = [
            Rule::auto(1e-6).unwrap(),
            Rule::auto(DEFAULT_TOLERANCE).unwrap(),
        ];
        let mut checked = 0usize;
        // The cells are independent: split over the cores (each chunk's checks as in one
        // loop; a failed assertion in a chunk fails the test when the scope joins).
        let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
        for (name, phi) in paper_densities() {
            let scale = phi.length_scales().expect("a Gaussian density has a scale");
            for (p, v) in &partitions {
                let n = p.len();
                let check = |i: usize| -> usize {
                    let pi = p[i];
                    let mut checked = 0;
                    let cell = v.cell(i);
                    let (mass, centroid) = if n <= 1000 || i.is_multiple_of(997) {
                        exact(cell.vertices(), &scale)
                    } else {
                        let r = coverage_moments(cell, pi, &Rule::triangle(15).unwrap(), |q| {
                            phi.value(q)
                        })
                        .unwrap();
                        (r.mass, r.centroid)
                    };
                    let size = 2.0 * cell.max_distance_from(pi);
                    for rule in &rules {
                        let Rule::Auto { tolerance: tol } = *rule else {
                            unreachable!()
                        };
                        let got = moments(cell, pi, rule, phi.as_ref());
                        let estimate = got.report.error_estimate.unwrap();
                        assert!(
                            estimate <= tol && !got.report.at_floor,
                            "{name} n={n} cell {i}"
                        );
                        let (ce, me) = (
                            (got.centroid - centroid).norm() / size,
                            ((got.mass - mass) / mass).abs(),
                        );
                        assert!(
                            ce <= tol && me <= tol,
                            "{name} n={n} cell {i} tol {tol:e}: centroid {ce:e}, mass {me:e}"
                        );
                        checked += 1;
                    }
                    checked
                };
                let chunk = n.div_ceil(threads);
                checked += std::thread::scope(|s| {
                    let workers: Vec<_> = (0..n)
                        .step_by(chunk)
                        .map(|start| {
                            s.spawn(move || (start..n.min(start + chunk)).map(check).sum::<usize>())
                        })
                        .collect();
                    workers
                        .into_iter()
                        .map(|w| w.join().unwrap())
                        .sum::<usize>()
                });
            }
        }
        assert_eq!(checked, 2 * 2 * (10 + 1000 + 100_000));
        // The controllers' own route takes the same rule (same bits).
        let (p, v) = &partitions[1];
        let phi = GaussianMixture::paper();
        let rule = Rule::auto(DEFAULT_TOLERANCE).unwrap();
        for i in (0..p.len()).step_by(97) {
            let a = cell_coverage(v.cell(i), p[i], &phi, &rule).unwrap();
            let b = moments(v.cell(i), p[i], &rule, &phi);
            assert_eq!(a.centroid, b.centroid);
            assert_eq!(a.evaluations, b.report.evaluations);
        }
    }

    /// The a-priori bound (`spec/quadrature.md`: ρ = 0.4, K = 1) holds: on random
    /// triangles and quadrilaterals (thin ones included) of radius 0.02σ to 4σ at
    /// distance 0 to 6σ from the Gaussians, with one or two terms and an offset, the
    /// rule chosen at tolerances 1e-3 … 1e-12 errs by at most its estimate, against the
    /// exact oracle. (The oracle's own error, ~1e-15 (1 + D²), is far below the
    /// estimates compared: those under 1e-12 are skipped.)
    #[test]
    fn the_a_priori_bound_holds() {
        // (0x5eed is odd: `Xorshift`'s state `seed | 1` is the seed itself.)
        let mut r = ladybug_testkit::strategies::Xorshift::new(0x5eed);
        let mut next = || r.unit();
        let (mut compared, mut worst) = (0, 0.0f64);
        for case in 0..400 {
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
            let k = 3 + case % 2;
            let mut angles: Vec<f64> = (0..k).map(|_| std::f64::consts::TAU * next()).collect();
            angles.sort_by(f64::total_cmp);
            let pts: Vec<Point> = angles
                .iter()
                .map(|&t| {
                    let (x, y) = (r * t.cos(), r * thin * t.sin());
                    centre
                        + Vector::new(x * rot.cos() - y * rot.sin(), x * rot.sin() + y * rot.cos())
                })
                .collect();
            let Ok(cell) = ConvexPolygon::new(&pts) else {
                continue;
            };
            let terms = [
                GaussianTerm {
                    mean: Point::new(0.5, 0.5),
                    sigma,
                    peak: 1.0 + 9.0 * next(),
                },
                GaussianTerm {
                    mean: Point::new(0.5 + sigma * next(), 0.5 - 2.0 * sigma * next()),
                    sigma: sigma * (0.7 + 0.6 * next()),
                    peak: if case % 4 == 0 { 0.0 } else { 5.0 * next() },
                },
            ];
            let scale = DensityScale {
                offset: if case % 5 == 0 { 0.3 } else { 0.0 },
                terms: &terms,
            };
            let phi = |q: Point| {
                scale.offset
                    + terms
                        .iter()
                        .map(|t| {
                            t.peak
                                * (-(q - t.mean).norm_squared() / (2.0 * t.sigma * t.sigma)).exp()
                        })
                        .sum::<f64>()
            };
            let (mass, centroid) = exact(cell.vertices(), &scale);
            let p = cell.vertices()[0];
            let size = 2.0 * cell.view().max_distance_from(p);
            for tol in [1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-12] {
                let rule = Rule::auto(tol).unwrap().for_cell(cell.view(), Some(&scale));
                let Rule::Cell(c) = rule else {
                    panic!("a cell rule")
                };
                let Some(choice) = c.choice() else { continue };
                let got = coverage_moments(cell.view(), p, &rule, phi).unwrap();
                let estimate = choice.estimate();
                assert_eq!(got.report.error_estimate, Some(estimate));
                if estimate < 1e-12 {
                    continue;
                }
                let err =
                    ((got.centroid - centroid).norm() / size).max(((got.mass - mass) / mass).abs());
                worst = worst.max(err / estimate);
                compared += 1;
                assert!(
                    err <= estimate,
                    "case {case}: r/σ {:.3}, D/σ {:.2}, thin {thin:.2}, degree {} levels {}: error {err:e} > estimate {estimate:e}",
                    r / sigma,
                    d / sigma,
                    choice.degree(),
                    choice.levels()
                );
            }
        }
        // Not vacuous: many comparisons, and the bound is not absurdly loose everywhere.
        assert!(compared > 400, "{compared} comparisons");
        assert!(
            worst > 1e-4,
            "the bound is never within 1e4 of the error ({worst:e})"
        );
    }

    /// A cell-relative reference: the cell in coordinates about the robot `p` (differences
    /// of nearby doubles are exact), the density evaluated there as
    /// `offset + Σ peak exp(−|(p − μ) + x|²/(2σ²))` (`p − μ` rounded once: a shift of the
    /// density by ~1e-16, invisible at the cell's scale), by degree 30 on the fan split
    /// `levels` times. Returns the mass and the centroid minus `p`: accurate relative to the
    /// cell's own size, which no absolute oracle is for a 1e-9 cell at 0.3.
    fn local_reference(cell: PolygonView<'_>, p: Point, scale: &DensityScale<'_>) -> (f64, Vector) {
        let local: Vec<Point> = cell.vertices().iter().map(|v| Point::from(v - p)).collect();
        let shifts: Vec<Vector> = scale.terms.iter().map(|t| p - t.mean).collect();
        let size = 2.0 * cell.max_distance_from(p);
        let levels = if size > 0.05 { 3 } else { 0 };
        let (mut m, mut l) = (0.0, Vector::zeros());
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
        let rule = Rule::triangle(30).unwrap();
        for tri in tris {
            let Ok(t) = ConvexPolygon::new(&tri) else {
                continue;
            };
            let mut acc = [0.0; 3];
            integrate(t.view(), &rule, &mut acc, |x, w, out: &mut [f64]| {
                let mut phi = scale.offset;
                for (term, s) in scale.terms.iter().zip(&shifts) {
                    let d = s + x.coords;
                    phi += term.peak * (-d.norm_squared() / (2.0 * term.sigma * term.sigma)).exp();
                }
                out[0] += w * phi;
                out[1] += w * phi * x.x;
                out[2] += w * phi * x.y;
            })
            .unwrap();
            m += acc[0];
            l += Vector::new(acc[1], acc[2]);
        }
        (m, l / m)
    }

    /// Robots launched from one spot (issue 15): clustered in boxes of side 1e-3 … 1e-9,
    /// their cells tiny, coordinates ~0.3, and the outer cells thin wedges out to ∂Q. At a
    /// tolerance of 1e-11 both the adaptive and the accuracy-driven rule answer (they used
    /// to exhaust the adaptive budget), each within its reported estimate of a reference
    /// accurate relative to the cell, and say when the tolerance was below the floor.
    #[test]
    fn tiny_cells_stop_at_their_floor() {
        let q = ConvexPolygon::unit_square();
        let densities: Vec<(&str, Box<dyn SensoryFunction>)> = vec![
            ("eq. 11", Box::new(GaussianMixture::paper())),
            (
                "offset + one Gaussian",
                Box::new(
                    GaussianMixture::new(
                        0.5,
                        vec![ladybug_control::Gaussian {
                            mean: Point::new(0.3, 0.4),
                            sigma: 0.18,
                            weight: 100.0,
                        }],
                    )
                    .unwrap(),
                ),
            ),
        ];
        let tol = 1e-11;
        let (mut at_floor, mut cells) = ([0usize; 2], 0usize);
        for side in [1e-3, 1e-5, 1e-7, 1e-9] {
            for (corner, n) in [(Point::new(0.3, 0.3), 40), (Point::new(0.71, 0.52), 12)] {
                let bx =
                    ConvexPolygon::rectangle(corner.x, corner.y, corner.x + side, corner.y + side)
                        .unwrap();
                let p = seeded_points(&bx, n, 15);
                let v = VoronoiPartition::new(&q, &p).unwrap();
                for (name, phi) in &densities {
                    let scale = phi.length_scales().unwrap();
                    for (i, &pi) in p.iter().enumerate() {
                        let cell = v.cell(i);
                        let size = 2.0 * cell.max_distance_from(pi);
                        let (m_ref, c_ref) = local_reference(cell, pi, &scale);
                        for (k, rule) in [Rule::auto(tol).unwrap(), Rule::adaptive(tol).unwrap()]
                            .iter()
                            .enumerate()
                        {
                            let got = moments(cell, pi, rule, phi.as_ref());
                            let est = got.report.error_estimate.unwrap();
                            let ce = ((got.centroid - pi) - c_ref).norm() / size;
                            let me = ((got.mass - m_ref) / m_ref).abs();
                            // Auto's estimate bounds the centroid (relative to the size) and the
                            // mass; the adaptive one is per component relative to ∫|f_c|, so the
                            // centroid is within 2 est of the size (|q − p| ≤ size).
                            let bound = if k == 0 { est } else { 2.0 * est };
                            assert!(
                                me <= est && ce <= bound,
                                "{name}, box {side:e}, cell {i}, rule {k}: centroid {ce:e}, mass {me:e}, estimate {est:e}"
                            );
                            assert_eq!(
                                got.report.at_floor,
                                est > tol,
                                "{name} box {side:e} cell {i} rule {k}"
                            );
                            at_floor[k] += usize::from(got.report.at_floor);
                        }
                        cells += 1;
                    }
                }
            }
        }
        // Not vacuous: the tiny boxes' inner cells are below the floor for both rules.
        assert!(
            at_floor[0] > cells / 4 && at_floor[1] > cells / 4,
            "{at_floor:?} of {cells}"
        );
    }

    /// A cell much larger than a narrow peak at its corner: the unit square, its robot
    /// at the centre, `0.01 + G(centre, 0.5) + w G(corner, σ)` with the peak 0.02 in from
    /// the corner (0.68 from the centre, 4.5 to 34 σ), σ from 0.02 to 0.15 and w from
    /// 1e-6 to 100. Seen from a fan triangle's centroid the peak is a tiny share of φ
    /// there, yet it holds a real share of the mass (up to most of it at w = 100): the
    /// a-priori bound must count its whole series `S(d)` (`spec/quadrature.md`), whose
    /// terms for `t = ρ r/σ ≈ 6` and `D ≈ 14` still grow at the 40th, and subdivide (or
    /// fall back to the adaptive rule) where degree 30 cannot resolve it. Every case
    /// meets its tolerance against the exact Gaussian integrals, at 1e-6 and the
    /// default, with the estimate within the tolerance. (Before the series' rest was
    /// taken from its closed form, σ = 0.05 and 0.06 failed: the mass off by up to 7%
    /// at 1e-6, the estimate 5e-7.)
    #[test]
    fn a_narrow_peak_in_a_corner_is_not_skipped() {
        use ladybug_control::Gaussian;
        let q = ConvexPolygon::unit_square();
        let p = Point::new(0.5, 0.5);
        let size = 2.0 * q.view().max_distance_from(p);
        for sigma in [0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15] {
            for w in [1e-6, 1e-3, 1.0, 100.0] {
                let phi = GaussianMixture::new(
                    0.01,
                    vec![
                        Gaussian {
                            mean: p,
                            sigma: 0.5,
                            weight: 1.0,
                        },
                        Gaussian {
                            mean: Point::new(0.98, 0.98),
                            sigma,
                            weight: w,
                        },
                    ],
                )
                .unwrap();
                let scale = phi.length_scales().expect("a Gaussian density has a scale");
                let (mass, centroid) = exact(q.vertices(), &scale);
                for tol in [1e-6, DEFAULT_TOLERANCE] {
                    let got = moments(q.view(), p, &Rule::auto(tol).unwrap(), &phi);
                    let (ce, me) = (
                        (got.centroid - centroid).norm() / size,
                        ((got.mass - mass) / mass).abs(),
                    );
                    let case = format!("sigma {sigma}, w {w}, tol {tol:e}");

                    assert!(
                        ce <= tol && me <= tol,
                        "{case}: centroid {ce:e}, mass {me:e}"
                    );
                    let estimate = got.report.error_estimate.unwrap();
                    assert!(estimate <= tol, "{case}: estimate {estimate:e}");
                }
            }
        }
    }
}

/// The paper's grid is laid over the cell's own bounding box: a rectangle moved from the
/// origin to (2, −1), with the density moved along, gets the same 49 points moved, so
/// the same mass and the centroid moved (to rounding of coordinates ≤ 3).
#[test]
fn paper_grid_moves_with_its_cell() {
    let at_origin = ConvexPolygon::rectangle(0.0, 0.0, 0.7, 0.35).unwrap();
    let moved = ConvexPolygon::rectangle(2.0, -1.0, 2.7, -0.65).unwrap();
    let shift = Vector::new(2.0, -1.0);
    let a = coverage_moments(at_origin.view(), Point::origin(), &Rule::PaperGrid, |q| {
        1.0 + q.x * q.y
    })
    .unwrap();
    let b = coverage_moments(
        moved.view(),
        Point::origin() + shift,
        &Rule::PaperGrid,
        |q| {
            let p = q - shift;
            1.0 + p.x * p.y
        },
    )
    .unwrap();
    assert_eq!(b.report.evaluations, 49);
    assert!(
        (a.mass - b.mass).abs() < 1e-14 * a.mass,
        "{} vs {}",
        a.mass,
        b.mass
    );
    let (ca, cb) = (a.centroid, b.centroid - shift);
    assert!((ca - cb).norm() < 1e-14, "{ca:?} vs {cb:?}");
}

/// `DensityScale::is_valid` is its doc: every number finite, offset and peaks ≥ 0, every
/// σ > 0. Each field made invalid in turn, by NaN, an infinity or a sign.
#[test]
fn density_scale_validity_is_field_by_field() {
    use ladybug_quadrature::{DensityScale, GaussianTerm};
    let good = GaussianTerm {
        mean: Point::new(0.5, 0.5),
        sigma: 0.2,
        peak: 3.0,
    };
    let zero_peak = GaussianTerm { peak: 0.0, ..good };
    assert!(
        DensityScale {
            offset: 0.0,
            terms: &[good, zero_peak]
        }
        .is_valid()
    );
    assert!(
        DensityScale {
            offset: 1.5,
            terms: &[]
        }
        .is_valid()
    );
    for offset in [-0.1, f64::NAN, f64::INFINITY] {
        assert!(
            !DensityScale {
                offset,
                terms: &[good]
            }
            .is_valid(),
            "offset {offset}"
        );
    }
    let bad = [
        GaussianTerm {
            mean: Point::new(f64::NAN, 0.5),
            ..good
        },
        GaussianTerm {
            mean: Point::new(0.5, f64::INFINITY),
            ..good
        },
        GaussianTerm { sigma: 0.0, ..good },
        GaussianTerm {
            sigma: -0.2,
            ..good
        },
        GaussianTerm {
            sigma: f64::INFINITY,
            ..good
        },
        GaussianTerm { peak: -1.0, ..good },
        GaussianTerm {
            peak: f64::NAN,
            ..good
        },
    ];
    for t in bad {
        let scale = DensityScale {
            offset: 0.5,
            terms: &[good, t],
        };
        assert!(!scale.is_valid(), "{t:?}");
    }
}

/// `Rule::for_cell` leaves an adaptive rule as it is when its tolerance is invalid (so
/// that integrating reports it) or the density's scale is (so that no floor is derived
/// from it); with both valid it resolves the rule for the cell.
#[test]
fn for_cell_resolves_only_valid_adaptive_rules() {
    use ladybug_quadrature::{DensityScale, GaussianTerm};
    let cell = ConvexPolygon::unit_square();
    let good = [GaussianTerm {
        mean: Point::new(0.5, 0.5),
        sigma: 0.2,
        peak: 3.0,
    }];
    let bad = [GaussianTerm {
        sigma: f64::NAN,
        ..good[0]
    }];
    let (valid, invalid) = (
        DensityScale {
            offset: 0.1,
            terms: &good,
        },
        DensityScale {
            offset: 0.1,
            terms: &bad,
        },
    );
    let adaptive = |tolerance| Rule::Adaptive {
        tolerance,
        max_evaluations: 10_000,
    };
    for tolerance in [0.0, -1e-6, f64::NAN] {
        let r = adaptive(tolerance);
        let resolved = r.for_cell(cell.view(), Some(&valid));
        assert!(
            matches!(resolved, Rule::Adaptive { tolerance: t, .. } if t.to_bits() == tolerance.to_bits()),
            "tolerance {tolerance}: {resolved:?}"
        );
    }
    assert_eq!(
        adaptive(1e-8).for_cell(cell.view(), Some(&invalid)),
        adaptive(1e-8)
    );
    assert!(matches!(
        adaptive(1e-8).for_cell(cell.view(), Some(&valid)),
        Rule::Cell(_)
    ));
}

/// The chunked route (`integrate_chunked`, whose batches live in a per-thread buffer reused
/// from cell to cell) gives the batched route's bits (`integrate_batched`, a fresh batch
/// per call) for rules that fill one chunk, several chunks, subdivided fans and the
/// adaptive rule; after a chunked integration stopped on an error (out of budget), and
/// from inside a chunked integrand (the buffer is then in use: a fresh one is taken), it
/// still does.
#[test]
fn chunked_integration_is_the_batched_one_whatever_the_buffer_saw_before() {
    use ladybug_quadrature::{PointBatch, integrate_batched, integrate_chunked};
    let f = |b: &PointBatch, acc: &mut [f64]| {
        for k in 0..16 {
            let (x, y) = (b.x[k], b.y[k]);
            let g = (-((x - 0.3) * (x - 0.3) + (y - 0.6) * (y - 0.6)) / 0.02).exp();
            acc[0] += b.w[k] * g;
            acc[1] += b.w[k] * g * x;
            acc[2] += b.w[k] * g * y;
        }
    };
    let chunks = |bs: &[PointBatch], acc: &mut [f64]| bs.iter().for_each(|b| f(b, acc));
    let corners: Vec<Point> = (0..6)
        .map(|k| {
            let a = std::f64::consts::PI * f64::from(k) / 3.0 + 0.1;
            Point::new(0.5 + 0.4 * a.cos(), 0.5 + 0.4 * a.sin())
        })
        .collect();
    let hexagon = ConvexPolygon::new(&corners).expect("convex");
    let square = ConvexPolygon::unit_square();
    let rules = [
        Rule::default(),
        Rule::Triangle { degree: 20 },
        Rule::Triangle { degree: 30 },
        Rule::adaptive(1e-10).expect("valid"),
    ];
    let bits = |r: Result<_, QuadratureError>, out: [f64; 3]| {
        r.expect("integrates");
        out.map(f64::to_bits)
    };
    let batched = |cell: &ConvexPolygon, rule: &Rule| {
        let mut out = [0.0; 3];
        bits(integrate_batched(cell.view(), rule, &mut out, f), out)
    };
    let chunked = |cell: &ConvexPolygon, rule: &Rule| {
        let mut out = [0.0; 3];
        bits(integrate_chunked(cell.view(), rule, &mut out, chunks), out)
    };
    for cell in [&square, &hexagon] {
        for rule in &rules {
            assert_eq!(chunked(cell, rule), batched(cell, rule), "{rule:?}");
        }
    }
    // An adaptive integration out of budget stops part-way, its batches left in the buffer.
    let starved = Rule::Adaptive {
        tolerance: 1e-14,
        max_evaluations: 200,
    };
    let mut out = [0.0; 3];
    let r = integrate_chunked(hexagon.view(), &starved, &mut out, chunks);
    assert!(
        matches!(r, Err(QuadratureError::ToleranceNotMet { .. })),
        "{r:?}"
    );
    for rule in &rules {
        assert_eq!(
            chunked(&square, rule),
            batched(&square, rule),
            "after an error"
        );
    }
    // Nested: the inner integration runs while the outer one holds the buffer.
    let mut inner = None;
    let mut outer = [0.0; 3];
    integrate_chunked(square.view(), &Rule::default(), &mut outer, |bs, acc| {
        if inner.is_none() {
            inner = Some(chunked(&hexagon, &Rule::Triangle { degree: 30 }));
        }
        chunks(bs, acc);
    })
    .expect("integrates");
    let fresh = batched(&hexagon, &Rule::Triangle { degree: 30 });
    assert_eq!(inner, Some(fresh), "nested");
    assert_eq!(outer.map(f64::to_bits), batched(&square, &Rule::default()));
}
