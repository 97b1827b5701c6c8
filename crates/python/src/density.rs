//! The sensory functions φ (sec. II): the Gaussian mixture (eq. 11), the basis network
//! `K(q)` and `φ = K(q)ᵀ a` (eq. 12, 35), and any Python callable as φ.

use crate::arrays::{points, vector, vector_out};
use crate::{error, guarded};
use ladybug_control::{self as control, Gaussian, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::{BATCH, DensityScale, PointBatch};
use ladybug_simulator::Density;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::sync::Mutex;

/// Python's `constant=True/False` keyword as the library's [`control::ConstantTerm`].
fn constant_term(constant: bool) -> control::ConstantTerm {
    if constant {
        control::ConstantTerm::Included
    } else {
        control::ConstantTerm::Omitted
    }
}

fn positive(field: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(error(format!("{field} = {v}: must be positive and finite")))
    }
}

fn non_negative(field: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(error(format!(
            "{field} = {v}: must be non-negative and finite"
        )))
    }
}

/// `f(q)` at every row of `q` (N, 2), GIL released, as a new (N,) array.
fn evaluate<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    f: &dyn SensoryFunction,
) -> PyResult<Bound<'py, PyAny>> {
    let q = points("q", q)?;
    let v = guarded(py, || {
        Ok(q.iter().map(|&p| f.value(p)).collect::<Vec<f64>>())
    })?;
    Ok(vector_out(py, v))
}

/// The Gaussian mixture `φ(q) = c + Σ_j w_j / (σ_j √(2π)) exp(−‖q − μ_j‖² / (2σ_j²))`
/// (eq. 11 with an offset c).
#[pyclass(frozen, module = "ladybug_coverage")]
pub(crate) struct GaussianMixture {
    pub(crate) inner: control::GaussianMixture,
}

#[pymethods]
impl GaussianMixture {
    #[new]
    #[pyo3(signature = (means, sigmas, weights, offset = 0.0))]
    fn new(
        means: &Bound<'_, PyAny>,
        sigmas: &Bound<'_, PyAny>,
        weights: &Bound<'_, PyAny>,
        offset: f64,
    ) -> PyResult<Self> {
        let means = points("means", means)?;
        let sigmas = vector("sigmas", sigmas, Some(means.len()))?;
        let weights = vector("weights", weights, Some(means.len()))?;
        non_negative("offset", offset)?;
        let mut gs = Vec::with_capacity(means.len());
        for (j, ((&mean, &sigma), &weight)) in means.iter().zip(&sigmas).zip(&weights).enumerate() {
            positive(&format!("sigmas[{j}]"), sigma)?;
            non_negative(&format!("weights[{j}]"), weight)?;
            gs.push(Gaussian {
                mean,
                sigma,
                weight,
            });
        }
        let inner = control::GaussianMixture::new(offset, gs).map_err(error)?;
        Ok(Self { inner })
    }

    /// The paper's density of sec. III-B: weights 100, σ = 0.18, at (1/6, 1/6) and (5/6, 5/6).
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: control::GaussianMixture::paper(),
        }
    }

    /// μ_j, (k, 2).
    #[getter]
    fn means<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::arrays::points_out(
            py,
            self.inner.gaussians().iter().map(|g| [g.mean.x, g.mean.y]),
        )
    }

    /// σ_j, (k,).
    #[getter]
    fn sigmas<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector_out(py, self.inner.gaussians().iter().map(|g| g.sigma).collect())
    }

    /// w_j, (k,).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector_out(
            py,
            self.inner.gaussians().iter().map(|g| g.weight).collect(),
        )
    }

    /// c.
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.offset()
    }

    /// φ(q) at every row of `q` (N, 2): (N,).
    fn __call__<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(py, q, &self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "GaussianMixture(k={}, offset={})",
            self.inner.gaussians().len(),
            self.inner.offset()
        )
    }
}

/// The basis network `K(q)` (eq. 12, 35): an optional constant 1 then Gaussians
/// `1/(σ_j √(2π)) exp(−‖q − μ_j‖²/(2σ_j²))`.
#[pyclass(frozen, module = "ladybug_coverage")]
pub(crate) struct BasisNetwork {
    inner: control::BasisNetwork,
}

#[pymethods]
impl BasisNetwork {
    #[new]
    #[pyo3(signature = (centres, sigma, constant = true))]
    fn new(centres: &Bound<'_, PyAny>, sigma: f64, constant: bool) -> PyResult<Self> {
        let c = points("centres", centres)?;
        positive("sigma", sigma)?;
        let cs: Vec<(Point, f64)> = c.into_iter().map(|p| (p, sigma)).collect();
        let inner = control::BasisNetwork::new(constant_term(constant), &cs)
            .map_err(|e| error(format!("centres: {e}")))?;
        Ok(Self { inner })
    }

    /// Gaussians of width `sigma` centred in an nx × ny grid over the region's bounding box.
    #[staticmethod]
    #[pyo3(signature = (nx, ny, sigma, region = None, constant = true))]
    fn grid(
        nx: usize,
        ny: usize,
        sigma: f64,
        region: Option<&Bound<'_, PyAny>>,
        constant: bool,
    ) -> PyResult<Self> {
        let q = crate::arrays::region(region)?;
        positive("sigma", sigma)?;
        if nx == 0 || ny == 0 {
            return Err(error(format!(
                "grid = [{nx}, {ny}]: must be at least [1, 1]"
            )));
        }
        let inner = control::BasisNetwork::grid(&q, nx, ny, sigma, constant_term(constant))
            .map_err(error)?;
        Ok(Self { inner })
    }

    /// The paper's network (sec. IV-B): the constant and a 3 × 3 grid of σ = 0.18, m = 10.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: control::BasisNetwork::paper(),
        }
    }

    /// Whether K starts with the constant 1.
    #[getter]
    fn constant(&self) -> bool {
        self.inner.has_constant()
    }

    /// The Gaussians' centres μ_j, (m − constant, 2).
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::arrays::points_out(
            py,
            self.inner.gaussians().iter().map(|g| [g.mean.x, g.mean.y]),
        )
    }

    /// The Gaussians' widths σ_j, (m − constant,).
    #[getter]
    fn sigmas<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector_out(py, self.inner.gaussians().iter().map(|g| g.sigma).collect())
    }

    /// m.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// `K(q)` at every row of `q` (N, 2): (N, m).
    fn __call__<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let q = points("q", q)?;
        let m = self.inner.len();
        let net = &self.inner;
        let v = guarded(py, || {
            let mut v = vec![0.0; q.len() * m];
            for (p, row) in q.iter().zip(v.chunks_exact_mut(m.max(1))) {
                net.fill(*p, row);
            }
            Ok(v)
        })?;
        Ok(PyArray1::from_vec(py, v).reshape([q.len(), m])?.into_any())
    }

    /// `φ = K(q)ᵀ a` with every `a(j) ≥ a_min > 0` (eq. 12-13).
    fn density(&self, a: &Bound<'_, PyAny>, a_min: f64) -> PyResult<BasisDensity> {
        let a = vector("a", a, Some(self.inner.len()))?;
        positive("a_min", a_min)?;
        for (j, &aj) in a.iter().enumerate() {
            if aj < a_min {
                return Err(error(format!(
                    "a[{j}] = {aj}: must be finite and at least a_min (eq. 13)"
                )));
            }
        }
        let inner = self.inner.with_parameters(a, a_min).map_err(error)?;
        Ok(BasisDensity { inner, a_min })
    }

    fn __repr__(&self) -> String {
        format!(
            "BasisNetwork(m={}, constant={})",
            self.inner.len(),
            self.inner.has_constant()
        )
    }
}

/// `φ(q) = K(q)ᵀ a` with known parameters a (eq. 12).
#[pyclass(frozen, module = "ladybug_coverage")]
pub(crate) struct BasisDensity {
    pub(crate) inner: control::BasisDensity,
    a_min: f64,
}

#[pymethods]
impl BasisDensity {
    /// a, (m,).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector_out(py, self.inner.parameters().to_vec())
    }

    /// a_min.
    #[getter]
    fn a_min(&self) -> f64 {
        self.a_min
    }

    /// φ(q) at every row of `q` (N, 2): (N,).
    fn __call__<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(py, q, &self.inner)
    }

    fn __repr__(&self) -> String {
        format!("BasisDensity(m={})", self.inner.parameters().len())
    }
}

/// A Python callable as φ: `f(q)` with `q` an (N, 2) float64 array of quadrature points
/// returns N values, each checked positive and finite. It is called once per chunk of
/// quadrature points (up to `CHUNK × BATCH` = 128 points), re-attaching to the GIL each
/// time, so it is sound from any thread (the callable is a `Py<PyAny>`, `Send + Sync`).
/// The first failure (an exception of the callable, a wrong shape, a value that is not
/// positive and finite) is kept and raised by the caller; later chunks are not evaluated.
/// It has no known length scale, so `rule = "auto"` is the adaptive rule for it.
pub(crate) struct PyDensity {
    f: Py<PyAny>,
    failure: Mutex<Option<PyErr>>,
}

impl PyDensity {
    fn new(f: Py<PyAny>) -> Self {
        Self {
            f,
            failure: Mutex::new(None),
        }
    }

    /// The first failure, if any (taken: a second call returns `None`).
    pub(crate) fn take_failure(&self) -> Option<PyErr> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }

    fn failed(&self) -> bool {
        self.failure.lock().map_or(true, |f| f.is_some())
    }

    fn fail(&self, e: PyErr) {
        if let Ok(mut f) = self.failure.lock() {
            f.get_or_insert(e);
        }
    }

    fn call(
        &self,
        py: Python<'_>,
        batches: &[PointBatch],
        out: &mut [[f64; BATCH]],
    ) -> PyResult<()> {
        let n: usize = batches.iter().map(|b| b.len).sum();
        let mut flat = Vec::with_capacity(2 * n);
        for b in batches {
            for k in 0..b.len {
                flat.push(b.x[k]);
                flat.push(b.y[k]);
            }
        }
        let q = PyArray1::from_vec(py, flat).reshape([n, 2])?;
        let r = self.f.bind(py).call1((q,))?;
        let np = py.import("numpy")?;
        let r = np
            .call_method1("asarray", (r, np.getattr("float64")?))
            .map_err(|e| {
                error(format!(
                    "density: the callable's result is not numbers ({e})"
                ))
            })?;
        let r = r
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| error("density: the callable's result is not numbers"))?;
        if r.shape() != [n] {
            return Err(error(format!(
                "density: the callable returned shape {:?} for {n} points: must return shape ({n},)",
                r.shape()
            )));
        }
        let ro = r.try_readonly().map_err(error)?;
        let v = ro.as_array();
        let mut it = v.iter().copied();
        for (b, o) in batches.iter().zip(out.iter_mut()) {
            for (k, o) in o.iter_mut().enumerate().take(b.len) {
                let val = it.next().unwrap_or(f64::NAN);
                if !(val.is_finite() && val > 0.0) {
                    return Err(error(format!(
                        "density({}, {}) = {val}: must be positive and finite",
                        b.x[k], b.y[k]
                    )));
                }
                *o = val;
            }
            // Padding lanes: points of the cell with weight 0; any finite value will do.
            let pad = if b.len > 0 { o[0] } else { 1.0 };
            for x in &mut o[b.len..] {
                *x = pad;
            }
        }
        Ok(())
    }
}

impl SensoryFunction for PyDensity {
    fn value(&self, q: Point) -> f64 {
        let b = PointBatch {
            len: 1,
            x: [q.x; BATCH],
            y: [q.y; BATCH],
            w: [0.0; BATCH],
            bounds: (q, q),
        };
        let mut out = [[0.0; BATCH]];
        self.values_chunk(std::slice::from_ref(&b), &mut out);
        out[0][0]
    }

    fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]) {
        let ok = !self.failed()
            && Python::attach(|py| match self.call(py, batches, out) {
                Ok(()) => true,
                Err(e) => {
                    self.fail(e);
                    false
                }
            });
        if !ok {
            // The result is discarded (the caller raises the failure): finite filler.
            for o in out.iter_mut().take(batches.len()) {
                *o = [1.0; BATCH];
            }
        }
    }

    /// Sampled, not rigorous: the smallest value at the polygon's vertices and centroid
    /// (every evaluated value is checked positive anyway).
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point) {
        q.vertices()
            .iter()
            .copied()
            .chain(std::iter::once(q.centroid()))
            .map(|p| (self.value(p), p))
            .fold(
                (f64::INFINITY, q.centroid()),
                |a, b| if b.0 < a.0 { b } else { a },
            )
    }

    fn length_scales(&self) -> Option<DensityScale<'_>> {
        None
    }
}

/// The `density` argument: a built-in φ or a Python callable.
pub(crate) enum Phi {
    /// A built-in density (evaluated in Rust, in parallel over cells).
    Known(Density),
    /// A Python callable.
    Python(PyDensity),
}

impl Phi {
    pub(crate) fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(g) = obj.cast::<GaussianMixture>() {
            return Ok(Phi::Known(Density::Mixture(g.get().inner.clone())));
        }
        if let Ok(b) = obj.cast::<BasisDensity>() {
            return Ok(Phi::Known(Density::Basis(b.get().inner.clone())));
        }
        if obj.cast::<BasisNetwork>().is_ok() {
            return Err(error(
                "density: a BasisNetwork is K(q), not φ: use network.density(a, a_min)",
            ));
        }
        if obj.is_callable() {
            return Ok(Phi::Python(PyDensity::new(obj.clone().unbind())));
        }
        Err(error(format!(
            "density: {}: must be a GaussianMixture, a BasisDensity or a callable mapping (N, 2) points to (N,) values",
            obj.get_type().name()?
        )))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<GaussianMixture>()?;
    m.add_class::<BasisNetwork>()?;
    m.add_class::<BasisDensity>()?;
    Ok(())
}
