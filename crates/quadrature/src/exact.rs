//! Exact polygon moments by Green's theorem: the oracle for polynomial densities and the
//! fast path for constant ones.
//!
//! For a polygon with vertices `(x_i, y_i)` (counter-clockwise, coordinates relative to
//! an origin `o`) the monomial moment is (Steger 1996, "On the calculation of arbitrary
//! moments of polygons", eq. from Green's theorem applied edge by edge)
//!
//! ```text
//! ∫∫_P x^p y^q dA = p! q! / (p+q+2)! · Σ_i (x_i y_{i+1} − x_{i+1} y_i)
//!                   · Σ_{k=0}^{p} Σ_{l=0}^{q} C(k+l, l) C(p+q−k−l, q−l) x_i^k x_{i+1}^{p−k} y_i^l y_{i+1}^{q−l}
//! ```
//!
//! which gives the area (p = q = 0), the first moments and the second moments as the
//! familiar shoelace-type sums. Working relative to an origin near the polygon keeps the
//! sums free of cancellation.

use ladybug_geometry::{Point, PolygonView, Vector};

/// `∫∫_P (x − o_x)^p (y − o_y)^q dA`, exactly up to rounding.
pub fn monomial_moment(cell: PolygonView<'_>, origin: Point, p: u32, q: u32) -> f64 {
    let v = cell.vertices();
    let n = v.len();
    let mut sum = 0.0;
    for i in 0..n {
        let a = v[i] - origin;
        let b = v[(i + 1) % n] - origin;
        let cross = a.x * b.y - b.x * a.y;
        let mut inner = 0.0;
        for k in 0..=p {
            for l in 0..=q {
                inner += binomial(k + l, l)
                    * binomial(p + q - k - l, q - l)
                    * a.x.powi(k as i32)
                    * b.x.powi((p - k) as i32)
                    * a.y.powi(l as i32)
                    * b.y.powi((q - l) as i32);
            }
        }
        sum += cross * inner;
    }
    sum * factorial(p) * factorial(q) / factorial(p + q + 2)
}

fn binomial(n: u32, k: u32) -> f64 {
    let mut r = 1.0;
    for i in 0..k {
        r = r * f64::from(n - i) / f64::from(i + 1);
    }
    r
}

fn factorial(n: u32) -> f64 {
    (1..=n).map(f64::from).product()
}

/// Area, first and second moments of a polygon about an origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolygonMoments {
    /// `A = ∫_P dq`.
    pub area: f64,
    /// `∫_P (q − o) dq`.
    pub first: Vector,
    /// `[∫ (x−o_x)², ∫ (x−o_x)(y−o_y), ∫ (y−o_y)²]` over P.
    pub second: [f64; 3],
}

/// Exact area, first and second moments of a polygon about `origin`.
///
/// For a constant density `c` these give the coverage quantities in closed form:
/// `M = c A`, `L = c (A o + first)`, and `½ ∫ |q − p|² c = ½ c (second_xx + second_yy)`
/// with `origin = p`.
pub fn polygon_moments(cell: PolygonView<'_>, origin: Point) -> PolygonMoments {
    PolygonMoments {
        area: monomial_moment(cell, origin, 0, 0),
        first: Vector::new(
            monomial_moment(cell, origin, 1, 0),
            monomial_moment(cell, origin, 0, 1),
        ),
        second: [
            monomial_moment(cell, origin, 2, 0),
            monomial_moment(cell, origin, 1, 1),
            monomial_moment(cell, origin, 0, 2),
        ],
    }
}
