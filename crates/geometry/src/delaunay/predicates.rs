//! Exact geometric predicates behind floating-point filters (Shewchuk's filters; then
//! integer arithmetic where the coordinates allow it, [`super::exact`], else Shewchuk's
//! adaptive tests through `robust`) and the order-free circumcentre.

use super::exact::{incircle_sign, orient_sign};
use crate::Point;
use robust::{Coord, incircle, orient2d};

#[inline]
pub(super) fn coord(p: Point) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Exact orientation: positive if `c` is left of `a -> b` (only the sign is meaningful).
/// Shewchuk's filter first (tested on the magnitude, a predictable branch, not on the
/// sign), then the exact integer test, or the exact adaptive one where the coordinates
/// span too many bits for it.
#[inline]
pub(super) fn orient(a: Point, b: Point, c: Point) -> f64 {
    const CCW_BOUND: f64 = (3.0 + 16.0 * f64::EPSILON * 0.5) * f64::EPSILON * 0.5;
    let left = (a.x - c.x) * (b.y - c.y);
    let right = (a.y - c.y) * (b.x - c.x);
    let det = left - right;
    if det.abs() > CCW_BOUND * (left.abs() + right.abs()) {
        det
    } else {
        orient_sign([a.x, a.y], [b.x, b.y], [c.x, c.y])
            .map_or_else(|| orient2d(coord(a), coord(b), coord(c)), f64::from)
    }
}

/// Whether `d` is strictly inside the circle through the counter-clockwise `a, b, c`:
/// Shewchuk's floating-point filter (the bound of `robust::incircle`), and an exact test
/// only when the filter cannot decide: in integers where the coordinates allow it (the
/// degenerate inputs: lattices, circles, lines), else Shewchuk's adaptive one.
#[inline]
pub(super) fn in_circle(a: Point, b: Point, c: Point, d: Point) -> bool {
    const ICC_ERRBOUND_A: f64 = (10.0 + 96.0 * f64::EPSILON * 0.5) * f64::EPSILON * 0.5;
    let (adx, ady) = (a.x - d.x, a.y - d.y);
    let (bdx, bdy) = (b.x - d.x, b.y - d.y);
    let (cdx, cdy) = (c.x - d.x, c.y - d.y);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let alift = adx * adx + ady * ady;
    let blift = bdx * bdx + bdy * bdy;
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    if det.abs() > ICC_ERRBOUND_A * permanent {
        det > 0.0
    } else {
        in_circle_exact(a, b, c, d)
    }
}

/// The exact in-circle test, for when the filter failed (kept out of line: rare).
#[inline(never)]
fn in_circle_exact(a: Point, b: Point, c: Point, d: Point) -> bool {
    match incircle_sign([a.x, a.y], [b.x, b.y], [c.x, c.y], [d.x, d.y]) {
        Some(s) => s > 0,
        None => incircle(coord(a), coord(b), coord(c), coord(d)) > 0.0,
    }
}

/// The circumcentre of a triangle, computed relative to the vertex opposite its longest
/// edge (the largest angle: the two edges it spans are the shortest, which minimises the
/// rounding of the cross product). The result depends on the three positions only, not
/// on their order: squared edge lengths are symmetric, ties go to the lexicographically
/// smaller vertex, and swapping the other two vertices negates numerator and
/// denominator exactly.
#[cfg(test)]
pub(crate) fn circumcentre(p0: Point, p1: Point, p2: Point) -> Point {
    circumcentre_checked(p0, p1, p2).0
}

/// [`circumcentre`], with the squared length of the shortest edge and whether the
/// triangle is certainly counter-clockwise (the cross product it computes, relative to
/// a vertex of the cyclic order, is positive beyond its rounding bound).
#[inline]
pub(super) fn circumcentre_checked(p0: Point, p1: Point, p2: Point) -> (Point, f64, bool) {
    const CCW_BOUND: f64 = 3.330_669_073_875_471_6e-16;
    let l0 = (p1 - p2).norm_squared();
    let l1 = (p2 - p0).norm_squared();
    let l2 = (p0 - p1).norm_squared();
    // The vertex opposite the longest edge; with tied lengths (rare: isoceles
    // triangles), the lexicographically smaller vertex. Indexing and selects rather than
    // branches: which edge is longest is unpredictable.
    let pts = [p0, p1, p2, p0, p1];
    let lens = [l0, l1, l2];
    let tied = (l0.to_bits() == l1.to_bits())
        | (l1.to_bits() == l2.to_bits())
        | (l0.to_bits() == l2.to_bits());
    let k = if tied {
        let before = |lx: f64, x: Point, ly: f64, y: Point| {
            lx.total_cmp(&ly)
                .then(y.x.total_cmp(&x.x))
                .then(y.y.total_cmp(&x.y))
                .is_gt()
        };
        let kf = usize::from(!before(l0, p0, l1, p1));
        if before(lens[kf], pts[kf], l2, p2) {
            kf
        } else {
            2
        }
    } else {
        let kf = usize::from(l1 > l0);
        if l2 > lens[kf] { 2 } else { kf }
    };
    // (a, b, c) is the cyclic rotation of (p0, p1, p2) that starts at vertex k, so the
    // orientation is kept.
    let (a, b, c) = (pts[k], pts[k + 1], pts[k + 2]);
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let bl = bx * bx + by * by;
    let cl = cx * cx + cy * cy;
    let (left, right) = (bx * cy, by * cx);
    let cross = left - right;
    let s = 0.5 / cross;
    let centre = Point::new(a.x + (cy * bl - by * cl) * s, a.y + (bx * cl - cx * bl) * s);
    (
        centre,
        l0.min(l1).min(l2),
        cross > CCW_BOUND * (left.abs() + right.abs()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcentre_is_equidistant_and_order_free() {
        let (a, b, c) = (
            Point::new(0.1, 0.2),
            Point::new(0.9, 0.3),
            Point::new(0.4, 0.8),
        );
        let o = circumcentre(a, b, c);
        let (ra, rb, rc) = ((o - a).norm(), (o - b).norm(), (o - c).norm());
        assert!((ra - rb).abs() < 1e-15 && (ra - rc).abs() < 1e-15);
        for (x, y, z) in [
            (a, b, c),
            (a, c, b),
            (b, a, c),
            (b, c, a),
            (c, a, b),
            (c, b, a),
        ] {
            let p = circumcentre(x, y, z);
            assert_eq!(
                (p.x.to_bits(), p.y.to_bits()),
                (o.x.to_bits(), o.y.to_bits())
            );
        }
        // Isoceles (tied edge lengths) too.
        let (a, b, c) = (
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(0.5, 0.7),
        );
        let o = circumcentre(a, b, c);
        for (x, y, z) in [
            (a, b, c),
            (a, c, b),
            (b, a, c),
            (b, c, a),
            (c, a, b),
            (c, b, a),
        ] {
            let p = circumcentre(x, y, z);
            assert_eq!(
                (p.x.to_bits(), p.y.to_bits()),
                (o.x.to_bits(), o.y.to_bits())
            );
        }
    }

    /// The filtered `in_circle` against Shewchuk's adaptive exact `incircle` (the
    /// `robust` crate, an independent implementation) where the filter is stressed:
    /// four points rounded from one circle (so nearly cocircular, the determinant at
    /// the level of its own rounding), three of them bunched on a short arc near `d`
    /// (arcs of 1e-4 to 1e-1 radians) and one across, so the third term of the permanent
    /// dominates the error bound. 20000 circles over scales 1e-3 to 1e3, each twice:
    /// anywhere, and with `d` at the circle's lowest point on the x axis, `(r cos(-π/2),
    /// 0)`, whose x is 6e-17 r, so that the coordinates span too many binary orders for
    /// the integer exact test and an undecided filter falls through to the adaptive one.
    /// The filter may answer only when its sign is certain, so every answer must be the
    /// exact one.
    #[test]
    fn in_circle_is_exact_on_nearly_cocircular_points() {
        let r = crate::delaunay::tests::pseudo_random(40000, 3);
        for (k, w) in r.chunks_exact(2).enumerate() {
            let scale = 10f64.powf(6.0 * w[0].x - 3.0);
            let spread = 10f64.powf(-4.0 + 3.0 * w[1].y);
            let radius = scale * (0.1 + w[1].x);
            let anywhere = (
                Point::new(w[0].y - 0.5, w[1].x - 0.5) * scale,
                std::f64::consts::TAU * ((k as f64 * 0.618_033_988_75) % 1.0),
            );
            let lowest = (
                Point::new(0.0, radius),
                -std::f64::consts::FRAC_PI_2 - 2.0 * spread,
            );
            for (centre, start) in [anywhere, lowest] {
                // a, b, c counter-clockwise: c across the circle, a and b just before d.
                let on = |t: f64| centre + crate::Vector::new(t.cos(), t.sin()) * radius;
                let (a, b, d) = (on(start), on(start + spread), on(start + 2.0 * spread));
                let c = on(start + std::f64::consts::PI + spread);
                let exact = incircle(coord(a), coord(b), coord(c), coord(d)) > 0.0;
                assert_eq!(
                    in_circle(a, b, c, d),
                    exact,
                    "circle {k}: {a:?} {b:?} {c:?} {d:?}"
                );
            }
        }
    }
}
