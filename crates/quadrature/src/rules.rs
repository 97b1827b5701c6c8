//! The integration rules and the one-pass integrator.

use crate::QuadratureError;
use crate::auto::{ADAPTIVE_BUDGET, CellRule};
use crate::evaluator::{Integrand, TriangleEvaluator};
use crate::report::Report;
use crate::scale::DensityScale;
use crate::triangle_tables::{TriangleRule, XIAO_GIMBUTAS, xiao_gimbutas};
use ladybug_geometry::{Point, PolygonView, Vector};

/// Highest tabulated triangle degree.
pub const MAX_DEGREE: u32 = 30;

/// How to integrate over a convex cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Fan triangulation from the first vertex; each triangle by the Xiao–Gimbutas
    /// symmetric rule of this degree (1 to 30; exact for polynomials of that degree,
    /// positive weights, interior points).
    Triangle {
        /// Polynomial degree integrated exactly.
        degree: u32,
    },
    /// Adaptive subdivision to a relative tolerance: every triangle of the fan is
    /// integrated with the degree-10 and degree-15 rules; the triangle with the largest
    /// estimated error is split into four at its edge midpoints, until for every
    /// integrand component c the summed estimate `Σ_t |I15_t[c] − I10_t[c]|` is at most
    /// `tolerance × ∫ |f_c|`. Returns the degree-15 sums.
    Adaptive {
        /// Relative tolerance (per component, relative to `∫ |f_c|`).
        tolerance: f64,
        /// Evaluation budget; exceeding it is [`QuadratureError::ToleranceNotMet`].
        max_evaluations: usize,
    },
    /// The paper's rule (sec. III-B: "discretizing each Voronoi region V_i into a 7×7
    /// grid and summing contributions of the integrand over the grid"), read as: the
    /// cell's bounding box is split into 7 × 7 equal rectangles, the integrand is sampled
    /// at each rectangle's centre that lies in the cell, with the rectangle's area as
    /// weight (a masked midpoint rule, first order at the cell boundary). If no centre
    /// lies in the cell (a sliver), the cell's centroid is used with the cell's area as
    /// weight, so that the mass stays positive. Kept to reproduce the paper, not as a
    /// default.
    PaperGrid,
    /// The accuracy-driven rule: for each cell, the cheapest triangle rule (degree, and
    /// where degree 30 would not do a fixed subdivision of the fan) whose a-priori bound
    /// keeps the centroid within `tolerance` of the cell's size and the mass within
    /// `tolerance` relative, chosen from the density's Gaussian terms by
    /// [`Rule::for_cell`] (`spec/quadrature.md`). Where the tolerance is below the cell's
    /// round-off floor it aims at the floor and says so ([`Report::at_floor`]).
    ///
    /// It needs the density's terms: integrated without [`Rule::for_cell`] (or for a
    /// density with no known scale) it is the adaptive rule at `tolerance / 2` (whose
    /// per-component relative tolerance implies the same centroid and mass bounds).
    Auto {
        /// Centroid error relative to the cell's size, and mass error relative.
        tolerance: f64,
    },
    /// A rule resolved for one cell by [`Rule::for_cell`] (what [`Rule::Auto`] chose, or
    /// the adaptive rule told the density's round-off floor).
    Cell(CellRule),
}

impl Default for Rule {
    /// The default: the degree-8 triangle rule (16 points per fan triangle), chosen from
    /// the accuracy table in `docs/quadrature.md`. On a real 1000-robot partition under
    /// the paper's density (σ = 0.18) it needs 62 evaluations per cell (the 7×7 grid:
    /// 36) for a worst centroid error of 1.3e-11 of the cell size (grid: 3e-2).
    ///
    /// Cells comparable to σ need more: on a 10-robot partition degree 8 leaves 1.5e-5,
    /// degree 15 1.1e-9, degree 20 4e-13. [`Rule::Auto`] gives each cell the degree its
    /// size needs (the built-in scenarios use it), [`Rule::Adaptive`] guarantees a
    /// tolerance by measurement.
    fn default() -> Self {
        Rule::Triangle { degree: 8 }
    }
}

impl Rule {
    /// The triangle rule of `degree`, validated.
    ///
    /// # Errors
    /// [`QuadratureError::UnknownDegree`] outside 1..=30.
    pub fn triangle(degree: u32) -> Result<Self, QuadratureError> {
        table(degree)?;
        Ok(Rule::Triangle { degree })
    }

    /// The adaptive rule with a budget of a million evaluations, validated.
    ///
    /// # Errors
    /// [`QuadratureError::InvalidTolerance`] unless `tolerance` is positive and finite.
    pub fn adaptive(tolerance: f64) -> Result<Self, QuadratureError> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(QuadratureError::InvalidTolerance { tolerance });
        }
        Ok(Rule::Adaptive {
            tolerance,
            max_evaluations: 1_000_000,
        })
    }

    /// The accuracy-driven rule ([`Rule::Auto`]) at `tolerance`, validated
    /// ([`crate::DEFAULT_TOLERANCE`] is the default of the built-in scenarios and of
    /// `ladybug cells`).
    ///
    /// # Errors
    /// [`QuadratureError::InvalidTolerance`] unless `tolerance` is positive and finite.
    pub fn auto(tolerance: f64) -> Result<Self, QuadratureError> {
        Self::adaptive(tolerance)?;
        Ok(Rule::Auto { tolerance })
    }
}

fn table(degree: u32) -> Result<&'static TriangleRule, QuadratureError> {
    xiao_gimbutas(degree).ok_or(QuadratureError::UnknownDegree {
        degree,
        max: XIAO_GIMBUTAS.last().map_or(0, |r| r.degree),
    })
}

/// Integrate a vector-valued integrand over a convex cell in one pass.
///
/// `out` receives `∫_cell f(q) dq` component by component (it is zeroed first). The
/// integrand is called once per quadrature point as `f(q, w, out)` and must *add*
/// `w · f(q)` to `out`: one evaluation of the density serves every component (mass,
/// moments, cost, basis-function moments), and nothing is allocated per point.
/// [`crate::integrate_batched`] is the same with the points handed over 16 at a time.
///
/// # Errors
/// [`QuadratureError::UnknownDegree`], [`QuadratureError::InvalidTolerance`],
/// [`QuadratureError::ToleranceNotMet`], or [`QuadratureError::NonFinite`] when an
/// integral is NaN or infinite.
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point};
/// use ladybug_quadrature::{Rule, integrate};
/// let q = ConvexPolygon::unit_square();
/// // Area and ∫ x² over the unit square in one pass.
/// let mut out = [0.0; 2];
/// integrate(q.view(), &Rule::triangle(2).unwrap(), &mut out, |p: Point, w, acc: &mut [f64]| {
///     acc[0] += w;
///     acc[1] += w * p.x * p.x;
/// }).unwrap();
/// assert!((out[0] - 1.0).abs() < 1e-15 && (out[1] - 1.0 / 3.0).abs() < 1e-15);
/// ```
pub fn integrate<F>(
    cell: PolygonView<'_>,
    rule: &Rule,
    out: &mut [f64],
    f: F,
) -> Result<Report, QuadratureError>
where
    F: FnMut(Point, f64, &mut [f64]),
{
    let mut eval = PerPoint { f, scratch: None };
    run(cell, rule, out, &mut eval)
}

// Everything the batched route reaches from `run` is `#[inline(always)]`, so that
// `integrate_batched_at` compiles the whole integration at the caller's SIMD level (a
// function left out of line would run at the baseline: the same bits, slower).
#[inline(always)]
pub(crate) fn run<I: Integrand>(
    cell: PolygonView<'_>,
    rule: &Rule,
    out: &mut [f64],
    f: &mut I,
) -> Result<Report, QuadratureError> {
    out.fill(0.0);
    let v = cell.vertices();
    let bounds = bounding_box(v);
    let report = match *rule {
        Rule::Triangle { degree } => {
            let t = table(degree)?;
            f.fan(t, v, bounds, out);
            Report {
                evaluations: t.points.len() * (v.len() - 2),
                error_estimate: None,
                at_floor: false,
            }
        }
        Rule::Adaptive {
            tolerance,
            max_evaluations,
        } => {
            f.set_bounds(bounds);
            crate::adaptive::integrate(cell, tolerance, max_evaluations, 0.0, out, f)?
        }
        Rule::PaperGrid => paper_grid(cell, bounds, out, f),
        Rule::Auto { tolerance } => {
            f.set_bounds(bounds);
            crate::adaptive::integrate(cell, 0.5 * tolerance, 1_000_000, 0.0, out, f)?
        }
        Rule::Cell(c) => crate::auto::integrate(c, cell, bounds, out, f)?,
    };
    f.finish(out);
    if let Some((component, &value)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(QuadratureError::NonFinite { component, value });
    }
    Ok(report)
}

#[inline(always)]
fn bounding_box(v: &[Point]) -> (Point, Point) {
    let (mut lo, mut hi) = (v[0], v[0]);
    for p in v {
        lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    (lo, hi)
}

/// Point k of rule `t` on triangle `(a, b, c)`: `q = a + ξ (b − a) + η (c − a)`, weight
/// `area × w_k` (zero for a degenerate triangle).
#[inline(always)]
pub(crate) fn mapped(a: Point, e1: Vector, e2: Vector, xi: f64, eta: f64) -> Point {
    a + e1 * xi + e2 * eta
}

/// A per-point integrand.
struct PerPoint<F> {
    f: F,
    scratch: Option<Vec<f64>>,
}

impl<F: FnMut(Point, f64, &mut [f64])> TriangleEvaluator for PerPoint<F> {
    fn with_abs(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64], abs: &mut [f64]) {
        let scratch = self.scratch.get_or_insert_with(Vec::new);
        scratch.resize(acc.len(), 0.0);
        let (a, e1, e2) = (tri[0], tri[1] - tri[0], tri[2] - tri[0]);
        let area = 0.5 * (e1.x * e2.y - e1.y * e2.x);
        for (&[xi, eta], &w) in t.points.iter().zip(t.weights) {
            scratch.fill(0.0);
            (self.f)(mapped(a, e1, e2, xi, eta), area * w, scratch);
            for ((s, a), m) in scratch.iter().zip(acc.iter_mut()).zip(abs.iter_mut()) {
                *a += s;
                *m += s.abs();
            }
        }
    }

    fn plain(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64]) {
        let (a, e1, e2) = (tri[0], tri[1] - tri[0], tri[2] - tri[0]);
        let area = 0.5 * (e1.x * e2.y - e1.y * e2.x);
        for (&[xi, eta], &w) in t.points.iter().zip(t.weights) {
            (self.f)(mapped(a, e1, e2, xi, eta), area * w, acc);
        }
    }
}

impl<F: FnMut(Point, f64, &mut [f64])> Integrand for PerPoint<F> {
    #[inline]
    fn triangle(&mut self, t: &TriangleRule, tri: [Point; 3], _: (Point, Point), out: &mut [f64]) {
        self.plain(t, tri, out);
    }

    fn points(
        &mut self,
        pts: &mut dyn Iterator<Item = (Point, f64)>,
        _: (Point, Point),
        out: &mut [f64],
    ) {
        for (q, w) in pts {
            (self.f)(q, w, out);
        }
    }

    fn set_bounds(&mut self, _: (Point, Point)) {}
}

#[inline(always)]
fn paper_grid<I: Integrand>(
    cell: PolygonView<'_>,
    (lo, hi): (Point, Point),
    out: &mut [f64],
    f: &mut I,
) -> Report {
    const N: usize = 7;
    let v = cell.vertices();
    let (dx, dy) = ((hi.x - lo.x) / N as f64, (hi.y - lo.y) / N as f64);
    let inside = |q: Point| {
        (0..v.len()).all(|k| {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            let (e, d) = (b - a, q - a);
            e.x * d.y - e.y * d.x >= 0.0
        })
    };
    let mut evaluations = 0;
    let mut pts = (0..N)
        .flat_map(|i| (0..N).map(move |j| (i, j)))
        .map(|(i, j)| lo + Vector::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dy))
        .filter(|&q| inside(q))
        .map(|q| {
            evaluations += 1;
            (q, dx * dy)
        });
    f.points(&mut pts, (lo, hi), out);
    drop(pts);
    if evaluations == 0 {
        f.points(
            &mut std::iter::once((cell.centroid(), cell.area())),
            (lo, hi),
            out,
        );
        evaluations = 1;
    }
    Report {
        evaluations,
        error_estimate: None,
        at_floor: false,
    }
}

impl Rule {
    /// This rule as it applies to `cell` for a density with `scale` (`None`: the density
    /// has no known length scale).
    ///
    /// - [`Rule::Auto`] with a scale: the cheapest fixed rule meeting the a-priori bound
    ///   ([`Choice`](crate::Choice)), or, where no degree up to 30 with up to
    ///   [`MAX_LEVELS`](crate::MAX_LEVELS) subdivisions
    ///   does, the adaptive rule at `tolerance / 2`; without a scale, that adaptive rule.
    /// - [`Rule::Adaptive`] with a scale: the same rule, told the density's part of the
    ///   round-off floor (so that it stops there).
    /// - Any other rule: itself.
    ///
    /// An invalid tolerance stays invalid (integrating reports it).
    ///
    /// # Example
    /// ```
    /// use ladybug_geometry::ConvexPolygon;
    /// use ladybug_quadrature::{DensityScale, GaussianTerm, Rule};
    /// use ladybug_geometry::Point;
    /// let terms = [GaussianTerm { mean: Point::new(0.5, 0.5), sigma: 0.18, peak: 100.0 }];
    /// let scale = DensityScale { offset: 0.0, terms: &terms };
    /// let chosen = |c: &ConvexPolygon| match Rule::auto(1e-10).unwrap().for_cell(c.view(), Some(&scale)) {
    ///     Rule::Cell(r) => r.choice().map(|c| (c.degree(), c.levels())),
    ///     _ => None,
    /// };
    /// // A cell small against σ gets a low degree, the whole square a high one.
    /// let (small, _) = chosen(&ConvexPolygon::rectangle(0.5, 0.5, 0.51, 0.51).unwrap()).unwrap();
    /// let (large, levels) = chosen(&ConvexPolygon::unit_square()).unwrap();
    /// assert!(small <= 6 && (levels > 0 || large >= 20));
    /// ```
    pub fn for_cell(&self, cell: PolygonView<'_>, scale: Option<&DensityScale<'_>>) -> Rule {
        let valid = |t: f64| t.is_finite() && t > 0.0;
        match (*self, scale) {
            (Rule::Auto { tolerance }, Some(scale)) if valid(tolerance) => {
                match CellRule::auto(cell.vertices(), scale, tolerance) {
                    Some(c) => Rule::Cell(c),
                    None => Rule::Adaptive {
                        tolerance: 0.5 * tolerance,
                        max_evaluations: ADAPTIVE_BUDGET,
                    }
                    .for_cell(cell, Some(scale)),
                }
            }
            (
                Rule::Adaptive {
                    tolerance,
                    max_evaluations,
                },
                Some(scale),
            ) if valid(tolerance) && scale.is_valid() => Rule::Cell(CellRule::adaptive(
                cell.vertices(),
                scale,
                tolerance,
                max_evaluations,
            )),
            (rule, _) => rule,
        }
    }
}
