//! The series bound of [`super::choose`] from a table, for the plain fan (no subdivision)
//! of a cell whose relevant terms are all narrow against their σ (`t = ρ r/σ ≤ 0.2`, the
//! walk's [`super::Sums::add`] range, and `D < 12`): most cells of a partition of more
//! than a few dozen robots. Where the table's two-sided bound of the walk's sum leaves the
//! decision certain, it is the walk's decision, degree for degree; elsewhere (a cell whose
//! bound lies within a few per cent of the tolerance) the cell goes to the walk. Derived
//! in `spec/quadrature.md`, "The table".
//!
//! With `a_n(D) = Ĥ_n(D)/n!` the walk sums `S(d) = Σ_{n≥d} a_n(D) tⁿ = t^d G_d(t, D)`,
//! `G_d(t, D) = Σ_{n≥d} a_n(D) t^{n−d}`. Every `a_n` is a polynomial in `D` with
//! non-negative coefficients (`Ĥ_n(D) = E[(D + Z)ⁿ] = Σ_k C(n, k) D^k E[Z^{n−k}]`), so
//! `G_d` is increasing and convex in `t ≥ 0` and in `D ≥ 0`. On the grid `t_i = i/32`,
//! `D_j = j/8` (exact in binary), for `t_i ≤ t < t_{i+1}`, `D_j ≤ D < D_{j+1}`, `α = 8D − j`:
//!
//! - above, with `G_d(t, D) = a_d(D) + t G_{d+1}(t, D)` (`a_d(D_j) = G_d(0, D_j)` is the
//!   first row), increasing in `t` and below its chords in `D`: `G_d(t, D) ≤ a_d(D_j) +
//!   α (a_d(D_{j+1}) − a_d(D_j)) + t (G_{d+1}(t_{i+1}, D_j) + α (G_{d+1}(t_{i+1}, D_{j+1}) −
//!   G_{d+1}(t_{i+1}, D_j)))`;
//! - below, since `∂G_d/∂D = G_{d−1}` (`Ĥ_n' = n Ĥ_{n−1}`, so `a_n' = a_{n−1}`) and
//!   `G_d(t, D) = a_d(D) + t G_{d+1}(t, D)`, with `δ = D − D_j` and tangents (below a
//!   convex function) in `D`: `G_d(t, D) ≥ a_d(D_j) + δ a_{d−1}(D_j) + t (G_{d+1}(t_i, D_j)
//!   + δ G_d(t_i, D_j))`.
use super::{Choice, DegreeTest, MIN_DEGREE, REFINE_T, TermSink, level_terms, target};
use crate::floor::CellShape;
use crate::scale::DensityScale;
use ladybug_geometry::Point;

/// Grid steps per unit of `t` (a power of two: `32 t` and the nodes are exact).
const T_SCALE: f64 = 32.0;
/// Nodes `t_i = i/32`, `i < T_NODES`: the last, 7/32, is above [`REFINE_T`].
const T_NODES: usize = 8;
/// Grid steps per unit of `D` (a power of two).
const D_SCALE: f64 = 8.0;
/// Nodes `D_j = j/8`, `j < D_NODES`: `D < 12`.
const D_NODES: usize = 97;
/// The largest `D` the table covers (exclusive).
const D_MAX: f64 = (D_NODES - 1) as f64 / D_SCALE;
/// The highest degree tabulated: a plain fan that needs more goes to the walk (which then
/// also weighs subdividing it).
const MAX_DEGREE: usize = 20;
/// Terms per cell the table handles (a cell with more relevant ones goes to the walk).
const MAX_TERMS: usize = 32;
/// The series are summed to this `n` (their terms fall faster than `(2.7)ⁿ/n!` on the
/// table's domain: below 1e-100 of the sum long before).
const SUMMED: usize = 160;
/// The relative margin on either side for rounding: of the table (sums of at most 160
/// positive terms, each from a recurrence of positive terms), of `t^d` and the
/// interpolation, and of the walk itself (at most 40 recurrence steps and 70 positive
/// additions): a few hundred units of round-off each, 1e-12 ≈ 4500 u.
const SLACK: f64 = 1e-12;
/// Degrees probed in turn before the scan (each failed, with every degree below it, from
/// its lower end moves the scan past it): the plain fans of 10³–10⁵ robots need degrees
/// 4–12 at 1e-10 (`docs/quadrature.md`).
const PROBES: [u32; 3] = [5, 8, 11];

/// Below this tolerance the table is not used (its margins are relative; a target near
/// the subnormal range would not be).
const MIN_TOLERANCE: f64 = 1e-200;

// The walk's range (t ≤ REFINE_T) lies below the table's last node.
const _: () = assert!((T_NODES - 1) as f64 / T_SCALE > REFINE_T);

/// `G_d(t_i, D_j)` for `d = 0..=MAX_DEGREE + 1` at row `i · D_NODES + j`, and the largest
/// excess of the walk's stopping rule over the tail it bounds at `n = 40`.
struct Table {
    rows: Box<[Row]>,
    /// `4 max(c_39, c_40)` at the domain's corner (`t = 7/32`, `D = 12`), where the `c_n`
    /// (increasing in both) are largest, with the margin: the most the walk's rest can
    /// exceed the true tail when it stops at `n = 40` (where it always converges here:
    /// `t (D + t)/41 < 1/2`).
    rest_at_40: f64,
}

/// `a_n(D) = Ĥ_n(D)/n!` for `n = 0..=SUMMED`: `a_0 = 1`, `a_1 = D`,
/// `a_{n+1} = (D a_n + a_{n−1})/(n + 1)` (from `Ĥ_{n+1} = D Ĥ_n + n Ĥ_{n−1}`).
fn hermite_bounds(dist: f64) -> [f64; SUMMED + 1] {
    let mut a = [0.0; SUMMED + 1];
    a[0] = 1.0;
    a[1] = dist;
    for n in 1..SUMMED {
        a[n + 1] = (dist * a[n] + a[n - 1]) / (n + 1) as f64;
    }
    a
}

static TABLE: std::sync::LazyLock<Table> = std::sync::LazyLock::new(|| {
    let mut rows = vec![[0.0; MAX_DEGREE + 2]; T_NODES * D_NODES].into_boxed_slice();
    for i in 0..T_NODES {
        let t = i as f64 / T_SCALE;
        for j in 0..D_NODES {
            let a = hermite_bounds(j as f64 / D_SCALE);
            // Horner from the top: G_21 = Σ_{n≥21} a_n t^{n−21}, then G_d = a_d + t G_{d+1}.
            let mut g = 0.0;
            for n in (MAX_DEGREE + 1..=SUMMED).rev() {
                g = a[n] + t * g;
            }
            let row = &mut rows[i * D_NODES + j];
            row[MAX_DEGREE + 1] = g;
            for d in (0..=MAX_DEGREE).rev() {
                g = a[d] + t * g;
                row[d] = g;
            }
        }
    }
    let (t, a) = ((T_NODES - 1) as f64 / T_SCALE, hermite_bounds(D_MAX));
    let c = |n: i32| a[n as usize] * t.powi(n);
    Table {
        rows,
        rest_at_40: 4.0 * c(39).max(c(40)) * (1.0 + SLACK),
    }
});

/// One term as the table sees it: its five rows, its place between the `D` nodes, its
/// `t` and share.
#[derive(Debug, Clone, Copy)]
struct Term {
    /// `a(D_j) = G(0, D_j)`, `a(D_{j+1})`, `G(t_i, D_j)`, `G(t_{i+1}, D_j)`,
    /// `G(t_{i+1}, D_{j+1})`.
    rows: [&'static Row; 5],
    /// `α = 8D − j` and `δ = D − D_j = α/8`.
    alpha: f64,
    delta: f64,
    t: f64,
    w: f64,
}

/// `G_d` at one node for `d = 0..=MAX_DEGREE + 1`.
type Row = [f64; MAX_DEGREE + 2];

/// A cell's relevant terms for the table ([`TermSink`]), or the note that one of them is
/// outside it.
pub(super) struct Terms {
    table: &'static Table,
    terms: [Option<Term>; MAX_TERMS],
    len: usize,
    fits: bool,
}

impl TermSink for Terms {
    fn term(&mut self, t: f64, dist: f64, w: f64, _target: f64) {
        // (Negated comparisons: a NaN does not fit either.)
        if !(t <= REFINE_T && dist < D_MAX) || self.len == MAX_TERMS {
            self.fits = false;
            return;
        }
        let (ti, dj) = ((T_SCALE * t) as usize, (D_SCALE * dist) as usize);
        let (row, rows) = (ti * D_NODES + dj, &self.table.rows);
        // (Both differences exact: `8D` is, and `D_j ≤ D < 2 D_j` for j ≥ 1.)
        let (alpha, delta) = (D_SCALE * dist - dj as f64, dist - dj as f64 / D_SCALE);
        self.terms[self.len] = Some(Term {
            rows: [
                &rows[dj],
                &rows[dj + 1],
                &rows[row],
                &rows[row + D_NODES],
                &rows[row + D_NODES + 1],
            ],
            alpha,
            delta,
            t,
            w,
        });
        self.len += 1;
    }
}

impl Terms {
    fn new(table: &'static Table) -> Self {
        Self {
            table,
            terms: [None; MAX_TERMS],
            len: 0,
            fits: true,
        }
    }

    /// The terms seen.
    fn live(&self) -> impl Iterator<Item = &Term> {
        self.terms[..self.len].iter().flatten()
    }

    /// `powers[j] ← t_j powers[j]` (from `t_j^{d−1}` to `t_j^d`).
    fn raise(&self, powers: &mut [f64; MAX_TERMS]) {
        for (term, power) in self.live().zip(powers.iter_mut()) {
            *power *= term.t;
        }
    }

    /// `Σ_j w_j L_j` at degree `d ≥ 1`, `L_j ≤ S_j(d)` the module's lower bound (before
    /// the margin), `powers[j] = t_j^d`.
    fn lower(&self, d: usize, powers: &[f64; MAX_TERMS]) -> f64 {
        let mut sum = 0.0;
        for (term, power) in self.live().zip(powers) {
            let [a, _, g, _, _] = term.rows;
            let lower = (a[d] + term.delta * a[d - 1]) + term.t * (g[d + 1] + term.delta * g[d]);
            sum += term.w * (power * lower);
        }
        sum
    }

    /// `Σ_j w_j U_j` at degree `d`, `U_j ≥ S_j(d)` the module's upper bound (before the
    /// margin), `powers[j] = t_j^d`.
    fn upper(&self, d: usize, powers: &[f64; MAX_TERMS]) -> f64 {
        let mut sum = 0.0;
        for (term, power) in self.live().zip(powers) {
            let [a, a_next, _, h, h_next] = term.rows;
            let upper = (a[d] + term.alpha * (a_next[d] - a[d]))
                + term.t * (h[d + 1] + term.alpha * (h_next[d + 1] - h[d + 1]));
            sum += term.w * (power * upper);
        }
        sum
    }
}

/// The cell's relevant terms into `terms` (empty) and the density's part of its floor,
/// where the table applies: the plain fan's whole-cell bound of series terms alone, every
/// term within the table, a tolerance within its margins. `None`: the walk's cell.
///
/// (`terms` is the caller's and this is not inlined: returned by value, or inlined into
/// [`certain_choice`], its 2.3 KiB were copied two or three times per cell, `memcpy` at
/// 5% of a 1000-robot run's samples; `objdump -d` of the binary shows whether a `memcpy`
/// of `0x908` bytes is back.)
#[inline(never)]
fn in_range(
    v: &[Point],
    shape: &CellShape,
    scale: &DensityScale<'_>,
    tolerance: f64,
    terms: &mut Terms,
) -> Option<f64> {
    if tolerance.is_nan() || tolerance < MIN_TOLERANCE {
        return None;
    }
    let (density_floor, spread) = level_terms(v, shape, scale, tolerance, 0, terms)?;
    (terms.fits && !(spread > 1.0 && v.len() > 3)).then_some(density_floor)
}

/// The choice [`super::choose`] makes for the cell with vertices `v` when the table
/// makes it certain: the plain fan, relevant terms all in the table's range, a whole-cell
/// bound (no triangle-by-triangle refinement), and a degree `d ≤ 20` whose estimate from
/// the walk's largest possible sum meets the tolerance while every lower degree's fails
/// from its smallest possible one. `None`: not certain (the walk decides).
///
/// The walk's sum `W(d) = Σ_j w_j W_j(d)` lies between `(1 − ε) Σ_j w_j L_j(d)` and
/// `(1 + ε) Σ_j w_j U_j(d) + Σ_j (1.001e-3 target + w_j rest_40)`: each `W_j(d)` is the
/// series `S_j(d)` (rounded, within ε) plus what its rest overstates the tail, at most a
/// thousandth of the target by the walk's stopping rule (`w_j rest ≤ 1e-3 target`), or,
/// where it stops at `n = 40`, at most `rest_40`. The degree test is monotone in the
/// sum, so a degree met from the upper end is met by the walk, and one failed from the
/// lower end is failed by it. The choice's estimate is the one of the upper end (at
/// least the walk's).
pub(super) fn certain_choice(
    v: &[Point],
    shape: &CellShape,
    scale: &DensityScale<'_>,
    tolerance: f64,
) -> Option<Choice> {
    let mut terms = Terms::new(&TABLE);
    let density_floor = in_range(v, shape, scale, tolerance, &mut terms)?;
    let table = terms.table;
    let target = target(tolerance);
    let excess: f64 = terms
        .live()
        .map(|t| 1.001e-3 * target + t.w * table.rest_at_40)
        .sum();
    let test = DegreeTest {
        levels: 0,
        per_triangle: shape.triangles,
        floor0: shape.centroid_floor(0, 0) + density_floor,
        tolerance,
    };
    // Skip what a probe fails for every degree up to it: the walk's sum at a lower
    // degree is at least its series there, at least the series at the probe (the tails
    // shrink with the degree), at least the probe's lower end; and an estimate above the
    // tolerance and the floor without points fails the degree test's first comparison.
    let mut start = MIN_DEGREE;
    let mut powers = [0.0; MAX_TERMS];
    for probe in PROBES {
        for (p, t) in powers.iter_mut().zip(terms.live()) {
            *p = t.t.powi(probe as i32);
        }
        if test.fails_before_points((1.0 - SLACK) * terms.lower(probe as usize, &powers)) {
            start = probe + 1;
        } else {
            break;
        }
    }
    // t_j^{d−1} for the first degree.
    for (p, t) in powers.iter_mut().zip(terms.live()) {
        *p = t.t.powi(start as i32 - 1);
    }
    for degree in start..=MAX_DEGREE as u32 {
        terms.raise(&mut powers);
        let d = degree as usize;
        // Failed from below: the walk fails it too (the usual case below the answer).
        if test
            .meets(degree, (1.0 - SLACK) * terms.lower(d, &powers))?
            .is_none()
        {
            continue;
        }
        // Met from above: the walk meets it; otherwise it may or may not.
        let high = (1.0 + SLACK) * terms.upper(d, &powers) + excess;
        return test.meets(degree, high)?.map(|(_, choice)| choice);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::super::series_tests::terms;
    use super::super::{Choice, choose_by_series};
    use super::{CellShape, DensityScale, MAX_DEGREE, SLACK, TABLE, TermSink, Terms};
    use crate::scale::GaussianTerm;
    use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};

    /// `(Σ_j w_j L_j, Σ_j w_j U_j)` for d = 2..=20 of the one term (t, D), share 1.
    fn table_bounds(t: f64, dist: f64) -> Vec<(f64, f64)> {
        let mut one = Terms::new(&TABLE);
        one.term(t, dist, 1.0, 1.0);
        assert!(one.fits && one.len == 1, "t {t}, D {dist} is in the table");
        let mut powers = [t; super::MAX_TERMS];
        (2..=MAX_DEGREE)
            .map(|d| {
                one.raise(&mut powers);
                (one.lower(d, &powers), one.upper(d, &powers))
            })
            .collect()
    }

    /// For `t` and `D` on the table's nodes, between them and at its edges (`D` below the
    /// first step, where only the node's value bounds from below; `t` up to the walk's 0.2),
    /// every degree 2..=20: the tail `S(d) = Σ_{n≥d} c_n` of the independently computed
    /// terms (`auto_series_tests::terms`, the Cauchy product of `e^{tD}` and `e^{t²/2}`; 200
    /// of them, the rest below 1e-150 of the sum here) lies between the table's bounds
    /// with their margins, and the bounds are within 1.2× of each other (measured at most
    /// 1.16, just below a `D` node: a chord against a tangent, second order in the step
    /// 1/8, `½ (1/8)² G_{d−2}/G_d`; the `t` step enters only through the `t G_{d+1}` part).
    /// Rounding of the oracle: 200 positive terms, 1e-13.
    #[test]
    fn the_table_brackets_the_series() {
        let ts = [1e-9, 0.003, 1.0 / 32.0, 0.05, 0.1, 0.15, 0.19, 0.2];
        let ds = [
            0.0, 0.01, 0.1249, 0.125, 0.3, 1.0, 2.5, 4.0, 7.77, 11.0, 11.999,
        ];
        let mut widest: f64 = 1.0;
        for &t in &ts {
            for &dist in &ds {
                let c = terms(t, dist, 200);
                let mut tail = vec![0.0; 201];
                for n in (0..200).rev() {
                    tail[n] = tail[n + 1] + c[n];
                }
                for (k, &(low, high)) in table_bounds(t, dist).iter().enumerate() {
                    let d = k + 2;
                    let s = tail[d];
                    assert!(
                        (1.0 - SLACK) * low <= s * (1.0 + 1e-13) && s <= (1.0 + SLACK) * high,
                        "t {t}, D {dist}, d {d}: {low:e} <= {s:e} <= {high:e}"
                    );
                    let ratio = high / low;
                    assert!(
                        ratio <= 1.2,
                        "t {t}, D {dist}, d {d}: bounds {ratio}× apart"
                    );
                    widest = widest.max(ratio);
                }
            }
        }
        eprintln!("widest bracket: {widest:.3}×");
        assert!(widest > 1.0, "the bounds are two-sided");
    }

    /// A term outside the table's range (wide: the walk's refined range; far; not a
    /// number) or one term too many makes the cell the walk's.
    #[test]
    fn terms_outside_the_table_leave_the_cell_to_the_walk() {
        for (t, dist) in [
            (0.2000001, 1.0),
            (0.1, 12.0),
            (0.1, 50.0),
            (f64::NAN, 1.0),
            (0.1, f64::NAN),
        ] {
            let mut one = Terms::new(&TABLE);
            one.term(t, dist, 1.0, 1.0);
            assert!(!one.fits, "t {t}, D {dist}");
        }
        let mut many = Terms::new(&TABLE);
        for _ in 0..super::MAX_TERMS {
            many.term(0.1, 1.0, 1.0, 1.0);
        }
        assert!(many.fits);
        many.term(0.1, 1.0, 1.0, 1.0);
        assert!(!many.fits);
    }

    /// `n` points uniform in the unit square (splitmix64, seeded).
    fn uniform(n: usize, seed: u64) -> Vec<Point> {
        let mut s = seed;
        let mut next = move || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| Point::new(next(), next())).collect()
    }

    /// The paper's two-Gaussian density (eq. 11) and a ten-term basis like eq. 35 (nine
    /// Gaussians on a 3×3 grid, σ = 0.18, two heavy, and a constant).
    fn densities() -> Vec<(&'static str, f64, Vec<GaussianTerm>)> {
        let sigma = 0.18;
        let peak = |w: f64| w / (sigma * (2.0 * std::f64::consts::PI).sqrt());
        let at = |x: f64, y: f64, w: f64| GaussianTerm {
            mean: Point::new(x, y),
            sigma,
            peak: peak(w),
        };
        let paper = vec![
            at(1.0 / 6.0, 1.0 / 6.0, 100.0),
            at(5.0 / 6.0, 5.0 / 6.0, 100.0),
        ];
        let grid = [1.0 / 6.0, 0.5, 5.0 / 6.0];
        let basis = (0..9)
            .map(|k| {
                let heavy = k == 0 || k == 8;
                at(grid[k % 3], grid[k / 3], if heavy { 100.0 } else { 0.1 })
            })
            .collect();
        vec![("eq. 11", 0.0, paper), ("basis", 0.1, basis)]
    }

    /// Every cell of partitions of 10, 100, 1000 and 10⁴ uniform robots, for both
    /// densities at tolerances 1e-6, 1e-10 and 1e-13 (near the cells' round-off floor):
    /// wherever the table decides, it is the walk's decision (degree, levels and whether
    /// at the floor), with an estimate at least the walk's and at most 1.2 times it plus
    /// the margins (a hundredth of the tolerance for ten terms); and from 1000 robots at
    /// 1e-10 it decides for at least 90% of the cells (what makes it pay). Some cells of
    /// every case are left to the walk, so the undecided branch runs too. Prints, per
    /// case, the cells decided, outside the table's range and undecided within it
    /// (`-- --nocapture`).
    #[test]
    fn the_table_decides_as_the_walk_does() {
        let q = ConvexPolygon::unit_square();
        let (mut decided, mut total) = (0usize, 0usize);
        for n in [10usize, 100, 1000, 10_000] {
            let p = uniform(n, 11 + n as u64);
            let v = VoronoiPartition::new(&q, &p).unwrap();
            for (name, offset, terms) in densities() {
                let scale = DensityScale {
                    offset,
                    terms: &terms,
                };
                for (k, tolerance) in [1e-6, 1e-10, 1e-13].into_iter().enumerate() {
                    let (mut here, mut outside) = (0usize, 0usize);
                    for i in 0..n {
                        let cell = v.cell(i).vertices();
                        let shape = CellShape::of(cell);
                        let walk: Option<Choice> =
                            choose_by_series(cell, &shape, &scale, tolerance);
                        let Some(fast) = super::certain_choice(cell, &shape, &scale, tolerance)
                        else {
                            if super::in_range(
                                cell,
                                &shape,
                                &scale,
                                tolerance,
                                &mut Terms::new(&TABLE),
                            )
                            .is_none()
                            {
                                outside += 1;
                            }
                            continue;
                        };
                        let walk = walk.expect("the walk chooses where the table does");
                        let case = format!("{name}, n {n}, tol {tolerance:e}, cell {i}");
                        assert_eq!(
                            (fast.degree(), fast.levels(), fast.at_floor()),
                            (walk.degree(), walk.levels(), walk.at_floor()),
                            "{case}"
                        );
                        assert!(
                            fast.estimate() >= walk.estimate()
                                && fast.estimate() <= 1.2 * walk.estimate() + 0.01 * tolerance,
                            "{case}: {:e} vs {:e}",
                            fast.estimate(),
                            walk.estimate()
                        );
                        here += 1;
                    }
                    eprintln!(
                        "{name}, n {n}, tol {tolerance:e}: decided {here}, outside the \
                         table's range {outside}, undecided within it {}",
                        n - here - outside
                    );
                    assert!(here < n, "{name}, n {n}, tol {tolerance:e}: none undecided");
                    if n >= 1000 && k == 1 {
                        assert!(
                            here * 10 >= n * 9,
                            "{name}, n {n}: the table decided {here} of {n}"
                        );
                    }
                    decided += here;
                    total += n;
                }
            }
        }
        assert!(decided > total / 2, "{decided} of {total}");
    }
}
