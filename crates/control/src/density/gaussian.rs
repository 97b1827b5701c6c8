//! One Gaussian term and the paper's mixture of them (eq. 11).

use super::{CUTOFF_SIGMAS, SensoryFunction, exponent_factor, normalisation};
use crate::ControlError;
use crate::error::{non_negative, positive};
use crate::exp::{exp, exp_lanes};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::simd::{self, Simd, WithSimd};
use ladybug_quadrature::{BATCH, DensityScale, GaussianTerm, PointBatch};

/// One Gaussian term `w / (σ √(2π)) exp(−‖q − μ‖² / (2σ²))`, with the paper's (1-D)
/// normalisation exactly as printed in eq. 11 and eq. 35.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian {
    /// Centre μ.
    pub mean: Point,
    /// Width σ > 0.
    pub sigma: f64,
    /// Weight w ≥ 0.
    pub weight: f64,
}

impl Gaussian {
    /// `exp(−‖q − μ‖² / (2σ²)) / (σ √(2π))`, without the weight, evaluated as
    /// `exp(‖q − μ‖² · c) · n` with `c = −1/(2σ²)` and `n = 1/(σ √(2π))` (no division per
    /// point) and this crate's [`exp`](crate::exp), as every density here.
    #[inline]
    pub fn basis(&self, q: Point) -> f64 {
        let (dx, dy) = (q.x - self.mean.x, q.y - self.mean.y);
        exp((dx * dx + dy * dy) * exponent_factor(self.sigma)) * normalisation(self.sigma)
    }

    /// [`Gaussian::basis`] at every lane of a batch (the same bits lane by lane).
    #[inline(always)]
    pub(super) fn basis_batch(&self, b: &PointBatch, out: &mut [f64; BATCH]) {
        let c = exponent_factor(self.sigma);
        for ((o, &x), &y) in out.iter_mut().zip(&b.x).zip(&b.y) {
            let (dx, dy) = (x - self.mean.x, y - self.mean.y);
            *o = (dx * dx + dy * dy) * c;
        }
        exp_lanes(out);
        let n = normalisation(self.sigma);
        for o in out.iter_mut() {
            *o *= n;
        }
    }

    /// Whether the batch's bounding box is farther than the cut-off from the centre.
    #[inline(always)]
    pub(super) fn far_from(&self, (lo, hi): (Point, Point)) -> bool {
        let dx = (lo.x - self.mean.x).max(self.mean.x - hi.x).max(0.0);
        let dy = (lo.y - self.mean.y).max(self.mean.y - hi.y).max(0.0);
        let r = CUTOFF_SIGMAS * self.sigma;
        dx * dx + dy * dy > r * r
    }

    /// This term as the accuracy-driven rule sees it: peak `w / (σ √(2π))`.
    pub(super) fn term(&self) -> GaussianTerm {
        GaussianTerm {
            mean: self.mean,
            sigma: self.sigma,
            peak: self.weight * normalisation(self.sigma),
        }
    }

    pub(super) fn validate(&self, index: usize) -> Result<(), ControlError> {
        let _ = index;
        if !(self.mean.x.is_finite() && self.mean.y.is_finite()) {
            return Err(ControlError::InvalidParameter {
                name: "gaussian mean",
                requirement: "finite",
                value: if self.mean.x.is_finite() {
                    self.mean.y
                } else {
                    self.mean.x
                },
            });
        }
        positive("gaussian sigma", self.sigma)?;
        non_negative("gaussian weight", self.weight)?;
        Ok(())
    }

    /// The smallest value of the (unweighted) basis over a convex polygon: a Gaussian
    /// decreases with distance from μ, and the farthest point of a convex polygon from any
    /// point is a vertex.
    pub(super) fn min_on(&self, q: &ConvexPolygon) -> (f64, Point) {
        let far = q
            .vertices()
            .iter()
            .copied()
            .max_by(|a, b| {
                (a - self.mean)
                    .norm_squared()
                    .total_cmp(&(b - self.mean).norm_squared())
            })
            .expect("a polygon has vertices");
        (self.basis(far), far)
    }
}

/// The paper's sensory function (eq. 11) with an optional constant offset:
/// `φ(q) = c + Σ_j w_j / (σ_j √(2π)) exp(−‖q − μ_j‖² / (2σ_j²))`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianMixture {
    offset: f64,
    gaussians: Vec<Gaussian>,
    /// The terms as [`SensoryFunction::length_scales`] reports them.
    scale: Vec<GaussianTerm>,
}

impl GaussianMixture {
    /// A validated mixture: `offset ≥ 0`, every `σ > 0`, every weight `≥ 0`, all finite.
    /// (Strict positivity on a region is checked by [`SensoryFunction::check_positive_on`].)
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the parameter.
    pub fn new(offset: f64, gaussians: Vec<Gaussian>) -> Result<Self, ControlError> {
        non_negative("density offset", offset)?;
        for (i, g) in gaussians.iter().enumerate() {
            g.validate(i)?;
        }
        let scale = gaussians.iter().map(Gaussian::term).collect();
        Ok(Self {
            offset,
            gaussians,
            scale,
        })
    }

    /// The paper's two-Gaussian density of sec. III-B: weights 100, σ = 0.18, centres
    /// (1/6, 1/6) and (5/6, 5/6), no offset.
    pub fn paper() -> Self {
        let g = |x: f64| Gaussian {
            mean: Point::new(x, x),
            sigma: 0.18,
            weight: 100.0,
        };
        Self::new(0.0, vec![g(1.0 / 6.0), g(5.0 / 6.0)]).expect("the paper's parameters are valid")
    }

    /// The constant offset c.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The Gaussian terms.
    pub fn gaussians(&self) -> &[Gaussian] {
        &self.gaussians
    }
}

impl SensoryFunction for GaussianMixture {
    #[inline]
    fn value(&self, q: Point) -> f64 {
        let mut sum = 0.0;
        for g in &self.gaussians {
            sum += g.weight * g.basis(q);
        }
        self.offset + sum
    }

    /// Lane by lane the same arithmetic as [`SensoryFunction::value`], except that
    /// Gaussians beyond the cut-off ([`CUTOFF_SIGMAS`]) of the batch's cell are skipped;
    /// dispatched once per call to the active SIMD level ([`simd::dispatch`]).
    fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]) {
        struct Op<'a>(
            &'a GaussianMixture,
            &'a [PointBatch],
            &'a mut [[f64; BATCH]],
        );
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                for (b, o) in self.1.iter().zip(self.2.iter_mut()) {
                    self.0.values_at(simd, b, o);
                }
            }
        }
        simd::dispatch(Op(self, batches, out));
    }

    /// Rigorous: `φ ≥ c + max_j w_j min_Q G_j`, each minimum at a vertex.
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point) {
        let mut best = (0.0, q.centroid());
        for g in &self.gaussians {
            let (m, at) = g.min_on(q);
            if g.weight * m > best.0 {
                best = (g.weight * m, at);
            }
        }
        (self.offset + best.0, best.1)
    }

    fn length_scales(&self) -> Option<DensityScale<'_>> {
        Some(DensityScale {
            offset: self.offset,
            terms: &self.scale,
        })
    }
}

impl GaussianMixture {
    /// `φ` at every lane of one batch ([`SensoryFunction::values`]) for a caller that has
    /// already dispatched (`simd` is its token): inlined, so it runs at the caller's level.
    #[inline(always)]
    pub fn values_at<S: Simd>(&self, simd: S, b: &PointBatch, out: &mut [f64; BATCH]) {
        let _ = simd;
        // Skip far terms only if something positive is left (a zero-weight Gaussian near
        // the cell does not count).
        let cut = self.offset > 0.0
            || self
                .gaussians
                .iter()
                .any(|g| g.weight > 0.0 && !g.far_from(b.bounds));
        let mut sum = [0.0; BATCH];
        let mut e = [0.0; BATCH];
        for g in &self.gaussians {
            if cut && g.far_from(b.bounds) {
                continue;
            }
            g.basis_batch(b, &mut e);
            for (s, e) in sum.iter_mut().zip(&e) {
                *s += g.weight * e;
            }
        }
        for (o, s) in out.iter_mut().zip(&sum) {
            *o = self.offset + s;
        }
    }
}
