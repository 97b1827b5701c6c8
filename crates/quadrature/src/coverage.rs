//! The coverage quantities of one cell (paper eq. 1–4), from one pass of density evaluations.

use crate::simd::{self, Simd, WithSimd};
use crate::{
    BATCH, CHUNK, PointBatch, QuadratureError, Report, Rule, batch_dot, integrate,
    integrate_chunked_at,
};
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
    finish(p, acc, report)
}

#[inline(always)]
fn finish(p: Point, acc: [f64; 4], report: Report) -> Result<CoverageMoments, QuadratureError> {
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

/// [`coverage_moments`] with the density evaluated a chunk of batches at a time:
/// `phi(batches, out)` writes `φ` at every lane of `batches[b]` into `out[b]` (padding
/// included; the padding has weight 0), for up to [`CHUNK`] batches per call
/// ([`crate::integrate_chunked`]). Each batch's four sums are [`batch_dot`]s, added batch by
/// batch in order, so the result differs from [`coverage_moments`] by rounding only (same
/// points and weights), and does not depend on how the batches were chunked. Dispatched
/// once ([`simd::dispatch`]): the reduction runs at the active SIMD level; a `phi` that
/// is a dynamic call dispatches by itself, once per chunk.
///
/// # Errors
/// As [`coverage_moments`].
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point};
/// use ladybug_quadrature::{BATCH, PointBatch, Rule, coverage_moments_batched};
/// let cell = ConvexPolygon::rectangle(0.0, 0.0, 2.0, 1.0).unwrap();
/// let m = coverage_moments_batched(cell.view(), Point::new(0.0, 0.0), &Rule::default(),
///     |bs: &[PointBatch], out: &mut [[f64; BATCH]]| {
///         for (b, o) in bs.iter().zip(out) {
///             o.copy_from_slice(&b.x);
///         }
///     }).unwrap();
/// // ∫ x over [0,2]×[0,1] = 2, ∫ x² = 8/3
/// assert!((m.mass - 2.0).abs() < 1e-14 && (m.centroid.x - 4.0 / 3.0).abs() < 1e-14);
/// ```
pub fn coverage_moments_batched<F>(
    cell: PolygonView<'_>,
    p: Point,
    rule: &Rule,
    phi: F,
) -> Result<CoverageMoments, QuadratureError>
where
    F: FnMut(&[PointBatch], &mut [[f64; BATCH]]),
{
    struct Op<'a, 'c, F> {
        cell: PolygonView<'c>,
        p: Point,
        rule: &'a Rule,
        phi: F,
    }
    impl<F: FnMut(&[PointBatch], &mut [[f64; BATCH]])> WithSimd for Op<'_, '_, F> {
        type Output = Result<CoverageMoments, QuadratureError>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            coverage_moments_batched_at(simd, self.cell, self.p, self.rule, self.phi)
        }
    }
    simd::dispatch(Op { cell, p, rule, phi })
}

/// [`coverage_moments_batched`] for a caller that has already dispatched
/// ([`simd::dispatch`]; `simd` is its token): inlined, `phi` included, so the whole cell
/// runs at the caller's level. Same bits as [`coverage_moments_batched`].
///
/// # Errors
/// As [`coverage_moments`].
#[inline(always)]
pub fn coverage_moments_batched_at<S: Simd, F>(
    simd: S,
    cell: PolygonView<'_>,
    p: Point,
    rule: &Rule,
    mut phi: F,
) -> Result<CoverageMoments, QuadratureError>
where
    F: FnMut(&[PointBatch], &mut [[f64; BATCH]]),
{
    let mut acc = [0.0; 4];
    let mut values = [[0.0; BATCH]; CHUNK];
    let report = integrate_chunked_at(
        simd,
        cell,
        rule,
        &mut acc,
        #[inline(always)]
        |batches, out: &mut [f64]| {
            let values = &mut values[..batches.len()];
            phi(batches, values);
            for (b, f) in batches.iter().zip(values.iter()) {
                let (mut wf, mut dx, mut dy, mut half_d2) =
                    ([0.0; BATCH], [0.0; BATCH], [0.0; BATCH], [0.0; BATCH]);
                for k in 0..BATCH {
                    wf[k] = b.w[k] * f[k];
                    dx[k] = b.x[k] - p.x;
                    dy[k] = b.y[k] - p.y;
                    half_d2[k] = 0.5 * (dx[k] * dx[k] + dy[k] * dy[k]);
                }
                out[0] += batch_dot(&wf, &[1.0; BATCH]);
                out[1] += batch_dot(&wf, &dx);
                out[2] += batch_dot(&wf, &dy);
                out[3] += batch_dot(&wf, &half_d2);
            }
        },
    )?;
    finish(p, acc, report)
}
