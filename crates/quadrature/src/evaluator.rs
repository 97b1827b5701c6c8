//! How a rule evaluates one triangle, and what the rules need from an integrand: the
//! interfaces between the integrands (per point or batched, `rules`, `batched`), the
//! adaptive subdivision (`adaptive`) and the accuracy-driven rule (`auto`), which all
//! depend on them and on nothing of each other's.

use crate::triangle_tables::TriangleRule;
use ladybug_geometry::Point;

/// How the adaptive rule evaluates one triangle: `with_abs(rule, tri, acc, abs)` adds the
/// rule's integral to `acc` and a measure of `∫|f|` to `abs`; `plain(rule, tri, acc)` adds
/// the integral only.
pub(crate) trait TriangleEvaluator {
    fn with_abs(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64], abs: &mut [f64]);
    fn plain(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64]);
}

/// What the rules need from an integrand: one tabulated triangle, and the points of the
/// paper's grid.
pub(crate) trait Integrand: TriangleEvaluator {
    /// Add the integral of one triangle by `t` to `out`.
    fn triangle(
        &mut self,
        t: &TriangleRule,
        tri: [Point; 3],
        bounds: (Point, Point),
        out: &mut [f64],
    );
    /// Add the integral over the fan of `v` (triangles `(v0, vk, vk+1)`) by `t`.
    fn fan(&mut self, t: &TriangleRule, v: &[Point], bounds: (Point, Point), out: &mut [f64]) {
        for k in 1..v.len() - 1 {
            self.triangle(t, [v[0], v[k], v[k + 1]], bounds, out);
        }
    }
    /// Add `Σ w f(q)` over the listed points.
    fn points(
        &mut self,
        pts: &mut dyn Iterator<Item = (Point, f64)>,
        bounds: (Point, Point),
        out: &mut [f64],
    );
    /// The cell's bounding box, for the adaptive route's triangles.
    fn set_bounds(&mut self, bounds: (Point, Point));
    /// Hand over whatever is still buffered (the chunked batched route); `run` calls it
    /// once the rule's points are all out.
    #[inline(always)]
    fn finish(&mut self, out: &mut [f64]) {
        let _ = out;
    }
}
