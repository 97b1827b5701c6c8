//! The basis network `K(q)` of the matching condition `φ = K(q)ᵀ a` (eq. 12, 35).

use super::{Gaussian, SensoryFunction, axis_factors, exponent_factor, far_1d, normalisation};
use crate::ControlError;
use crate::error::positive;
use crate::exp::exp;
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::simd::{self, Simd, WithSimd};
use ladybug_quadrature::{BATCH, DensityScale, GaussianTerm, PointBatch};

/// Whether the first component of a [`BasisNetwork`] is the constant function 1 (the
/// paper's `K = [1 K(2) … K(10)]ᵀ`, sec. IV-B, has it: "9 Gaussians and a constant offset").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstantTerm {
    /// `K(q) = [1, G_1(q), …]ᵀ`.
    Included,
    /// `K(q) = [G_1(q), …]ᵀ`.
    Omitted,
}

/// The basis-function vector `K(q)` of the matching condition `φ(q) = K(q)ᵀ a` (eq. 12):
/// an optional constant `1` ([`ConstantTerm`]) followed by Gaussians `1/(σ_j √(2π)) exp(−‖q − μ_j‖²/(2σ_j²))`
/// (eq. 35). `m` = number of components.
#[derive(Debug, Clone, PartialEq)]
pub struct BasisNetwork {
    constant: bool,
    gaussians: Vec<Gaussian>,
    axes: Axes,
}

/// The separable form of the Gaussians: `exp(−‖q − μ‖²/(2σ²)) = exp(−(x − μx)²/(2σ²))
/// exp(−(y − μy)²/(2σ²))`. Gaussians sharing a centre coordinate and a width share the
/// factor, so a 3 × 3 grid needs 6 exponentials per point instead of 9.
#[derive(Debug, Clone, PartialEq)]
struct Axes {
    /// Distinct (μx, σ) and (μy, σ) pairs.
    xs: Vec<(f64, f64)>,
    ys: Vec<(f64, f64)>,
    /// Per Gaussian: its x factor, its y factor, its normalisation 1/(σ √(2π)).
    index: Vec<(usize, usize, f64)>,
}

/// Most distinct axis factors the stack buffers of [`BasisNetwork::fill`] hold; larger
/// networks evaluate each Gaussian directly.
const MAX_AXIS_FACTORS: usize = 16;

impl Axes {
    fn of(gaussians: &[Gaussian]) -> Self {
        let mut xs: Vec<(f64, f64)> = Vec::new();
        let mut ys: Vec<(f64, f64)> = Vec::new();
        let find = |list: &mut Vec<(f64, f64)>, key: (f64, f64)| {
            // Exact matches only: factors are shared when the coordinates are equal bits.
            match list
                .iter()
                .position(|k| k.0.to_bits() == key.0.to_bits() && k.1.to_bits() == key.1.to_bits())
            {
                Some(i) => i,
                None => {
                    list.push(key);
                    list.len() - 1
                }
            }
        };
        let index = gaussians
            .iter()
            .map(|g| {
                let ix = find(&mut xs, (g.mean.x, g.sigma));
                let iy = find(&mut ys, (g.mean.y, g.sigma));
                (ix, iy, normalisation(g.sigma))
            })
            .collect();
        Self { xs, ys, index }
    }

    fn usable(&self) -> bool {
        self.xs.len() <= MAX_AXIS_FACTORS
            && self.ys.len() <= MAX_AXIS_FACTORS
            && self.xs.len() + self.ys.len() < self.index.len()
    }
}

impl BasisNetwork {
    /// Basis functions at the given centres `μ_j` with the given widths `σ_j` (eq. 35),
    /// after the constant 1 if `constant` is [`ConstantTerm::Included`].
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a non-finite centre or a non-positive σ;
    /// a network with no component at all is rejected too.
    pub fn new(constant: ConstantTerm, centres: &[(Point, f64)]) -> Result<Self, ControlError> {
        let constant = constant == ConstantTerm::Included;
        let gaussians: Vec<Gaussian> = centres
            .iter()
            .map(|&(mean, sigma)| Gaussian {
                mean,
                sigma,
                weight: 1.0,
            })
            .collect();
        for (i, g) in gaussians.iter().enumerate() {
            g.validate(i)?;
        }
        if gaussians.is_empty() && !constant {
            return Err(ControlError::InvalidParameter {
                name: "basis size m",
                requirement: "at least 1",
                value: 0.0,
            });
        }
        let axes = Axes::of(&gaussians);
        Ok(Self {
            constant,
            gaussians,
            axes,
        })
    }

    /// Gaussians of width `sigma` centred in the cells of an `nx × ny` grid over the
    /// region's bounding box, row by row from the lower left, after the constant 1 if
    /// `constant` is [`ConstantTerm::Included`] (the paper's sec. IV-B: a 3 × 3 grid over
    /// the unit square, σ = 0.18, with the constant term: m = 10).
    ///
    /// # Errors
    /// As [`BasisNetwork::new`]; `nx` or `ny` zero is rejected.
    pub fn grid(
        region: &ConvexPolygon,
        nx: usize,
        ny: usize,
        sigma: f64,
        constant: ConstantTerm,
    ) -> Result<Self, ControlError> {
        if nx == 0 || ny == 0 {
            return Err(ControlError::InvalidParameter {
                name: "basis grid size",
                requirement: "at least 1 × 1",
                value: (nx.min(ny)) as f64,
            });
        }
        let (lo, hi) = region.bounding_box();
        let (dx, dy) = ((hi.x - lo.x) / nx as f64, (hi.y - lo.y) / ny as f64);
        let mut centres = Vec::with_capacity(nx * ny);
        // Row-major from the lower left: the paper's a = [a_min, 100, a_min, ..., 100]
        // puts weight on the lower-left and upper-right Gaussians.
        for j in 0..ny {
            for i in 0..nx {
                centres.push((
                    Point::new(lo.x + (i as f64 + 0.5) * dx, lo.y + (j as f64 + 0.5) * dy),
                    sigma,
                ));
            }
        }
        Self::new(constant, &centres)
    }

    /// The paper's network (sec. IV-B): constant term plus a 3 × 3 grid of σ = 0.18
    /// Gaussians over the unit square, m = 10.
    pub fn paper() -> Self {
        Self::grid(
            &ConvexPolygon::unit_square(),
            3,
            3,
            0.18,
            ConstantTerm::Included,
        )
        .expect("the paper's network is valid")
    }

    /// m, the number of basis functions.
    pub fn len(&self) -> usize {
        usize::from(self.constant) + self.gaussians.len()
    }

    /// Whether there are no basis functions (never, for a validated network).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the first component is the constant 1.
    pub fn has_constant(&self) -> bool {
        self.constant
    }

    /// The Gaussian components.
    pub fn gaussians(&self) -> &[Gaussian] {
        &self.gaussians
    }

    /// Write `K(q)` into `out` (length m). Allocation-free.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    #[inline]
    pub fn fill(&self, q: Point, out: &mut [f64]) {
        assert_eq!(out.len(), self.len(), "basis vector length");
        let off = usize::from(self.constant);
        if self.constant {
            out[0] = 1.0;
        }
        self.fill_gaussians(q, &mut out[off..]);
    }

    /// The Gaussian components of K(q), separably when that saves exponentials.
    #[inline]
    fn fill_gaussians(&self, q: Point, out: &mut [f64]) {
        self.each_gaussian(q, |j, v| out[j] = v);
    }

    /// Hand every Gaussian's value `G_j(q)` to `f(j, value)`, separably when that saves
    /// exponentials (the same arithmetic, lane by lane, as the batched
    /// [`BasisNetwork::fill_batch`]).
    #[inline]
    fn each_gaussian(&self, q: Point, mut f: impl FnMut(usize, f64)) {
        let axes = &self.axes;
        if !axes.usable() {
            for (j, g) in self.gaussians.iter().enumerate() {
                f(j, g.basis(q));
            }
            return;
        }
        let mut ex = [0.0; MAX_AXIS_FACTORS];
        let mut ey = [0.0; MAX_AXIS_FACTORS];
        for (e, &(mu, s)) in ex.iter_mut().zip(&axes.xs) {
            let d = q.x - mu;
            *e = exp(d * d * exponent_factor(s));
        }
        for (e, &(mu, s)) in ey.iter_mut().zip(&axes.ys) {
            let d = q.y - mu;
            *e = exp(d * d * exponent_factor(s));
        }
        for (j, &(ix, iy, norm)) in axes.index.iter().enumerate() {
            f(j, norm * ex[ix] * ey[iy]);
        }
    }

    /// `K(q)` at every lane of a batch: `out[j][k] = K_j(q_k)` (`out.len()` = m), lane by
    /// lane the same bits as [`BasisNetwork::fill`] except that Gaussians with an axis
    /// factor beyond the cut-off ([`CUTOFF_SIGMAS`]) of the batch's cell are set to 0.
    /// Allocation-free; the exponentials are vectorised, at the caller's SIMD level
    /// (inlined: inside a kernel run by [`simd::dispatch`], e.g. an
    /// [`ladybug_quadrature::integrate_batched`] integrand, at the dispatched level).
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    #[inline(always)]
    pub fn fill_batch(&self, b: &PointBatch, out: &mut [[f64; BATCH]]) {
        assert_eq!(out.len(), self.len(), "basis vector length");
        let off = usize::from(self.constant);
        if self.constant {
            out[0] = [1.0; BATCH];
        }
        self.gaussian_rows(b, |j, row| out[off + j] = *row);
    }

    /// Hand every Gaussian's row `G_j(q_k)` (k over the lanes) to `f(j, row)`, skipping
    /// (as zero rows) those beyond the cut-off, separably when that saves exponentials.
    #[inline(always)]
    fn gaussian_rows(&self, b: &PointBatch, mut f: impl FnMut(usize, &[f64; BATCH])) {
        let axes = &self.axes;
        if !axes.usable() {
            let keep = |g: &Gaussian| !g.far_from(b.bounds);
            let cut = self.constant || self.gaussians.iter().any(keep);
            let mut row = [0.0; BATCH];
            for (j, g) in self.gaussians.iter().enumerate() {
                if cut && !keep(g) {
                    f(j, &[0.0; BATCH]);
                } else {
                    g.basis_batch(b, &mut row);
                    f(j, &row);
                }
            }
            return;
        }
        // Stack room for the axis factors: small networks (the paper's has 3 + 3) zero
        // a small buffer per batch.
        if axes.xs.len() <= 4 && axes.ys.len() <= 4 {
            self.separable_rows::<4>(b, f);
        } else {
            self.separable_rows::<MAX_AXIS_FACTORS>(b, f);
        }
    }

    /// The separable branch of [`BasisNetwork::gaussian_rows`], with room for `N` factors
    /// per axis.
    #[inline(always)]
    fn separable_rows<const N: usize>(
        &self,
        b: &PointBatch,
        mut f: impl FnMut(usize, &[f64; BATCH]),
    ) {
        let axes = &self.axes;
        let (lo, hi) = b.bounds;
        let mut far_x = [false; N];
        let mut far_y = [false; N];
        for (far, &(mu, s)) in far_x.iter_mut().zip(&axes.xs) {
            *far = far_1d(mu, s, lo.x, hi.x);
        }
        for (far, &(mu, s)) in far_y.iter_mut().zip(&axes.ys) {
            *far = far_1d(mu, s, lo.y, hi.y);
        }
        if !self.constant && axes.index.iter().all(|&(ix, iy, _)| far_x[ix] || far_y[iy]) {
            far_x = [false; N];
            far_y = [false; N];
        }
        let mut ex = [[0.0; BATCH]; N];
        let mut ey = [[0.0; BATCH]; N];
        axis_factors(&axes.xs, &far_x, &b.x, &mut ex);
        axis_factors(&axes.ys, &far_y, &b.y, &mut ey);
        let mut row = [0.0; BATCH];
        for (j, &(ix, iy, norm)) in axes.index.iter().enumerate() {
            let (x, y) = (&ex[ix], &ey[iy]);
            for k in 0..BATCH {
                row[k] = norm * x[k] * y[k];
            }
            f(j, &row);
        }
    }

    /// `K(q)ᵀ a`.
    ///
    /// # Panics
    /// If `a.len() != self.len()`.
    #[inline]
    pub fn value(&self, q: Point, a: &[f64]) -> f64 {
        assert_eq!(a.len(), self.len(), "parameter vector length");
        let off = usize::from(self.constant);
        let c = if self.constant { a[0] } else { 0.0 };
        // Same factors and the same order as `fill` and `BasisDensity::values`, so the
        // results agree bit for bit.
        let a = &a[off..];
        let mut sum = 0.0;
        self.each_gaussian(q, |j, v| sum += a[j] * v);
        c + sum
    }

    /// The sensory function `φ = K(q)ᵀ a` for true parameters `a` with every
    /// `a(j) ≥ a_min > 0` (eq. 12–13).
    ///
    /// # Errors
    /// [`ControlError::LengthMismatch`] or [`ControlError::InvalidParameter`] when a
    /// parameter is below `a_min` or `a_min` is not positive.
    pub fn with_parameters(&self, a: Vec<f64>, a_min: f64) -> Result<BasisDensity, ControlError> {
        positive("a_min", a_min)?;
        if a.len() != self.len() {
            return Err(ControlError::LengthMismatch {
                name: "true parameters a",
                got: a.len(),
                robots: self.len(),
            });
        }
        for &ai in &a {
            if !(ai.is_finite() && ai >= a_min) {
                return Err(ControlError::InvalidParameter {
                    name: "true parameter a(j)",
                    requirement: "finite and at least a_min (eq. 13)",
                    value: ai,
                });
            }
        }
        let mut scale = Vec::with_capacity(self.gaussians.len());
        let offset = self.scale_terms(&a, &mut scale);
        Ok(BasisDensity {
            network: self.clone(),
            a,
            offset,
            scale,
        })
    }

    /// `φ = K(q)ᵀ a` as the accuracy-driven rule sees it (`Rule::Auto`): the terms
    /// `a_j / (σ_j √(2π)) exp(−‖q − μ_j‖²/(2σ_j²))` into `out` (cleared first; no
    /// allocation once it has the capacity), and the constant `a_1` (0 without the
    /// constant term) returned. For the adaptive law's `φ̂_i = K(q)ᵀ â_i` too.
    ///
    /// # Panics
    /// If `a.len() != self.len()`.
    pub fn scale_terms(&self, a: &[f64], out: &mut Vec<GaussianTerm>) -> f64 {
        assert_eq!(a.len(), self.len(), "parameter vector length");
        let off = usize::from(self.constant);
        out.clear();
        out.extend(
            self.gaussians
                .iter()
                .zip(&a[off..])
                .map(|(g, &aj)| GaussianTerm {
                    peak: aj * normalisation(g.sigma),
                    ..g.term()
                }),
        );
        if self.constant { a[0] } else { 0.0 }
    }
}

/// `φ(q) = K(q)ᵀ a` with known parameters: a sensory function satisfying the matching
/// conditions (eq. 12–13).
#[derive(Debug, Clone, PartialEq)]
pub struct BasisDensity {
    network: BasisNetwork,
    a: Vec<f64>,
    /// φ's constant and terms as [`SensoryFunction::length_scales`] reports them.
    offset: f64,
    scale: Vec<GaussianTerm>,
}

impl BasisDensity {
    /// The paper's true sensory function (sec. IV-B): [`BasisNetwork::paper`] (eq. 35)
    /// with `a = [a_min, 100, a_min, …, a_min, 100]`, `a_min = 0.1`, so that only the
    /// lower-left and upper-right Gaussians weigh ("a bimodal distribution essentially
    /// identical to the one used previously", eq. 11).
    pub fn paper() -> Self {
        let mut a = vec![0.1; 10];
        a[1] = 100.0;
        a[9] = 100.0;
        BasisNetwork::paper()
            .with_parameters(a, 0.1)
            .expect("the paper's parameters are valid")
    }

    /// The basis network K.
    pub fn network(&self) -> &BasisNetwork {
        &self.network
    }

    /// The true parameters a.
    pub fn parameters(&self) -> &[f64] {
        &self.a
    }
}

impl SensoryFunction for BasisDensity {
    #[inline]
    fn value(&self, q: Point) -> f64 {
        self.network.value(q, &self.a)
    }

    /// Lane by lane the same arithmetic as [`SensoryFunction::value`], up to the cut-off
    /// ([`CUTOFF_SIGMAS`]); dispatched once per call to the active SIMD level ([`simd::dispatch`]).
    fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]) {
        struct Op<'a>(&'a BasisDensity, &'a [PointBatch], &'a mut [[f64; BATCH]]);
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

    /// Rigorous: every term is non-negative, so `φ ≥ a_1` (constant) `+ max_j a_j min_Q G_j`.
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point) {
        let off = usize::from(self.network.constant);
        let c = if self.network.constant {
            self.a[0]
        } else {
            0.0
        };
        let mut best = (0.0, q.centroid());
        for (g, &aj) in self.network.gaussians.iter().zip(&self.a[off..]) {
            let (m, at) = g.min_on(q);
            if aj * m > best.0 {
                best = (aj * m, at);
            }
        }
        (c + best.0, best.1)
    }

    fn length_scales(&self) -> Option<DensityScale<'_>> {
        Some(DensityScale {
            offset: self.offset,
            terms: &self.scale,
        })
    }
}

impl BasisDensity {
    /// `φ` at every lane of one batch ([`SensoryFunction::values`]) for a caller that has
    /// already dispatched (`simd` is its token): inlined, so it runs at the caller's level.
    #[inline(always)]
    pub fn values_at<S: Simd>(&self, simd: S, b: &PointBatch, out: &mut [f64; BATCH]) {
        let _ = simd;
        let off = usize::from(self.network.constant);
        let c = if self.network.constant {
            self.a[0]
        } else {
            0.0
        };
        let mut sum = [0.0; BATCH];
        let a = &self.a[off..];
        self.network.gaussian_rows(b, |j, row| {
            for (s, r) in sum.iter_mut().zip(row) {
                *s += a[j] * r;
            }
        });
        for (o, s) in out.iter_mut().zip(&sum) {
            *o = c + s;
        }
    }
}
