//! Adaptive subdivision of the fan's triangles until a relative tolerance is met.

use crate::QuadratureError;
use crate::evaluator::TriangleEvaluator;
use crate::floor::CellShape;
use crate::report::Report;
use crate::triangle_tables::xiao_gimbutas;
use ladybug_geometry::{Point, PolygonView};

/// Lower and higher degree of the adaptive rule's error estimate: each triangle is
/// integrated by both, the difference estimates the error of the lower one (so the
/// estimate is pessimistic for the returned, higher-degree value). 25 + 49 points.
pub const ADAPTIVE_DEGREES: (u32, u32) = (10, 15);

struct Piece {
    tri: [Point; 3],
    /// Offset of this piece's data in the flat buffers (`dim` values each).
    slot: usize,
    /// How often the fan triangle it came from was split.
    depth: u32,
}

/// See [`crate::Rule::Adaptive`]. Allocates its working lists once per call (not per
/// point).
///
/// The goal per component is `max(tolerance, floor)` relative to `∫|f_c|`, where the
/// floor is the cell's round-off floor (`CellShape::adaptive_floor`, growing with the
/// pieces' depth and count) plus `density_floor` (the density's part, when the caller
/// knows it; 0 otherwise): below the floor no subdivision can help, so the rule stops
/// there and says so (`Report::at_floor`) instead of exhausting its budget.
///
/// Inlined, so that the batched route runs at its caller's SIMD level.
#[inline(always)]
pub(crate) fn integrate<E: TriangleEvaluator>(
    cell: PolygonView<'_>,
    tolerance: f64,
    max_evaluations: usize,
    density_floor: f64,
    out: &mut [f64],
    f: &mut E,
) -> Result<Report, QuadratureError> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(QuadratureError::InvalidTolerance { tolerance });
    }
    let low = xiao_gimbutas(ADAPTIVE_DEGREES.0).expect("tabulated");
    let high = xiao_gimbutas(ADAPTIVE_DEGREES.1).expect("tabulated");
    let dim = out.len();
    let per_piece = low.points.len() + high.points.len();
    // Flat per-piece data: high-rule integral, |high − low|, and ∫|f| (high rule).
    let mut value: Vec<f64> = Vec::new();
    let mut diff: Vec<f64> = Vec::new();
    let mut magnitude: Vec<f64> = Vec::new();
    let mut low_sum = vec![0.0; dim];
    let mut pieces: Vec<Piece> = Vec::new();
    let mut free: Vec<usize> = Vec::new();
    let mut evaluations = 0;

    let mut evaluate = |tri: [Point; 3],
                        value: &mut Vec<f64>,
                        diff: &mut Vec<f64>,
                        magnitude: &mut Vec<f64>,
                        free: &mut Vec<usize>|
     -> usize {
        let slot = free.pop().unwrap_or_else(|| {
            let s = value.len();
            value.resize(s + dim, 0.0);
            diff.resize(s + dim, 0.0);
            magnitude.resize(s + dim, 0.0);
            s
        });
        let (hi, di, ma) = (
            &mut value[slot..slot + dim],
            &mut diff[slot..slot + dim],
            &mut magnitude[slot..slot + dim],
        );
        hi.fill(0.0);
        ma.fill(0.0);
        f.with_abs(high, tri, hi, ma);
        low_sum.fill(0.0);
        f.plain(low, tri, &mut low_sum);
        for c in 0..dim {
            di[c] = (hi[c] - low_sum[c]).abs();
        }
        slot
    };

    let v = cell.vertices();
    for k in 1..v.len() - 1 {
        let tri = [v[0], v[k], v[k + 1]];
        let slot = evaluate(tri, &mut value, &mut diff, &mut magnitude, &mut free);
        pieces.push(Piece {
            tri,
            slot,
            depth: 0,
        });
        evaluations += per_piece;
    }
    let shape = CellShape::of(v);
    let mut depth = 0;
    loop {
        let goal = tolerance.max(shape.adaptive_floor(depth, pieces.len()) + density_floor);
        // Totals per component.
        let mut estimate: f64 = 0.0;
        let mut worst = (0usize, -1.0f64);
        for c in 0..dim {
            let (mut err, mut mag) = (0.0, 0.0);
            for p in &pieces {
                err += diff[p.slot + c];
                mag += magnitude[p.slot + c];
            }
            let rel = if mag > 0.0 { err / mag } else { 0.0 };
            estimate = estimate.max(rel);
            if rel > goal {
                for (idx, p) in pieces.iter().enumerate() {
                    let share = diff[p.slot + c] / mag;
                    if share > worst.1 {
                        worst = (idx, share);
                    }
                }
            }
        }
        if estimate <= goal {
            out.fill(0.0);
            for p in &pieces {
                for c in 0..dim {
                    out[c] += value[p.slot + c];
                }
            }
            // At the floor the measured difference is round-off noise, which the error
            // of the returned sums can match: report the floor, a bound of that noise.
            let at_floor = estimate > tolerance;
            return Ok(Report {
                evaluations,
                error_estimate: Some(if at_floor { goal } else { estimate }),
                at_floor,
            });
        }
        if evaluations + 4 * per_piece > max_evaluations {
            return Err(QuadratureError::ToleranceNotMet {
                tolerance,
                evaluations,
                estimate,
            });
        }
        let Piece {
            tri: [a, b, c],
            slot,
            depth: parent,
        } = pieces.swap_remove(worst.0);
        depth = depth.max(parent + 1);
        free.push(slot);
        let (ab, bc, ca) = (
            Point::from((a.coords + b.coords) * 0.5),
            Point::from((b.coords + c.coords) * 0.5),
            Point::from((c.coords + a.coords) * 0.5),
        );
        for tri in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
            let slot = evaluate(tri, &mut value, &mut diff, &mut magnitude, &mut free);
            pieces.push(Piece {
                tri,
                slot,
                depth: parent + 1,
            });
        }
        evaluations += 4 * per_piece;
    }
}
