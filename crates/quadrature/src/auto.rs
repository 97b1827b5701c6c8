//! The accuracy-driven rule ([`crate::Rule::Auto`]): for each cell, the triangle-rule
//! degree, and where even degree 30 would not do a fixed subdivision of the fan, chosen a
//! priori from the density's Gaussian terms ([`DensityScale`]) so that the centroid error
//! is within `tolerance` of the cell's size and the mass within `tolerance` relative, or
//! within the cell's round-off floor when that is larger (derived in
//! `spec/quadrature.md`, "The accuracy-driven rule" and "The floor").
//!
//! The bound, per fan triangle `T` (centroid `c`, radius `r`) and term
//! `G(q) = exp(−‖q − μ‖²/(2σ²))`: along a ray from `c`, `G(c + s v)/G(c) =
//! Σ_n (−1)ⁿ Heₙ(b) (s/σ)ⁿ / n!` with `|b| ≤ D = |c − μ|/σ`, and `|Heₙ(b)| ≤ Ĥₙ(D) =
//! E[(D + Z)ⁿ]` (Z standard normal; `Ĥₙ₊₁ = D Ĥₙ + n Ĥₙ₋₁`). A rule of degree `d` with
//! positive weights errs by at most the degree-`d` best approximation; in place of
//! Taylor's `(r/σ)ⁿ` that is about `(ρ r/σ)ⁿ`, `ρ = 0.4` (Chebyshev's factor `1/2` in one
//! dimension; the constant checked numerically). So the relative error of the term's
//! integral over `T` is `K Σ_{n≥d} Ĥₙ(D) (ρ r/σ)ⁿ / n!` (`K = 1`), the moment's integrand
//! `(q − p) G` one degree lower, and the cell's centroid error at most three times the
//! worst triangle's bound, each term weighted by its share of φ on the cell.

use crate::evaluator::Integrand;
use crate::floor::{CellShape, FanGeometry, U, density_floor};
use crate::scale::DensityScale;
use crate::triangle_tables::{TriangleRule, xiao_gimbutas};
use crate::{QuadratureError, Report};
use ladybug_geometry::{Point, PolygonView};

/// The default tolerance of [`crate::Rule::Auto`] and of `ladybug cells`: the centroid
/// within `1e-10` of the cell's size and the mass within `1e-10` relative (or the
/// cell's round-off floor, when that is larger).
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// The bound's contraction factor ρ: the rule's error against Taylor's remainder
/// (`spec/quadrature.md`; checked by `tests/quadrature.rs::the_a_priori_bound_holds`).
pub(crate) const RHO: f64 = 0.4;

/// The bound's constant K (same check).
pub(crate) const MODEL_CONSTANT: f64 = 1.0;

/// Most subdivision levels (each splits every fan triangle into 4 at its edge midpoints);
/// a cell that would need more falls back to the adaptive rule.
pub const MAX_LEVELS: u32 = 4;

/// The lowest degree chosen: 2 integrates the cost `½‖q − p‖² φ` of a constant φ exactly.
const MIN_DEGREE: u32 = 2;

/// Highest degree of the series `c_n = Ĥ_n(D) tⁿ / n!` summed term by term; the tail
/// beyond it is [`series_rest`].
const SERIES: usize = 40;

/// A rescaled width `t = ρ r/σ` above this makes the series unusable at that level
/// (degree 30 cannot resolve the term): the next level is tried.
const MAX_T: f64 = 6.0;

/// Terms wider than this (`t = ρ r/σ`) also get the closed-form [`decay_bound`].
const REFINE_T: f64 = 0.2;

/// What [`crate::Rule::Auto`] chose for one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    degree: u32,
    levels: u32,
    estimate: f64,
    at_floor: bool,
}

impl Choice {
    /// The triangle rule's degree.
    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// How often each fan triangle is split into 4 (0: the plain fan).
    pub fn levels(&self) -> u32 {
        self.levels
    }

    /// The a-priori error estimate: the bound for the chosen rule plus the round-off
    /// floor (centroid error relative to the cell's size, and mass relative).
    pub fn estimate(&self) -> f64 {
        self.estimate
    }

    /// Whether the tolerance was below the cell's round-off floor (the rule then aims at
    /// the floor, and [`Choice::estimate`] says what was attained).
    pub fn at_floor(&self) -> bool {
        self.at_floor
    }
}

/// The bound's sums over a cell's terms: `weighted[n] = Σ_j w_j c_{j,n}` for `n ≤ 30`,
/// `rest = Σ_j w_j (Σ_{n>30} c_{j,n} + tail_j)`, and the wide terms' own share of
/// `Σ_j w_j S_j(d)` (bounded lane by lane by the closed form too).
struct Sums {
    weighted: [f64; 31],
    rest: f64,
    refined: [f64; 31],
}

impl Sums {
    fn new() -> Self {
        Self {
            weighted: [0.0; 31],
            rest: 0.0,
            refined: [0.0; 31],
        }
    }

    /// `Σ_j w_j S_j(d)` for `d = 0..=30`.
    fn bound(&self) -> [f64; 31] {
        let mut out = [0.0; 31];
        let mut suffix = self.rest;
        for d in (0..=30).rev() {
            suffix += self.weighted[d];
            out[d] = suffix + self.refined[d];
        }
        out
    }

    /// Add one term: `c_n = Ĥ_n(D) tⁿ / n!` (`c_0 = 1`, `c_1 = t D`,
    /// `c_{n+1} = t (D c_n + t c_{n−1}) / (n + 1)`), weighted by `w`.
    ///
    /// The series stops at `n` once the ratio bound `t (D + t)/(n + 1)` is at most 1/2
    /// (then `max(c_{n+1}, c_{n+2}) ≤ max(c_n, c_{n−1})/2`, so the rest is at most
    /// `4 max(c_n, c_{n−1})`) and `w` times that rest is below `target/1000`, or at
    /// [`SERIES`], where the rest is [`series_rest`]. Wide terms go to
    /// [`Sums::add_refined`].
    fn add(&mut self, t: f64, dist: f64, w: f64, target: f64) {
        let (mut prev, mut cur) = (1.0f64, t * dist);
        let mut partial = 1.0;
        self.weighted[0] += w;
        for (n, &inv) in INVERSES.iter().enumerate().skip(1) {
            if n <= 30 {
                self.weighted[n] += w * cur;
            } else {
                self.rest += w * cur;
            }
            partial += cur;
            let converging = t * (dist + t) * inv <= 0.5;
            let rest = 4.0 * cur.max(prev);
            if converging && w * rest <= 1e-3 * target {
                self.rest += w * rest;
                return;
            }
            if n == SERIES {
                self.rest += w * series_rest(t, dist, partial, converging.then_some(rest));
                return;
            }
            let next = t * (dist * cur + t * prev) * inv;
            prev = cur;
            cur = next;
        }
    }

    /// One wide term (`t > REFINE_T`), kept apart: its `S(d)` is also bounded by the
    /// closed form [`decay_bound`] where that is smaller (the series as in
    /// [`Sums::add`]).
    fn add_refined(&mut self, t: f64, dist: f64, w: f64, target: f64) {
        let mut c = [0.0f64; 31];
        c[0] = 1.0;
        let (mut prev, mut cur) = (1.0f64, t * dist);
        let (mut beyond, mut partial) = (0.0, 1.0);
        for (n, &inv) in INVERSES.iter().enumerate().skip(1) {
            if n <= 30 {
                c[n] = cur;
            } else {
                beyond += cur;
            }
            partial += cur;
            let converging = t * (dist + t) * inv <= 0.5;
            let rest = 4.0 * cur.max(prev);
            if converging && w * rest <= 1e-3 * target {
                beyond += rest;
                break;
            }
            if n == SERIES {
                beyond += series_rest(t, dist, partial, converging.then_some(rest));
                break;
            }
            let next = t * (dist * cur + t * prev) * inv;
            prev = cur;
            cur = next;
        }
        let mut suffix = beyond;
        // What decay_bound needs of t, and of n, computed once (the same bits).
        let (ln_t, table) = (t.ln(), &*DECAY_TABLE);
        for d in (0..=30).rev() {
            suffix += c[d];
            let s = if w * suffix > 1e-3 * target {
                suffix.min(decay_bound_with(&table[d], t, ln_t, dist))
            } else {
                suffix
            };
            self.refined[d] += w * s;
        }
    }
}

/// The rest `Σ_{n>SERIES} c_n` of the series, given the partial sum
/// `Σ_{n≤SERIES} c_n`. Every `c_n` is non-negative and the whole series sums to
/// `S(0) = e^{tD + t²/2}` (`Σ Ĥ_n(D) sⁿ/n! = e^{Ds + s²/2}` at `s = t`), so the rest is
/// `S(0)` less the partial sum, plus 1e-13 `S(0)` for the rounding of the 41 positive
/// additions and of the exponential (at most about 41 ulps of `S(0)`). Where the terms
/// already halve, the ratio bound `ratio_rest = 4 max(c_n, c_{n−1})` holds and is kept
/// (as before, so those choices are unchanged). Far terms seen from a large triangle
/// (`t (D + t) > (SERIES + 1)/2`, e.g. t = 6, D = 14) are still growing at `SERIES`:
/// there `4 max(c_n, c_{n−1})` is no bound (it was taken as one, and the rule then
/// missed a narrow peak in a cell's corner by up to 7% of the mass:
/// `tests/quadrature.rs`, `a_narrow_peak_in_a_corner_is_not_skipped`).
fn series_rest(t: f64, dist: f64, partial: f64, ratio_rest: Option<f64>) -> f64 {
    ratio_rest.unwrap_or_else(|| {
        let whole = (t * dist + 0.5 * t * t).exp();
        (whole - partial).max(0.0) + 1e-13 * whole
    })
}

/// `1/(n + 1)` for `n ≤ SERIES`.
const INVERSES: [f64; SERIES + 1] = {
    let mut a = [0.0; SERIES + 1];
    let mut n = 0;
    while n <= SERIES {
        a[n] = 1.0 / (n + 1) as f64;
        n += 1;
    }
    a
};

/// The same tail `Σ_{n≥d} |a_n| tⁿ` from the sharper Cauchy estimate on the circle
/// `|s| = R ≥ D/2`: `|G(c + s v)/G(c)| = exp(−b s − s²/2) ≤ exp(R²/2 + D²/4)` (σ units,
/// `|b| ≤ D`; the Gaussian's decay along the real axis caps the linear term), so with
/// `R = √n`: `|a_n| ≤ e^{D²/4} (e/n)^{n/2}`. The terms' ratio is at most `t √(e/(n+1))`,
/// so for `d ≥ D²/4` and a ratio ≤ 1/2 the tail is at most twice its first term;
/// otherwise `∞` (the series bound applies).
#[cfg(test)]
fn decay_bound(d: u32, t: f64, dist: f64) -> f64 {
    let n = f64::from(d.max(1));
    if n < 0.25 * dist * dist || t * (std::f64::consts::E / (n + 1.0)).sqrt() > 0.5 {
        return f64::INFINITY;
    }
    2.0 * (0.25 * dist * dist + 0.5 * n * (1.0 - n.ln()) + n * t.ln()).exp()
}

/// Per degree `d ≤ 30`, what [`decay_bound`] computes of `n = max(d, 1)` alone.
struct DecayRow {
    n: f64,
    /// `√(e/(n + 1))`.
    ratio: f64,
    /// `½ n (1 − ln n)`.
    half_n_log: f64,
}

/// [`DecayRow`]s for `d = 0..=30`: the bound is evaluated for up to 31 degrees per wide
/// term and cell, where a logarithm and a square root per degree were most of the rule's
/// choice (`perf record` of `ladybug run adaptive-ladybug`).
static DECAY_TABLE: std::sync::LazyLock<[DecayRow; 31]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|d| {
        let n = f64::from((d as u32).max(1));
        DecayRow {
            n,
            ratio: (std::f64::consts::E / (n + 1.0)).sqrt(),
            half_n_log: 0.5 * n * (1.0 - n.ln()),
        }
    })
});

/// [`decay_bound`] from its table row and `ln t`: the same operations in the same order,
/// so the same bits (checked by `decay_bound_from_the_table_is_the_same`).
#[inline]
fn decay_bound_with(row: &DecayRow, t: f64, ln_t: f64, dist: f64) -> f64 {
    let n = row.n;
    if n < 0.25 * dist * dist || t * row.ratio > 0.5 {
        return f64::INFINITY;
    }
    2.0 * (0.25 * dist * dist + row.half_n_log + n * ln_t).exp()
}

/// The rule for `cell` (vertices `v`) and a density with `scale`, or `None` when no
/// degree up to 30 with at most [`MAX_LEVELS`] subdivisions meets the bound (or the
/// scale or cell is unusable): the caller then falls back to the adaptive rule.
pub(crate) fn choose(v: &[Point], scale: &DensityScale<'_>, tolerance: f64) -> Option<Choice> {
    let shape = CellShape::of(v);
    if !(shape.area > 0.0 && shape.size > 0.0 && scale.is_valid()) {
        return None;
    }
    // Most cells: the series walk's decision, made certain by the tabulated series.
    table::certain_choice(v, &shape, scale, tolerance)
        .or_else(|| choose_by_series(v, &shape, scale, tolerance))
}

/// [`choose`] by the series walk ([`Sums`]) for every level, from the valid cell's
/// `shape`.
fn choose_by_series(
    v: &[Point],
    shape: &CellShape,
    scale: &DensityScale<'_>,
    tolerance: f64,
) -> Option<Choice> {
    let mut best: Option<(usize, Choice)> = None;
    for levels in 0..=MAX_LEVELS {
        let bound = match level_bound(v, shape, scale, tolerance, levels) {
            // Large cells: each triangle with its own distances and shares (the whole-cell
            // bound pairs a term's share at the nearest triangle with φ's lower bound at
            // the farthest, a factor exp(spread)).
            Some((_, _, spread)) if spread > 1.0 && v.len() > 3 => {
                let mut worst: Option<([f64; 31], f64)> = Some(([0.0; 31], 0.0));
                for k in 1..v.len() - 1 {
                    let tri = [v[0], v[k], v[k + 1]];
                    let b = level_bound(&tri, &CellShape::of(&tri), scale, tolerance, levels);
                    worst = worst.zip(b).map(|((w, fw), (b, fb, _))| {
                        (std::array::from_fn(|d| w[d].max(b[d])), fw.max(fb))
                    });
                }
                worst
            }
            b => b.map(|(b, f, _)| (b, f)),
        };
        let Some((bound, density_floor)) = bound else {
            continue;
        };
        let per_triangle = shape.triangles << (2 * levels);
        let floor0 = shape.centroid_floor(levels, 0) + density_floor;
        let test = DegreeTest {
            levels,
            per_triangle,
            floor0,
            tolerance,
        };
        for degree in MIN_DEGREE..=30 {
            if let Some((points, choice)) = test.meets(degree, bound[degree as usize])? {
                if best.is_none_or(|(p, _)| points < p) {
                    best = Some((points, choice));
                }
                break;
            }
        }
        // A subdivided fan costs 4× per level: once a level works with degree ≤ 20, the
        // next cannot be cheaper (degree 20: 79 points per triangle, 4 × 25 for degree 10).
        if let Some((_, c)) = best
            && (c.degree <= 20 || c.levels < levels)
        {
            break;
        }
    }
    best.map(|(_, c)| c)
}

/// Where [`level_terms`] sends each relevant term of a cell: its rescaled width
/// `t = ρ r/σ`, its distance `D` in units of σ, its share `w` and the bound's target
/// (the series bound [`Sums`], or the table's [`table::Terms`]).
trait TermSink {
    fn term(&mut self, t: f64, dist: f64, w: f64, target: f64);
}

impl TermSink for Sums {
    fn term(&mut self, t: f64, dist: f64, w: f64, target: f64) {
        if t > REFINE_T {
            self.add_refined(t, dist, w, target);
        } else {
            self.add(t, dist, w, target);
        }
    }
}

/// `Σ_j w_j S_j(d)` for `d = 0..=30` at `levels` (without the factor `3K`), the
/// density's part of the floor, and the largest `(D_far² − D_near²)/(2σ²)` of a relevant
/// term (how differently the fan's triangles see it); `None` if some relevant term is too
/// wide for degree 30 at this level, or φ underflows on the cell.
fn level_bound(
    v: &[Point],
    shape: &CellShape,
    scale: &DensityScale<'_>,
    tolerance: f64,
    levels: u32,
) -> Option<([f64; 31], f64, f64)> {
    let mut sums = Sums::new();
    let (density_floor, spread) = level_terms(v, shape, scale, tolerance, levels, &mut sums)?;
    Some((sums.bound(), density_floor, spread))
}

/// The relevant terms of the cell at `levels`, each to `sink`; the density's part of the
/// floor and the terms' largest `(D_far² − D_near²)/(2σ²)` (see [`level_bound`]), or `None`
/// where [`level_bound`] is `None` (the sink then has seen only some of the terms).
fn level_terms(
    v: &[Point],
    shape: &CellShape,
    scale: &DensityScale<'_>,
    tolerance: f64,
    levels: u32,
    sink: &mut impl TermSink,
) -> Option<(f64, f64)> {
    let g = FanGeometry::of(shape, levels);
    // A term whose share times its whole series `S(0) = E[exp(t (D + Z))] =
    // exp(t D + t²/2)` is below this cannot move the bound (nor, at that share, the floor).
    let negligible = 1e-3 * tolerance.min(1e-12) / scale.terms.len().max(1) as f64;
    let (mut density_floor, mut spread) = (0.0, 0.0f64);
    let mut usable = true;
    let target = target(tolerance);
    g.term_chunks(v, scale, |terms, weights| {
        for (term, wt) in terms.iter().zip(weights) {
            let (tj, dj) = (RHO * g.radius / term.sigma, wt.distance / term.sigma);
            let x = tj * dj + 0.5 * tj * tj;
            if wt.share
                * if x <= 1.0 {
                    std::f64::consts::E
                } else {
                    x.exp()
                }
                < negligible
            {
                continue;
            }
            if tj > MAX_T {
                usable = false;
            }
            let reach = (wt.distance + g.radius) / term.sigma;
            density_floor += wt.share.min(1.0)
                * (4.3 * shape.x_max * reach / term.sigma
                    + 2.0 * (reach * reach).min(1490.0)
                    + 1.0);
            let dn = wt.near / term.sigma;
            spread = spread.max(0.5 * (dj * dj - dn * dn));
            if !usable {
                continue;
            }
            sink.term(tj, dj, wt.share, target);
        }
    })?;
    usable.then_some((U * density_floor, spread))
}

/// A rule resolved for one cell by [`Rule::for_cell`]: what [`Rule::Auto`] chose there,
/// or the adaptive rule told the density's part of the cell's round-off floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellRule(Resolved);

#[derive(Debug, Clone, Copy, PartialEq)]
enum Resolved {
    Fixed(Choice),
    Adaptive {
        tolerance: f64,
        max_evaluations: usize,
        density_floor: f64,
    },
}

impl CellRule {
    /// What the accuracy-driven rule chose (`None`: the adaptive rule).
    pub fn choice(&self) -> Option<Choice> {
        match self.0 {
            Resolved::Fixed(c) => Some(c),
            Resolved::Adaptive { .. } => None,
        }
    }
}

/// The adaptive rule's default budget (as [`crate::Rule::adaptive`]).
pub(crate) const ADAPTIVE_BUDGET: usize = 1_000_000;

impl CellRule {
    /// What [`crate::Rule::Auto`] chooses for the cell with vertices `v` at `tolerance`
    /// ([`choose`]), or `None` where no fixed rule meets the bound.
    pub(crate) fn auto(v: &[Point], scale: &DensityScale<'_>, tolerance: f64) -> Option<Self> {
        choose(v, scale, tolerance).map(|c| CellRule(Resolved::Fixed(c)))
    }

    /// The adaptive rule on the cell with vertices `v`, told the density's part of the
    /// cell's round-off floor (so that it stops there).
    pub(crate) fn adaptive(
        v: &[Point],
        scale: &DensityScale<'_>,
        tolerance: f64,
        max_evaluations: usize,
    ) -> Self {
        CellRule(Resolved::Adaptive {
            tolerance,
            max_evaluations,
            density_floor: density_floor(v, &CellShape::of(v), scale),
        })
    }
}

/// Integrate with a resolved rule (see [`Rule::Cell`]). Inlined like everything the
/// batched route reaches from `rules::run`, so that it runs at the caller's SIMD level
/// (`split`, recursive, stays out of line: only cells needing subdivision take it).
#[inline(always)]
pub(crate) fn integrate<I: Integrand>(
    rule: CellRule,
    cell: PolygonView<'_>,
    bounds: (Point, Point),
    out: &mut [f64],
    f: &mut I,
) -> Result<Report, QuadratureError> {
    match rule.0 {
        Resolved::Fixed(c) => {
            let t = xiao_gimbutas(c.degree).ok_or(QuadratureError::UnknownDegree {
                degree: c.degree,
                max: 30,
            })?;
            let v = cell.vertices();
            if c.levels == 0 {
                f.fan(t, v, bounds, out);
            } else {
                for k in 1..v.len() - 1 {
                    split(f, t, [v[0], v[k], v[k + 1]], c.levels, bounds, out);
                }
            }
            Ok(Report {
                evaluations: (t.points.len() * (v.len() - 2)) << (2 * c.levels),
                error_estimate: Some(c.estimate),
                at_floor: c.at_floor,
            })
        }
        Resolved::Adaptive {
            tolerance,
            max_evaluations,
            density_floor,
        } => {
            f.set_bounds(bounds);
            crate::adaptive::integrate(cell, tolerance, max_evaluations, density_floor, out, f)
        }
    }
}

/// The triangle `[a, b, c]` split `levels` times at its edge midpoints (4 congruent
/// pieces per level), each piece by `t`.
fn split<I: Integrand>(
    f: &mut I,
    t: &TriangleRule,
    [a, b, c]: [Point; 3],
    levels: u32,
    bounds: (Point, Point),
    out: &mut [f64],
) {
    if levels == 0 {
        f.triangle(t, [a, b, c], bounds, out);
        return;
    }
    let mid = |p: Point, q: Point| Point::from((p.coords + q.coords) * 0.5);
    let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
    for tri in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
        split(f, t, tri, levels - 1, bounds, out);
    }
}

/// The degree loop's test.
#[path = "auto_degree.rs"]
mod degree;
use degree::{DegreeTest, target};

/// The series bound from a table, for the plain fan of cells narrow against σ.
#[path = "auto_table.rs"]
mod table;

/// The series bound against independently computed terms (its own file: auto.rs holds
/// the rule).
#[cfg(test)]
#[path = "auto_series_tests.rs"]
mod series_tests;
