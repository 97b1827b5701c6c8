//! Array-likes in, numpy arrays out. Inputs are converted with `numpy.asarray(x,
//! dtype=float64)` and their shape checked exactly: an (n, 2) argument given as (2, n) is
//! an error, never silently transposed.

use crate::error;
use ladybug_geometry::{ConvexPolygon, Point};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// `obj` as a float64 numpy array (any shape), or a `LadybugError` naming `field`.
fn as_f64<'py>(field: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let arr = np
        .call_method("asarray", (obj,), Some(&kwargs))
        .map_err(|e| error(format!("{field}: not an array of numbers ({e})")))?;
    arr.cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| error(format!("{field}: not an array of numbers")))
}

fn shape_text(shape: &[usize]) -> String {
    let s: Vec<String> = shape.iter().map(usize::to_string).collect();
    if s.len() == 1 {
        format!("({},)", s[0])
    } else {
        format!("({})", s.join(", "))
    }
}

/// The values of a float64 array in C order (copied).
fn values(a: &Bound<'_, PyArrayDyn<f64>>) -> PyResult<Vec<f64>> {
    let r = a.try_readonly().map_err(error)?;
    Ok(r.as_array().iter().copied().collect())
}

/// An (n, 2) array of points; `n == 0` allowed (the caller rejects it where needed).
/// Every coordinate must be finite; the error names the row.
pub(crate) fn points(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Point>> {
    let a = as_f64(field, obj)?;
    let shape = a.shape().to_vec();
    if shape.len() != 2 || shape[1] != 2 {
        let hint = if shape.len() == 2 && shape[0] == 2 {
            " (this looks like the transpose: pass an array with one row per point)"
        } else {
            ""
        };
        return Err(error(format!(
            "{field}: expected shape (n, 2), got {}{hint}",
            shape_text(&shape)
        )));
    }
    let v = values(&a)?;
    let mut out = Vec::with_capacity(shape[0]);
    for (i, c) in v.chunks_exact(2).enumerate() {
        if !(c[0].is_finite() && c[1].is_finite()) {
            return Err(error(format!(
                "{field}[{i}] = [{}, {}]: must be finite coordinates",
                c[0], c[1]
            )));
        }
        out.push(Point::new(c[0], c[1]));
    }
    Ok(out)
}

/// A (len,) vector of finite numbers (`len` given: exactly that many).
pub(crate) fn vector(
    field: &str,
    obj: &Bound<'_, PyAny>,
    len: Option<usize>,
) -> PyResult<Vec<f64>> {
    let a = as_f64(field, obj)?;
    let shape = a.shape().to_vec();
    let ok = shape.len() == 1 && len.is_none_or(|n| shape[0] == n);
    if !ok {
        let want = len.map_or("(m,)".to_string(), |n| format!("({n},)"));
        return Err(error(format!(
            "{field}: expected shape {want}, got {}",
            shape_text(&shape)
        )));
    }
    let v = values(&a)?;
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(error(format!("{field}[{i}] = {x}: must be finite")));
    }
    Ok(v)
}

/// The region Q: a convex polygon from a (k, 2) array, default the unit square.
pub(crate) fn region(obj: Option<&Bound<'_, PyAny>>) -> PyResult<ConvexPolygon> {
    match obj {
        None => Ok(ConvexPolygon::unit_square()),
        Some(o) if o.is_none() => Ok(ConvexPolygon::unit_square()),
        Some(o) => {
            let v = points("region", o)?;
            ConvexPolygon::new(&v).map_err(|e| {
                error(format!(
                    "region: {e}: must be a convex polygon with positive area"
                ))
            })
        }
    }
}

/// Points as a new (n, 2) float64 array.
pub(crate) fn points_out<'py>(
    py: Python<'py>,
    p: impl ExactSizeIterator<Item = [f64; 2]>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = p.len();
    let flat: Vec<f64> = p.flat_map(|q| q.into_iter()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([n, 2])?.into_any())
}

/// A new (n,) float64 array.
pub(crate) fn vector_out(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}
