//! Exact integrals of an isotropic Gaussian over a convex polygon (test oracle).
//!
//! For `G(q) = exp(-|q - mu|^2 / (2 s^2))` (unnormalised) and a convex polygon `P` this
//! module computes `∫_P G`, `∫_P q G` and `∫_P |q - p|^2 G` from closed forms and
//! convergent series only — no numerical quadrature of the integrand. It is meant to be
//! independent of the library's quadrature, which is checked against it.
//!
//! # Method
//! Everything is computed in scaled coordinates `x = (q - mu) / s` (so `G = e^{-|x|²/2}`),
//! then scaled back (`s²`, `s³`, `s⁴`). Two exact methods are used:
//!
//! **Series** (polygon small compared with the Gaussian's curvature: with `c` the vertex
//! average, `R` the largest vertex distance from `c`, `ε = |c|R + R²/2 ≤ 2`): fan the
//! polygon from `c` into positive triangles `c + u a + v b` over the unit simplex (the
//! shape `a, b` is taken from the original coordinates, not through `q - mu`); there
//! `|x|²/2 = |c|²/2 + p(u, v)` with `p` a quadratic polynomial, and
//! `∫ m(u,v) e^{-p} = Σ_n ∫ m (-p)^n / n!` with the exact simplex monomial integrals
//! `∫ u^i v^j = i! j! / (i+j+2)!` (`|p| ≤ ε`, so at most 27 terms reach 1e-18 of the
//! result). This is the regime where the boundary formulas below cancel (tiny polygons,
//! and small polygons a few `s` away, whose moments about `mu` would lose ~`D/L`).
//!
//! **Fan from the mean** (otherwise). For an edge at signed distance `h` from the mean
//! (positive when the mean is on the inner side) with arc positions `t1 < t2` measured from
//! the foot of the perpendicular, the signed triangle `(mu, A, B)` has mass
//! `∫_{t1/h}^{t2/h} (1 - e^{-h²(1+x²)/2}) / (1+x²) dx` (polar coordinates, `x = tan φ`).
//! Split at the foot, each right triangle with legs `h`, `t` has mass
//! `R(h,t) = atan(t/h) - 2π T(h, t/h) = (π/2) erf(h/√2) - atan2(h, t) + U(h, t)` where `T` is
//! Owen's T function and `U(h, t) = ∫_{t/h}^∞ e^{-h²(1+x²)/2} / (1+x²) dx` is its tail.
//! The polygon's mass is the sum over edges of the wedge terms ("W form", all positive
//! when the mean is inside), or — when the mean is outside, where those terms cancel to an
//! exponentially small result — minus the sum of the complementary terms
//! `E = ∫ e^{-h²(1+x²)/2}/(1+x²) dx` (the angles cancel exactly since the winding number
//! is 0). Whichever of the two sums has the smaller sum of magnitudes is used. Each `E`
//! piece is `2π [T(h, a2) - T(h, a1)]` (Owen's T from the `owens-t` crate) or
//! `U(h, t1) - U(h, t2)`, whichever cancels less: a segment far beyond the foot (e.g. an
//! edge pointing at a distant mean) has a tiny `E` that the `T` difference would lose
//! entirely. The tail comes from the convergent positive series (substitute
//! `τ² = t² + 2w`, expand `(t² + 2w)^{-1/2}` binomially about `r² + 2w`)
//! `U(h,t) = h r^{-3} e^{-r²/2} Σ_j C(2j,j) 4^{-j} (h²/r²)^j γ_j(r²/2)`, `r² = h² + t²`,
//! `γ_j(z) = e^z z^{j+3/2} Γ(-j-1/2, z)` from one bottom-up Legendre continued fraction and
//! the recurrence `γ_{j-1} = 1 - (j + 1/2) γ_j / z` run in its stable direction on each
//! side of `j ≈ z`; for `h² > 2 t²` the quadrant identity
//! `U(h,t) + U(t,h) = (π/2) erfc(h/√2) erfc(t/√2)` keeps the ratio `h²/r²` below 2/3.
//! Right triangles inside the unit disc (`h² + t² ≤ 1`) use the series
//! `R = h Σ_k (-1)^{k+1} / (2^k k!) ∫ (h² + τ²)^{k-1} dτ` instead.
//!
//! The moments use the divergence theorem: `∇·(x G) = (2 - |x|²) G` and `∇G = -x G`, so
//! `∫ x G = -Σ_e n_e ℓ_e` and `∫ |x|² G = 2 ∫ G - Σ_e h_e ℓ_e`, where on each edge
//! `ℓ_e = ∫_e G ds = e^{-h²/2} ∫_{t1}^{t2} e^{-τ²/2} dτ` (erf/erfc, or a Hermite series
//! about the midpoint for short intervals). Finally
//! `|q - p|² = |q - r|² + 2 (q - r)·(r - p) + |r - p|²` about the method's reference point
//! `r` (`c` for the series, `mu` for the fan).
//!
//! `erf`/`erfc` are implemented here (series and continued fraction, a few ulp):
//! `statrs` 0.19's are only good to ~1e-10 relative on [0.5, 5] (its own tests allow
//! `|erf(0.5) - exact| < 1e-9`), far too coarse for this oracle.
//!
//! # Accuracy
//! About 1e-15 relative for the mass, times the problem's own condition number
//! `~1 + D²` (`D` = distance from `mu` to the polygon in units of `s`; rounding the inputs
//! by ε moves the result by ~`D² ε`), in both regimes: `mu` inside, on an edge or vertex,
//! outside or far away (down to the underflow limit; beyond it 0, never NaN), polygons from
//! 1e-6 s to 1e6 s. Known extra losses: in the fan regime the moments are formed about
//! `mu`, so for a polygon far from `mu` (size `L`, in units of `s`) the first moment and
//! the second moment about a point near the polygon lose a factor up to about `D/L`
//! (bounded by ~`D²`, i.e. < 1.5e3 before underflow; ~2–5 in the tested cases); very thin
//! slivers (width `w`) at distance ~`s` lose about `1/w`. Components that vanish by
//! symmetry are accurate only absolutely (relative to `mass · (|mu| + s)`).

use core::f64::consts::PI;

use ladybug_geometry::{Point, Vector};

/// `sqrt(pi / 2)`.
const SQRT_FRAC_PI_2: f64 = 1.253_314_137_315_500_3;

/// Polygons with `|c| R + R² / 2` up to this (scaled units) use the series method.
const SERIES_EPS: f64 = 2.0;

/// All three integrals of [`moments`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussianMoments {
    /// `∫_P G dq`.
    pub mass: f64,
    /// `∫_P q G dq`.
    pub first: Vector,
    /// `∫_P |q - p|² G dq` for the `p` given to [`moments`].
    pub second_about_p: f64,
}

/// `∫_P exp(-|q - mu|² / (2 s²)) dq` over the convex polygon `poly` (counter-clockwise;
/// clockwise input is reversed, fewer than 3 vertices give 0).
///
/// # Panics
/// If `s` is not finite and positive.
#[must_use]
pub fn mass(poly: &[Point], mu: Point, s: f64) -> f64 {
    moments(poly, mu, s, mu).mass
}

/// `∫_P q exp(-|q - mu|² / (2 s²)) dq` over the convex polygon `poly`.
///
/// # Panics
/// If `s` is not finite and positive.
#[must_use]
pub fn first_moment(poly: &[Point], mu: Point, s: f64) -> Vector {
    moments(poly, mu, s, mu).first
}

/// `∫_P |q - p|² exp(-|q - mu|² / (2 s²)) dq` over the convex polygon `poly`, for any point
/// `p` (half of it is the coverage cost term `½ ∫ |q - p|² φ`).
///
/// # Panics
/// If `s` is not finite and positive.
#[must_use]
pub fn second_moment_about(poly: &[Point], mu: Point, s: f64, p: Point) -> f64 {
    moments(poly, mu, s, p).second_about_p
}

/// Mass, first moment and second moment about `p` in one call (see [`mass`],
/// [`first_moment`], [`second_moment_about`]).
///
/// # Panics
/// If `s` is not finite and positive.
#[must_use]
pub fn moments(poly: &[Point], mu: Point, s: f64, p: Point) -> GaussianMoments {
    moments_with(poly, mu, s, p, Method::Auto)
}

/// Exact mass and centroid of `φ = offset + Σ_j peak_j exp(−|q − μ_j|²/(2σ_j²))` over the
/// convex polygon `poly` (counter-clockwise): the accuracy-driven rule's density form
/// (eq. 11, and eq. 35 with its constant term), `terms` as `(μ_j, σ_j, peak_j)`. Each term
/// by [`moments`]; the constant by the fan from the first vertex, its first moment about
/// that vertex (so a small polygon far from the origin keeps its digits).
///
/// # Panics
/// If a σ is not finite and positive.
#[must_use]
pub fn mixture_mass_centroid(
    poly: &[Point],
    offset: f64,
    terms: impl IntoIterator<Item = (Point, f64, f64)>,
) -> (f64, Point) {
    let o = poly[0];
    let (mut area, mut first) = (0.0, Vector::zeros());
    for k in 1..poly.len().saturating_sub(1) {
        let (e1, e2) = (poly[k] - o, poly[k + 1] - o);
        let a = 0.5 * (e1.x * e2.y - e1.y * e2.x);
        area += a;
        first += (e1 + e2) * (a / 3.0);
    }
    let (mut m, mut l) = (offset * area, (first + o.coords * area) * offset);
    for (mu, sigma, peak) in terms {
        let g = moments(poly, mu, sigma, mu);
        m += peak * g.mass;
        l += g.first * peak;
    }
    (m, Point::from(l / m))
}

/// Which exact method to use (tests force each one to cross-check them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    not(test),
    allow(dead_code, reason = "the forced methods are used by the tests only")
)]
enum Method {
    Auto,
    Series,
    Fan,
}

/// Moments in scaled coordinates (`x = (q - mu) / s`, so `G = e^{-|x|²/2}`) about a
/// reference point, which is kept in the original coordinates.
#[derive(Clone, Copy, Debug)]
struct Scaled {
    mass: f64,
    /// `∫ (x - reference) G dx`.
    m1: Vector,
    /// `∫ |x - reference|² G dx`.
    m2: f64,
    /// The reference point, unscaled.
    reference: Point,
}

fn moments_with(poly: &[Point], mu: Point, s: f64, p: Point, method: Method) -> GaussianMoments {
    assert!(
        s.is_finite() && s > 0.0,
        "Gaussian width s must be finite and positive, got {s}"
    );
    let zero = GaussianMoments {
        mass: 0.0,
        first: Vector::zeros(),
        second_about_p: 0.0,
    };
    if poly.len() < 3 {
        return zero;
    }
    let mut verts = poly.to_vec();
    let twice_area: f64 = (1..verts.len() - 1)
        .map(|k| cross(verts[k] - verts[0], verts[k + 1] - verts[0]))
        .sum();
    if twice_area < 0.0 {
        verts.reverse();
    } else if twice_area.abs() <= 0.0 {
        return zero;
    }
    // The polygon's shape relative to its vertex average is taken from the original
    // coordinates (going through `q - mu` would cost `ε |c - mu| / L` relative for a small
    // polygon far from `mu`); only the fan needs coordinates relative to `mu`.
    let centre = Point::from(verts.iter().map(|v| v.coords).sum::<Vector>() / verts.len() as f64);
    let shape: Vec<Vector> = verts.iter().map(|v| (v - centre) / s).collect();
    let c = (centre - mu) / s;
    let series = match method {
        Method::Series => true,
        Method::Fan => false,
        Method::Auto => series_parameter(&shape, c) <= SERIES_EPS,
    };
    let sc = if series {
        series_moments(&shape, c, centre)
    } else {
        fan_moments(&verts, mu, s)
    };
    let s2 = s * s;
    let rp = (sc.reference - p) / s;
    GaussianMoments {
        mass: s2 * sc.mass,
        first: sc.reference.coords * (s2 * sc.mass) + sc.m1 * (s2 * s),
        second_about_p: s2 * s2 * (sc.m2 + 2.0 * rp.dot(&sc.m1) + rp.norm_squared() * sc.mass),
    }
}

fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `ε = |c| R + R²/2` bounds `| |x|²/2 - |c|²/2 |` over the polygon (scaled units).
fn series_parameter(shape: &[Vector], c: Vector) -> f64 {
    let r = shape.iter().map(|v| v.norm()).fold(0.0, f64::max);
    c.norm() * r + 0.5 * r * r
}

// ---------------------------------------------------------------------------------------
// Series method.

/// Maximum order of the exponential series (`ε ≤ SERIES_EPS` needs at most 27).
const SERIES_NMAX: usize = 60;
/// Row length of the coefficient arrays (degree up to `2 NMAX`, plus 2 for the weights).
const SERIES_DIM: usize = 2 * SERIES_NMAX + 3;

/// `∫_S u^i v^j du dv = i! j! / (i+j+2)!` over the unit simplex, `i, j < SERIES_DIM`.
fn simplex_monomials() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut fact = vec![1.0_f64; SERIES_DIM + 2];
        for k in 1..fact.len() {
            fact[k] = fact[k - 1] * k as f64;
        }
        let mut mom = vec![0.0; SERIES_DIM * SERIES_DIM];
        for i in 0..SERIES_DIM {
            for j in 0..SERIES_DIM - i {
                mom[i * SERIES_DIM + j] = fact[i] / fact[i + j + 2] * fact[j];
            }
        }
        mom
    })
}

/// Series method on the polygon `centre + s·shape`, with `c = (centre - mu) / s`.
fn series_moments(shape: &[Vector], c: Vector, centre: Point) -> Scaled {
    let mom = simplex_monomials();
    let eps = series_parameter(shape, c); // bounds |p| on every fan triangle
    assert!(
        eps <= 10.0,
        "series method used outside its range (eps = {eps})"
    );
    let n = shape.len();
    let mut mass = 0.0;
    let mut m1 = Vector::zeros();
    let mut m2 = 0.0;
    for k in 0..n {
        let a = shape[k];
        let b = shape[(k + 1) % n];
        let jac = cross(a, b);
        if jac.abs() <= 0.0 {
            continue;
        }
        let (aa, ab, bb) = (a.norm_squared(), a.dot(&b), b.norm_squared());
        // |c + u a + v b|² / 2 = |c|² / 2 + p(u, v).
        let quad = [c.dot(&a), c.dot(&b), 0.5 * aa, ab, 0.5 * bb];
        let i = simplex_exp_quadratic(quad, eps, mom);
        mass += jac * i[0];
        m1 += (a * i[1] + b * i[2]) * jac;
        m2 += jac * (aa * i[3] + 2.0 * ab * i[4] + bb * i[5]);
    }
    let g0 = exp_half_sq(c.x) * exp_half_sq(c.y);
    Scaled {
        mass: g0 * mass,
        m1: m1 * g0,
        m2: g0 * m2,
        reference: centre,
    }
}

/// `∫_S m e^{-p}` over the unit simplex for `m ∈ {1, u, v, u², uv, v²}` and
/// `p = q[0] u + q[1] v + q[2] u² + q[3] uv + q[4] v²` with `|p| ≤ eps` on the simplex, by
/// the exponential series with exact monomial integrals. The `n`-th term is at most
/// `eps^n / n!` times the simplex area while the result is at least `e^{-eps}` times it,
/// which decides when to stop.
fn simplex_exp_quadratic(q: [f64; 5], eps: f64, mom: &[f64]) -> [f64; 6] {
    const D: usize = SERIES_DIM;
    let at = |i: usize, j: usize| mom[i * D + j];
    // Number of terms: the first n with eps^(n+1)/(n+1)! ≤ 1e-18 e^{-eps}, past the peak.
    let stop = 1e-18 * (-eps).exp();
    let (mut nterms, mut bound) = (0, 1.0);
    while nterms < SERIES_NMAX {
        nterms += 1;
        bound *= eps / (nterms + 1) as f64;
        if (nterms + 2) as f64 > 2.0 * eps && bound <= stop {
            break;
        }
    }
    // Coefficient arrays (degree ≤ 2 nterms) padded by two zero rows/columns so that
    // `next` can gather from `term`.
    let w = 2 * nterms + 3;
    let mut term = vec![0.0; w * w];
    let mut next = vec![0.0; w * w];
    term[2 * w + 2] = 1.0;
    let mut acc = [at(0, 0), at(1, 0), at(0, 1), at(2, 0), at(1, 1), at(0, 2)];
    let mut deg = 0;
    for n in 1..=nterms {
        // next = term * (-p) / n, integrated on the fly.
        let f = -1.0 / n as f64;
        deg += 2;
        for i in 0..=deg {
            for j in 0..=deg - i {
                let b = (i + 2) * w + j + 2;
                let v = f
                    * (q[0] * term[b - w]
                        + q[1] * term[b - 1]
                        + q[2] * term[b - 2 * w]
                        + q[3] * term[b - w - 1]
                        + q[4] * term[b - 2]);
                next[b] = v;
                acc[0] += v * at(i, j);
                acc[1] += v * at(i + 1, j);
                acc[2] += v * at(i, j + 1);
                acc[3] += v * at(i + 2, j);
                acc[4] += v * at(i + 1, j + 1);
                acc[5] += v * at(i, j + 2);
            }
        }
        core::mem::swap(&mut term, &mut next);
    }
    acc
}

// ---------------------------------------------------------------------------------------
// Fan-from-the-mean method.

fn fan_moments(verts: &[Point], mu: Point, s: f64) -> Scaled {
    let n = verts.len();
    let (mut w_sum, mut w_abs, mut e_sum, mut e_abs) = (0.0, 0.0, 0.0, 0.0);
    let mut inside = true;
    let mut m1 = Vector::zeros();
    let mut hl = 0.0;
    for k in 0..n {
        // The edge direction from the original coordinates: through `q - mu` a short edge
        // far from `mu` would get its normal, hence `h`, wrong by ~ε |q - mu|² / len.
        let (va, vb) = (verts[k], verts[(k + 1) % n]);
        let d = (vb - va) / s;
        let len = d.norm();
        if len.abs() <= 0.0 {
            continue;
        }
        let u = d / len;
        let normal = Vector::new(u.y, -u.x);
        let a = (va - mu) / s;
        let b = (vb - mu) / s;
        let h = 0.5 * (a + b).dot(&normal);
        let t1 = a.dot(&u);
        let ell = exp_half_sq(h) * gauss_interval(t1, t1 + len);
        m1 -= normal * ell;
        hl += h * ell;
        if h < 0.0 {
            inside = false;
        }
        if h.abs() < 1e-300 {
            continue; // the edge's line passes through the mean: zero-area wedge
        }
        let (wp, ep) = wedge(h.abs(), t1, len);
        let sg = h.signum();
        w_sum += sg * wp;
        w_abs += wp;
        e_sum += sg * ep;
        e_abs += ep;
    }
    let mass = if inside || w_abs <= e_abs {
        w_sum
    } else {
        -e_sum
    };
    Scaled {
        mass,
        m1,
        m2: 2.0 * mass - hl,
        reference: mu,
    }
}

/// Unsigned wedge terms `(W, E)` of the edge at distance `h > 0` from the mean, from arc
/// position `t1` to `t1 + len`: `W` is the Gaussian mass of the triangle (mean, A, B) and
/// `E = angle - W`.
fn wedge(h: f64, t1: f64, len: f64) -> (f64, f64) {
    let t2 = t1 + len;
    if t1 >= 0.0 {
        same_side(h, t1, len)
    } else if t2 <= 0.0 {
        same_side(h, -t2, len)
    } else {
        (
            right_triangle(h, -t1) + right_triangle(h, t2),
            head(h, -t1) + head(h, t2),
        )
    }
}

/// Wedge terms for a segment `[t1, t1 + len]` with `t1 ≥ 0` (foot of the perpendicular
/// outside or at the end of the segment).
fn same_side(h: f64, t1: f64, len: f64) -> (f64, f64) {
    let t2 = t1 + len;
    let (u1, u2) = (tail(h, t1), tail(h, t2));
    let (c1, c2) = (head(h, t1), head(h, t2));
    let e = if u1 <= c2 { u1 - u2 } else { c2 - c1 }.max(0.0);
    let w = if h * h + t2 * t2 <= 1.0 {
        disc_series(h, t1, t2)
    } else {
        let r2 = right_triangle(h, t2);
        let dtheta = (h * len).atan2(h * h + t1 * t2);
        if r2 <= dtheta {
            r2 - right_triangle(h, t1)
        } else {
            dtheta - e
        }
    }
    .max(0.0);
    (w, e)
}

/// Mass of the right triangle (mean, foot, foot + t·u) with legs `h > 0` and `t ≥ 0`.
fn right_triangle(h: f64, t: f64) -> f64 {
    if t <= 0.0 {
        0.0
    } else if h * h + t * t <= 1.0 {
        disc_series(h, 0.0, t)
    } else {
        (SQRT_FRAC_PI_2 * gauss_central(h) - h.atan2(t) + tail(h, t)).max(0.0)
    }
}

/// `h ∫_{t1}^{t2} (1 - e^{-(h²+τ²)/2}) / (h²+τ²) dτ` for `0 ≤ t1 < t2`, `h² + t2² ≤ 1`,
/// by the alternating series in `(h² + τ²) / 2`.
fn disc_series(h: f64, t1: f64, t2: f64) -> f64 {
    let h2 = h * h;
    let (r1, r2) = (h2 + t1 * t1, h2 + t2 * t2);
    let mut pk = t2 - t1; // ∫ (h²+τ²)^{k-1} dτ, starting at k = 1
    let (mut pow1, mut pow2) = (1.0, 1.0);
    let mut coef = 0.5; // (-1)^{k+1} / (2^k k!)
    let mut sum = 0.0;
    for k in 1..=60 {
        let term = coef * pk;
        sum += term;
        if term.abs() <= 1e-19 * sum.abs() {
            break;
        }
        pow1 *= r1;
        pow2 *= r2;
        let kk = k as f64;
        pk = (t2 * pow2 - t1 * pow1 + 2.0 * kk * h2 * pk) / (2.0 * kk + 1.0);
        coef /= -2.0 * (kk + 1.0);
    }
    h * sum
}

/// `2π T(h, t/h) = ∫_0^{t/h} e^{-h²(1+x²)/2} / (1+x²) dx` for `h > 0`, `t ≥ 0`: Owen's T
/// from `owens-t`, except where the tail is under half the total, where
/// `U(h, 0) - U(h, t)` is at least as accurate (`owens-t` evaluates `e^{-h²/2}` directly,
/// good to ~`h² ε / 2` only).
fn head(h: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let (total, rest) = (SQRT_FRAC_PI_2 * gauss_tail(h), tail(h, t));
    if rest <= 0.5 * total {
        total - rest
    } else {
        2.0 * PI * owens_t::owens_t(h, t / h)
    }
}

/// Tail of Owen's T: `U(h, t) = ∫_{t/h}^∞ e^{-h²(1+x²)/2} / (1+x²) dx` for `h > 0`, `t ≥ 0`.
fn tail(h: f64, t: f64) -> f64 {
    if t <= 0.0 {
        SQRT_FRAC_PI_2 * gauss_tail(h)
    } else if h * h <= 2.0 * t * t {
        tail_series(h, t)
    } else {
        let quadrant = gauss_tail(h) * gauss_tail(t);
        (quadrant - tail_series(t, h)).max(0.0)
    }
}

/// `U(h, t) = h r^{-3} e^{-r²/2} Σ_j C(2j, j) 4^{-j} ρ^j γ_j(r²/2)` with `ρ = h² / r²`;
/// converges geometrically with ratio `ρ`, used for `ρ ≤ 2/3`.
fn tail_series(h: f64, t: f64) -> f64 {
    let r2 = h * h + t * t;
    if h <= 0.0 || r2 > 1500.0 {
        return 0.0; // e^{-750} underflows
    }
    let z = 0.5 * r2;
    let rho = h * h / r2;
    let jmax = if rho <= 1e-300 {
        0
    } else {
        ((-42.0 / rho.ln()).ceil() as usize).clamp(1, 400)
    };
    // γ_{j-1} = 1 - (j + 1/2) γ_j / z multiplies errors by (j + 1/2) / z: run it downwards
    // below j ≈ z and upwards above, from one continued-fraction value at j0 ≈ z.
    let mut g = vec![0.0; jmax + 1];
    let j0 = (z.floor() as usize).min(jmax);
    g[j0] = if z < 0.5 {
        // γ_0 = 2z (1 - √(πz) e^z erfc(√z)) from Γ(-1/2, z) = 2 (z^{-1/2} e^{-z} - Γ(1/2, z));
        // the continued fraction converges slowly this close to 0.
        let r = r2.sqrt();
        2.0 * z * (1.0 - r * gauss_tail(r) / exp_half_sq(r))
    } else {
        z * gamma_upper_cf(-(j0 as f64) - 0.5, z)
    };
    for j in (1..=j0).rev() {
        g[j - 1] = 1.0 - (j as f64 + 0.5) * g[j] / z;
    }
    for j in j0 + 1..=jmax {
        g[j] = (1.0 - g[j - 1]) * z / (j as f64 + 0.5);
    }
    let mut sum = 0.0;
    let mut cj = 1.0;
    for (j, gj) in g.iter().enumerate() {
        sum += cj * gj;
        cj *= rho * (2 * j + 1) as f64 / (2 * j + 2) as f64;
    }
    h / (r2 * r2.sqrt()) * (exp_half_sq(h) * exp_half_sq(t)) * sum
}

/// `e^{-x²/2}` with `x²` split exactly (`hi + lo` by a fused multiply-add), so that only
/// `exp`'s own rounding remains (a plain `(-x*x/2).exp()` is off by ~`x² ε / 2` relative).
fn exp_half_sq(x: f64) -> f64 {
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    (-0.5 * hi).exp() * (-0.5 * lo).exp()
}

/// `∫_0^x e^{-τ²/2} dτ = √(π/2) erf(x/√2)`, to a few ulp.
///
/// Written here because `statrs` 0.19's `erf`/`erfc` are only good to ~1e-10 relative
/// between 0.5 and 5 (its own tests allow `|erf(0.5) - exact| < 1e-9`).
fn gauss_central(x: f64) -> f64 {
    let ax = x.abs();
    let v = if ax < 1.0 {
        // e^{-x²/2} Σ_n x^{2n+1} / (1·3·…·(2n+1)), all terms positive.
        let x2 = ax * ax;
        let (mut term, mut sum) = (ax, ax);
        for n in 1..100_u32 {
            term *= x2 / f64::from(2 * n + 1);
            sum += term;
            if term <= 1e-18 * sum {
                break;
            }
        }
        exp_half_sq(ax) * sum
    } else {
        SQRT_FRAC_PI_2 - gauss_tail(ax)
    };
    v.copysign(x)
}

/// `∫_x^∞ e^{-τ²/2} dτ = √(π/2) erfc(x/√2)`, to a few ulp relative, down to underflow.
fn gauss_tail(x: f64) -> f64 {
    if x < 0.0 {
        2.0 * SQRT_FRAC_PI_2 - gauss_tail(-x)
    } else if x < 1.0 {
        SQRT_FRAC_PI_2 - gauss_central(x) // ≥ 0.397 of 1.25: mild cancellation only
    } else if x > 38.7 {
        0.0 // below the smallest subnormal
    } else {
        // Γ(1/2, x²/2) / √2 by the incomplete-gamma continued fraction.
        exp_half_sq(x) * (0.5 * x) * gamma_upper_cf(0.5, 0.5 * x * x)
    }
}

/// `Γ(a, x) e^x x^{-a}` for `x ≥ 1/2`, `a ≤ 1/2`, from Legendre's continued fraction
/// `1 / (x + 1 - a - 1(1-a) / (x + 3 - a - 2(2-a) / (x + 5 - a - …)))`, evaluated bottom-up
/// from a fixed depth (more accurate than forward Lentz, which accumulates ~1e-15 here).
/// The depth `20 + 150/√x` was checked against 40-digit values: below 1e-16 relative for
/// `x ≥ 1/2` and `-100 ≤ a ≤ 1/2`.
fn gamma_upper_cf(a: f64, x: f64) -> f64 {
    debug_assert!(x >= 0.5 && a <= 0.5);
    let depth = (20.0 + 150.0 / x.sqrt()).ceil().min(400.0) as u32;
    let mut f = x + f64::from(2 * depth + 1) - a;
    for k in (0..depth).rev() {
        let kf = f64::from(k);
        f = (x + 2.0 * kf + 1.0 - a) - (kf + 1.0) * (kf + 1.0 - a) / f;
    }
    1.0 / f
}

/// `∫_{t1}^{t2} e^{-τ²/2} dτ` for `t1 ≤ t2`, accurate relative to the result.
fn gauss_interval(t1: f64, t2: f64) -> f64 {
    if t1 < 0.0 && t2 > 0.0 {
        return gauss_central(t2) - gauss_central(t1);
    }
    let (a, b) = if t1 >= 0.0 { (t1, t2) } else { (-t2, -t1) };
    if a > 40.0 {
        return 0.0;
    }
    let (m, d) = (0.5 * (a + b), 0.5 * (b - a));
    if d * (m + 1.0) < 0.25 {
        // e^{-(m+y)²/2} = e^{-m²/2} Σ He_n(m) (-y)^n / n!, integrated over [-d, d].
        let (mut he_prev, mut he) = (0.0, 1.0);
        let mut f = d; // d^{n+1} / n!
        let mut sum = 0.0;
        for n in 0..60_u32 {
            let nf = f64::from(n);
            if n % 2 == 0 {
                sum += he * f / (nf + 1.0);
            }
            let he_next = m * he - nf * he_prev;
            he_prev = he;
            he = he_next;
            f *= d / (nf + 1.0);
            if f * (he.abs() + he_prev.abs()) <= 1e-19 * sum.abs() {
                break;
            }
        }
        2.0 * exp_half_sq(m) * sum
    } else {
        gauss_tail(a) - gauss_tail(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::FRAC_1_SQRT_2;

    fn pt(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<Point> {
        vec![pt(x0, y0), pt(x1, y0), pt(x1, y1), pt(x0, y1)]
    }

    /// The constant's part is the polygon's area and centroid (a rectangle far from the
    /// origin: closed form), a term's part is [`moments`], and they add by mass.
    /// Rounding: sums of a few products of numbers ≤ 1e3, 1e-12 relative.
    #[test]
    fn mixture_is_its_parts() {
        let r = rect(1000.0, 1000.5, 20.0, 20.25);
        let (m, c) = mixture_mass_centroid(&r, 2.0, []);
        assert!(rel(m, 2.0 * 0.125) < 1e-12 && (c - pt(1000.25, 20.125)).norm() < 1e-9);
        let (mu, s) = (pt(1000.1, 20.2), 0.3);
        let g = moments(&r, mu, s, mu);
        let (m, c) = mixture_mass_centroid(&r, 2.0, [(mu, s, 5.0)]);
        let want_m = 2.0 * 0.125 + 5.0 * g.mass;
        let want_c = (pt(1000.25, 20.125).coords * 0.25 + g.first * 5.0) / want_m;
        assert!(
            rel(m, want_m) < 1e-12 && (c.coords - want_c).norm() < 1e-9,
            "{m} {c:?}"
        );
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    // ----- independent 1-D closed forms for rectangles -----------------------------------

    /// Test-only `erfc` for `x ≥ 0`, by different algorithms from the module's: Laplace's
    /// continued fraction `√π e^{x²} erfc(x) = 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …))))`,
    /// evaluated bottom-up (converged to < 4e-16 at depth 400 for `x ≥ 1`, checked against
    /// 30-digit values), for `x ≥ 1`, else `1 - ref_erf`.
    fn ref_erfc(x: f64) -> f64 {
        if x < 1.0 {
            return 1.0 - ref_erf(x);
        }
        let mut f = x;
        for k in (1..=400).rev() {
            f = x + 0.5 * f64::from(k) / f;
        }
        (-x * x).exp() / (PI.sqrt() * f)
    }

    /// Test-only `erf` for `x ≥ 0`: Maclaurin series `(2/√π) Σ (-1)^n x^{2n+1} / (n! (2n+1))`
    /// below 1 (alternating, terms below 1: no loss), `1 - ref_erfc` above.
    fn ref_erf(x: f64) -> f64 {
        if x >= 1.0 {
            return 1.0 - ref_erfc(x);
        }
        let x2 = x * x;
        let (mut p, mut sum) = (x, x);
        for n in 1..200 {
            p *= -x2 / f64::from(n);
            let t = p / f64::from(2 * n + 1);
            sum += t;
            if t.abs() < 1e-18 * sum.abs() {
                break;
            }
        }
        2.0 / PI.sqrt() * sum
    }

    #[test]
    fn gaussian_integrals_match_reference_values() {
        // (x, ∫_0^x e^{-τ²/2}, ∫_x^∞ e^{-τ²/2}) from mpmath at 30 digits.
        let table = [
            (0.3, 0.295_560_104_760_781_8, 0.957_754_032_554_718_4),
            (0.9, 0.791_943_822_889_186_8, 0.461_370_314_426_313_4),
            (1.0, 0.855_624_391_892_148_8, 0.397_689_745_423_351_45),
            (1.4, 1.050_887_211_915_389, 0.202_426_925_400_111_2),
            (2.0, 1.196_288_013_322_608_2, 0.057_026_123_992_892_05),
            (3.7, 1.253_043_923_455_568_1, 0.000_270_213_859_932_107_44),
            (8.5, 1.253_314_137_315_500_2, 2.376_167_001_568_399_2e-17),
            (12.0, 1.253_314_137_315_500_3, 4.452_980_291_510_108e-33),
            (30.0, 1.253_314_137_315_500_3, 1.229_930_786_531_536e-197),
        ];
        let (s2, sq) = (FRAC_1_SQRT_2, SQRT_FRAC_PI_2);
        let mut worst = [0.0_f64; 4];
        for (x, c, t) in table {
            let e = [
                rel(gauss_central(x), c),
                rel(gauss_tail(x), t),
                rel(sq * ref_erf(x * s2), c),
                rel(sq * ref_erfc(x * s2), t),
            ];
            // The test's erf/erfc take x/√2, whose rounding moves e^{-x²/2} by ~x² ε; the
            // module's tail below 1 is √(π/2) minus the central part (3x cancellation).
            let tol = [5e-16, 1e-15, 5e-16, 5e-16 * (1.0 + x * x)];
            for k in 0..4 {
                assert!(e[k] < tol[k], "x = {x}: {e:?}");
                worst[k] = worst[k].max(e[k]);
            }
            assert!(
                rel(gauss_central(-x), -c) < 5e-16 && rel(gauss_tail(-x), 2.0 * sq - t) < 5e-16
            );
        }
        eprintln!("gaussian integrals: worst {worst:?}");
    }

    /// `[K0, K1, K2]` with `K_k = ∫_a^b (τ - o)^k e^{-τ²/2} dτ` about `o = m - δ`, where
    /// `m = (a+b)/2`, `d = (b-a)/2` (both passed in, computed without cancellation),
    /// written independently of the module: for short intervals the double series from
    /// `e^{-(m+y)²/2} = e^{-m²/2} e^{-my} e^{-y²/2}` (both factors expanded, `y^n`
    /// integrated over `[-d, d]`), shifted from the midpoint to `o`; otherwise erf/erfc,
    /// `∫ τ e^{-τ²/2} = e^{-a²/2} - e^{-b²/2}` (via `expm1`) and integration by parts,
    /// shifted from 0 to `o`.
    fn moments_1d((a, b): (f64, f64), m: f64, d: f64, delta: f64) -> [f64; 3] {
        if d * (m.abs() + 1.0) < 0.1 {
            let inty = |p: usize| {
                if p % 2 == 1 {
                    0.0
                } else {
                    2.0 * d.powi(p as i32 + 1) / (p as f64 + 1.0)
                }
            };
            let mut c = [0.0_f64; 3];
            let mut ei = 1.0; // (-m)^i / i!
            for i in 0..40 {
                let mut ej = 1.0; // (-1/2)^j / j!
                for j in 0..20 {
                    let n = i + 2 * j;
                    let coef = ei * ej;
                    for (k, ck) in c.iter_mut().enumerate() {
                        *ck += coef * inty(n + k);
                    }
                    ej *= -0.5 / (j as f64 + 1.0);
                }
                ei *= -m / (i as f64 + 1.0);
            }
            let g = (-0.5 * m * m).exp();
            let j = [g * c[0], g * c[1], g * c[2]];
            return [
                j[0],
                j[1] + delta * j[0],
                j[2] + 2.0 * delta * j[1] + delta * delta * j[0],
            ];
        }
        let s2 = core::f64::consts::FRAC_1_SQRT_2;
        let sq = (PI / 2.0).sqrt();
        let i0 = if a >= 0.0 {
            sq * (ref_erfc(a * s2) - ref_erfc(b * s2))
        } else if b <= 0.0 {
            sq * (ref_erfc(-b * s2) - ref_erfc(-a * s2))
        } else {
            sq * (ref_erf(b * s2) + ref_erf(-a * s2))
        };
        let ea = (-0.5 * a * a).exp();
        let eb = (-0.5 * b * b).exp();
        let i1 = if a >= 0.0 {
            -ea * (-(b - a) * (b + a) * 0.5).exp_m1()
        } else if b <= 0.0 {
            eb * (-(b - a) * (-a - b) * 0.5).exp_m1()
        } else {
            ea - eb
        };
        let i2 = i0 + a * ea - b * eb;
        let o = m - delta;
        [i0, i1 - o * i0, i2 - 2.0 * o * i1 + o * o * i0]
    }

    /// Mass, first moment and second moment about `p` of a rectangle by factorisation
    /// into 1-D integrals.
    fn rect_exact(
        x0: f64,
        x1: f64,
        y0: f64,
        y1: f64,
        mu: Point,
        s: f64,
        p: Point,
    ) -> (f64, Vector, f64) {
        let centre = Vector::new(0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (mx, dx) = ((centre.x - mu.x) / s, 0.5 * (x1 - x0) / s);
        let (my, dy) = ((centre.y - mu.y) / s, 0.5 * (y1 - y0) / s);
        let ix = ((x0 - mu.x) / s, (x1 - mu.x) / s);
        let iy = ((y0 - mu.y) / s, (y1 - mu.y) / s);
        // About the centre (for the first moment) and about p (for the second).
        let (jx, jy) = (moments_1d(ix, mx, dx, 0.0), moments_1d(iy, my, dy, 0.0));
        let kx = moments_1d(ix, mx, dx, (centre.x - p.x) / s);
        let ky = moments_1d(iy, my, dy, (centre.y - p.y) / s);
        let mass = s * s * jx[0] * jy[0];
        let first = centre * mass + Vector::new(jx[1] * jy[0], jx[0] * jy[1]) * s.powi(3);
        (mass, first, s.powi(4) * (kx[2] * jy[0] + jx[0] * ky[2]))
    }

    #[test]
    fn rectangles_match_factorised_closed_form() {
        let s = 0.7;
        // (x0, x1, y0, y1, mu) with mu inside, on an edge, at a vertex, outside, far
        // outside (diagonal and straight), tiny (inside/outside) and huge.
        let cases: Vec<(f64, f64, f64, f64, Point)> = vec![
            (0.0, 1.0, 0.0, 1.0, pt(0.3, 0.6)),
            (0.0, 1.0, 0.0, 1.0, pt(0.5, 0.5)),
            (-0.2, 0.9, 0.1, 0.5, pt(0.4, 0.1)),
            (-0.2, 0.9, 0.1, 0.5, pt(0.9, 0.5)),
            (0.0, 2.0, 0.0, 1.0, pt(-0.6, 0.4)),
            (0.0, 1.0, 0.0, 1.0, pt(2.5, -1.0)),
            (0.0, 0.5, 0.0, 0.4, pt(5.0, 0.2)),
            (1.0, 1.7, 2.0, 2.2, pt(-3.0, -2.0)),
            (0.0, 1.0, -0.2, 0.3, pt(-12.0, 0.0)),
            (3.0, 3.0 + 1e-6, 1.0, 1.0 + 2e-6, pt(3.0 + 4e-7, 1.0 + 1e-6)),
            (3.0, 3.0 + 1e-6, 1.0, 1.0 + 2e-6, pt(3.5, 1.4)),
            (0.0, 1e-6, 0.0, 1e-6, pt(-2.0, 1.0)),
            (-1e6, 2e6, -3e6, 1e6, pt(0.5, 0.5)),
            (-1e6, 2e6, 0.0, 1e6, pt(0.5, -0.3)),
            (0.0, 1e6, 2.0, 1e6, pt(0.0, 0.0)),
            (-3.0, 4.0, -2.0, 5.0, pt(0.0, 0.0)),
            // Larger than s (fan method): mu at a vertex, on an edge, a hair inside and
            // outside an edge, beside a corner, and far out.
            (0.0, 5.0, 0.0, 3.0, pt(5.0, 3.0)),
            (0.0, 5.0, 0.0, 3.0, pt(2.0, 0.0)),
            (0.0, 5.0, 0.0, 3.0, pt(2.0, 1e-12)),
            (0.0, 5.0, 0.0, 3.0, pt(2.0, -1e-12)),
            (0.0, 5.0, 0.0, 3.0, pt(-0.5, -0.4)),
            (0.0, 4.0, 0.0, 3.0, pt(-9.0, 1.5)),
            (0.0, 4.0, 0.0, 3.0, pt(9.0, 7.0)),
        ];
        // Tolerance 1e-13: the oracle and the reference round the inputs differently, which
        // alone moves results by ~(D/s)² ε (D up to 13 s here, so up to ~2e-14); the
        // reference's first moment of a long interval far from mu is `I1 - m I0`, which
        // cancels by a factor up to ~25 (mpmath spot checks put the oracle at ≤ 3e-15 on
        // the far cases).
        let mut worst = [0.0_f64; 3];
        for &(x0, x1, y0, y1, mu) in &cases {
            let poly = rect(x0, x1, y0, y1);
            let (m, f, q) = rect_exact(x0, x1, y0, y1, mu, s, mu);
            let g = moments(&poly, mu, s, mu);
            let e_m = rel(g.mass, m);
            // The first moment's natural scale: mass times the largest |q| on the polygon.
            let scale = m * poly.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
            let e_f = (g.first - f).norm() / scale;
            let e_q = rel(g.second_about_p, q);
            assert!(
                e_m < 1e-13,
                "mass {e_m:e} for {x0},{x1},{y0},{y1} mu {mu}: {} vs {m}",
                g.mass
            );
            assert!(e_f < 1e-13, "first {e_f:e} for {x0},{x1},{y0},{y1} mu {mu}");
            assert!(
                e_q < 1e-13,
                "second {e_q:e} for {x0},{x1},{y0},{y1} mu {mu}"
            );
            worst = [worst[0].max(e_m), worst[1].max(e_f), worst[2].max(e_q)];
        }
        eprintln!(
            "rectangles: worst relative error mass {:e}, first {:e}, second {:e}",
            worst[0], worst[1], worst[2]
        );
    }

    /// The second moment about a point inside the rectangle (for `mu` near the rectangle;
    /// far from `mu` the oracle forms it about `mu` and loses up to ~`D/L`, see the module
    /// docs).
    #[test]
    fn rectangles_second_moment_about_interior_point() {
        let s = 1.3;
        let cases = [
            (0.0, 1.0, 0.0, 1.0, pt(0.3, 0.6), pt(0.5, 0.5)),
            (-2.0, 3.0, -1.0, 1.5, pt(0.4, 0.1), pt(1.0, -0.5)),
            (0.0, 2.0, 0.0, 1.0, pt(2.6, 0.4), pt(1.8, 0.2)),
            (0.0, 1e-3, 0.0, 2e-3, pt(0.5, 0.5), pt(5e-4, 1e-3)),
        ];
        let mut worst = 0.0_f64;
        for &(x0, x1, y0, y1, mu, p) in &cases {
            let (_, _, want) = rect_exact(x0, x1, y0, y1, mu, s, p);
            let got = second_moment_about(&rect(x0, x1, y0, y1), mu, s, p);
            let e = rel(got, want);
            assert!(e < 1e-13, "{e:e}: {got} vs {want}");
            worst = worst.max(e);
        }
        eprintln!("second moment about interior p: worst {worst:e}");
    }

    // ----- invariances --------------------------------------------------------------------

    fn hexagon() -> Vec<Point> {
        vec![
            pt(0.0, 0.0),
            pt(1.1, -0.2),
            pt(1.9, 0.5),
            pt(1.7, 1.4),
            pt(0.6, 1.8),
            pt(-0.3, 0.9),
        ]
    }

    fn pentagon() -> Vec<Point> {
        vec![
            pt(2.0, 1.0),
            pt(3.2, 1.3),
            pt(3.5, 2.4),
            pt(2.6, 3.1),
            pt(1.8, 2.2),
        ]
    }

    /// A thin triangle (area 0.01, aspect ~ 1:40).
    fn sliver() -> Vec<Point> {
        vec![pt(0.0, 0.0), pt(2.0, 0.3), pt(1.0, 0.16)]
    }

    fn rotate(q: Point, o: Point, th: f64) -> Point {
        let (sn, cs) = th.sin_cos();
        let d = q - o;
        o + Vector::new(cs * d.x - sn * d.y, sn * d.x + cs * d.y)
    }

    #[test]
    fn rotation_invariance() {
        let o = pt(0.4, -0.7);
        let configs: Vec<(Vec<Point>, Point, f64, Point)> = vec![
            (hexagon(), pt(0.8, 0.7), 0.6, pt(0.5, 0.5)),
            (hexagon(), pt(0.8, 0.7), 0.05, pt(0.5, 0.5)),
            (hexagon(), pt(-1.5, 2.0), 0.4, pt(0.9, 1.1)),
            (pentagon(), pt(0.0, 0.0), 0.5, pt(2.5, 2.0)),
            (pentagon(), pt(2.6, 1.15), 1.0, pt(2.5, 2.0)),
            (rect(0.0, 1.0, 0.0, 1.0), pt(0.0, 0.0), 0.3, pt(0.0, 0.0)),
        ];
        let mut worst = 0.0_f64;
        for (poly, mu, s, p) in &configs {
            let base = moments(poly, *mu, *s, *p);
            for &th in &[0.3, 1.0, 2.0, -2.5, 3.0] {
                let rp: Vec<Point> = poly.iter().map(|&q| rotate(q, o, th)).collect();
                let g = moments(&rp, rotate(*mu, o, th), *s, rotate(*p, o, th));
                let want_first = rotate(
                    Point::from(base.first - o.coords * base.mass),
                    Point::origin(),
                    th,
                )
                .coords
                    + o.coords * base.mass;
                let scale = base.mass * rp.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
                let e = [
                    rel(g.mass, base.mass),
                    (g.first - want_first).norm() / scale,
                    rel(g.second_about_p, base.second_about_p),
                ];
                for x in e {
                    assert!(x < 1e-13, "rotation {th}: {e:?}");
                    worst = worst.max(x);
                }
            }
        }
        eprintln!("rotation: worst {worst:e}");
    }

    /// Keeps the part of a convex polygon with `n·q ≤ c` (Sutherland–Hodgman, one plane).
    fn clip(poly: &[Point], n: Vector, c: f64) -> Vec<Point> {
        let mut out = Vec::new();
        for k in 0..poly.len() {
            let a = poly[k];
            let b = poly[(k + 1) % poly.len()];
            let (fa, fb) = (n.dot(&a.coords) - c, n.dot(&b.coords) - c);
            if fa <= 0.0 {
                out.push(a);
            }
            if (fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0) {
                out.push(a + (b - a) * (fa / (fa - fb)));
            }
        }
        out
    }

    #[test]
    fn additivity_under_splitting() {
        let cases: Vec<(Vec<Point>, Vector, f64, Point, f64)> = vec![
            (hexagon(), Vector::new(1.0, 0.3), 1.0, pt(0.8, 0.7), 0.6),
            (hexagon(), Vector::new(-0.2, 1.0), 0.4, pt(3.0, -1.0), 0.5),
            (hexagon(), Vector::new(1.0, 1.0), 1.7, pt(0.8, 0.7), 0.08),
            (pentagon(), Vector::new(0.0, 1.0), 2.0, pt(0.0, 0.0), 0.5),
            (pentagon(), Vector::new(1.0, -0.4), 2.0, pt(2.6, 2.0), 2.0),
            (
                rect(0.0, 1.0, 0.0, 1.0),
                Vector::new(1.0, 0.0),
                0.5,
                pt(0.5, 0.5),
                0.2,
            ),
        ];
        let mut worst = 0.0_f64;
        for (poly, n, c, mu, s) in &cases {
            let p = pt(0.9, 0.8);
            let a = clip(poly, *n, *c);
            let b = clip(poly, -n, -c);
            assert!(a.len() >= 3 && b.len() >= 3);
            let (ga, gb, g) = (
                moments(&a, *mu, *s, p),
                moments(&b, *mu, *s, p),
                moments(poly, *mu, *s, p),
            );
            let scale = g.mass * poly.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
            let e = [
                rel(ga.mass + gb.mass, g.mass),
                (ga.first + gb.first - g.first).norm() / scale,
                rel(ga.second_about_p + gb.second_about_p, g.second_about_p),
            ];
            for x in e {
                assert!(x < 1e-13, "split {n} {c}: {e:?}");
                worst = worst.max(x);
            }
        }
        eprintln!("additivity: worst {worst:e}");
    }

    #[test]
    fn whole_plane_limit() {
        let mut worst = 0.0_f64;
        for &(mu, s) in &[
            (pt(0.3, -0.2), 1.0),
            (pt(5.0, 7.0), 0.01),
            (pt(-1e3, 2e3), 50.0),
        ] {
            let w = 40.0 * s;
            let poly = rect(mu.x - w, mu.x + w, mu.y - w, mu.y + w);
            let g = moments(&poly, mu, s, mu);
            let m = 2.0 * PI * s * s;
            let e = [
                rel(g.mass, m),
                (g.first - mu.coords * m).norm() / (mu.coords.norm() * m),
                rel(g.second_about_p, 4.0 * PI * s.powi(4)),
            ];
            for x in e {
                assert!(x < 1e-13, "whole plane {mu} {s}: {e:?}");
                worst = worst.max(x);
            }
        }
        eprintln!("whole plane: worst {worst:e}");
    }

    // ----- brute force --------------------------------------------------------------------

    /// Gauss–Legendre nodes and weights on [-1, 1] by Newton iteration on P_n.
    fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
        }
        out
    }

    /// Fan from the vertex average, each triangle by a tensor rule on the collapsed square.
    fn brute_force(poly: &[Point], mu: Point, s: f64, p: Point) -> (f64, Vector, f64) {
        let gl: Vec<(f64, f64)> = gauss_legendre(60)
            .into_iter()
            .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
            .collect();
        let c = Point::from(poly.iter().map(|v| v.coords).sum::<Vector>() / poly.len() as f64);
        let (mut m, mut f, mut q) = (0.0, Vector::zeros(), 0.0);
        for k in 0..poly.len() {
            let a = poly[k] - c;
            let b = poly[(k + 1) % poly.len()] - c;
            let jac = a.x * b.y - a.y * b.x;
            for &(xi, wx) in &gl {
                for &(eta, wy) in &gl {
                    let (u, v) = (xi, eta * (1.0 - xi));
                    let x = c + a * u + b * v;
                    let wgt = wx
                        * wy
                        * (1.0 - xi)
                        * jac
                        * (-(x - mu).norm_squared() / (2.0 * s * s)).exp();
                    m += wgt;
                    f += x.coords * wgt;
                    q += (x - p).norm_squared() * wgt;
                }
            }
        }
        (m, f, q)
    }

    #[test]
    fn brute_force_agreement() {
        // Tolerance: the integrand is entire and each fan triangle spans at most a few s, so
        // the 60-point Gauss–Legendre rule (exact to degree 119 per direction) is converged
        // to ~1e-16; the 3600-term sums per triangle add rounding of a few 1e-16. 1e-12 is
        // a margin of >1e3 over both, yet far below any real formula error.
        let cases: Vec<(Vec<Point>, Point, f64, Point)> = vec![
            (hexagon(), pt(0.8, 0.7), 0.6, pt(0.5, 0.5)),
            (hexagon(), pt(0.8, 0.7), 3.0, pt(0.5, 0.5)),
            (hexagon(), pt(2.5, -0.5), 0.45, pt(1.0, 1.0)),
            (sliver(), pt(1.0, 0.1), 0.5, pt(1.0, 0.15)),
            (sliver(), pt(0.5, 1.0), 0.4, pt(0.0, 0.0)),
            (pentagon(), pt(0.5, 0.5), 0.8, pt(2.6, 2.0)),
            (pentagon(), pt(1.0, 4.0), 0.5, pt(2.6, 2.0)),
        ];
        let mut worst = 0.0_f64;
        for (poly, mu, s, p) in &cases {
            let (m, f, q) = brute_force(poly, *mu, *s, *p);
            let g = moments(poly, *mu, *s, *p);
            let e = [
                rel(g.mass, m),
                (g.first - f).norm() / f.norm(),
                rel(g.second_about_p, q),
            ];
            for x in e {
                assert!(x < 1e-12, "brute force {mu} {s}: {e:?}");
                worst = worst.max(x);
            }
        }
        eprintln!("brute force: worst {worst:e}");
    }

    /// A convex polygon inscribed in a rotated ellipse of diameter 1 around the origin.
    fn inscribed(k: usize, gaps: &[f64], rotation: f64, aspect: f64) -> Vec<Point> {
        let total: f64 = gaps[..k].iter().sum();
        let (sn, cs) = rotation.sin_cos();
        let mut theta = 0.0_f64;
        gaps[..k]
            .iter()
            .map(|g| {
                let (y, x) = theta.sin_cos();
                theta += g / total * core::f64::consts::TAU;
                let (ex, ey) = (0.5 * x, 0.5 * aspect * y);
                pt(cs * ex - sn * ey, sn * ex + cs * ey)
            })
            .collect()
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 40,
            failure_persistence: None,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a55_0e7a),
            ..proptest::test_runner::Config::default()
        })]

        /// Random convex polygons (3..8 vertices, unit size) against the brute-force rule,
        /// with `s` from 0.3 to 2 and `mu` anywhere within 3 s of the polygon's centre
        /// (tolerance as in `brute_force_agreement`).
        #[test]
        fn random_polygons_against_brute_force(
            k in 3usize..=8,
            gaps in proptest::collection::vec(0.2f64..1.0, 8),
            rotation in 0.0f64..6.3,
            aspect in 0.3f64..=1.0,
            s in 0.3f64..2.0,
            (mx, my) in (-3.0f64..3.0, -3.0f64..3.0),
            (px, py) in (-1.0f64..1.0, -1.0f64..1.0),
        ) {
            let poly = inscribed(k, &gaps, rotation, aspect);
            let (mu, p) = (pt(mx * s, my * s), pt(px, py));
            let (m, f, q) = brute_force(&poly, mu, s, p);
            let g = moments(&poly, mu, s, p);
            let scale = m * poly.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
            let e = [rel(g.mass, m), (g.first - f).norm() / scale, rel(g.second_about_p, q)];
            proptest::prop_assert!(e.iter().all(|&x| x < 1e-12), "{e:?}");
        }
    }

    // ----- internal cross-checks ----------------------------------------------------------

    /// Both exact methods agree where both are well conditioned.
    #[test]
    fn series_and_fan_agree() {
        let mut worst = 0.0_f64;
        for &(mu, s) in &[
            (pt(0.8, 0.7), 1.5),
            (pt(0.8, 0.7), 2.5),
            (pt(3.0, 1.0), 3.0),
            (pt(0.0, -0.5), 2.0),
        ] {
            let poly = hexagon();
            let p = pt(0.2, 0.3);
            let a = moments_with(&poly, mu, s, p, Method::Series);
            let b = moments_with(&poly, mu, s, p, Method::Fan);
            let scale = a.mass * 2.0;
            let e = [
                rel(b.mass, a.mass),
                (a.first - b.first).norm() / scale,
                rel(b.second_about_p, a.second_about_p),
            ];
            for x in e {
                assert!(x < 1e-13, "methods {mu} {s}: {e:?}");
                worst = worst.max(x);
            }
        }
        eprintln!("series vs fan: worst {worst:e}");
    }

    /// The tail of Owen's T against 40-digit values (mpmath quadrature of
    /// `h e^{-h²/2} ∫_t^∞ e^{-τ²/2} / (h² + τ²) dτ`), over both branches (direct series for
    /// `h² ≤ 2t²`, quadrant identity otherwise), small and large `z = r²/2`.
    #[test]
    fn owen_tail_matches_reference_values() {
        let table = [
            (0.01, 0.0001, 1.548_264_227_605_132_5),
            (1.0, 1.0, 0.079_078_566_807_445_04),
            (2.0, 1.0, 0.017_278_684_124_691_41),
            (0.5, 3.0, 0.000_137_586_172_268_446_2),
            (12.0, 1.0, 1.752_526_389_331_651_8e-33),
            (12.0, 3.0, 1.410_983_192_964_404e-35),
            (30.0, 1.0, 4.883_047_304_953_549_4e-198),
            (0.5, 8.0, 1.039_919_732_597_598e-17),
            (3.0, 9.0, 1.025_502_019_051_478e-22),
            (0.001, 2.0, 1.064_151_021_286_069_6e-5),
            (7.0, 0.01, 3.987_939_755_466_998e-12),
            (0.3, 0.2, 0.641_602_412_978_472),
        ];
        let mut worst = 0.0_f64;
        for (h, t, u) in table {
            let e = rel(tail(h, t), u);
            assert!(
                e < 2e-15,
                "U({h}, {t}) = {:e}, want {u:e}: {e:e}",
                tail(h, t)
            );
            worst = worst.max(e);
        }
        eprintln!("owen tail: worst {worst:e}");
    }

    /// The tail series, the quadrant identity and Owen's T are mutually consistent:
    /// `T(h, t/h)·2π + U(h, t) = π erfc(h/√2) / 2`.
    #[test]
    fn owen_head_plus_tail_is_half_plane() {
        let mut worst = 0.0_f64;
        for &h in &[0.01, 0.3, 1.0, 2.0, 5.0, 12.0, 30.0] {
            for &t in &[1e-4, 0.05, 0.5, 1.0, 3.0, 7.0, 20.0] {
                let total = SQRT_FRAC_PI_2 * gauss_tail(h);
                let sum = 2.0 * PI * owens_t::owens_t(h, t / h) + tail(h, t);
                // owens-t evaluates exp(-h²/2 ...) directly, which is only good to ~h² ε/2.
                let e = rel(sum, total) / (1.0 + 0.5 * h * h);
                assert!(e < 4e-16, "h {h} t {t}: {e:e}");
                worst = worst.max(e);
            }
        }
        eprintln!("head + tail: worst {worst:e} (relative / (1 + h²/2))");
    }

    #[test]
    fn degenerate_inputs() {
        let mu = pt(0.0, 0.0);
        assert!(mass(&[pt(0.0, 0.0), pt(1.0, 0.0)], mu, 1.0).abs() <= 0.0);
        assert!(mass(&[pt(0.0, 0.0), pt(1.0, 0.0), pt(2.0, 0.0)], mu, 1.0).abs() <= 0.0);
        // Clockwise input is accepted.
        let mut cw = rect(0.0, 1.0, 0.0, 1.0);
        let ccw = mass(&cw, mu, 1.0);
        cw.reverse();
        assert!(rel(mass(&cw, mu, 1.0), ccw) < 1e-15);
        // Far away: zero, not NaN.
        let g = moments(&rect(1e3, 1e3 + 1.0, 0.0, 1.0), mu, 1.0, mu);
        assert!(g.mass.abs() <= 0.0 && g.first.norm() <= 0.0 && g.second_about_p.abs() <= 0.0);
        let g = moments(&rect(1e100, 2e100, 0.0, 1e100), mu, 1.0, mu);
        assert!(g.mass.is_finite() && g.first.x.is_finite() && g.second_about_p.is_finite());
    }

    #[test]
    #[ignore = "timing only: cargo test --release -- --ignored timing --nocapture"]
    fn timing() {
        let cases = [
            (hexagon(), pt(0.8, 0.7), 2.0),
            (hexagon(), pt(0.8, 0.7), 0.9),
            (hexagon(), pt(2.5, -0.5), 1.2),
            (hexagon(), pt(2.2, -0.3), 1.3),
            (hexagon(), pt(2.5, -0.5), 0.9),
            (hexagon(), pt(0.8, 0.7), 0.3),
            (pentagon(), pt(0.0, 0.0), 0.5),
        ];
        for (poly, mu, s) in &cases {
            let n = 2000;
            let t = std::time::Instant::now();
            let mut acc = 0.0;
            for k in 0..n {
                acc += moments(poly, *mu, *s, pt(f64::from(k) * 1e-4, 0.0)).mass;
            }
            let dt = t.elapsed().as_secs_f64() / f64::from(n);
            let c = Point::from(poly.iter().map(|v| v.coords).sum::<Vector>() / poly.len() as f64);
            let shape: Vec<Vector> = poly.iter().map(|v| (v - c) / *s).collect();
            let eps = series_parameter(&shape, (c - mu) / *s);
            let method = if eps <= SERIES_EPS { "series" } else { "fan" };
            eprintln!(
                "{} vertices, eps {eps:.2} ({method}): {:.1} us per call ({acc:.3e})",
                poly.len(),
                dt * 1e6
            );
        }
    }
}
