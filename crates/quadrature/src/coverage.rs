//! The coverage quantities of one cell (paper eq. 1–4), from one pass of density evaluations.

use crate::{QuadratureError, Report, Rule, integrate};
use ladybug_geometry::{Point, PolygonView, Vector};

/// Mass, first moment, centroid and cost contribution of a cell `V_i` for a robot at `p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageMoments {
    /// `M_{V_i} = ∫_{V_i} φ(q) dq` (eq. 2).
    pub mass: f64,
    /// `L_{V_i} = ∫_{V_i} q φ(q) dq` (eq. 2).
    pub moment: Vector,
    /// `C_{V_i} = L_{V_i} / M_{V_i}` (eq. 3).
    pub centroid: Point,
    /// The cell's term of the cost (eq. 1): `∫_{V_i} ½ ‖q − p_i‖² φ(q) dq`.
    pub cost: f64,
    /// What the integration cost.
    pub report: Report,
}

impl CoverageMoments {
    /// The position error `e_i = C_{V_i} − p_i` (eq. 4).
    pub fn error(&self, p: Point) -> Vector {
        self.centroid - p
    }
}

/// The coverage moments of `cell` for a robot at `p` and density `phi`.
///
/// One evaluation of `phi` per quadrature point serves all four integrals. The moments
/// are accumulated about `p` (`∫ (q − p) φ` and `∫ ½‖q − p‖² φ`), which keeps them
/// accurate for cells far from the origin; `C = p + ∫ (q − p) φ / M`.
///
/// # Errors
/// [`QuadratureError::NonPositiveMass`] when `M` is not positive and finite, and any
/// error of [`integrate`].
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point};
/// use ladybug_quadrature::{Rule, coverage_moments};
/// let cell = ConvexPolygon::rectangle(0.0, 0.0, 2.0, 1.0).unwrap();
/// let m = coverage_moments(cell.view(), Point::new(0.0, 0.0), &Rule::default(), |_| 1.0).unwrap();
/// assert!((m.mass - 2.0).abs() < 1e-14);
/// assert!((m.centroid - Point::new(1.0, 0.5)).norm() < 1e-14);
/// // ½ ∫ (x² + y²) over [0,2]×[0,1] = ½ (8/3 + 2/3)
/// assert!((m.cost - 5.0 / 3.0).abs() < 1e-14);
/// ```
pub fn coverage_moments<F>(
    cell: PolygonView<'_>,
    p: Point,
    rule: &Rule,
    phi: F,
) -> Result<CoverageMoments, QuadratureError>
where
    F: Fn(Point) -> f64,
{
    let mut acc = [0.0; 4];
    let report = integrate(cell, rule, &mut acc, |q, w, out: &mut [f64]| {
        let d = q - p;
        let wf = w * phi(q);
        out[0] += wf;
        out[1] += wf * d.x;
        out[2] += wf * d.y;
        out[3] += 0.5 * wf * (d.x * d.x + d.y * d.y);
    })?;
    let mass = acc[0];
    if !(mass.is_finite() && mass > 0.0) {
        return Err(QuadratureError::NonPositiveMass { mass });
    }
    let first = Vector::new(acc[1], acc[2]);
    Ok(CoverageMoments {
        mass,
        moment: p.coords * mass + first,
        centroid: p + first / mass,
        cost: acc[3],
        report,
    })
}
