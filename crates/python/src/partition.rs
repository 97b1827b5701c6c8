//! `voronoi(positions, region=None) -> Partition`: the Voronoi cells
//! `V_i = {q ∈ Q : ‖q − p_i‖ ≤ ‖q − p_j‖ ∀ j}` (sec. II) of the robots in the convex
//! region Q, exact (the geometry crate's partition, with its exact predicates).

use crate::arrays::{points, points_out, vector_out};
use crate::{error, guarded};
use ladybug_geometry::{ConvexPolygon, GeometryError, Point, VoronoiPartition};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// The cells of one partition (copied out of the Rust partition).
#[pyclass(frozen, module = "ladybug_coverage")]
pub(crate) struct Partition {
    generators: Vec<[f64; 2]>,
    region: Vec<[f64; 2]>,
    /// Cell i's vertices are `vertices[offsets[i]..offsets[i + 1]]` (counter-clockwise).
    vertices: Vec<[f64; 2]>,
    offsets: Vec<usize>,
    neighbors: Vec<Vec<usize>>,
    areas: Vec<f64>,
    on_boundary: Vec<bool>,
}

/// A geometry error with the field named as in the Python call (`positions[i]`).
pub(crate) fn geometry_error(e: &GeometryError) -> PyErr {
    match e {
        GeometryError::GeneratorOutside { index, x, y, .. } => error(format!(
            "positions[{index}] = [{x}, {y}]: must be inside the region ({e})"
        )),
        GeometryError::CoincidentGenerators {
            first,
            second,
            distance,
        } => error(format!(
            "positions[{first}] and positions[{second}] = distance {distance:e}: must be distinct positions (farther apart than 1e-12 of the region's size)"
        )),
        GeometryError::NoGenerators => error("positions: 0 robots: must be at least 1 robot"),
        GeometryError::NonFiniteGenerator { index, x, y } => error(format!(
            "positions[{index}] = [{x}, {y}]: must be finite coordinates"
        )),
        other => error(format!("positions: {other}")),
    }
}

/// The partition of `q` by `p`, or the error naming the robot.
pub(crate) fn partition(q: &ConvexPolygon, p: &[Point]) -> PyResult<VoronoiPartition> {
    if p.is_empty() {
        return Err(geometry_error(&GeometryError::NoGenerators));
    }
    VoronoiPartition::new(q, p).map_err(|e| geometry_error(&e))
}

fn xy(p: &Point) -> [f64; 2] {
    [p.x, p.y]
}

impl Partition {
    fn of(q: &ConvexPolygon, v: &VoronoiPartition) -> Self {
        let n = v.len();
        let mut vertices = Vec::new();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        for i in 0..n {
            vertices.extend(v.cell(i).vertices().iter().map(xy));
            offsets.push(vertices.len());
        }
        Self {
            generators: v.generators().iter().map(xy).collect(),
            region: q.vertices().iter().map(xy).collect(),
            vertices,
            offsets,
            neighbors: (0..n).map(|i| v.neighbors(i).to_vec()).collect(),
            areas: (0..n).map(|i| v.cell(i).area()).collect(),
            on_boundary: (0..n).map(|i| v.touches_boundary(i)).collect(),
        }
    }

    fn cell_points(&self, i: usize) -> &[[f64; 2]] {
        &self.vertices[self.offsets[i]..self.offsets[i + 1]]
    }
}

fn indices<'py>(py: Python<'py>, v: &[usize]) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v.iter().map(|&j| j as i64).collect()).into_any()
}

#[pymethods]
impl Partition {
    /// The robots' positions p_i, (n, 2).
    #[getter]
    fn generators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        points_out(py, self.generators.iter().copied())
    }

    /// The region Q's vertices, counter-clockwise, (k, 2).
    #[getter]
    fn region<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        points_out(py, self.region.iter().copied())
    }

    /// The cells V_i, one (k_i, 2) array each, counter-clockwise.
    #[getter]
    fn cells<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let cells = (0..self.areas.len())
            .map(|i| points_out(py, self.cell_points(i).iter().copied()))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, cells)
    }

    /// Every cell's vertices, concatenated, (M, 2): cell i is `vertices[offsets[i]:offsets[i+1]]`.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        points_out(py, self.vertices.iter().copied())
    }

    /// (n + 1,) int64 offsets into `vertices`.
    #[getter]
    fn offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        indices(py, &self.offsets)
    }

    /// For each robot, the robots whose cells share an edge with its cell (int64 arrays).
    #[getter]
    fn neighbors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.neighbors.iter().map(|v| indices(py, v)))
    }

    /// The cells' areas |V_i|, (n,).
    #[getter]
    fn areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector_out(py, self.areas.clone())
    }

    /// Whether cell i has an edge on the boundary of Q, (n,) bool.
    #[getter]
    fn on_boundary<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        PyArray1::from_vec(py, self.on_boundary.clone()).into_any()
    }

    fn __len__(&self) -> usize {
        self.areas.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Partition(n={}, vertices={})",
            self.areas.len(),
            self.vertices.len()
        )
    }
}

/// The Voronoi partition of `region` (default the unit square) by `positions` (n, 2).
#[pyfunction]
#[pyo3(signature = (positions, region = None))]
fn voronoi(
    py: Python<'_>,
    positions: &Bound<'_, PyAny>,
    region: Option<&Bound<'_, PyAny>>,
) -> PyResult<Partition> {
    let p = points("positions", positions)?;
    let q = crate::arrays::region(region)?;
    guarded(py, move || {
        let v = partition(&q, &p)?;
        Ok(Partition::of(&q, &v))
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Partition>()?;
    m.add_function(wrap_pyfunction!(voronoi, m)?)?;
    Ok(())
}
