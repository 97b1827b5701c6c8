//! The degree loop's test of the accuracy-driven rule ([`super::choose`]): whether a
//! rule of a given degree meets the tolerance, from the bound's sum and the cell's
//! round-off floor (`spec/quadrature.md`, "The choice").

use super::{Choice, MODEL_CONSTANT};
use crate::floor::U;
use crate::triangle_tables::xiao_gimbutas;

/// The degree loop's test at one level: whether the rule of a degree meets the tolerance
/// when the bound's sum `Σ_j w_j S_j(d)` is `bound`.
#[derive(Debug, Clone, Copy)]
pub(super) struct DegreeTest {
    pub(super) levels: u32,
    pub(super) per_triangle: usize,
    /// The floor without the points' part.
    pub(super) floor0: f64,
    pub(super) tolerance: f64,
}

impl DegreeTest {
    /// The rule's points and the choice when the estimate `3K·bound` (plus the floor, or
    /// within the floor when the tolerance is below it) meets the tolerance; `Some(None)`
    /// when it does not; `None` when there is no rule of that degree. The answer only
    /// goes from met to not met as `bound` grows (every step is a monotone rounding).
    pub(super) fn meets(&self, degree: u32, bound: f64) -> Option<Option<(usize, Choice)>> {
        // (Cheap test first: the floor only grows with the points.)
        if self.fails_before_points(bound) {
            return Some(None);
        }
        let estimate = estimate(bound);
        let points = self.per_triangle * xiao_gimbutas(degree)?.points.len();
        let floor = self.floor0 + U * points as f64 / 16.0;
        // Below the floor the truncation need only match the round-off.
        let at_floor = floor >= self.tolerance;
        let met = if at_floor {
            estimate <= floor
        } else {
            estimate + floor <= self.tolerance
        };
        Some(met.then_some((
            points,
            Choice {
                degree,
                levels: self.levels,
                estimate: estimate + floor,
                at_floor,
            },
        )))
    }

    /// Whether `bound` fails the test's first comparison, its estimate above both the
    /// tolerance and the floor without points (as every larger bound does, at any degree
    /// of this level).
    pub(super) fn fails_before_points(&self, bound: f64) -> bool {
        estimate(bound) > self.tolerance.max(self.floor0)
    }
}

/// The a-priori estimate `3K Σ_j w_j S_j(d)` from the bound's sum.
pub(super) fn estimate(bound: f64) -> f64 {
    3.0 * MODEL_CONSTANT * bound
}

/// The sum `Σ_j w_j S_j(d)` whose estimate is `tolerance`.
pub(super) fn target(tolerance: f64) -> f64 {
    tolerance / (3.0 * MODEL_CONSTANT)
}
