//! The round-off floor of a cell integral: the relative accuracy that floating point can
//! deliver on a cell, whatever the rule (derived in `spec/quadrature.md`, "The floor").
//!
//! With `u = 2⁻⁵³`, `X` the largest coordinate magnitude of the cell's vertices, `h` its
//! size, `A` its area, `S = Σ_T |e₁||e₂|` over the fan's triangles, the error sources are:
//! a quadrature point `q = a + ξ e₁ + η e₂` is rounded by about `3uX` (relative to the cell:
//! `X/h`); the fan's weights `|e₁ × e₂|/2` lose `u |e₁||e₂| / |e₁ × e₂|` each (thin cells:
//! `S/A`); the density is evaluated at the rounded point (its log-gradient `λ` turns `3uX`
//! into a relative `3uXλ`) with an exponent `t` rounded to `~4u|t|`; and the sums add
//! `u` per level. The constants below are those worst cases; the measured floor is a few
//! times lower (`tests/quadrature.rs::tiny_cells_stop_at_their_floor`).

use crate::scale::{DensityScale, GaussianTerm};
use ladybug_geometry::Point;

/// The unit round-off `u = ε/2 = 2⁻⁵³`.
pub(crate) const U: f64 = f64::EPSILON / 2.0;

/// The largest exponent `|t|` of a Gaussian term whose value `exp(−t)` is still a normal
/// double (beyond it the term is 0 and rounds nothing).
const MAX_EXPONENT: f64 = 745.0;

/// What the floor (and the a-priori bound) need of a cell's geometry.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellShape {
    /// `X = max_k max(|x_k|, |y_k|)` over the vertices.
    pub x_max: f64,
    /// `max_k |v_k − v_0|`: at most the diameter, at least half of it.
    pub size: f64,
    /// The area (sum of the fan's triangles).
    pub area: f64,
    /// `Σ_T |e₁||e₂|` over the fan from `v_0`: the area's condition (thin triangles).
    pub cross_sum: f64,
    /// The largest distance of a fan triangle's vertex from that triangle's centroid.
    pub radius: f64,
    /// The largest mean of `‖q − c_T‖²` over a fan triangle (its squared sides' sum / 36).
    pub mean_square: f64,
    /// Number of fan triangles.
    pub triangles: usize,
}

impl CellShape {
    /// The shape of the convex cell with vertices `v` (counter-clockwise, at least 3).
    pub(crate) fn of(v: &[Point]) -> Self {
        let o = v[0];
        let (mut size2, mut area2, mut cross_sum, mut radius2, mut sides) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        // Each |v_k − v_0| once (`norm()` is `norm_squared().sqrt()`), and max(s)/36 for
        // max(s/36) (rounding is monotone): the same bits with fewer roots and divisions.
        let (mut e1, mut n1) = (v[1] - o, (v[1] - o).norm_squared());
        let mut r1 = n1.sqrt();
        for k in 1..v.len() - 1 {
            let e2 = v[k + 1] - o;
            area2 += e1.x * e2.y - e1.y * e2.x;
            let (n2, c) = (e2.norm_squared(), (e1 + e2) / 3.0);
            cross_sum += r1 * n2.sqrt();
            let m = c.norm_squared().max((e1 - c).norm_squared());
            radius2 = radius2.max(m).max((e2 - c).norm_squared());
            sides = sides.max(n1 + n2 + (e2 - e1).norm_squared());
            (size2, e1, n1, r1) = (size2.max(n1).max(n2), e2, n2, n2.sqrt());
        }
        let abs_max = |m: f64, p: &Point| m.max(p.x.abs()).max(p.y.abs());
        let x_max = v.iter().fold(0.0f64, abs_max);
        Self {
            x_max,
            size: size2.sqrt(),
            area: 0.5 * area2,
            cross_sum,
            radius: radius2.sqrt(),
            mean_square: sides / 36.0,
            triangles: v.len() - 2,
        }
    }

    /// The geometric part of the floor for the centroid (relative to the cell's size) and
    /// the mass (relative), with the fan's triangles split `levels` times and `points`
    /// evaluations: `u [(5 + 3·2^levels) X/h + 5 S/A + 7 + points/16]`.
    pub(crate) fn centroid_floor(&self, levels: u32, points: usize) -> f64 {
        let x_over_h = self.x_max / self.size;
        let tiling = f64::from(1u32 << levels.min(20));
        U * ((5.0 + 3.0 * tiling) * x_over_h
            + 5.0 * self.cross_sum / self.area
            + 7.0
            + points as f64 / 16.0)
    }

    /// The geometric part of the floor of the adaptive rule, per component relative to
    /// `∫|f_c|`: a first moment in the cell's thin direction is relative to the cell's
    /// width (at least `A/h`), not its size, and both the degree-10 and the degree-15 sum
    /// carry it: `2u [12 X h/A + 3·2^depth X/h + 5 S/A + 12 + pieces]`.
    pub(crate) fn adaptive_floor(&self, depth: u32, pieces: usize) -> f64 {
        let x_over_h = self.x_max / self.size;
        let tiling = f64::from(1u32 << depth.min(20));
        2.0 * U
            * (12.0 * self.x_max * self.size / self.area
                + 3.0 * tiling * x_over_h
                + 5.0 * self.cross_sum / self.area
                + 12.0
                + pieces as f64)
    }
}

/// The density's part of the floor on a cell, relative: for each term, its share `w_j` of
/// φ on the cell times the rounding its evaluation adds, `3√2 u X λ_j` through the
/// rounded point (`λ_j = (D_j + r)/σ_j²`, the term's log-gradient bound on the cell,
/// `D_j` the largest distance of a fan triangle's centroid from `μ_j`, `r` the triangles'
/// radius) and `4u t_j` through its exponent (`t_j = (D_j + r)²/(2σ_j²)`, at most 745),
/// plus `u` per term for their sum.
pub(crate) fn density_floor(v: &[Point], shape: &CellShape, scale: &DensityScale<'_>) -> f64 {
    let geometry = FanGeometry::of(shape, 0);
    let mut floor = 0.0;
    let den = geometry.term_chunks(v, scale, |terms, weights| {
        for (t, w) in terms.iter().zip(weights) {
            let reach = w.distance + geometry.radius;
            let exponent = (0.5 * (reach / t.sigma).powi(2)).min(MAX_EXPONENT);
            floor += w.share.min(1.0)
                * (4.3 * shape.x_max * reach / (t.sigma * t.sigma) + 4.0 * exponent + 1.0);
        }
    });
    // φ underflowing on the whole cell: only the relative floor of a zero mass is left,
    // which the mass check reports.
    if den.is_none() {
        return 0.0;
    }
    U * floor
}

/// Terms are handled this many at a time (stack buffers: no allocation per cell).
pub(crate) const CHUNK: usize = 16;

/// One term's weight on a cell: its largest possible share of φ and its distances.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TermWeight {
    /// Upper bound of the term's share `peak_j G_j / φ` of a fan triangle's mean: its
    /// value at the nearest triangle centroid over the smallest lower bound of φ's
    /// triangle means (at most 1 in truth, possibly above as a bound; 0 for a zero peak).
    pub share: f64,
    /// Largest distance of a fan triangle's centroid from `μ_j`.
    pub distance: f64,
    /// Smallest distance of a fan triangle's centroid from `μ_j`.
    pub near: f64,
}

/// The fan's triangles as the terms see them, split `levels` times: the radius halves per
/// level, and the sub-triangles' centroids lie within `radius` of their parent's.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FanGeometry {
    /// The (sub-)triangles' radius about their centroid.
    pub radius: f64,
    /// The largest mean of `‖q − c_T‖²` over a (sub-)triangle `T` (centroid `c_T`).
    pub mean_square: f64,
    /// How far a sub-triangle's centroid can be from its parent's (0 without splitting).
    pub grow: f64,
}

impl FanGeometry {
    pub(crate) fn of(shape: &CellShape, levels: u32) -> Self {
        let s = f64::from(1u32 << levels.min(20));
        Self {
            radius: shape.radius / s,
            mean_square: shape.mean_square / (s * s),
            grow: if levels > 0 { shape.radius } else { 0.0 },
        }
    }

    /// Nearest and farthest fan-triangle centroid of each term of `terms` (squared).
    fn distances(v: &[Point], terms: &[GaussianTerm]) -> ([f64; CHUNK], [f64; CHUNK]) {
        let o = v[0];
        let mut near = [f64::INFINITY; CHUNK];
        let mut far = [0.0f64; CHUNK];
        for k in 1..v.len() - 1 {
            let c = o + ((v[k] - o) + (v[k + 1] - o)) / 3.0;
            for ((t, n), f) in terms.iter().zip(&mut near).zip(&mut far) {
                let d2 = (c - t.mean).norm_squared();
                *n = n.min(d2);
                *f = f.max(d2);
            }
        }
        (near, far)
    }

    /// Term `t`'s part of a lower bound of φ's mean over every (sub-)triangle,
    /// `peak exp(−(D² + m)/(2σ²))` with `D` the farthest centroid (`far2 = D²` before
    /// splitting) and `m` the mean square radius (Jensen: the linear part of `ln G`
    /// averages to 0 about a triangle's centroid, the quadratic part to `m/(2σ²)`).
    fn mean_part(&self, t: &GaussianTerm, far2: f64) -> f64 {
        if t.peak > 0.0 {
            let d = far2.sqrt() + self.grow;
            t.peak * (-0.5 * (d * d + self.mean_square) / (t.sigma * t.sigma)).exp()
        } else {
            0.0
        }
    }

    /// Hand the terms to `f` a chunk at a time with their weights on the cell; returns
    /// the lower bound of φ's triangle means the shares are relative to (one pass over
    /// the fan when the terms fit one chunk, two otherwise). `None` if that bound is not
    /// positive (φ underflows on the whole cell).
    pub(crate) fn term_chunks(
        &self,
        v: &[Point],
        scale: &DensityScale<'_>,
        mut f: impl FnMut(&[GaussianTerm], &[TermWeight]),
    ) -> Option<f64> {
        let mut den = scale.offset;
        let first = if scale.terms.len() <= CHUNK {
            let d = Self::distances(v, scale.terms);
            for (t, far) in scale.terms.iter().zip(&d.1) {
                den += self.mean_part(t, *far);
            }
            Some(d)
        } else {
            for terms in scale.terms.chunks(CHUNK) {
                let (_, far) = Self::distances(v, terms);
                for (t, far) in terms.iter().zip(&far) {
                    den += self.mean_part(t, *far);
                }
            }
            None
        };
        if !(den.is_finite() && den > 0.0) {
            return None;
        }
        let inv_den = 1.0 / den;
        for terms in scale.terms.chunks(CHUNK) {
            let (near, far) = first.unwrap_or_else(|| Self::distances(v, terms));
            let mut w = [TermWeight::default(); CHUNK];
            for (k, t) in terms.iter().enumerate() {
                let dn = (near[k].sqrt() - self.grow).max(0.0);
                let share = if t.peak > 0.0 {
                    t.peak * (-0.5 * dn * dn / (t.sigma * t.sigma)).exp() * inv_den
                } else {
                    0.0
                };
                w[k] = TermWeight {
                    share,
                    distance: far[k].sqrt() + self.grow,
                    near: dn,
                };
            }
            f(terms, &w[..terms.len()]);
        }
        Some(den)
    }
}

#[cfg(test)]
mod tests {
    use super::{CellShape, U, density_floor};
    use crate::scale::{DensityScale, GaussianTerm};
    use ladybug_geometry::Point;

    fn close(got: f64, want: f64, rel: f64) -> bool {
        (got - want).abs() <= rel * want.abs()
    }

    /// Convex, counter-clockwise: an irregular pentagon away from the origin, a triangle
    /// and a thin quadrilateral (S/A large).
    fn cells() -> Vec<Vec<Point>> {
        let p = |x, y| Point::new(x, y);
        vec![
            vec![
                p(2.0, 1.0),
                p(3.5, 0.8),
                p(4.2, 2.1),
                p(3.0, 3.3),
                p(1.9, 2.4),
            ],
            vec![p(-0.3, -0.2), p(0.5, -0.1), p(0.1, 0.6)],
            vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 0.01), p(0.0, 0.012)],
        ]
    }

    /// The fan from `v_0`, as triangles of absolute coordinates.
    fn fan(v: &[Point]) -> Vec<[Point; 3]> {
        (1..v.len() - 1).map(|k| [v[0], v[k], v[k + 1]]).collect()
    }

    fn centroid(t: &[Point; 3]) -> Point {
        Point::new(
            (t[0].x + t[1].x + t[2].x) / 3.0,
            (t[0].y + t[1].y + t[2].y) / 3.0,
        )
    }

    #[test]
    fn u_is_the_unit_roundoff() {
        assert_eq!(U.to_bits(), 2f64.powi(-53).to_bits());
    }

    /// Every field against its definition, computed another way: the area by the shoelace
    /// formula over the polygon's edges (not the fan), the radius and mean square from
    /// absolute coordinates and the triangles' centroids. Rounding: coordinates ≤ 4.2 and
    /// areas ≥ 0.01, so the shoelace sum loses at most ~ε X² / A ≈ 4e-13 relative; 1e-12.
    #[test]
    fn cell_shape_is_its_definition() {
        for v in cells() {
            let s = CellShape::of(&v);
            let n = v.len();
            let x_max = v
                .iter()
                .fold(0.0f64, |m, p| m.max(p.x.abs()).max(p.y.abs()));
            assert_eq!(s.x_max.to_bits(), x_max.to_bits());
            let size = v.iter().map(|p| (p - v[0]).norm()).fold(0.0, f64::max);
            assert!(close(s.size, size, 1e-15), "{} vs {size}", s.size);
            let area = 0.5
                * (0..n)
                    .map(|i| {
                        let (a, b) = (v[i], v[(i + 1) % n]);
                        a.x * b.y - b.x * a.y
                    })
                    .sum::<f64>();
            assert!(close(s.area, area, 1e-12), "{} vs {area}", s.area);
            let tris = fan(&v);
            let cross: f64 = tris
                .iter()
                .map(|t| (t[1] - t[0]).norm() * (t[2] - t[0]).norm())
                .sum();
            assert!(
                close(s.cross_sum, cross, 1e-14),
                "{} vs {cross}",
                s.cross_sum
            );
            let radius = tris
                .iter()
                .flat_map(|t| t.map(|a| (a - centroid(t)).norm()))
                .fold(0.0, f64::max);
            assert!(close(s.radius, radius, 1e-12), "{} vs {radius}", s.radius);
            let mean_square = tris
                .iter()
                .map(|t| {
                    ((t[0] - t[1]).norm_squared()
                        + (t[1] - t[2]).norm_squared()
                        + (t[2] - t[0]).norm_squared())
                        / 36.0
                })
                .fold(0.0, f64::max);
            assert!(close(s.mean_square, mean_square, 1e-12));
            assert_eq!(s.triangles, n - 2);
        }
    }

    /// The floors are the formulas of their docs (and of spec/quadrature.md, "The floor"),
    /// from the shape's fields (checked above): the centroid's `u [(5 + 3·2^levels) X/h +
    /// 5 S/A + 7 + points/16]` and the adaptive rule's `2u [12 X h/A + 3·2^depth X/h +
    /// 5 S/A + 12 + pieces]`, to rounding of a few positive additions.
    #[test]
    fn floors_are_the_documented_formulas() {
        for v in cells() {
            let s = CellShape::of(&v);
            let (xh, sa) = (s.x_max / s.size, s.cross_sum / s.area);
            for levels in 0..4u32 {
                let tiling = f64::from(1 << levels);
                for points in [0usize, 49, 4000] {
                    let want =
                        U * ((5.0 + 3.0 * tiling) * xh + 5.0 * sa + 7.0 + points as f64 / 16.0);
                    let got = s.centroid_floor(levels, points);
                    assert!(
                        close(got, want, 1e-14),
                        "levels {levels}, points {points}: {got:e} vs {want:e}"
                    );
                    let want = 2.0
                        * U
                        * (12.0 * s.x_max * s.size / s.area
                            + 3.0 * tiling * xh
                            + 5.0 * sa
                            + 12.0
                            + points as f64);
                    let got = s.adaptive_floor(levels, points);
                    assert!(
                        close(got, want, 1e-14),
                        "depth {levels}, pieces {points}: {got:e} vs {want:e}"
                    );
                }
            }
        }
    }

    /// The density's part of the floor as its doc defines it, with the fan's centroids
    /// found here: `u Σ_j min(w_j, 1) (4.3 X (D_j + r)/σ_j² + 4 min((D_j + r)²/(2σ_j²),
    /// 745) + 1)`, where `D_j` (`d_j`) is the farthest (nearest) centroid's distance from
    /// `μ_j`, `r` the triangles' radius, and the share `w_j = peak_j e^{−d_j²/(2σ_j²)} /
    /// φ_low` with `φ_low = offset + Σ_j peak_j e^{−(D_j² + m)/(2σ_j²)}` (`m` the mean
    /// square radius; 0 for a zero peak). Three terms (one chunk, one of them of zero
    /// peak) and 21 (two chunks), with and without an offset. Rounding: exponentials and
    /// about 100 positive additions, 1e-12 relative.
    #[test]
    fn density_floor_is_its_definition() {
        for v in cells() {
            let s = CellShape::of(&v);
            let cs: Vec<Point> = fan(&v).iter().map(centroid).collect();
            for count in [3usize, 21] {
                let terms: Vec<GaussianTerm> = (0..count)
                    .map(|j| GaussianTerm {
                        mean: Point::new(0.37 * j as f64 - 1.0, 2.0 - 0.21 * j as f64),
                        sigma: 0.3 + 0.05 * (j % 7) as f64,
                        peak: if j == 1 { 0.0 } else { 1.0 + j as f64 },
                    })
                    .collect();
                for offset in [0.0, 0.2] {
                    let scale = DensityScale {
                        offset,
                        terms: &terms,
                    };
                    let dist = |t: &GaussianTerm| {
                        let d = cs.iter().map(|c| (c - t.mean).norm());
                        (
                            d.clone().fold(f64::INFINITY, f64::min),
                            d.fold(0.0, f64::max),
                        )
                    };
                    let low: f64 = offset
                        + terms
                            .iter()
                            .map(|t| {
                                let far = dist(t).1;
                                let z = (far * far + s.mean_square) / (2.0 * t.sigma * t.sigma);
                                t.peak * (-z).exp()
                            })
                            .sum::<f64>();
                    let want = U * terms
                        .iter()
                        .map(|t| {
                            let (near, far) = dist(t);
                            let share =
                                t.peak * (-near * near / (2.0 * t.sigma * t.sigma)).exp() / low;
                            let reach = far + s.radius;
                            let exponent = (reach * reach / (2.0 * t.sigma * t.sigma)).min(745.0);
                            share.min(1.0)
                                * (4.3 * s.x_max * reach / (t.sigma * t.sigma)
                                    + 4.0 * exponent
                                    + 1.0)
                        })
                        .sum::<f64>();
                    let got = density_floor(&v, &s, &scale);
                    assert!(want > 0.0);
                    assert!(
                        close(got, want, 1e-12),
                        "{count} terms, offset {offset}: {got:e} vs {want:e}"
                    );
                }
            }
        }
    }
}
