//! The fast kernels against plain reference implementations kept in this file.
//!
//! The hot paths (the branch-free `exp`, the 16-point structure-of-arrays batches, the
//! vectorised densities with their per-cell cut-off, the batched coverage moments and the
//! one-pass adaptive kernel) are each compared with the obvious way of computing the same
//! thing: libm's `f64::exp`, per-point loops through `ladybug_quadrature::integrate`, the
//! Gaussian formula `w / (σ √(2π)) exp(−‖q − μ‖² / (2σ²))` written out, dense matrices.
//! Every tolerance is derived next to its assertion.

use ladybug_adaptation::{
    AdaptationGains, AdaptiveContext, AdaptiveRobotInput, LearnerView, RobotWorkspace, block_len,
    packed_len, robot_rates,
};
use ladybug_control::{
    BasisNetwork, CUTOFF_SIGMAS, ConstantTerm, Gaussian, GaussianMixture, SensoryFunction,
    cell_coverage, exp, exp_in_place,
};
use ladybug_geometry::{ConvexPolygon, Point, PolygonView, VoronoiPartition};
use ladybug_quadrature::exact::monomial_moment;
use ladybug_quadrature::{BATCH, PointBatch, Rule, coverage_moments, integrate, integrate_batched};
use ladybug_testkit::strategies::{config, convex_polygon, seeded_points};
use nalgebra::DMatrix;
use proptest::prelude::*;
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

/// The documented and measured accuracy of the fast `exp` against libm, in ulp (test 1
/// asserts it; the density tolerances below build on it).
const EXP_ULP: f64 = 2.0;

/// glibc documents its `exp` as accurate to < 1 ulp (it is correctly rounded in all but
/// rare cases); the references below use it, so their own error is ≤ 1 ε relative.
const LIBM_ULP: f64 = 1.0;

// ---------------------------------------------------------------------------------------
// Plain references.
// ---------------------------------------------------------------------------------------

/// The tests' deterministic generator (xorshift64, uniform in [0, 1)).
type Rng = ladybug_testkit::strategies::Xorshift;

/// One Gaussian term by the textbook formula with libm's exp, and the magnitude of its
/// exponent `‖q − μ‖² / (2σ²)` (which the tolerances need).
fn plain_gaussian(q: Point, mean: Point, sigma: f64, weight: f64) -> (f64, f64) {
    let d2 = (q.x - mean.x).powi(2) + (q.y - mean.y).powi(2);
    let arg = d2 / (2.0 * sigma * sigma);
    (weight / (sigma * (2.0 * PI).sqrt()) * (-arg).exp(), arg)
}

/// Relative error bound of one Gaussian term of a fast density against
/// [`plain_gaussian`]:
/// - the fast exp: ≤ `EXP_ULP` ulp, and a separable Gaussian is a product of two of them
///   (so 2 `EXP_ULP`), plus the two roundings of that product: ≤ (2·2 + 1) ε;
/// - libm's exp in the reference: ≤ `LIBM_ULP` ε;
/// - the exponent: computed in a different order by the two (per axis and summed inside
///   exp(a)·exp(b), or summed first), each with ≤ 6 roundings of ½ε on a sum of
///   non-negative terms (subtract, square, add, σ², divide), so each side's exponent is
///   off by ≤ 3ε |arg|, which exp turns into a relative error 3ε |arg|: 6ε |arg| total;
/// - the normalisation `w / (σ √(2π))` (√, two products, a quotient, in different
///   orders): ≤ 4 roundings of ½ε per side: 4ε.
fn term_rel_tol(arg: f64) -> f64 {
    EPS * (2.0 * EXP_ULP + 1.0 + LIBM_ULP + 6.0 * arg + 4.0)
}

/// A plain Gaussian mixture: the offset plus every term, no cut-off; evaluates to the
/// value and its rounding tolerance against a fast evaluation.
struct PlainMixture {
    offset: f64,
    terms: Vec<Gaussian>,
}

impl PlainMixture {
    fn of(g: &GaussianMixture) -> Self {
        Self {
            offset: g.offset(),
            terms: g.gaussians().to_vec(),
        }
    }

    /// `(φ(q), tolerance)`: the terms are non-negative, so the sum's error is bounded by
    /// each term's own (`term_rel_tol`) plus the two summations in different orders,
    /// each ≤ n·½ε of the sum of magnitudes (n = terms + offset).
    fn eval(&self, q: Point) -> (f64, f64) {
        let (mut sum, mut tol) = (0.0, 0.0);
        for g in &self.terms {
            let (v, arg) = plain_gaussian(q, g.mean, g.sigma, g.weight);
            sum += v;
            tol += v * term_rel_tol(arg);
        }
        let value = self.offset + sum;
        let n = self.terms.len() as f64 + 1.0;
        (value, tol + n * EPS * value)
    }
}

/// The plain basis vector `K(q)` (constant first if any), libm Gaussians, no cut-off,
/// with the exponents for the tolerances.
fn plain_basis(net: &BasisNetwork, q: Point, out: &mut Vec<f64>, args: &mut Vec<f64>) {
    out.clear();
    args.clear();
    if net.has_constant() {
        out.push(1.0);
        args.push(0.0);
    }
    for g in net.gaussians() {
        let (v, arg) = plain_gaussian(q, g.mean, g.sigma, 1.0);
        out.push(v);
        args.push(arg);
    }
}

/// `(K(q)ᵀ a, tolerance)` by [`plain_basis`]; tolerance as in [`PlainMixture::eval`].
fn plain_basis_density(net: &BasisNetwork, a: &[f64], q: Point) -> (f64, f64) {
    let (mut k, mut args) = (Vec::new(), Vec::new());
    plain_basis(net, q, &mut k, &mut args);
    let (mut sum, mut tol) = (0.0, 0.0);
    for ((kj, arg), aj) in k.iter().zip(&args).zip(a) {
        sum += aj * kj;
        tol += aj * kj * (term_rel_tol(*arg) + EPS);
    }
    (sum, tol + k.len() as f64 * EPS * sum)
}

/// Whether `[lo, hi]` is farther than `r` from `c` on one axis.
fn far_axis(c: f64, r: f64, lo: f64, hi: f64) -> bool {
    (lo - c).max(c - hi) > r
}

/// Whether a Gaussian is beyond the documented cut-off of a box (as the distance from the
/// box, computed here independently: the Euclidean distance from the centre to the box).
fn far_2d(g: &Gaussian, (lo, hi): (Point, Point)) -> bool {
    let dx = (lo.x - g.mean.x).max(g.mean.x - hi.x).max(0.0);
    let dy = (lo.y - g.mean.y).max(g.mean.y - hi.y).max(0.0);
    (dx * dx + dy * dy).sqrt() > CUTOFF_SIGMAS * g.sigma
}

/// The per-axis form of the cut-off (the basis network's separable path): some axis
/// factor is beyond `8σ`.
fn far_some_axis(g: &Gaussian, (lo, hi): (Point, Point)) -> bool {
    let r = CUTOFF_SIGMAS * g.sigma;
    far_axis(g.mean.x, r, lo.x, hi.x) || far_axis(g.mean.y, r, lo.y, hi.y)
}

fn bbox(v: &[Point]) -> (Point, Point) {
    let mut lo = v[0];
    let mut hi = v[0];
    for p in v {
        lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    (lo, hi)
}

/// The paper's true parameters for its basis network (sec. IV-B).
fn paper_a() -> Vec<f64> {
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    a
}

/// Distance between two floats in units in the last place (consecutive floats are 1
/// apart, across zero too); `u64::MAX` if either is NaN.
fn ulp_distance(a: f64, b: f64) -> u64 {
    if a.is_nan() || b.is_nan() {
        return u64::MAX;
    }
    let key = |x: f64| {
        let bits = x.to_bits();
        if bits >> 63 == 1 {
            (!bits) as i128
        } else {
            (bits | 1 << 63) as i128
        }
    };
    (key(a) - key(b)).unsigned_abs() as u64
}

// ---------------------------------------------------------------------------------------
// 1. exp against libm.
// ---------------------------------------------------------------------------------------

/// The smallest positive normal number's logarithm: below it the results are subnormal.
const LN_MIN_NORMAL: f64 = -708.396_418_532_264_1;

/// Worst ulp distance from libm over the dense sweep of [−745, 709.7] (normal results
/// only) and the worst absolute error where the result is subnormal or zero.
///
/// Bound for normal results, from the method: the Cody–Waite reduction is exact up to
/// the rounding of `r` (½ ulp of |r| ≤ 0.35, i.e. ≤ ¼ ulp of the result) and the
/// truncation of ln 2 (≤ 1443 · 2⁻⁸⁶, negligible); the Taylor truncation is < 5·10⁻¹⁸
/// relative (0.05 ulp); Estrin's scheme ends in three additions into values of the size
/// of the result (`q0 = 1 + r`, `s0 + s1 r⁴`, `t0 + t1 r⁸`) plus the first one, each
/// ≤ ½ ulp, and the products feeding them contribute ≤ 0.2 ulp; the scaling by 2ⁿ is
/// exact. That is ≤ ~2.5 ulp from the true value in the worst case, and libm is within
/// < 1 ulp (glibc's documentation; in practice correctly rounded). Measured: 2 ulp
/// (this test prints it), which is also what exp.rs documents, so 2 is asserted: a
/// change that makes the kernel worse than measured fails here.
///
/// Subnormal results: `p · 2^n1` is exact and the final product rounds once onto the
/// subnormal grid (spacing 2⁻¹⁰⁷⁴): |error| ≤ ½·2⁻¹⁰⁷⁴ + (relative error of p ≈ 2.5 ε)
/// · 2⁻¹⁰²² ≈ 1.1·2⁻¹⁰⁷⁴, libm another ≤ 1 spacing: 2 spacings of 2⁻¹⁰⁷⁴ are asserted.
#[test]
fn fast_exp_matches_libm() {
    let (lo, hi) = (-745.0, 709.7);
    let mut worst_normal = (0u64, 0.0);
    let mut worst_sub = (0.0f64, 0.0);
    let mut checked = 0usize;
    let mut check = |x: f64| {
        let (got, want) = (exp(x), x.exp());
        checked += 1;
        if want >= f64::MIN_POSITIVE {
            let d = ulp_distance(got, want);
            if d > worst_normal.0 {
                worst_normal = (d, x);
            }
        } else {
            let d = (got - want).abs();
            assert!(got >= 0.0, "exp({x}) = {got} is negative");
            if d > worst_sub.0 {
                worst_sub = (d, x);
            }
        }
    };
    // A dense uniform sweep (step ≈ 1.2e-4, incommensurate with ln 2 so every reduced
    // argument r in [−½ ln 2, ½ ln 2] is visited) ...
    let n = 12_000_000;
    for i in 0..=n {
        check(lo + (hi - lo) * (i as f64 / n as f64));
    }
    // ... random points, a dense sweep of [−2, 2] (the polynomial alone, n ∈ {−3..3}),
    // and the extremes of the reduction: x next to (k + ½) ln 2, where |r| is largest
    // and n = round(x / ln 2) may go either way.
    let mut rng = Rng::new(0x0065_7870);
    for _ in 0..2_000_000 {
        check(rng.range(lo, hi));
    }
    for i in 0..=1_000_000 {
        check(-2.0 + 4.0 * (i as f64 / 1_000_000.0));
    }
    for k in -1075..1024 {
        let x = (f64::from(k) + 0.5) * std::f64::consts::LN_2;
        let mut y = x;
        for _ in 0..8 {
            check(y);
            y = y.next_up();
        }
        let mut y = x;
        for _ in 0..8 {
            check(y);
            y = y.next_down();
        }
    }
    // The subnormal range, densely: results from 2⁻¹⁰²² down to 0.
    let n = 1_000_000;
    for i in 0..=n {
        check(-745.2 + (LN_MIN_NORMAL + 745.2) * (i as f64 / n as f64));
    }
    eprintln!(
        "exp: {checked} arguments; worst normal {} ulp at x = {:e}; worst subnormal \
         |error| {:e} (= {} · 2^-1074) at x = {:e}",
        worst_normal.0,
        worst_normal.1,
        worst_sub.0,
        worst_sub.0 / 2f64.powi(-1074),
        worst_sub.1
    );
    assert!(
        worst_normal.0 as f64 <= EXP_ULP,
        "exp is {} ulp from libm at x = {:e}",
        worst_normal.0,
        worst_normal.1
    );
    assert!(
        worst_sub.0 <= 2.0 * 2f64.powi(-1074),
        "exp is {:e} from libm at x = {:e} (subnormal result)",
        worst_sub.0,
        worst_sub.1
    );
}

/// The special values, exactly.
#[test]
#[allow(clippy::float_cmp, reason = "exact special values")]
fn fast_exp_special_values() {
    // e⁰ = 1 exactly, for both zeros and for arguments too small to move it.
    for x in [0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324, 1e-18, -1e-18] {
        assert_eq!(exp(x).to_bits(), 1.0f64.to_bits(), "exp({x:e})");
    }
    // Tiny but not negligible: 1 + x is the correctly rounded result.
    for x in [1e-10, -1e-10, 2f64.powi(-30), -(2f64.powi(-30))] {
        assert!(ulp_distance(exp(x), x.exp()) <= 1, "exp({x:e})");
    }
    assert!(exp(f64::NAN).is_nan());
    assert!(exp(-f64::NAN).is_nan());
    // The clamp: at and beyond ±1000 the results are 0 and +∞.
    assert_eq!(exp(-1000.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(exp(-1e300).to_bits(), 0.0f64.to_bits());
    assert_eq!(exp(f64::NEG_INFINITY).to_bits(), 0.0f64.to_bits());
    assert_eq!(exp(1000.0), f64::INFINITY);
    assert_eq!(exp(1e300), f64::INFINITY);
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    // Overflow and underflow come out where libm's do: exp(709.78) is finite,
    // exp(709.79) is not; exp(−745.14) is 0, exp(−745.13) the smallest subnormal.
    // (Within the 2 ulp of `fast_exp_matches_libm` at the top, exactly at the bottom.)
    assert!(exp(709.78).is_finite() && exp(709.79) == f64::INFINITY);
    assert!(ulp_distance(exp(709.78), 709.78f64.exp()) <= 2);
    assert_eq!(exp(-745.14), 0.0);
    assert_eq!(exp(-745.13), 5e-324);
    assert!((exp(-720.0) - (-720.0f64).exp()).abs() <= 2.0 * 5e-324);
    // e¹ and e⁻¹ to within a ulp.
    assert!(ulp_distance(exp(1.0), std::f64::consts::E) <= 1);
    assert!(ulp_distance(exp(-1.0), 1.0 / std::f64::consts::E) <= 1);
}

proptest! {
    #![proptest_config(config(64, 0x6b65_726e_0001, "proptest-regressions/kernels.txt"))]

    /// The vectorised loop is the scalar function, bit for bit, for every length (the
    /// SIMD body and the scalar remainder) and every kind of argument.
    #[test]
    fn exp_in_place_is_exp(v in proptest::collection::vec(
        prop_oneof![
            -800.0f64..800.0,
            -1.0f64..1.0,
            Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY),
            Just(0.0), Just(-0.0), Just(-1000.0), Just(1000.0), -1e6f64..1e6,
        ], 0..70)) {
        let mut w = v.clone();
        exp_in_place(&mut w);
        for (x, y) in v.iter().zip(&w) {
            prop_assert_eq!(exp(*x).to_bits(), y.to_bits(), "x = {:e}", x);
        }
    }

    /// The same where every argument is within ±700, so that the whole slice takes the
    /// in-range loop (one `2ⁿ` instead of two, no clamp): the arguments the densities
    /// give, the ends of that range, and where `n = round(x / ln 2)` changes.
    #[test]
    fn exp_in_place_in_range_is_exp(v in proptest::collection::vec(
        prop_oneof![
            -700.0f64..=700.0,
            -40.0f64..=0.0,
            -1.0f64..1.0,
            (-1010i32..=1010).prop_map(|n| f64::from(n) * std::f64::consts::LN_2 * 0.5),
            Just(700.0), Just(-700.0), Just(0.0), Just(-0.0), Just(-1e-300),
        ], 0..70)) {
        let mut w = v.clone();
        exp_in_place(&mut w);
        for (x, y) in v.iter().zip(&w) {
            prop_assert_eq!(exp(*x).to_bits(), y.to_bits(), "x = {:e}", x);
        }
    }
}

// ---------------------------------------------------------------------------------------
// 2–3. The batched densities against their scalar forms and the plain formula.
// ---------------------------------------------------------------------------------------

/// A batch of up to 16 points (the rest padding at the first point, weight 0), bounds
/// given.
fn batch_of(pts: &[Point], bounds: (Point, Point)) -> PointBatch {
    assert!(!pts.is_empty() && pts.len() <= BATCH);
    let mut b = PointBatch {
        len: pts.len(),
        x: [pts[0].x; BATCH],
        y: [pts[0].y; BATCH],
        w: [0.0; BATCH],
        bounds,
    };
    for (k, p) in pts.iter().enumerate() {
        b.x[k] = p.x;
        b.y[k] = p.y;
        b.w[k] = 1.0;
    }
    b
}

/// The unit-square densities of the paper: no centre is more than √2 < 8 · 0.18 from
/// any point of Q, so no cut-off can apply anywhere in Q.
fn unit_square_densities() -> (GaussianMixture, Vec<(BasisNetwork, Vec<f64>)>) {
    let q = ConvexPolygon::unit_square();
    let mut nets = vec![(BasisNetwork::paper(), paper_a())];
    // Constant + 3 × 3 at σ = 0.25 with uneven parameters (separable path), and four
    // scattered centres without a constant (direct path: no shared axis factor).
    let g = BasisNetwork::grid(&q, 3, 3, 0.25, ConstantTerm::Included).unwrap();
    nets.push((g, (0..10).map(|j| 0.5 + 3.0 * j as f64).collect()));
    let scattered = [
        (Point::new(0.1, 0.7), 0.2),
        (Point::new(0.4, 0.3), 0.3),
        (Point::new(0.8, 0.9), 0.19),
        (Point::new(0.6, 0.05), 0.25),
    ];
    nets.push((
        BasisNetwork::new(ConstantTerm::Omitted, &scattered).unwrap(),
        vec![2.0, 0.3, 7.0, 1.0],
    ));
    // 17 × 2 and 2 × 17 grids: 17 distinct axis factors on one axis, one more than the
    // separable route's stack buffers hold, so both take the direct path too.
    for (nx, ny, constant) in [
        (17, 2, ConstantTerm::Omitted),
        (2, 17, ConstantTerm::Included),
    ] {
        let g = BasisNetwork::grid(&q, nx, ny, 0.25, constant).unwrap();
        let a = (0..g.len()).map(|j| 0.25 + (j % 5) as f64).collect();
        nets.push((g, a));
    }
    (GaussianMixture::paper(), nets)
}

/// Worst observed |fast − plain| / tolerance of the density comparisons, for the report.
fn report_ratio(name: &str, (worst, rel): (f64, f64)) {
    eprintln!(
        "{name}: worst |fast − plain| / tolerance = {worst:.3e}, worst |fast − plain| / (ε · plain) = {rel:.2}"
    );
}

/// Check `values`/`fill_batch` of every unit-square density on one batch: bit for bit
/// against `value`/`fill`, and against the plain formula within its tolerance. Returns
/// the worst error/tolerance ratio.
fn check_unit_square_batch(b: &PointBatch) -> Result<(f64, f64), TestCaseError> {
    let (mix, nets) = unit_square_densities();
    let plain = PlainMixture::of(&mix);
    let (mut worst, mut rel): (f64, f64) = (0.0, 0.0);
    let mut out = [0.0; BATCH];
    mix.values(b, &mut out);
    for (k, &got) in out.iter().enumerate() {
        let q = b.point(k);
        prop_assert_eq!(
            got.to_bits(),
            mix.value(q).to_bits(),
            "mixture lane {} at {}",
            k,
            q
        );
        let (want, tol) = plain.eval(q);
        prop_assert!(
            (got - want).abs() <= tol,
            "mixture at {}: {} vs {} (tol {:e})",
            q,
            got,
            want,
            tol
        );
        worst = worst.max((got - want).abs() / tol);
        rel = rel.max((got - want).abs() / (EPS * want));
    }
    for (net, a) in &nets {
        let m = net.len();
        let density = net.with_parameters(a.clone(), 0.1).unwrap();
        density.values(b, &mut out);
        let mut rows = vec![[0.0; BATCH]; m];
        net.fill_batch(b, &mut rows);
        let (mut k_scalar, mut k_plain, mut args) = (vec![0.0; m], Vec::new(), Vec::new());
        for (k, &got) in out.iter().enumerate() {
            let q = b.point(k);
            prop_assert_eq!(
                got.to_bits(),
                density.value(q).to_bits(),
                "basis density lane {} at {}",
                k,
                q
            );
            let (want, tol) = plain_basis_density(net, a, q);
            prop_assert!(
                (got - want).abs() <= tol,
                "basis density at {}: {} vs {} (tol {:e})",
                q,
                got,
                want,
                tol
            );
            worst = worst.max((got - want).abs() / tol);
            rel = rel.max((got - want).abs() / (EPS * want));
            net.fill(q, &mut k_scalar);
            plain_basis(net, q, &mut k_plain, &mut args);
            for j in 0..m {
                prop_assert_eq!(
                    rows[j][k].to_bits(),
                    k_scalar[j].to_bits(),
                    "fill_batch row {} lane {} at {}",
                    j,
                    k,
                    q
                );
                // One basis function: its own term tolerance (+ ε for the product with a
                // in the density, not needed here).
                let tol = k_plain[j] * term_rel_tol(args[j]);
                prop_assert!(
                    (rows[j][k] - k_plain[j]).abs() <= tol,
                    "K_{}({}) = {} vs plain {} (tol {:e})",
                    j,
                    q,
                    rows[j][k],
                    k_plain[j],
                    tol
                );
                worst = worst.max((rows[j][k] - k_plain[j]).abs() / tol.max(f64::MIN_POSITIVE));
                if k_plain[j] > 0.0 {
                    rel = rel.max((rows[j][k] - k_plain[j]).abs() / (EPS * k_plain[j]));
                }
            }
        }
    }
    Ok((worst, rel))
}

/// Real batches, as the integrators hand them over (padding included), on the cells of
/// a 30-robot partition of the unit square under every rule.
#[test]
fn batched_densities_match_scalar_and_plain_on_real_batches() {
    let q = ConvexPolygon::unit_square();
    let robots = seeded_points(&q, 30, 0xba7c);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    let rules = [
        Rule::default(),
        Rule::Triangle { degree: 20 },
        Rule::PaperGrid,
    ];
    let mut worst = (0.0f64, 0.0f64);
    let mut batches = 0;
    for rule in &rules {
        for i in 0..v.len() {
            let cell = v.cell(i);
            let mut sink = [0.0];
            integrate_batched(cell, rule, &mut sink, |b: &PointBatch, out: &mut [f64]| {
                batches += 1;
                let (w, r) = check_unit_square_batch(b).unwrap();
                worst = (worst.0.max(w), worst.1.max(r));
                out[0] += b.w.iter().sum::<f64>();
            })
            .unwrap();
        }
    }
    assert!(batches > 100);
    report_ratio("densities on real batches", worst);
}

proptest! {
    #![proptest_config(config(256, 0x6b65_726e_0002, "proptest-regressions/kernels.txt"))]

    /// Arbitrary points of the unit square, any batch length, bounds = Q.
    #[test]
    fn batched_densities_match_scalar_and_plain(
        pts in proptest::collection::vec((0.0f64..=1.0, 0.0f64..=1.0), 1..=BATCH),
    ) {
        let pts: Vec<Point> = pts.into_iter().map(|(x, y)| Point::new(x, y)).collect();
        let q = ConvexPolygon::unit_square();
        check_unit_square_batch(&batch_of(&pts, q.bounding_box()))?;
        // A box tight around the points (what a small cell gives): still no cut-off.
        check_unit_square_batch(&batch_of(&pts, bbox(&pts)))?;
    }
}

/// The batched densities on the adaptive rule's batches (its triangles are refined, so
/// the batch bounds there come from the cell, not the triangle).
#[test]
fn batched_densities_match_scalar_and_plain_on_adaptive_batches() {
    let q = ConvexPolygon::unit_square();
    let robots = seeded_points(&q, 30, 0xba7c);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    let rule = Rule::adaptive(1e-8).unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..v.len() {
        let mut sink = [0.0];
        integrate_batched(
            v.cell(i),
            &rule,
            &mut sink,
            |b: &PointBatch, out: &mut [f64]| {
                let (w, r) = check_unit_square_batch(b).unwrap();
                worst = (worst.0.max(w), worst.1.max(r));
                out[0] += b.w.iter().sum::<f64>();
            },
        )
        .unwrap();
    }
    report_ratio("densities on adaptive batches", worst);
}

// ---------------------------------------------------------------------------------------
// Plain cell moments with their tolerance integrals.
// ---------------------------------------------------------------------------------------

/// The rule for the magnitude and tolerance integrals, and a safety factor for them.
/// For a fixed rule: the same rule, so that they are sums over the very points of the
/// value (factor 1). For the adaptive rule the points depend on the integrand, and
/// `|q − p|` has a kink that the adaptive rule cannot integrate to 1e-10 within its
/// budget; these are only magnitudes, so they come from the degree-30 rule (accurate to
/// far better than a factor 2 for a smooth integrand times |q − p|), times 2.
fn magnitude_rule(rule: &Rule) -> (Rule, f64) {
    match rule {
        Rule::Adaptive { .. } => (Rule::Triangle { degree: 30 }, 2.0),
        _ => (*rule, 1.0),
    }
}

/// A plain per-point integration of the coverage moments of `phi` (libm, no cut-off)
/// about `p`, plus the integrals the tolerances need.
#[derive(Debug, Clone, Copy)]
struct PlainCell {
    mass: f64,
    first: [f64; 2],
    cost: f64,
    /// `Σ w tol(q)`: the pointwise density tolerance integrated.
    tol_mass: f64,
    /// `Σ w |q − p|_c tol(q)`, c = x, y.
    tol_first: [f64; 2],
    /// `Σ w ½‖q − p‖² tol(q)`.
    tol_cost: f64,
    /// `Σ w φ |q − p|_c`.
    abs_first: [f64; 2],
    evaluations: usize,
}

fn plain_cell(
    cell: PolygonView<'_>,
    p: Point,
    rule: &Rule,
    phi: impl Fn(Point) -> (f64, f64),
) -> PlainCell {
    let mut acc = [0.0; 10];
    let report = integrate(cell, rule, &mut acc[..4], |q, w, o: &mut [f64]| {
        let (f, _) = phi(q);
        let (dx, dy) = (q.x - p.x, q.y - p.y);
        let h = 0.5 * (dx * dx + dy * dy);
        o[0] += w * f;
        o[1] += w * f * dx;
        o[2] += w * f * dy;
        o[3] += w * f * h;
    })
    .unwrap();
    let (magnitude_rule, margin) = magnitude_rule(rule);
    integrate(
        cell,
        &magnitude_rule,
        &mut acc[4..],
        |q, w, o: &mut [f64]| {
            let (f, tol) = phi(q);
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            let h = 0.5 * (dx * dx + dy * dy);
            o[0] += w * tol;
            o[1] += w * dx.abs() * tol;
            o[2] += w * dy.abs() * tol;
            o[3] += w * h * tol;
            o[4] += w * f * dx.abs();
            o[5] += w * f * dy.abs();
        },
    )
    .unwrap();
    for x in &mut acc[4..] {
        *x *= margin;
    }
    PlainCell {
        mass: acc[0],
        first: [acc[1], acc[2]],
        cost: acc[3],
        tol_mass: acc[4],
        tol_first: [acc[5], acc[6]],
        tol_cost: acc[7],
        abs_first: [acc[8], acc[9]],
        evaluations: report.evaluations,
    }
}

/// Tolerances of the fast cell moments against the plain ones, given the bound `cut` on
/// what the cut-off may drop from φ at any point of the cell (0 without a cut-off).
///
/// With N quadrature points (both paths use the same points and weights):
/// - mass: `Σ w φ` has non-negative terms; the densities differ pointwise by ≤ tol(q)
///   (see `term_rel_tol`), integrated: `Σ w tol`; the products w·φ (½ε each side) and
///   the two summations in different orders (sequential vs four-way `batch_dot`, each
///   ≤ (N − 1)·½ε of the sum): (N + 1)ε M; the cut-off: ≤ cut · area.
/// - first moment about p (mixed signs): the same, against `Σ w φ |q − p|`, with two
///   more roundings per term (q − p and the product): (N + 3)ε; the cut-off: ≤ cut ·
///   area · R, R the largest distance from p in the cell.
/// - centroid `p + L₁ / M`: `|Δ(L₁/M)| ≤ (|ΔL₁| + |L₁/M| |ΔM|) / M`, and 2ε |L₁/M| for
///   the quotient on each side. That is ε × N × the cell's "condition" R·M/M.
/// - cost (non-negative terms): as the mass against `Σ w ½‖q − p‖² φ` with three more
///   roundings (the squares, the sum, ½): (N + 4)ε; cut-off: ≤ cut · area · R² / 2.
struct CellTolerances {
    mass: f64,
    centroid: f64,
    cost: f64,
}

fn cell_tolerances(cell: PolygonView<'_>, p: Point, plain: &PlainCell, cut: f64) -> CellTolerances {
    let n = plain.evaluations as f64;
    let area = cell.area();
    let r = cell.max_distance_from(p);
    let mass = plain.tol_mass + (n + 1.0) * EPS * plain.mass + cut * area;
    let mut centroid = 0.0f64;
    for c in 0..2 {
        let first = plain.tol_first[c] + (n + 3.0) * EPS * plain.abs_first[c] + cut * area * r;
        let e = plain.first[c] / plain.mass;
        centroid = centroid.max((first + e.abs() * mass) / plain.mass + 2.0 * EPS * e.abs());
    }
    let cost = plain.tol_cost + (n + 4.0) * EPS * plain.cost + cut * area * r * r / 2.0;
    CellTolerances {
        mass,
        centroid,
        cost,
    }
}

// ---------------------------------------------------------------------------------------
// 4. The cut-off on a region much larger than σ.
// ---------------------------------------------------------------------------------------

/// What the documented cut-off may drop at one point of a cell with bounding box `bx`: every
/// term beyond 8σ (by the Euclidean box distance, which includes every term either the
/// per-axis or the Euclidean test of the fast code skips: an axis beyond 8σ puts the
/// box beyond 8σ) is below `weight / (σ √(2π)) · exp(−32)` on the whole box.
fn cut_bound(terms: &[(Gaussian, f64)], bx: (Point, Point)) -> (f64, usize) {
    // The documented cut-off is 8σ, a relative term size of exp(−8²/2) = exp(−32): the
    // bound below is that documented figure, not whatever the constant may become.
    assert_eq!(
        CUTOFF_SIGMAS.to_bits(),
        8f64.to_bits(),
        "the documented cut-off is 8σ"
    );
    let mut bound = 0.0;
    let mut far = 0;
    for (g, w) in terms {
        if far_2d(g, bx) {
            far += 1;
            bound +=
                w / (g.sigma * (2.0 * PI).sqrt()) * (-(CUTOFF_SIGMAS * CUTOFF_SIGMAS) / 2.0).exp();
        }
    }
    (bound, far)
}

/// The 10 × 10 square, 120 robots: cells of size ~1 against σ = 0.2 (8σ = 1.6).
fn big_square() -> (ConvexPolygon, VoronoiPartition) {
    let q = ConvexPolygon::rectangle(0.0, 0.0, 10.0, 10.0).unwrap();
    let robots = seeded_points(&q, 120, 0xc0ff);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    (q, v)
}

/// A plain density: `q ↦ (φ(q), tolerance of a fast evaluation against it)`.
type PlainPhiRef<'a> = dyn Fn(Point) -> (f64, f64) + 'a;
type PlainPhi = Box<PlainPhiRef<'static>>;
/// A fast density.
type Density = Box<dyn SensoryFunction>;

/// A density of the cut-off test: the fast one, and its terms (Gaussian, weight) plus
/// offset for the plain reference.
struct CutCase {
    name: &'static str,
    phi: Density,
    plain: PlainPhi,
    terms: Vec<(Gaussian, f64)>,
    /// Whether the smallest part of φ is so small that skipping a term just beyond 8σ
    /// is visible above the rounding (then the test demands that it is visible).
    tiny_floor: bool,
}

fn cut_cases(q: &ConvexPolygon) -> Vec<CutCase> {
    let mut cases = Vec::new();
    let g = |x: f64, y: f64, sigma: f64, weight: f64| Gaussian {
        mean: Point::new(x, y),
        sigma,
        weight,
    };
    let gs = vec![
        g(2.0, 2.0, 0.2, 1.0),
        g(8.0, 3.0, 0.2, 3.0),
        g(3.0, 7.5, 0.2, 0.5),
        g(7.5, 8.0, 0.2, 2.0),
        g(5.0, 5.0, 0.35, 1.0),
    ];
    for (name, offset) in [("mixture, offset 1e-9", 1e-9), ("mixture, no offset", 0.0)] {
        let mix = GaussianMixture::new(offset, gs.clone()).unwrap();
        let plain = PlainMixture::of(&mix);
        cases.push(CutCase {
            name,
            phi: Box::new(mix),
            plain: Box::new(move |x| plain.eval(x)),
            terms: gs.iter().map(|g| (*g, g.weight)).collect(),
            tiny_floor: offset > 0.0,
        });
    }
    let mut rng = Rng::new(0xa11);
    let sparse: Vec<(Point, f64)> = [1.0, 2.0, 9.0]
        .iter()
        .flat_map(|&y| [1.0, 2.0, 9.0].map(|x| (Point::new(x, y), 0.2)))
        .collect();
    let nets = [
        // 25 Gaussians, 5 + 5 axis factors: the separable path (per-axis cut-off).
        (
            "basis 5x5 grid (separable)",
            BasisNetwork::grid(q, 5, 5, 0.2, ConstantTerm::Included).unwrap(),
        ),
        // 18 Gaussians, 3 + 6 factors: separable with one axis short and one long (the
        // factor buffers are sized by the longer axis).
        (
            "basis 3x6 grid (separable, unequal axes)",
            BasisNetwork::grid(q, 3, 6, 0.2, ConstantTerm::Included).unwrap(),
        ),
        // 4 Gaussians, 2 + 2 factors: not worth it, the direct path (Euclidean cut-off).
        (
            "basis 2x2 grid (direct)",
            BasisNetwork::grid(q, 2, 2, 0.2, ConstantTerm::Included).unwrap(),
        ),
        // A sparse separable grid: most of Q is beyond 8σ of every axis factor.
        (
            "basis sparse 3x3 (separable)",
            BasisNetwork::new(ConstantTerm::Included, &sparse).unwrap(),
        ),
    ];
    for (name, net) in nets {
        // On the 5 × 5 and 3 × 6 grids (spacing < 2 · 8σ) every cell has a near Gaussian
        // that dwarfs both the floor and what is skipped, so the cut-off acts there but
        // below the rounding; on the other two, cells beyond 8σ of everything exist.
        let tiny_floor = !(name.starts_with("basis 5x5") || name.starts_with("basis 3x6"));
        let mut a = vec![1e-9];
        a.extend((1..net.len()).map(|_| rng.range(0.5, 5.0)));
        let terms = net
            .gaussians()
            .iter()
            .zip(&a[1..])
            .map(|(g, &aj)| (*g, aj))
            .collect();
        let density = net.with_parameters(a.clone(), 1e-9).unwrap();
        cases.push(CutCase {
            name,
            phi: Box::new(density),
            plain: Box::new(move |x| plain_basis_density(&net, &a, x)),
            terms,
            tiny_floor,
        });
    }
    cases
}

/// Cell integrals with the cut-off (the batched `cell_coverage`) against the plain
/// per-point reference without any cut-off, on cells of size ~1 in a 10 × 10 square
/// (σ = 0.2, so 8σ = 1.6 and most centres are far from most cells): within rounding (as in `cell_tolerances`) plus the documented bound
/// of each skipped term (weight × 1/(σ√(2π)) × exp(−32) × cell area, `cut_bound`). The
/// cut-off must also be seen to act: many (cell, term) pairs are beyond 8σ, and where φ
/// has a tiny floor (offset or constant 1e-9) the skipped terms just beyond 8σ change the
/// mass by more than the rounding tolerance in some cell (so the fast path did skip).
#[test]
fn cut_off_stays_within_its_documented_bound() {
    let (q, v) = big_square();
    for case in cut_cases(&q) {
        let (mut far_pairs, mut visible, mut worst_ratio) = (0, 0, 0.0f64);
        let mut worst_cut_share = 0.0f64;
        for rule in [Rule::default(), Rule::Triangle { degree: 20 }] {
            for i in 0..v.len() {
                let (cell, p) = (v.cell(i), v.generators()[i]);
                let (cut, far) = cut_bound(&case.terms, bbox(cell.vertices()));
                far_pairs += far;
                let fast = cell_coverage(cell, p, case.phi.as_ref(), &rule).unwrap();
                let plain = plain_cell(cell, p, &rule, &case.plain);
                let rounding = cell_tolerances(cell, p, &plain, 0.0);
                let tol = cell_tolerances(cell, p, &plain, cut);
                let dm = (fast.mass - plain.mass).abs();
                let centroid_plain = Point::new(
                    p.x + plain.first[0] / plain.mass,
                    p.y + plain.first[1] / plain.mass,
                );
                let dc = (fast.centroid - centroid_plain).abs().max();
                let dh = (fast.cost - plain.cost).abs();
                assert!(
                    dm <= tol.mass,
                    "{}: cell {i} mass {} vs {} (tol {:e})",
                    case.name,
                    fast.mass,
                    plain.mass,
                    tol.mass
                );
                assert!(
                    dc <= tol.centroid,
                    "{}: cell {i} centroid {} vs {} (tol {:e})",
                    case.name,
                    fast.centroid,
                    centroid_plain,
                    tol.centroid
                );
                assert!(
                    dh <= tol.cost,
                    "{}: cell {i} cost {} vs {} (tol {:e})",
                    case.name,
                    fast.cost,
                    plain.cost,
                    tol.cost
                );
                worst_ratio = worst_ratio
                    .max(dm / tol.mass)
                    .max(dc / tol.centroid)
                    .max(dh / tol.cost);
                if dm > rounding.mass {
                    visible += 1;
                    worst_cut_share =
                        worst_cut_share.max((dm - rounding.mass) / (cut * cell.area()));
                }
            }
        }
        eprintln!(
            "cut-off, {}: {far_pairs} (cell, term) pairs beyond 8σ; {visible} cell integrals \
             visibly cut; worst |fast − plain| / tolerance {worst_ratio:.3e}; worst visible \
             cut / its bound {worst_cut_share:.3e}",
            case.name
        );
        assert!(far_pairs > 100, "{}: the cut-off never applies", case.name);
        if case.tiny_floor {
            assert!(
                visible > 0,
                "{}: no cell shows the cut-off acting",
                case.name
            );
        }
    }
}

/// A density with no offset (or constant) whose every Gaussian is beyond 8σ of a cell
/// must still have a positive mass there (the "nothing left" safety net): then nothing
/// is skipped, so the batched result is the plain one within rounding alone.
#[test]
fn cut_off_never_leaves_nothing() {
    let g = |x: f64, y: f64| Gaussian {
        mean: Point::new(x, y),
        sigma: 0.2,
        weight: 1.0,
    };
    // Cells 10σ to 13σ from the nearest centre: φ ~ exp(−50) there, still far from
    // underflow.
    let cells = [
        ConvexPolygon::rectangle(4.0, 0.8, 4.5, 1.2).unwrap(),
        ConvexPolygon::rectangle(4.0, 4.0, 4.3, 4.2).unwrap(),
    ];
    let mix = GaussianMixture::new(0.0, vec![g(1.0, 1.0), g(2.0, 1.0), g(2.0, 2.0)]).unwrap();
    let direct = BasisNetwork::new(
        ConstantTerm::Omitted,
        &[(Point::new(1.0, 1.0), 0.2), (Point::new(2.0, 2.0), 0.2)],
    )
    .unwrap();
    // 3 × 3 at x, y ∈ {1, 1.5, 2}: the separable path (3 + 3 < 9 factors).
    let centres: Vec<(Point, f64)> = [1.0, 1.5, 2.0]
        .iter()
        .flat_map(|&y| [1.0, 1.5, 2.0].map(|x| (Point::new(x, y), 0.2)))
        .collect();
    let separable = BasisNetwork::new(ConstantTerm::Omitted, &centres).unwrap();
    let plain_mix = PlainMixture::of(&mix);
    let a_direct = vec![1.0, 2.0];
    let a_sep: Vec<f64> = (0..9).map(|j| 1.0 + j as f64).collect();
    let cases: Vec<(&str, Density, PlainPhi, Vec<Gaussian>)> = vec![
        (
            "mixture",
            Box::new(mix.clone()),
            Box::new(move |x| plain_mix.eval(x)),
            mix.gaussians().to_vec(),
        ),
        (
            "basis (direct)",
            Box::new(direct.with_parameters(a_direct.clone(), 0.1).unwrap()),
            {
                let n = direct.clone();
                Box::new(move |x| plain_basis_density(&n, &a_direct, x))
            },
            direct.gaussians().to_vec(),
        ),
        (
            "basis (separable)",
            Box::new(separable.with_parameters(a_sep.clone(), 0.1).unwrap()),
            {
                let n = separable.clone();
                Box::new(move |x| plain_basis_density(&n, &a_sep, x))
            },
            separable.gaussians().to_vec(),
        ),
    ];
    for (name, phi, plain_phi, gaussians) in &cases {
        for cell in &cells {
            let bx = cell.bounding_box();
            assert!(
                gaussians
                    .iter()
                    .all(|g| far_2d(g, bx) && far_some_axis(g, bx)),
                "{name}: a centre is near"
            );
            let p = cell.centroid();
            for rule in [Rule::default(), Rule::PaperGrid] {
                let fast = cell_coverage(cell.view(), p, phi.as_ref(), &rule)
                    .unwrap_or_else(|e| panic!("{name}: the safety net failed: {e}"));
                assert!(fast.mass > 0.0);
                let plain = plain_cell(cell.view(), p, &rule, plain_phi);
                let tol = cell_tolerances(cell.view(), p, &plain, 0.0);
                assert!(
                    (fast.mass - plain.mass).abs() <= tol.mass,
                    "{name}: mass {:e} vs {:e} (tol {:e})",
                    fast.mass,
                    plain.mass,
                    tol.mass
                );
                let c = Point::new(
                    p.x + plain.first[0] / plain.mass,
                    p.y + plain.first[1] / plain.mass,
                );
                assert!(
                    (fast.centroid - c).abs().max() <= tol.centroid,
                    "{name}: centroid"
                );
                assert!((fast.cost - plain.cost).abs() <= tol.cost, "{name}: cost");
            }
            // And directly on one batch of the cell: every lane positive.
            let pts: Vec<Point> = (0..BATCH)
                .map(|k| {
                    let t = k as f64 / BATCH as f64;
                    Point::new(
                        bx.0.x + t * (bx.1.x - bx.0.x),
                        bx.0.y + (1.0 - t) * (bx.1.y - bx.0.y),
                    )
                })
                .collect();
            let mut out = [0.0; BATCH];
            phi.values(&batch_of(&pts, bx), &mut out);
            assert!(out.iter().all(|&x| x > 0.0), "{name}: {out:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// 5. cell_coverage (batched) against coverage_moments with a libm closure.
// ---------------------------------------------------------------------------------------

fn check_cell_coverage_200(rules: &[Rule]) {
    let q = ConvexPolygon::unit_square();
    let robots = seeded_points(&q, 200, 0x200);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    let mix = GaussianMixture::paper();
    let plain_mix = PlainMixture::of(&mix);
    let net = BasisNetwork::paper();
    let a = paper_a();
    let basis = net.with_parameters(a.clone(), 0.1).unwrap();
    let densities: [(&str, &dyn SensoryFunction, &PlainPhiRef<'_>); 2] = [
        ("paper mixture", &mix, &|x| plain_mix.eval(x)),
        ("paper basis density", &basis, &|x| {
            plain_basis_density(&net, &a, x)
        }),
    ];
    for rule in rules {
        for (name, phi, plain_phi) in densities {
            let mut worst = [0.0f64; 3];
            let mut worst_abs = [0.0f64; 3];
            let mut refined_differently = 0;
            for i in 0..v.len() {
                let (cell, p) = (v.cell(i), v.generators()[i]);
                let fast = cell_coverage(cell, p, phi, rule).unwrap();
                let reference = coverage_moments(cell, p, rule, |x| plain_phi(x).0).unwrap();
                let plain = plain_cell(cell, p, rule, plain_phi);
                // The adaptive rule may refine differently when the two paths' error
                // estimates straddle the tolerance; then both are within the tolerance
                // (relative to ∫|f|, here ∫φ = M and ∫φ|q−p|) of the integral, so of each
                // other within twice that.
                let tol = cell_tolerances(cell, p, &plain, 0.0);
                let (mut tm, mut tc, mut th) = (tol.mass, tol.centroid, tol.cost);
                if fast.evaluations != reference.report.evaluations {
                    refined_differently += 1;
                    let Rule::Adaptive { tolerance, .. } = *rule else {
                        panic!(
                            "{name}, {rule:?}: different points ({} vs {})",
                            fast.evaluations, reference.report.evaluations
                        );
                    };
                    // Centroid: (ΔL₁ + |e| ΔM) / M with ΔL₁ ≤ 2 tol ∫φ|q − p|_c and
                    // |e| ≤ ∫φ|q − p|_c / M: ≤ 2 tol · 2 ∫φ|q − p|_c / M.
                    tm += 2.0 * tolerance * plain.mass;
                    tc += 2.0 * tolerance * 2.0 * plain.abs_first[0].max(plain.abs_first[1])
                        / plain.mass;
                    th += 2.0 * tolerance * plain.cost;
                }
                let d = [
                    (fast.mass - reference.mass).abs(),
                    (fast.centroid - reference.centroid).abs().max(),
                    (fast.cost - reference.cost).abs(),
                ];
                assert!(
                    d[0] <= tm,
                    "{name}, {rule:?}, cell {i}: mass {} vs {} (tol {tm:e})",
                    fast.mass,
                    reference.mass
                );
                assert!(
                    d[1] <= tc,
                    "{name}, {rule:?}, cell {i}: centroid {} vs {} (tol {tc:e})",
                    fast.centroid,
                    reference.centroid
                );
                assert!(
                    d[2] <= th,
                    "{name}, {rule:?}, cell {i}: cost {} vs {} (tol {th:e})",
                    fast.cost,
                    reference.cost
                );
                for (w, r) in worst.iter_mut().zip([d[0] / tm, d[1] / tc, d[2] / th]) {
                    *w = w.max(r);
                }
                for (w, r) in worst_abs.iter_mut().zip([
                    d[0] / reference.mass,
                    d[1] / cell.max_distance_from(p),
                    d[2] / reference.cost,
                ]) {
                    *w = w.max(r);
                }
            }
            eprintln!(
                "cell_coverage, {name}, {rule:?}: worst |Δ|/tol mass {:.2e}, centroid {:.2e}, \
                 cost {:.2e}; relative |Δ| mass {:.2e}, centroid/R {:.2e}, cost {:.2e}; \
                 {refined_differently} cells refined differently",
                worst[0], worst[1], worst[2], worst_abs[0], worst_abs[1], worst_abs[2]
            );
        }
    }
}

#[test]
fn cell_coverage_matches_plain_coverage_moments() {
    check_cell_coverage_200(&[
        Rule::default(),
        Rule::Triangle { degree: 20 },
        Rule::PaperGrid,
    ]);
}

#[test]
fn cell_coverage_matches_plain_coverage_moments_adaptive_rule() {
    check_cell_coverage_200(&[Rule::adaptive(1e-10).unwrap()]);
}

// ---------------------------------------------------------------------------------------
// 6. The adaptive kernel: M̂, ê and F_i (eq. 14, 17, 21) against a per-point reference.
// ---------------------------------------------------------------------------------------

/// The plain per-point integrals of robot i's kernel, with magnitudes and tolerances.
struct PlainAdaptive {
    mass: f64,
    error: [f64; 2],
    /// `A = ∫ K (q − p)ᵀ` (m × 2).
    a: DMatrix<f64>,
    /// Bounds of |M̂ error|, |ê_c error| and |A_jc error| of the fast path.
    tol_mass: f64,
    tol_error: [f64; 2],
    tol_a: DMatrix<f64>,
    /// `∫ K |q − p|ᵀ`, the magnitude of A's terms (K ≥ 0).
    abs_a: DMatrix<f64>,
}

/// Per point: K(q) by the plain formula, `φ̂ = K(q)ᵀ â`, and the integrals
/// `M̂ = ∫ φ̂`, `∫ (q − p) φ̂`, `A = ∫ K (q − p)ᵀ`, plus the magnitudes `∫ φ̂ |q − p|`,
/// `∫ K |q − p|ᵀ` and the integrated pointwise tolerances (`term_rel_tol` per basis
/// function, `plain_basis_density` for φ̂). The fast path's extra roundings per term
/// (w·(q − p), the products, the four-way `batch_dot` against a sequential sum): N + 3
/// roundings of ε against the magnitudes, as in `cell_tolerances`.
fn plain_adaptive(
    net: &BasisNetwork,
    a_hat: &[f64],
    cell: PolygonView<'_>,
    p: Point,
    rule: &Rule,
) -> PlainAdaptive {
    let m = net.len();
    let dim = 8 + 6 * m;
    let mut acc = vec![0.0; dim];
    let mut mag = vec![0.0; dim];
    // The values with the rule itself, the magnitudes and tolerances (same layout, the
    // value slots unused) as in `magnitude_rule`.
    let integrand = |values: bool| {
        let (mut k, mut args) = (Vec::new(), Vec::new());
        move |q: Point, w: f64, o: &mut [f64]| {
            plain_basis(net, q, &mut k, &mut args);
            let (phi, tol_phi) = plain_basis_density(net, a_hat, q);
            let d = [q.x - p.x, q.y - p.y];
            if values {
                o[0] += w * phi;
                for c in 0..2 {
                    o[2 + c] += w * phi * d[c];
                }
                for j in 0..m {
                    for c in 0..2 {
                        o[8 + 2 * j + c] += w * k[j] * d[c];
                    }
                }
                return;
            }
            o[1] += w * tol_phi;
            for c in 0..2 {
                o[4 + c] += w * phi * d[c].abs();
                o[6 + c] += w * tol_phi * d[c].abs();
            }
            for j in 0..m {
                let tol_k = k[j] * term_rel_tol(args[j]);
                for c in 0..2 {
                    o[8 + 2 * m + 2 * j + c] += w * k[j] * d[c].abs();
                    o[8 + 4 * m + 2 * j + c] += w * tol_k * d[c].abs();
                }
            }
        }
    };
    let report = integrate(cell, rule, &mut acc, integrand(true)).unwrap();
    let (magnitude_rule, margin) = magnitude_rule(rule);
    integrate(cell, &magnitude_rule, &mut mag, integrand(false)).unwrap();
    for (i, x) in acc.iter_mut().enumerate() {
        let is_magnitude = i == 1 || (4..8).contains(&i) || i >= 8 + 2 * m;
        if is_magnitude {
            *x = margin * mag[i];
        }
    }
    let n = report.evaluations as f64;
    // The adaptive rule may refine the two paths differently (the batched route measures
    // ∫|f| per batch); each result is then within its tolerance τ of ∫|f_c| of the
    // integral, so the two within 2τ ∫|f_c| of each other (0 for the fixed rules).
    let refine = match *rule {
        Rule::Adaptive { tolerance, .. } => 2.0 * tolerance,
        _ => 0.0,
    };
    let mass = acc[0];
    let tol_mass = acc[1] + (n + 1.0) * EPS * mass + refine * mass;
    let mut error = [0.0; 2];
    let mut tol_error = [0.0; 2];
    for c in 0..2 {
        error[c] = acc[2 + c] / mass;
        let tol_first = acc[6 + c] + ((n + 3.0) * EPS + refine) * acc[4 + c];
        // ê = L₁ / M̂: (|ΔL₁| + |ê| |ΔM̂|) / M̂, plus the quotient's rounding on each side.
        tol_error[c] = (tol_first + error[c].abs() * tol_mass) / mass + 2.0 * EPS * error[c].abs();
    }
    let a = DMatrix::from_fn(m, 2, |j, c| acc[8 + 2 * j + c]);
    let abs_a = DMatrix::from_fn(m, 2, |j, c| acc[8 + 2 * m + 2 * j + c]);
    let tol_a = DMatrix::from_fn(m, 2, |j, c| {
        acc[8 + 4 * m + 2 * j + c] + ((n + 3.0) * EPS + refine) * abs_a[(j, c)]
    });
    PlainAdaptive {
        mass,
        error,
        a,
        tol_mass,
        tol_error,
        tol_a,
        abs_a,
    }
}

/// `K_gain = [[k, −f], [f, k]]` (eq. 7).
fn gain_matrix(k: f64, f: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[k, -f, f, k])
}

/// Eq. 21 by dense matrices: `F = A K_gain Aᵀ / M̂`, and its tolerance against the fast
/// path: with |ΔA| ≤ δA elementwise, |A| ≤ Ā (= ∫ K |q − p|ᵀ) and |ΔM̂| ≤ δM,
/// `|ΔF| ≤ (δA |K| (Ā + δA)ᵀ + Ā |K| δAᵀ) / M̂ + (Ā |K| Āᵀ / M̂)(δM / M̂ + 6ε)`, the last
/// 6ε for the products and sums of the 2 × 2 contraction and the division (≤ 5 roundings
/// on the fast side, the same on this side, relative to the magnitude Ā |K| Āᵀ / M̂ =
/// Σ |terms|).
fn plain_f(r: &PlainAdaptive, kg: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let f = &r.a * kg * r.a.transpose() / r.mass;
    let abs_k = kg.abs();
    let magnitude = &r.abs_a * &abs_k * r.abs_a.transpose() / r.mass;
    let tol = (&r.tol_a * &abs_k * (&r.abs_a + &r.tol_a).transpose()
        + &r.abs_a * &abs_k * r.tol_a.transpose())
        / r.mass
        + magnitude * (r.tol_mass / r.mass + 6.0 * EPS);
    (f, tol)
}

/// Run robot_rates on every cell of a partition for one â and compare. Returns the worst
/// |Δ|/tol over (M̂, ê, F, F â) and how many F entries a wrong K_gain would have failed.
fn check_robot_rates(
    net: &BasisNetwork,
    a_hat: &[f64],
    robots: &[Point],
    rule: &Rule,
    dt: Option<f64>,
) -> Result<(f64, usize), TestCaseError> {
    let q = ConvexPolygon::unit_square();
    let v = VoronoiPartition::new(&q, robots).unwrap();
    let m = net.len();
    let gains = AdaptationGains::paper(m);
    let ctx = AdaptiveContext {
        region: &q,
        basis: net,
        gains: &gains,
        k: 1.0,
        rule,
        dt,
    };
    // Λ_i = 0 and λ_i = 0 (in the state's packed layout): they do not enter M̂, ê or F.
    let (big, small) = (vec![0.0; packed_len(m)], vec![0.0; m]);
    let mut ws = RobotWorkspace::default();
    let mut out = vec![0.0; block_len(m)];
    let (mut worst, mut caught) = (0.0f64, 0usize);
    for i in 0..v.len() {
        let p = v.generators()[i];
        let f = if i % 2 == 0 { 10.0 } else { -7.0 };
        let input = AdaptiveRobotInput {
            time: 0.0,
            position: p,
            exploration_gain: f,
            cell: v.cell(i),
            learner: LearnerView {
                a_hat,
                big_lambda: &big,
                small_lambda: &small,
            },
            measurement: 0.0,
            neighbours: &[],
        };
        let est = robot_rates(&ctx, &input, &mut ws, &mut out).unwrap();
        if dt.is_none() {
            // Interior robots, continuous boundary rule: the exploration gain is applied,
            // so K_gain's skew part is present in F (and a wrong sign would show).
            prop_assert!(
                (est.effective_gain - f).abs() == 0.0,
                "robot {}: effective gain {}",
                i,
                est.effective_gain
            );
        }
        let r = plain_adaptive(net, a_hat, v.cell(i), p, rule);
        let dm = (est.mass_hat - r.mass).abs();
        prop_assert!(
            dm <= r.tol_mass,
            "robot {}: M̂ {} vs {} (tol {:e})",
            i,
            est.mass_hat,
            r.mass,
            r.tol_mass
        );
        worst = worst.max(dm / r.tol_mass);
        for c in 0..2 {
            let de = (est.error_hat[c] - r.error[c]).abs();
            prop_assert!(
                de <= r.tol_error[c],
                "robot {}: ê[{}] {} vs {} (tol {:e})",
                i,
                c,
                est.error_hat[c],
                r.error[c],
                r.tol_error[c]
            );
            worst = worst.max(de / r.tol_error[c]);
        }
        let kg = gain_matrix(1.0, est.effective_gain);
        // u = K_gain ê (eq. 18).
        let e = nalgebra::Vector2::new(r.error[0], r.error[1]);
        let u = &kg * nalgebra::DVector::from_column_slice(e.as_slice());
        for c in 0..2 {
            let tol = kg[(c, 0)].abs() * r.tol_error[0]
                + kg[(c, 1)].abs() * r.tol_error[1]
                + 2.0 * EPS * u[c].abs();
            prop_assert!(
                (est.velocity[c] - u[c]).abs() <= tol,
                "robot {}: u[{}] {} vs {}",
                i,
                c,
                est.velocity[c],
                u[c]
            );
        }
        let (f_plain, f_tol) = plain_f(&r, &kg);
        let f_fast = DMatrix::from_column_slice(m, m, &ws.f_matrix);
        for j in 0..m {
            for c in 0..m {
                let d = (f_fast[(j, c)] - f_plain[(j, c)]).abs();
                prop_assert!(
                    d <= f_tol[(j, c)],
                    "robot {}: F[{},{}] {:e} vs {:e} (tol {:e})",
                    i,
                    j,
                    c,
                    f_fast[(j, c)],
                    f_plain[(j, c)],
                    f_tol[(j, c)]
                );
                worst = worst.max(d / f_tol[(j, c)]);
            }
        }
        // F â, against the plain F times â: |Δ(F â)_j| ≤ Σ_c tol_F[j,c] â_c + (m + 1)ε
        // Σ_c |F_jc| â_c (the dot product's roundings).
        let a_vec = nalgebra::DVector::from_column_slice(a_hat);
        let fa = &f_plain * &a_vec;
        let fa_tol = &f_tol * &a_vec + f_plain.abs() * &a_vec * ((m as f64 + 1.0) * EPS);
        for j in 0..m {
            let d = (ws.f_times_a[j] - fa[j]).abs();
            prop_assert!(
                d <= fa_tol[j],
                "robot {}: (F â)[{}] {:e} vs {:e}",
                i,
                j,
                ws.f_times_a[j],
                fa[j]
            );
            worst = worst.max(d / fa_tol[j]);
        }
        // The test's power: F with a wrong gain matrix (sign of f flipped, f dropped, or
        // K_gain transposed, which is the same as the flip) must fail somewhere.
        if est.effective_gain != 0.0 {
            for wrong in [gain_matrix(1.0, -est.effective_gain), gain_matrix(1.0, 0.0)] {
                let (fw, _) = plain_f(&r, &wrong);
                if (0..m)
                    .any(|j| (0..m).any(|c| (f_fast[(j, c)] - fw[(j, c)]).abs() > f_tol[(j, c)]))
                {
                    caught += 1;
                }
            }
        }
    }
    Ok((worst, caught))
}

/// The paper's network and parameters, uniform and skewed â, two rules; the boundary
/// rule in continuous time (every robot interior, so f_i is applied) and discrete time.
#[test]
fn robot_rates_match_plain_eq_14_and_21() {
    let q = ConvexPolygon::unit_square();
    let net = BasisNetwork::paper();
    let robots = seeded_points(&q, 16, 0xada);
    let mut rng = Rng::new(0xa4a7);
    let mut a_hats = vec![paper_a(), vec![1.0; 10], vec![0.1; 10]];
    a_hats.push((0..10).map(|_| rng.range(0.1, 20.0)).collect());
    let mut worst = 0.0f64;
    for rule in [
        Rule::default(),
        Rule::Triangle { degree: 20 },
        Rule::PaperGrid,
    ] {
        for a in &a_hats {
            for dt in [None, Some(0.05)] {
                let (w, caught) = check_robot_rates(&net, a, &robots, &rule, dt).unwrap();
                worst = worst.max(w);
                if dt.is_none() {
                    // Two wrong gain matrices per robot, every one must be caught.
                    assert_eq!(
                        caught,
                        2 * robots.len(),
                        "a wrong K_gain would pass ({rule:?}, {a:?})"
                    );
                }
            }
        }
    }
    eprintln!("robot_rates: worst |fast − plain| / tolerance over M̂, ê, u, F, F â = {worst:.3e}");
}

proptest! {
    #![proptest_config(config(16, 0x6b65_726e_0006, "proptest-regressions/kernels.txt"))]

    /// Random â and robot positions; a network without a constant term and with the
    /// direct (non-separable) evaluation as well as the paper's.
    #[test]
    fn robot_rates_match_plain_random(
        a in proptest::collection::vec(0.1f64..50.0, 10),
        seed in any::<u64>(),
        which in 0usize..2,
    ) {
        let q = ConvexPolygon::unit_square();
        let net = if which == 0 {
            BasisNetwork::paper()
        } else {
            let centres: Vec<(Point, f64)> = (0..10)
                .map(|j| (Point::new(0.05 + 0.09 * j as f64, (0.37 * j as f64 + 0.1) % 1.0), 0.15 + 0.01 * j as f64))
                .collect();
            BasisNetwork::new(ConstantTerm::Omitted, &centres).unwrap()
        };
        let robots = seeded_points(&q, 12, seed);
        let (_, caught) = check_robot_rates(&net, &a, &robots, &Rule::default(), None)?;
        prop_assert_eq!(caught, 2 * robots.len());
    }
}

/// A network larger than the learner's fixed lanes (m = 26 > 16: a 5×5 grid and the
/// constant), so `F_i`, `F_i â_i` and `Λ_i â_i` take the general (heap-scratch) route
/// of `learner_products`; the paper's m = 10 and the suites' m = 5 take the lanes.
#[test]
fn robot_rates_match_plain_beyond_the_lanes() {
    let q = ConvexPolygon::unit_square();
    let net = BasisNetwork::grid(&q, 5, 5, 0.2, ConstantTerm::Included).unwrap();
    assert!(net.len() > 16, "m = {} takes the lanes", net.len());
    let robots = seeded_points(&q, 12, 0x1a2e);
    let mut rng = Rng::new(0x26);
    let a: Vec<f64> = (0..net.len()).map(|_| rng.range(0.1, 20.0)).collect();
    for dt in [None, Some(0.05)] {
        let (_, caught) = check_robot_rates(&net, &a, &robots, &Rule::default(), dt).unwrap();
        if dt.is_none() {
            assert_eq!(caught, 2 * robots.len(), "a wrong K_gain would pass");
        }
    }
}

/// The adaptive rule through robot_rates (the batched adaptive route).
#[test]
fn robot_rates_match_plain_adaptive_rule() {
    let q = ConvexPolygon::unit_square();
    let net = BasisNetwork::paper();
    let robots = seeded_points(&q, 16, 0xada);
    // Tolerances as for the fixed rules, plus 2τ ∫|f_c| in case the two routes refine
    // differently (see `plain_adaptive`).
    let rule = Rule::adaptive(1e-10).unwrap();
    check_robot_rates(&net, &paper_a(), &robots, &rule, None).unwrap();
}

// ---------------------------------------------------------------------------------------
// 7. integrate_batched against integrate, polynomial integrands, exact values.
// ---------------------------------------------------------------------------------------

/// Every monomial `(x − o_x)^a (y − o_y)^b`, a + b ≤ d, at a point.
fn monomials(q: Point, o: Point, d: u32, out: &mut [f64], w: f64) {
    let (dx, dy) = (q.x - o.x, q.y - o.y);
    let mut c = 0;
    for a in 0..=d {
        for b in 0..=(d - a) {
            out[c] += w * dx.powi(a as i32) * dy.powi(b as i32);
            c += 1;
        }
    }
}

fn monomial_count(d: u32) -> usize {
    ((d + 1) * (d + 2) / 2) as usize
}

/// Batched and per-point integration of the same polynomial integrand on the same rule:
/// identical bits (the batches hold the same points in the same order, and the padding's
/// weight is exactly 0, so summing every lane adds exact zeros); and for the triangle
/// rules of degree ≥ d, the exact integral (Green's theorem) within rounding: each of N
/// points contributes a value ≤ R^(a+b) (R the largest vertex distance from the centroid
/// o) times weights summing to the area, with ≤ d + 2 roundings per term and N in the
/// sum, so ≤ (N + d + 2)·½ε·area·R^(a+b); the Green sum has `n_v (k + 1)(l + 1)` terms of
/// the same magnitude (all vertex cross products are positive about an interior origin,
/// their sum is 2·area, and the coefficient sum is ≤ 2 area R^(a+b)), so its own error
/// is ≤ (n_v (d + 1)² + d + 4)·ε·area·R^(a+b). The batches themselves: every lane
/// inside the batch's bounds, the padding with weight exactly 0.
fn check_batched_polynomial(
    cell: PolygonView<'_>,
    rule: &Rule,
    d: u32,
) -> Result<f64, TestCaseError> {
    let o = cell.centroid();
    let n = monomial_count(d);
    let (mut per_point, mut batched) = (vec![0.0; n], vec![0.0; n]);
    let r1 = integrate(cell, rule, &mut per_point, |q, w, out: &mut [f64]| {
        monomials(q, o, d, out, w)
    })
    .unwrap();
    let (lo, hi) = bbox(cell.vertices());
    let mut bad_batch = None;
    let r2 = integrate_batched(
        cell,
        rule,
        &mut batched,
        |b: &PointBatch, out: &mut [f64]| {
            if b.bounds != (lo, hi) || b.len == 0 || b.len > BATCH {
                bad_batch = Some(format!("bounds {:?} len {}", b.bounds, b.len));
            }
            for k in 0..BATCH {
                let q = b.point(k);
                let inside = q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y;
                if !inside || (k >= b.len && b.w[k].to_bits() != 0) {
                    bad_batch = Some(format!("lane {k} of {}: {q}, w = {}", b.len, b.w[k]));
                }
                monomials(q, o, d, out, b.w[k]);
            }
        },
    )
    .unwrap();
    prop_assert!(bad_batch.is_none(), "{:?}: {:?}", rule, bad_batch);
    prop_assert_eq!(r1.evaluations, r2.evaluations);
    let (area, radius) = (cell.area(), cell.max_distance_from(o));
    let is_adaptive = matches!(rule, Rule::Adaptive { .. });
    let mut c = 0;
    for a in 0..=d {
        for b in 0..=(d - a) {
            if is_adaptive {
                // The adaptive route sums each batch (resp. point) into a scratch buffer
                // before adding it to the triangle's total, so the association differs:
                // both are sums of the same N terms (same points, as the evaluation
                // counts agree), each within (N − 1)·½ε of Σ|terms| ≤ area·R^(a+b).
                let tol = r1.evaluations as f64 * EPS * area * radius.powi((a + b) as i32);
                prop_assert!(
                    (per_point[c] - batched[c]).abs() <= tol,
                    "{:?}, x^{} y^{}: {:e} vs {:e} (tol {:e})",
                    rule,
                    a,
                    b,
                    per_point[c],
                    batched[c],
                    tol
                );
            } else {
                prop_assert!(
                    per_point[c].to_bits() == batched[c].to_bits(),
                    "{:?}, x^{} y^{}: {:e} vs {:e}",
                    rule,
                    a,
                    b,
                    per_point[c],
                    batched[c]
                );
            }
            c += 1;
        }
    }
    let mut worst = 0.0f64;
    let exact_degree = match *rule {
        Rule::Triangle { degree } => degree,
        Rule::Adaptive { .. } => ladybug_quadrature::ADAPTIVE_DEGREES.0,
        Rule::PaperGrid => return Ok(0.0),
        // (Resolved per cell from a density's scale; not among this test's rules.)
        Rule::Auto { .. } | Rule::Cell(_) => return Ok(0.0),
    };
    if d <= exact_degree {
        let nv = cell.vertices().len() as f64;
        let mut c = 0;
        for a in 0..=d {
            for b in 0..=(d - a) {
                let exact = monomial_moment(cell, o, a, b);
                let scale = area * radius.powi((a + b) as i32);
                let dd = f64::from(d);
                let tol =
                    ((r1.evaluations as f64 + dd + 2.0) * 0.5 + nv * (dd + 1.0).powi(2) + dd + 4.0)
                        * EPS
                        * scale;
                let err = (batched[c] - exact).abs();
                prop_assert!(
                    err <= tol,
                    "{:?}: x^{} y^{}: {:e} vs exact {:e} (tol {:e})",
                    rule,
                    a,
                    b,
                    batched[c],
                    exact,
                    tol
                );
                worst = worst.max(err / tol);
                c += 1;
            }
        }
    }
    Ok(worst)
}

proptest! {
    #![proptest_config(config(48, 0x6b65_726e_0007, "proptest-regressions/kernels.txt"))]

    #[test]
    fn integrate_batched_is_integrate_on_polynomials(q in convex_polygon(), d in 0u32..=6) {
        for rule in [
            Rule::Triangle { degree: 1 },
            Rule::Triangle { degree: 6 },
            Rule::default(),
            Rule::Triangle { degree: 13 },
            Rule::Triangle { degree: 20 },
            Rule::Triangle { degree: 30 },
            Rule::PaperGrid,
        ] {
            check_batched_polynomial(q.view(), &rule, d)?;
        }
    }
}

/// The same with the adaptive rule (degree-10 and -15 rules exact for d ≤ 6: no
/// refinement, so the same points on both routes).
#[test]
fn integrate_batched_is_integrate_on_polynomials_adaptive_rule() {
    let q = ConvexPolygon::unit_square();
    let robots = seeded_points(&q, 20, 0x77);
    let v = VoronoiPartition::new(&q, &robots).unwrap();
    for i in 0..v.len() {
        check_batched_polynomial(v.cell(i), &Rule::adaptive(1e-9).unwrap(), 6).unwrap();
    }
}

// ---------------------------------------------------------------------------------------
// Regressions found by this file's review.
// ---------------------------------------------------------------------------------------

/// A zero-weight Gaussian near the cell must not count as "something left" for the
/// cut-off's safety net: with no offset, the only weighted Gaussian 10σ away must still be
/// evaluated (φ ≈ w/(σ√2π) e⁻⁵⁰ > 0, not 0).
#[test]
fn zero_weight_gaussian_does_not_disable_the_safety_net() {
    let sigma = 0.2;
    let near = Gaussian {
        mean: Point::new(0.5, 0.5),
        sigma,
        weight: 0.0,
    };
    let far = Gaussian {
        mean: Point::new(0.5, 0.5 + 1.0 + 10.0 * sigma),
        sigma,
        weight: 1.0,
    };
    let phi = GaussianMixture::new(0.0, vec![near, far]).unwrap();
    let cell = ConvexPolygon::unit_square();
    let m = cell_coverage(cell.view(), Point::new(0.5, 0.5), &phi, &Rule::default())
        .expect("the far Gaussian is evaluated: positive mass");
    let plain = coverage_moments(cell.view(), Point::new(0.5, 0.5), &Rule::default(), |q| {
        plain_gaussian(q, far.mean, sigma, 1.0).0
    })
    .unwrap();
    // Same points and weights; per-point relative difference ≤ term_rel_tol (a few ε per
    // exp plus ε|arg| for the exponent's rounding), summed over positive terms.
    let arg = (1.0 + 10.0 * sigma) * (1.0 + 10.0 * sigma) / (2.0 * sigma * sigma);
    assert!(
        (m.mass - plain.mass).abs() <= (term_rel_tol(arg) + 64.0 * EPS) * plain.mass,
        "mass {} vs plain {}",
        m.mass,
        plain.mass
    );
}

/// `BasisDensity::value` and `BasisNetwork::fill` follow the separable path for every
/// network the batched path treats separably (here 9×9, 12×12 and 16×16 grids, more than
/// the 64 Gaussians of an earlier stack-buffer limit), so `values` equals `value` bit for
/// bit, lane by lane.
#[test]
fn large_networks_value_matches_values_bitwise() {
    let q = ConvexPolygon::unit_square();
    for side in [9usize, 12, 16] {
        let net = BasisNetwork::grid(&q, side, side, 0.15, ConstantTerm::Included).unwrap();
        let a: Vec<f64> = (0..net.len()).map(|j| 0.1 + (j % 7) as f64).collect();
        let phi = net.with_parameters(a, 0.1).unwrap();
        let pts: Vec<Point> = (0..BATCH)
            .map(|k| Point::new(0.03 + 0.06 * k as f64, 0.97 - 0.05 * k as f64))
            .collect();
        let b = batch_of(&pts, (Point::new(0.0, 0.0), Point::new(1.0, 1.0)));
        let mut out = [0.0; BATCH];
        phi.values(&b, &mut out);
        let mut rows = vec![[0.0; BATCH]; net.len()];
        net.fill_batch(&b, &mut rows);
        let mut k_at = vec![0.0; net.len()];
        for (k, &p) in pts.iter().enumerate() {
            assert_eq!(
                out[k].to_bits(),
                phi.value(p).to_bits(),
                "{side}×{side}, lane {k}"
            );
            net.fill(p, &mut k_at);
            for (j, row) in rows.iter().enumerate() {
                assert_eq!(
                    row[k].to_bits(),
                    k_at[j].to_bits(),
                    "{side}×{side}, K_{j}, lane {k}"
                );
            }
        }
    }
}

/// The mixture's batched `values` skips a Gaussian beyond the cut-off of the batch's box
/// whenever something positive is left (the offset, or a positive term near the box):
/// the lanes are then bit for bit those of the mixture without the far term. The far term
/// sits at 8.5σ to 8.8σ, where `e^(−d²/2σ²) / (σ√(2π)) ≈ 4 e^(−37)` ~ 1e-16 is still seen
/// in the last bits of 0.1 (ulp 1.4e-17) and of the weak near term's 0.016 (the scalar
/// `value`, which never cuts, differs), so the check would see the term kept.
#[test]
fn far_terms_are_skipped_when_something_positive_is_left() {
    let g = |x: f64, y: f64, weight: f64| Gaussian {
        mean: Point::new(x, y),
        sigma: 0.1,
        weight,
    };
    let pts: Vec<Point> = (0..BATCH)
        .map(|k| {
            Point::new(
                0.85 + 0.03 * k as f64 / BATCH as f64,
                0.1 * (k % 4) as f64 / 4.0,
            )
        })
        .collect();
    let b = batch_of(&pts, (Point::new(0.85, 0.0), Point::new(0.88, 0.1)));
    let far = g(0.0, 0.05, 1.0);
    // Weak enough (φ ≈ 0.016) that the far term shows in its last bits.
    let near = g(0.9, 0.05, 1e-3);
    // (with the far term, without it): the offset alone left, or a near term alone.
    let cases = [
        (
            GaussianMixture::new(0.1, vec![far]).unwrap(),
            GaussianMixture::new(0.1, vec![]).unwrap(),
        ),
        (
            GaussianMixture::new(0.0, vec![far, near]).unwrap(),
            GaussianMixture::new(0.0, vec![near]).unwrap(),
        ),
    ];
    for (with_far, without) in &cases {
        let (mut got, mut expected) = ([0.0; BATCH], [0.0; BATCH]);
        with_far.values(&b, &mut got);
        without.values(&b, &mut expected);
        for (k, (x, y)) in got.iter().zip(&expected).enumerate() {
            assert_eq!(x.to_bits(), y.to_bits(), "lane {k}: {x} vs {y}");
            assert_ne!(
                with_far.value(b.point(k)).to_bits(),
                y.to_bits(),
                "lane {k}: the far term is invisible"
            );
        }
    }
}
