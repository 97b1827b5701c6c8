//! `coverage(positions, density, region=None, rule="auto", tolerance=None)`: per robot
//! the mass `M_{V_i} = ∫_{V_i} φ` and first moment `L_{V_i} = ∫_{V_i} q φ` (eq. 2), the
//! centroid `C_{V_i} = L/M` (eq. 3), the error `e_i = C_{V_i} − p_i` (eq. 4), the cell's
//! cost `∫_{V_i} ½‖q − p_i‖² φ` and `H(P)`, their sum (eq. 1).

use crate::arrays::{points, points_out, vector_out};
use crate::density::Phi;
use crate::partition::partition;
use crate::{error, guarded};
use ladybug_control::SensoryFunction;
use ladybug_geometry::Point;
use ladybug_quadrature::{CoverageMoments, DEFAULT_TOLERANCE, Rule, coverage_moments_batched};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// The `rule` and `tolerance` arguments as a rule.
fn rule(rule: &Bound<'_, PyAny>, tolerance: Option<f64>) -> PyResult<Rule> {
    let tol = |default: f64| -> PyResult<f64> {
        let t = tolerance.unwrap_or(default);
        if t.is_finite() && t > 0.0 {
            Ok(t)
        } else {
            Err(error(format!(
                "tolerance = {t}: must be positive and finite"
            )))
        }
    };
    let no_tol = |name: &str| -> PyResult<()> {
        match tolerance {
            Some(t) => Err(error(format!(
                "tolerance = {t}: only for rule='auto' or rule='adaptive' (the {name} rule has none)"
            ))),
            None => Ok(()),
        }
    };
    if let Ok(degree) = rule.extract::<i64>() {
        no_tol("triangle")?;
        return u32::try_from(degree)
            .ok()
            .and_then(|d| Rule::triangle(d).ok())
            .ok_or_else(|| {
                error(format!(
                    "rule = {degree}: a triangle rule's degree must be between 1 and 30"
                ))
            });
    }
    let name: String = rule
        .extract()
        .map_err(|_| error("rule: must be 'auto', 'adaptive', 'paper-grid' or a degree 1..30"))?;
    match name.as_str() {
        "auto" => Rule::auto(tol(DEFAULT_TOLERANCE)?).map_err(error),
        "adaptive" => Rule::adaptive(tol(DEFAULT_TOLERANCE)?).map_err(error),
        "paper-grid" => {
            no_tol("paper-grid")?;
            Ok(Rule::PaperGrid)
        }
        other => Err(error(format!(
            "rule = {other:?}: must be 'auto', 'adaptive', 'paper-grid' or a degree 1..30"
        ))),
    }
}

/// The cell integrals of robot i, with the rule resolved for its cell as
/// `ladybug_control::cell_coverage` does (`Rule::for_cell` from φ's length scales).
fn cell(
    v: &ladybug_geometry::VoronoiPartition,
    i: usize,
    phi: &dyn SensoryFunction,
    rule: &Rule,
) -> PyResult<CoverageMoments> {
    let c = v.cell(i);
    let r = rule.for_cell(c, phi.length_scales().as_ref());
    coverage_moments_batched(c, v.generators()[i], &r, |b, out| phi.values_chunk(b, out))
        .map_err(|e| error(format!("cell integrals of robot {i}: {e}")))
}

#[pyfunction]
#[pyo3(signature = (positions, density, region = None, rule = None, tolerance = None))]
fn coverage<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    density: &Bound<'py, PyAny>,
    region: Option<&Bound<'py, PyAny>>,
    rule: Option<&Bound<'py, PyAny>>,
    tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p: Vec<Point> = points("positions", positions)?;
    let q = crate::arrays::region(region)?;
    let phi = Phi::from_py(density)?;
    let auto = pyo3::types::PyString::new(py, "auto").into_any();
    let rule = self::rule(rule.unwrap_or(&auto), tolerance)?;
    let phi_ref = &phi;
    let at = p.clone();
    let moments = guarded(py, move || {
        let v = partition(&q, &p)?;
        match phi_ref {
            Phi::Known(d) => (0..v.len())
                .into_par_iter()
                .map(|i| cell(&v, i, d, &rule))
                .collect::<PyResult<Vec<_>>>(),
            Phi::Python(d) => {
                let r = (0..v.len())
                    .map(|i| cell(&v, i, d, &rule))
                    .collect::<PyResult<Vec<_>>>();
                match d.take_failure() {
                    Some(e) => Err(e),
                    None => r,
                }
            }
        }
    })?;
    let p = at;
    let out = PyDict::new(py);
    out.set_item(
        "mass",
        vector_out(py, moments.iter().map(|m| m.mass).collect()),
    )?;
    out.set_item(
        "moment",
        points_out(py, moments.iter().map(|m| [m.moment.x, m.moment.y]))?,
    )?;
    out.set_item(
        "centroid",
        points_out(py, moments.iter().map(|m| [m.centroid.x, m.centroid.y]))?,
    )?;
    out.set_item(
        "error",
        points_out(
            py,
            moments.iter().zip(&p).map(|(m, &pi)| {
                let e = m.error(pi);
                [e.x, e.y]
            }),
        )?,
    )?;
    out.set_item(
        "cost",
        vector_out(py, moments.iter().map(|m| m.cost).collect()),
    )?;
    out.set_item("total_cost", moments.iter().map(|m| m.cost).sum::<f64>())?;
    let estimates: Option<Vec<f64>> = moments.iter().map(|m| m.report.error_estimate).collect();
    if let Some(e) = estimates {
        out.set_item("error_estimate", vector_out(py, e))?;
    }
    out.set_item(
        "at_floor",
        PyArray1::from_vec(py, moments.iter().map(|m| m.report.at_floor).collect()),
    )?;
    out.set_item(
        "evaluations",
        PyArray1::from_vec(
            py,
            moments
                .iter()
                .map(|m| m.report.evaluations as i64)
                .collect(),
        ),
    )?;
    Ok(out)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(coverage, m)?)?;
    Ok(())
}
