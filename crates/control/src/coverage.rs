//! Coverage quantities per robot (eq. 2–4) and the cost H(P) (eq. 1).

use crate::{ControlError, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point, PolygonView, TasksOf, Vector, VoronoiPartition};
use ladybug_quadrature::{QuadratureError, Rule, coverage_moments_batched};

/// The coverage quantities of one robot's cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellCoverage {
    /// `M_{V_i} = ∫_{V_i} φ` (eq. 2).
    pub mass: f64,
    /// `L_{V_i} = ∫_{V_i} q φ` (eq. 2).
    pub moment: Vector,
    /// `C_{V_i} = L_{V_i} / M_{V_i}` (eq. 3).
    pub centroid: Point,
    /// `e_i = C_{V_i} − p_i` (eq. 4).
    pub error: Vector,
    /// `∫_{V_i} ½ ‖q − p_i‖² φ`, the cell's term of H (eq. 1).
    pub cost: f64,
    /// Density evaluations spent.
    pub evaluations: usize,
}

/// Robot i's coverage quantities from its own cell and position only (the density
/// evaluated a chunk of batches of quadrature points at a time,
/// [`SensoryFunction::values_chunk`]; the reduction dispatched once per cell, the density
/// once per chunk, to the active SIMD level).
///
/// `Rule::Auto` (and the adaptive rule's floor) is resolved for this cell from
/// [`SensoryFunction::length_scales`] (`Rule::for_cell`).
///
/// # Errors
/// [`QuadratureError`] when the integrals fail (e.g. zero mass).
pub fn cell_coverage(
    cell: PolygonView<'_>,
    position: Point,
    phi: &dyn SensoryFunction,
    rule: &Rule,
) -> Result<CellCoverage, QuadratureError> {
    let rule = rule.for_cell(cell, phi.length_scales().as_ref());
    let m = coverage_moments_batched(cell, position, &rule, |b, out| phi.values_chunk(b, out))?;
    Ok(CellCoverage {
        mass: m.mass,
        moment: m.moment,
        centroid: m.centroid,
        error: m.centroid - position,
        cost: m.cost,
        evaluations: m.report.evaluations,
    })
}

/// Every robot's coverage quantities for a computed partition, into `out` (reused), and
/// the cost `H(P) = Σ_i ∫_{V_i} ½ ‖q − p_i‖² φ(q) dq` (eq. 1).
///
/// The cells are integrated in parallel (rayon's global pool, at least 64 cells per
/// task, as the network's step) and `H` summed in robot order, so the
/// result is the same, bit for bit, for any number of threads.
///
/// # Errors
/// [`ControlError::Quadrature`] naming the first robot (in index order) whose cell fails.
pub fn network_coverage(
    partition: &VoronoiPartition,
    phi: &dyn SensoryFunction,
    rule: &Rule,
    out: &mut Vec<CellCoverage>,
) -> Result<f64, ControlError> {
    use rayon::prelude::*;
    let generators = partition.generators();
    let results: Vec<Result<CellCoverage, QuadratureError>> = generators
        .par_iter()
        .enumerate()
        .small_tasks_of(
            crate::network::ROBOTS_PER_CELL_TASK,
            crate::network::MIN_ROBOTS_PER_TASK,
        )
        .map(|(i, &p)| cell_coverage(partition.cell(i), p, phi, rule))
        .collect();
    out.clear();
    out.reserve(results.len());
    let mut cost = 0.0;
    for (i, r) in results.into_iter().enumerate() {
        let c = r.map_err(|source| ControlError::Quadrature { robot: i, source })?;
        cost += c.cost;
        out.push(c);
    }
    Ok(cost)
}

/// The coverage cost `H(P)` (eq. 1) of robots at `positions` in `region`.
///
/// # Errors
/// [`ControlError::Geometry`] for an invalid configuration, [`ControlError::Quadrature`].
pub fn coverage_cost(
    region: &ConvexPolygon,
    positions: &[Point],
    phi: &dyn SensoryFunction,
    rule: &Rule,
) -> Result<f64, ControlError> {
    let v = VoronoiPartition::new(region, positions)?;
    let mut scratch = Vec::with_capacity(positions.len());
    network_coverage(&v, phi, rule, &mut scratch)
}
