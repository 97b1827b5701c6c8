//! How a rule evaluates one triangle: the interface between the integrands (per point or
//! batched, `rules`) and the adaptive subdivision (`adaptive`), which both depend on.

use crate::triangle_tables::TriangleRule;
use ladybug_geometry::Point;

/// How the adaptive rule evaluates one triangle: `with_abs(rule, tri, acc, abs)` adds the
/// rule's integral to `acc` and a measure of `∫|f|` to `abs`; `plain(rule, tri, acc)` adds
/// the integral only.
pub(crate) trait TriangleEvaluator {
    fn with_abs(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64], abs: &mut [f64]);
    fn plain(&mut self, t: &TriangleRule, tri: [Point; 3], acc: &mut [f64]);
}
