//! Sutherland–Hodgman clipping specialised to a convex polygon and one half-plane,
//! with a label carried on every edge (which half-plane made it).
//!
//! For a convex input the intersection with a half-plane is convex and the boundary
//! crosses the clip line at most twice, so one pass over the vertices suffices.

use crate::{Point, Vector};

/// The closed half-plane `{ x : normal · (x - point) <= 0 }`.
///
/// Stored as a normal and a point on the line (not `normal · x <= c`) so that the
/// value `normal · (x - point)` is computed from differences of nearby points, which
/// keeps relative accuracy for regions far from the origin or of extreme size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    /// Outward normal: the half-plane is where `normal · (x - point)` is not positive.
    pub normal: Vector,
    /// A point on the bounding line.
    pub point: Point,
}

impl HalfPlane {
    /// The half-plane through `point` with outward `normal`.
    pub fn new(normal: Vector, point: Point) -> Self {
        Self { normal, point }
    }

    /// The points at least as close to `p` as to `q`: the half-plane bounded by their
    /// perpendicular bisector, `(q - p) · (x - (p + q)/2) <= 0`, that is `|x - p| <= |x - q|`.
    pub fn bisector(p: Point, q: Point) -> Self {
        Self {
            normal: q - p,
            point: Point::from((p.coords + q.coords) * 0.5),
        }
    }

    /// Signed value `normal · (x - point)`: negative inside, zero on the line, positive outside.
    #[inline]
    pub fn value(&self, x: Point) -> f64 {
        let d = x - self.point;
        self.normal.x.mul_add(d.x, self.normal.y * d.y)
    }
}

/// Clip the convex polygon `(src, src_labels)` (edge k runs from `src[k]` to `src[k+1]`
/// and carries `src_labels[k]`) by `plane`, writing the result to `dst`/`dst_labels`
/// (cleared first). New edges on the clip line carry `plane_label`.
///
/// Emitted points closer than `merge` to the previously emitted point are merged into
/// it (the surviving vertex takes the later edge's label), so no edge is shorter than
/// `merge` and edge directions stay meaningful.
///
/// Returns `false`, leaving `dst` untouched, when the polygon lies entirely inside the
/// half-plane (nothing to clip). Allocates only if `dst` must grow.
pub(crate) fn clip_convex<L: Copy>(
    src: &[Point],
    src_labels: &[L],
    plane: &HalfPlane,
    plane_label: L,
    merge: f64,
    dst: &mut Vec<Point>,
    dst_labels: &mut Vec<L>,
) -> bool {
    let n = src.len();
    debug_assert_eq!(n, src_labels.len());
    // Quick accept: the whole polygon is inside.
    if src.iter().all(|&v| plane.value(v) <= 0.0) {
        return false;
    }
    dst.clear();
    dst_labels.clear();
    let merge2 = merge * merge;
    let push = |x: Point, label: L, dst: &mut Vec<Point>, dst_labels: &mut Vec<L>| {
        if let Some(&last) = dst.last() {
            if (x - last).norm_squared() <= merge2 {
                // The edge from `last` to `x` is degenerate: `last` now starts x's edge.
                *dst_labels.last_mut().expect("labels parallel vertices") = label;
                return;
            }
        }
        dst.push(x);
        dst_labels.push(label);
    };
    let mut s_cur = plane.value(src[0]);
    for k in 0..n {
        let cur = src[k];
        let next = src[(k + 1) % n];
        let s_next = if k + 1 == n {
            plane.value(src[0])
        } else {
            plane.value(next)
        };
        let inside_cur = s_cur <= 0.0;
        let inside_next = s_next <= 0.0;
        if inside_cur {
            // A vertex exactly on the line whose successor is outside starts the clip edge.
            let label = if !inside_next && s_cur >= 0.0 {
                plane_label
            } else {
                src_labels[k]
            };
            push(cur, label, dst, dst_labels);
            if !inside_next && s_cur < 0.0 {
                push(intersect(cur, next, s_cur, s_next), plane_label, dst, dst_labels);
            }
        } else if inside_next && s_next < 0.0 {
            push(intersect(cur, next, s_cur, s_next), src_labels[k], dst, dst_labels);
        }
        s_cur = s_next;
    }
    // Close the loop: a last vertex that duplicates the first is dropped.
    if dst.len() >= 2 {
        let first = dst[0];
        let last = *dst.last().expect("len >= 2");
        if (last - first).norm_squared() <= merge2 {
            dst.pop();
            dst_labels.pop();
        }
    }
    true
}

/// The point where segment `a -> b` crosses the line, given the signed values at its
/// ends (of opposite strict signs). Interpolates from the end nearer the line.
#[inline]
fn intersect(a: Point, b: Point, sa: f64, sb: f64) -> Point {
    if sa.abs() <= sb.abs() {
        a + (b - a) * (sa / (sa - sb))
    } else {
        b + (a - b) * (sb / (sb - sa))
    }
}
