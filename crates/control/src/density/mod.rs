//! Sensory functions `φ: Q → R+` (the paper's sec. II), behind one trait.
//!
//! - [`gaussian`]: one Gaussian term and the paper's mixture (eq. 11);
//! - [`basis`]: the basis network `K(q)` and `φ = K(q)ᵀ a` (eq. 12, 35).

use crate::ControlError;
use crate::exp::exp_lanes;
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::{BATCH, DensityScale, PointBatch};
use std::f64::consts::PI;

mod basis;
mod gaussian;

pub use basis::{BasisDensity, BasisNetwork, ConstantTerm};
pub use gaussian::{Gaussian, GaussianMixture};

/// The per-cell cut-off of the batched evaluations, in widths σ: a Gaussian (or, for a
/// [`BasisNetwork`], one axis factor of it) whose centre is farther than `8σ` from the
/// cell's bounding box is below `exp(−32) ≈ 1.3·10⁻¹⁴` of its peak on the whole cell and
/// is skipped there: an absolute error of at most `w / (σ √(2π)) · exp(−32)` per skipped
/// term and point, i.e. `exp(−32)` relative to that term's peak. When skipping would leave
/// nothing (no constant term and every Gaussian far), nothing is skipped.
pub const CUTOFF_SIGMAS: f64 = 8.0;

/// `−1/(2σ²)`: the Gaussians' exponent is `d² · exponent_factor(σ)`.
#[inline(always)]
fn exponent_factor(sigma: f64) -> f64 {
    -0.5 / (sigma * sigma)
}

/// `1/(σ √(2π))`, the paper's normalisation (eq. 11, 35).
#[inline(always)]
fn normalisation(sigma: f64) -> f64 {
    1.0 / (sigma * (2.0 * PI).sqrt())
}

/// One axis's factors `exp((t − μ)² · (−1/(2σ²)))` at every lane, for each `(μ, σ)` not
/// marked `far` (those rows stay 0).
#[inline(always)]
fn axis_factors(
    factors: &[(f64, f64)],
    far: &[bool],
    coords: &[f64; BATCH],
    out: &mut [[f64; BATCH]],
) {
    for ((e, &(mu, s)), &far) in out.iter_mut().zip(factors).zip(far) {
        if !far {
            let c = exponent_factor(s);
            for (e, &t) in e.iter_mut().zip(coords) {
                let d = t - mu;
                *e = d * d * c;
            }
            exp_lanes(e);
        }
    }
}

/// Whether `[lo, hi]` is farther than `CUTOFF_SIGMAS · σ` from `mu`.
#[inline(always)]
fn far_1d(mu: f64, sigma: f64, lo: f64, hi: f64) -> bool {
    let d = (lo - mu).max(mu - hi);
    d > CUTOFF_SIGMAS * sigma
}

/// A sensory function `φ(q) > 0` on the region (the weighting of importance of points).
pub trait SensoryFunction: Send + Sync {
    /// `φ(q)`.
    fn value(&self, q: Point) -> f64;

    /// `φ` at every lane of a batch of quadrature points (the padding lanes included):
    /// `out[k] = φ(q_k)`, up to the documented cut-off of far terms ([`CUTOFF_SIGMAS`]).
    /// The same as [`SensoryFunction::values_chunk`] on one batch (which it calls).
    fn values(&self, batch: &PointBatch, out: &mut [f64; BATCH]) {
        self.values_chunk(std::slice::from_ref(batch), std::slice::from_mut(out));
    }

    /// `φ` at every lane of several batches of one cell (up to
    /// [`ladybug_quadrature::CHUNK`] per call from the controllers):
    /// `out[b][k] = φ(q_{b,k})` for `b < batches.len()` (`out` may be longer), up to the
    /// documented cut-off of far terms ([`CUTOFF_SIGMAS`]).
    ///
    /// Every quadrature rule of the controllers evaluates `φ` through this method, so it
    /// is required: there is no per-point default a wrapper could silently fall back to.
    /// The Gaussian densities compute it with vectorised exponentials, dispatched once per
    /// call to the active SIMD level ([`ladybug_quadrature::simd`]); a wrapper forwards it;
    /// a density with no batched form may call [`values_chunk_per_point`] explicitly.
    fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]);

    /// A rigorous lower bound of `φ` over the polygon and where it is attained (or
    /// approached), used to check strict positivity on Q. Required, like
    /// [`SensoryFunction::values`]: a sampled bound is valid only for functions whose
    /// minimum lies at the sampled points, so each density states its own.
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point);

    /// φ's length scales, for the accuracy-driven rule (`Rule::Auto`, resolved per cell
    /// by `Rule::for_cell`): φ as `offset + Σ_j peak_j exp(−‖q − μ_j‖²/(2σ_j²))`, or
    /// `None` when φ has no known length scale (then `auto` is the adaptive rule).
    /// Required, like [`SensoryFunction::values`], so that no wrapper can forget it.
    fn length_scales(&self) -> Option<DensityScale<'_>>;

    /// `Ok` if `φ` is strictly positive (and finite) on `q`.
    ///
    /// # Errors
    /// [`ControlError::NotPositive`] with the point and the bound.
    fn check_positive_on(&self, q: &ConvexPolygon) -> Result<(), ControlError> {
        let (bound, at) = self.lower_bound_on(q);
        if bound.is_finite() && bound > 0.0 {
            Ok(())
        } else {
            Err(ControlError::NotPositive {
                x: at.x,
                y: at.y,
                bound,
            })
        }
    }
}

/// `out[k] = f.value(q_k)` lane by lane: the per-point form of
/// [`SensoryFunction::values`], for densities that have no batched evaluation (a test's
/// polynomial, a user's closure). It is one call per point, so an implementation that
/// uses it says so explicitly; [`values_chunk_per_point`] is the same for a chunk.
pub fn values_per_point<F: SensoryFunction + ?Sized>(
    f: &F,
    batch: &PointBatch,
    out: &mut [f64; BATCH],
) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = f.value(batch.point(k));
    }
}

/// [`values_per_point`] for every batch of a chunk: the per-point form of
/// [`SensoryFunction::values_chunk`].
pub fn values_chunk_per_point<F: SensoryFunction + ?Sized>(
    f: &F,
    batches: &[PointBatch],
    out: &mut [[f64; BATCH]],
) {
    for (b, o) in batches.iter().zip(out.iter_mut()) {
        values_per_point(f, b, o);
    }
}
