//! Python bindings of ladybug: the module `ladybug_coverage._core`, wrapped by the
//! pure-Python package `ladybug_coverage` (`python/ladybug_coverage`, with the type stub
//! `__init__.pyi`). See `docs/python.md`.
//!
//! ```python
//! import ladybug_coverage as lc
//! part = lc.voronoi([[0.2, 0.3], [0.7, 0.6], [0.4, 0.9]])      # V_i in the unit square
//! cov = lc.coverage(part.generators, lc.GaussianMixture.paper())  # M, C, H (eq. 1-3)
//! ```
//!
//! - `arrays`: array-likes in (checked shapes, never transposed), numpy arrays out;
//! - `partition`: `voronoi` and `Partition` (the cells V_i of sec. II);
//! - `density`: the sensory functions φ (eq. 11, 12) and a Python callable as φ;
//! - `coverage`: `coverage`, the cell integrals M, L, C and H (eq. 1-3);
//! - `simulation`: `Simulation`, a scenario stepped from Python (the `ladybug run` loop).
//!
//! Every computation runs with the GIL released ([`guarded`]); every failure is a
//! `LadybugError` (a `ValueError`) with the library's field-naming message; a panic is
//! caught and raised as a `LadybugError` too, never reaching the interpreter.

mod arrays;
mod coverage;
mod density;
mod partition;
mod simulation;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    ladybug_coverage,
    LadybugError,
    PyValueError,
    "Invalid input or a failed computation; the message names the field and the value."
);

/// A `LadybugError` with this message.
pub(crate) fn error(message: impl std::fmt::Display) -> PyErr {
    LadybugError::new_err(message.to_string())
}

/// Run `work` with the GIL released, turning a panic into a `LadybugError` (the state it
/// leaves behind is reported as an internal error, never as a result).
pub(crate) fn guarded<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    F: FnOnce() -> PyResult<T> + Send,
    T: Send,
{
    py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).unwrap_or_else(|p| {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(error(format!("internal error (please report): {what}")))
        })
    })
}

/// The module `ladybug_coverage._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LadybugError", m.py().get_type::<LadybugError>())?;
    m.add("DEFAULT_TOLERANCE", ladybug_quadrature::DEFAULT_TOLERANCE)?;
    partition::register(m)?;
    density::register(m)?;
    coverage::register(m)?;
    simulation::register(m)?;
    Ok(())
}
