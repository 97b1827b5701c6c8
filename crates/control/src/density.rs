//! Sensory functions `φ: Q → R+` (the paper's sec. II), behind one trait.

use crate::ControlError;
use crate::error::{non_negative, positive};
use crate::exp::{exp, exp_in_place};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::{BATCH, PointBatch};
use std::f64::consts::PI;

/// The per-cell cut-off of the batched evaluations, in widths σ: a Gaussian (or, for a
/// [`BasisNetwork`], one axis factor of it) whose centre is farther than `8σ` from the
/// cell's bounding box is below `exp(−32) ≈ 1.3·10⁻¹⁴` of its peak on the whole cell and
/// is skipped there: an absolute error of at most `w / (σ √(2π)) · exp(−32)` per skipped
/// term and point, i.e. `exp(−32)` relative to that term's peak. When skipping would leave
/// nothing (no constant term and every Gaussian far), nothing is skipped.
pub const CUTOFF_SIGMAS: f64 = 8.0;

/// `−1/(2σ²)`: the Gaussians' exponent is `d² · exponent_factor(σ)`.
#[inline]
fn exponent_factor(sigma: f64) -> f64 {
    -0.5 / (sigma * sigma)
}

/// `1/(σ √(2π))`, the paper's normalisation (eq. 11, 35).
#[inline]
fn normalisation(sigma: f64) -> f64 {
    1.0 / (sigma * (2.0 * PI).sqrt())
}

/// One axis's factors `exp((t − μ)² · (−1/(2σ²)))` at every lane, for each `(μ, σ)` not
/// marked `far` (those rows stay 0).
#[inline]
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
            exp_in_place(e);
        }
    }
}

/// Whether `[lo, hi]` is farther than `CUTOFF_SIGMAS · σ` from `mu`.
#[inline]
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
    ///
    /// Every quadrature rule of the controllers evaluates `φ` through this method, so it
    /// is required: there is no per-point default a wrapper could silently fall back to.
    /// The Gaussian densities compute it with vectorised exponentials; a density with no
    /// batched form may call [`values_per_point`] explicitly.
    fn values(&self, batch: &PointBatch, out: &mut [f64; BATCH]);

    /// A rigorous lower bound of `φ` over the polygon and where it is attained (or
    /// approached), used to check strict positivity on Q. Required, like
    /// [`SensoryFunction::values`]: a sampled bound is valid only for functions whose
    /// minimum lies at the sampled points, so each density states its own.
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point);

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
/// uses it says so explicitly.
pub fn values_per_point<F: SensoryFunction + ?Sized>(
    f: &F,
    batch: &PointBatch,
    out: &mut [f64; BATCH],
) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = f.value(batch.point(k));
    }
}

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
    #[inline]
    fn basis_batch(&self, b: &PointBatch, out: &mut [f64; BATCH]) {
        let c = exponent_factor(self.sigma);
        for ((o, &x), &y) in out.iter_mut().zip(&b.x).zip(&b.y) {
            let (dx, dy) = (x - self.mean.x, y - self.mean.y);
            *o = (dx * dx + dy * dy) * c;
        }
        exp_in_place(out);
        let n = normalisation(self.sigma);
        for o in out.iter_mut() {
            *o *= n;
        }
    }

    /// Whether the batch's bounding box is farther than the cut-off from the centre.
    #[inline]
    fn far_from(&self, (lo, hi): (Point, Point)) -> bool {
        let dx = (lo.x - self.mean.x).max(self.mean.x - hi.x).max(0.0);
        let dy = (lo.y - self.mean.y).max(self.mean.y - hi.y).max(0.0);
        let r = CUTOFF_SIGMAS * self.sigma;
        dx * dx + dy * dy > r * r
    }

    fn validate(&self, index: usize) -> Result<(), ControlError> {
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
    fn min_on(&self, q: &ConvexPolygon) -> (f64, Point) {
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
        Ok(Self { offset, gaussians })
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
    /// Gaussians beyond the cut-off ([`CUTOFF_SIGMAS`]) of the batch's cell are skipped.
    fn values(&self, b: &PointBatch, out: &mut [f64; BATCH]) {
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
}

/// The basis-function vector `K(q)` of the matching condition `φ(q) = K(q)ᵀ a` (eq. 12):
/// an optional constant `1` followed by Gaussians `1/(σ_j √(2π)) exp(−‖q − μ_j‖²/(2σ_j²))`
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
    /// Basis functions at the given centres with the given widths (weights are ignored).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a non-finite centre or a non-positive σ;
    /// a network with no component at all is rejected too.
    pub fn new(constant: bool, centres: &[(Point, f64)]) -> Result<Self, ControlError> {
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
    /// region's bounding box (the paper's sec. IV-B: a 3 × 3 grid over the unit square,
    /// σ = 0.18, with the constant term: m = 10).
    ///
    /// # Errors
    /// As [`BasisNetwork::new`]; `nx` or `ny` zero is rejected.
    pub fn grid(
        region: &ConvexPolygon,
        nx: usize,
        ny: usize,
        sigma: f64,
        constant: bool,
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
        Self::grid(&ConvexPolygon::unit_square(), 3, 3, 0.18, true)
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
    /// Allocation-free; the exponentials are vectorised.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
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
    #[inline]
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
    #[inline]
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
        Ok(BasisDensity {
            network: self.clone(),
            a,
        })
    }
}

/// `φ(q) = K(q)ᵀ a` with known parameters: a sensory function satisfying the matching
/// conditions (eq. 12–13).
#[derive(Debug, Clone, PartialEq)]
pub struct BasisDensity {
    network: BasisNetwork,
    a: Vec<f64>,
}

impl BasisDensity {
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
    /// ([`CUTOFF_SIGMAS`]).
    fn values(&self, b: &PointBatch, out: &mut [f64; BATCH]) {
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
}
