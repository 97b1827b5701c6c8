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
        // Plain multiply-add: `f64::mul_add` is a slow library call on targets built
        // without the FMA feature (the default x86-64 target).
        let d = x - self.point;
        self.normal.x * d.x + self.normal.y * d.y
    }
}

/// Clip the convex polygon `(src, src_labels)` (edge k runs from `src[k]` to `src[k+1]`
/// and carries `src_labels[k]`) by `plane`, writing the result to `dst`/`dst_labels`
/// (cleared first). New edges on the clip line carry `plane_label`. `values` is scratch
/// space for the signed values of the vertices.
///
/// Emitted points closer than `merge` to their neighbour are merged into it (the
/// surviving vertex takes the later edge's label), so no edge is shorter than `merge`
/// and edge directions stay meaningful.
///
/// Returns `false`, leaving `dst` untouched, when the polygon lies entirely inside the
/// half-plane (nothing to clip). Allocates only if `dst` must grow.
pub(crate) fn clip_convex<L: Copy>(
    (src, src_labels): (&[Point], &[L]),
    (plane, plane_label): (&HalfPlane, L),
    merge: f64,
    values: &mut Vec<f64>,
    (dst, dst_labels): (&mut Vec<Point>, &mut Vec<L>),
) -> bool {
    let n = src.len();
    debug_assert_eq!(n, src_labels.len());
    // Values of all vertices, and the quick accept (the common case for far candidates).
    values.resize(n, 0.0);
    let mut max_value = f64::NEG_INFINITY;
    // Bit k: vertex k is outside (for the first 64 vertices).
    let mut outside = 0u64;
    for (k, (slot, &v)) in values.iter_mut().zip(src).enumerate() {
        *slot = plane.value(v);
        max_value = max_value.max(*slot);
        outside |= u64::from(*slot > 0.0) << (k & 63);
    }
    if max_value <= 0.0 {
        return false;
    }
    // Outside vertices of a convex polygon form one cyclic run; find where it starts
    // and ends (an inside -> outside and an outside -> inside transition).
    let mut first_out = usize::MAX; // index s: vals[s-1] <= 0 < vals[s]
    let mut last_out = usize::MAX; // index e: vals[e] > 0 >= vals[e+1]
    let mut transitions = 0;
    if n <= 64 {
        // From the bit mask, without branches (which vertices are outside is
        // unpredictable): starts are outside vertices whose predecessor is inside, ends
        // outside vertices whose successor is inside.
        let full = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        let prev_out = ((outside << 1) | (outside >> (n - 1))) & full;
        let next_out = ((outside >> 1) | (outside << (n - 1))) & full;
        let starts = outside & !prev_out;
        let ends = outside & !next_out;
        transitions = starts.count_ones();
        if transitions == 1 {
            first_out = starts.trailing_zeros() as usize;
            last_out = ends.trailing_zeros() as usize;
        }
    } else {
        for k in 0..n {
            let prev = values[if k == 0 { n - 1 } else { k - 1 }];
            let cur = values[k];
            if prev <= 0.0 && cur > 0.0 {
                first_out = k;
                transitions += 1;
            }
            if prev > 0.0 && cur <= 0.0 {
                last_out = if k == 0 { n - 1 } else { k - 1 };
            }
        }
    }
    if transitions == 0 {
        // Some vertex is outside and none inside: the intersection is empty.
        dst.clear();
        dst_labels.clear();
        return true;
    }
    if transitions > 1 {
        // Rounding made the outside set non-contiguous (a nearly degenerate cut).
        clip_general(src, src_labels, values, plane_label, merge, dst, dst_labels);
        return true;
    }
    dst.clear();
    dst_labels.clear();
    let merge2 = merge * merge;
    let (s, e) = (first_out, last_out);
    let before_s = if s == 0 { n - 1 } else { s - 1 };
    let after_e = if e + 1 == n { 0 } else { e + 1 };
    // Inside run: after_e ..= before_s (cyclic). Copied element by element: the runs
    // are a handful of vertices, too short for a `memcpy` call to pay off.
    dst.reserve(n + 2);
    dst_labels.reserve(n + 2);
    let mut k = after_e;
    loop {
        dst.push(src[k]);
        dst_labels.push(src_labels[k]);
        if k == before_s {
            break;
        }
        k = if k + 1 == n { 0 } else { k + 1 };
    }
    // Entry point on edge (before_s -> s), then the clip edge, then the exit point on
    // edge (e -> after_e), which continues along edge e.
    let x_in = intersect(src[before_s], src[s], values[before_s], values[s]);
    let x_out = intersect(src[e], src[after_e], values[e], values[after_e]);
    let last = *dst.last().expect("the inside run is not empty");
    if (x_in - last).norm_squared() <= merge2 {
        *dst_labels.last_mut().expect("parallel") = plane_label;
    } else {
        dst.push(x_in);
        dst_labels.push(plane_label);
    }
    let last = *dst.last().expect("not empty");
    let first = dst[0];
    if (x_out - last).norm_squared() <= merge2 {
        // The clip edge is degenerate: the previous vertex continues along edge e.
        *dst_labels.last_mut().expect("parallel") = src_labels[e];
    } else if (x_out - first).norm_squared() > merge2 {
        dst.push(x_out);
        dst_labels.push(src_labels[e]);
    }
    true
}

/// The general Sutherland–Hodgman pass, for the rare cut where rounding makes the
/// outside vertices non-contiguous.
fn clip_general<L: Copy>(
    src: &[Point],
    src_labels: &[L],
    values: &[f64],
    plane_label: L,
    merge: f64,
    dst: &mut Vec<Point>,
    dst_labels: &mut Vec<L>,
) {
    let n = src.len();
    dst.clear();
    dst_labels.clear();
    let merge2 = merge * merge;
    let push = |x: Point, label: L, dst: &mut Vec<Point>, dst_labels: &mut Vec<L>| {
        if let Some(&last) = dst.last()
            && (x - last).norm_squared() <= merge2
        {
            // The edge from `last` to `x` is degenerate: `last` now starts x's edge.
            *dst_labels.last_mut().expect("labels parallel vertices") = label;
            return;
        }
        dst.push(x);
        dst_labels.push(label);
    };
    for k in 0..n {
        let k1 = if k + 1 == n { 0 } else { k + 1 };
        let (cur, next) = (src[k], src[k1]);
        let (s_cur, s_next) = (values[k], values[k1]);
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
                push(
                    intersect(cur, next, s_cur, s_next),
                    plane_label,
                    dst,
                    dst_labels,
                );
            }
        } else if inside_next && s_next < 0.0 {
            push(
                intersect(cur, next, s_cur, s_next),
                src_labels[k],
                dst,
                dst_labels,
            );
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::tests::pseudo_random;

    /// `n` vertices of a convex polygon: a regular n-gon around `c` with each vertex's
    /// angle jittered by up to a third of the step (so still strictly convex).
    fn jittered_polygon(n: usize, c: Point, radius: f64, jitter: &[Point]) -> Vec<Point> {
        let step = std::f64::consts::TAU / n as f64;
        (0..n)
            .map(|k| {
                let a = step * (k as f64 + (jitter[k].x - 0.5) * 0.66);
                c + Vector::new(a.cos(), a.sin()) * radius
            })
            .collect()
    }

    /// The one-pass clip's output depends on the polygon and the plane only, not on
    /// which vertex the input list starts at: it starts at the first inside vertex after
    /// the cut-off run, whatever the rotation of the input, so the same cell gives the
    /// same vertex list, hence the same bits of everything integrated over it (the fan
    /// of `crate::PolygonView` starts at vertex 0). Cuts with a vertex within 1e-9 of
    /// the line are skipped: only there may rounding make the outside run
    /// non-contiguous, and the general pass (which starts at the input's first inside
    /// vertex) take over. Checked for every rotation of 400 random polygons of 3-12
    /// vertices, against the unrotated input's result, bit for bit.
    #[test]
    fn one_pass_result_does_not_depend_on_the_input_rotation() {
        let mut checked = 0;
        for case in 0..400u64 {
            let n = 3 + (case % 10) as usize;
            let jitter = pseudo_random(n + 2, 2 * case + 1);
            let c = Point::new(jitter[n].x * 10.0 - 5.0, jitter[n].y * 10.0 - 5.0);
            let poly = jittered_polygon(n, c, 1.0 + jitter[n + 1].x, &jitter);
            // A line through a random point of the polygon's box, in a random direction.
            let ab = pseudo_random(2, 2 * case + 2);
            let a = std::f64::consts::TAU * ab[0].x;
            let plane = HalfPlane::new(
                Vector::new(a.cos(), a.sin()),
                c + Vector::new(ab[1].x - 0.5, ab[1].y - 0.5) * 2.0,
            );
            let values: Vec<f64> = poly.iter().map(|&v| plane.value(v)).collect();
            if values.iter().any(|v| v.abs() < 1e-9)
                || values.iter().all(|&v| v > 0.0)
                || values.iter().all(|&v| v <= 0.0)
            {
                continue;
            }
            let labels: Vec<usize> = (0..n).collect();
            let clip = |src: &[Point], src_labels: &[usize]| {
                let (mut dst, mut dst_labels, mut scratch) = (Vec::new(), Vec::new(), Vec::new());
                assert!(clip_convex(
                    (src, src_labels),
                    (&plane, usize::MAX),
                    1e-12,
                    &mut scratch,
                    (&mut dst, &mut dst_labels),
                ));
                (dst, dst_labels)
            };
            let reference = clip(&poly, &labels);
            assert!(
                reference.0.len() >= 3,
                "case {case}: a cut through the polygon"
            );
            for r in 1..n {
                let (mut p, mut l) = (poly.clone(), labels.clone());
                p.rotate_left(r);
                l.rotate_left(r);
                assert_eq!(clip(&p, &l), reference, "case {case}, input rotated by {r}");
            }
            checked += 1;
        }
        // Most random lines through the box cut the polygon: the test is not vacuous.
        assert!(
            checked >= 200,
            "only {checked} of 400 cases cut their polygon"
        );
    }
}
