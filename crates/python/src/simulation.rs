//! `Simulation`: a scenario (built-in or a TOML file in the CLI's format) stepped from
//! Python through the simulator's `Session` (the simulation `ladybug run` builds, stepped
//! and recorded as its loop does): the same scenario, seed and overrides give the same
//! bits as `ladybug run`.

use crate::arrays::{points_out, vector_out};
use crate::{error, guarded};
use ladybug_simulator::{
    BUILTIN_NAMES, IntegratorKind, Measurement, Overrides, Scenario, ScenarioError, Session,
    builtin, step_count,
};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// How long the GIL stays released between two checks for Ctrl-C (`check_signals`).
const SIGNAL_INTERVAL: Duration = Duration::from_millis(50);

/// The scenario named `arg` (a built-in) or read from the file `arg`, with the CLI's messages.
fn load(arg: &str) -> PyResult<Scenario> {
    if let Some(s) = builtin(arg) {
        return Ok(s);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(error(format!(
            "{arg}: neither a scenario file nor a built-in scenario (built-ins: {})",
            BUILTIN_NAMES.join(", ")
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| error(format!("{arg}: {e}")))?;
    Scenario::from_toml(&text).map_err(|e| error(format!("{arg}: {e}")))
}

fn integrator(name: &str) -> PyResult<IntegratorKind> {
    match name {
        "euler" => Ok(IntegratorKind::Euler),
        "rk4" => Ok(IntegratorKind::Rk4),
        "semi-implicit-euler" => Ok(IntegratorKind::SemiImplicitEuler),
        other => Err(error(format!(
            "integrator = {other:?}: must be 'euler', 'rk4' or 'semi-implicit-euler'"
        ))),
    }
}

/// A running simulation of one scenario (the robots' positions, time, and for a learned
/// density the estimates â_i, Λ_i, λ_i of every robot).
#[pyclass(frozen, module = "ladybug_coverage")]
pub(crate) struct Simulation {
    session: Mutex<Session>,
    name: String,
    adaptive: bool,
    robots: usize,
    dt: f64,
    duration: f64,
    record_every: usize,
    region: Vec<[f64; 2]>,
    exploration_gains: Vec<f64>,
}

impl Simulation {
    fn lock(&self) -> PyResult<MutexGuard<'_, Session>> {
        self.session.lock().map_err(|_| {
            error("the simulation failed part-way (an internal error) and cannot continue")
        })
    }

    /// Take `steps` steps with the GIL released, calling `each(session, k)` after step k
    /// (1-based), re-attaching every [`SIGNAL_INTERVAL`] to let Ctrl-C through.
    fn advance<F>(&self, py: Python<'_>, steps: usize, mut each: F) -> PyResult<()>
    where
        F: FnMut(&mut Session, usize) -> PyResult<()> + Send,
    {
        let mut k = 0;
        while k < steps {
            let each = &mut each;
            k = guarded(py, || {
                let mut guard = self.lock()?;
                let s: &mut Session = &mut guard;
                let start = Instant::now();
                // The steps between two signal checks on rayon's pool, entered once
                // (when a step's loops split), as `ladybug run` does.
                ladybug_control::on_thread_pool(s.loops(), || {
                    let mut k = k;
                    while k < steps {
                        s.step().map_err(error)?;
                        k += 1;
                        each(s, k)?;
                        if start.elapsed() > SIGNAL_INTERVAL {
                            break;
                        }
                    }
                    Ok(k)
                })
            })?;
            py.check_signals()?;
        }
        Ok(())
    }

    fn measure(&self, py: Python<'_>) -> PyResult<Measurement> {
        guarded(py, || self.lock()?.measure().map_err(error))
    }
}

fn opt(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (scenario, *, robots = None, seed = None, dt = None, duration = None, integrator = None))]
    fn new(
        py: Python<'_>,
        scenario: &str,
        robots: Option<usize>,
        seed: Option<u64>,
        dt: Option<f64>,
        duration: Option<f64>,
        integrator: Option<&str>,
    ) -> PyResult<Self> {
        if robots == Some(0) {
            return Err(error("robots = 0: must be at least 1 robot"));
        }
        let o = Overrides {
            seed,
            robots,
            dt,
            duration,
            integrator: integrator.map(self::integrator).transpose()?,
        };
        let s = load(scenario)?.with_overrides(&o);
        guarded(py, move || {
            let p = s.prepare().map_err(|e: ScenarioError| error(e))?;
            let session = Session::start(&p).map_err(error)?;
            let it = &p.scenario.integrator;
            Ok(Self {
                session: Mutex::new(session),
                name: p.scenario.name.clone(),
                adaptive: p.adaptive.is_some(),
                robots: p.positions.len(),
                dt: it.dt,
                duration: it.duration,
                record_every: it.record_every,
                region: p.region.vertices().iter().map(|v| [v.x, v.y]).collect(),
                exploration_gains: p.law.exploration_gains().to_vec(),
            })
        })
    }

    /// Take `steps` steps of dt (GIL released; Ctrl-C interrupts between steps).
    #[pyo3(signature = (steps = 1))]
    fn step(&self, py: Python<'_>, steps: i64) -> PyResult<()> {
        let steps = usize::try_from(steps)
            .map_err(|_| error(format!("steps = {steps}: must be non-negative")))?;
        self.advance(py, steps, |_, _| Ok(()))
    }

    /// The robots' positions p_i now, (n, 2).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        // Locked with the GIL released: a step in another thread holds the lock.
        let p: Vec<[f64; 2]> = guarded(py, || {
            Ok(self
                .lock()?
                .positions()
                .iter()
                .map(|p| [p.x, p.y])
                .collect())
        })?;
        points_out(py, p.into_iter())
    }

    /// The simulated time t.
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        guarded(py, || Ok(self.lock()?.time()))
    }

    /// Steps taken.
    #[getter]
    fn steps(&self, py: Python<'_>) -> PyResult<usize> {
        guarded(py, || Ok(self.lock()?.steps()))
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Whether the robots learn φ (sec. IV) or know it (sec. III).
    #[getter]
    fn adaptive(&self) -> bool {
        self.adaptive
    }

    /// The number of robots n.
    #[getter]
    fn robots(&self) -> usize {
        self.robots
    }

    /// The step dt.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// The scenario's duration (after overrides): `run()`'s default.
    #[getter]
    fn duration(&self) -> f64 {
        self.duration
    }

    /// Q's vertices, counter-clockwise, (k, 2).
    #[getter]
    fn region<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        points_out(py, self.region.iter().copied())
    }

    /// The exploration gains f_i (sec. III-A), (n,).
    #[getter]
    fn exploration_gains<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        vector_out(py, self.exploration_gains.clone())
    }

    /// The metrics now (the columns of `metrics.csv`, and `pe_eigenvalues` per robot for a
    /// learned density).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.measure(py)?;
        let r = &m.record;
        let d = PyDict::new(py);
        d.set_item("time", r.time)?;
        d.set_item("cost", r.cost)?;
        d.set_item("mean_true_error", r.mean_true_error)?;
        d.set_item("min_explored_fraction", r.min_explored_fraction)?;
        if self.adaptive {
            d.set_item("lyapunov", opt(r.lyapunov))?;
            d.set_item("mean_estimated_error", opt(r.mean_estimated_error))?;
            d.set_item("min_pe_eigenvalue", opt(r.min_pe_eigenvalue))?;
            d.set_item("pe_robots", r.pe_robots.unwrap_or(0))?;
            d.set_item("mean_parameter_error", opt(r.mean_parameter_error))?;
            d.set_item(
                "pe_eigenvalues",
                vector_out(py, m.pe_eigenvalues.clone().unwrap_or_default()),
            )?;
        }
        Ok(d)
    }

    /// Run for `duration` (default: the scenario's) from the current state, recording now,
    /// every `record_every` steps (default: the scenario's) and at the end, as `ladybug run`
    /// does; returns the time series (the columns of `metrics.csv`) and `trajectories`
    /// (records, n, 2).
    #[pyo3(signature = (duration = None, record_every = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        duration: Option<f64>,
        record_every: Option<i64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let duration = duration.unwrap_or(self.duration);
        if !(duration.is_finite() && duration > 0.0) {
            return Err(error(format!(
                "duration = {duration}: must be positive and finite"
            )));
        }
        if duration / self.dt > 1e8 {
            return Err(error(format!(
                "duration = {duration}: must be at most 1e8 steps of dt"
            )));
        }
        let every = record_every.unwrap_or(self.record_every as i64);
        let every = usize::try_from(every)
            .ok()
            .filter(|&e| e >= 1)
            .ok_or_else(|| error(format!("record_every = {every}: must be at least 1")))?;
        let steps = step_count(duration, self.dt);
        let mut records = Vec::with_capacity(steps / every + 2);
        let mut trajectory: Vec<f64> = Vec::new();
        let mut keep = |s: &mut Session| -> PyResult<()> {
            records.push(s.measure().map_err(error)?);
            trajectory.extend(s.positions().iter().flat_map(|p| [p.x, p.y]));
            Ok(())
        };
        guarded(py, || keep(&mut *self.lock()?))?;
        self.advance(py, steps, |s, k| {
            if k % every == 0 || k == steps {
                keep(s)?;
            }
            Ok(())
        })?;
        let n = self.robots;
        let rows = records.len();
        let col = |f: &dyn Fn(&Measurement) -> f64| -> Bound<'py, PyAny> {
            vector_out(py, records.iter().map(f).collect())
        };
        let d = PyDict::new(py);
        d.set_item("time", col(&|m| m.record.time))?;
        d.set_item("cost", col(&|m| m.record.cost))?;
        d.set_item("mean_true_error", col(&|m| m.record.mean_true_error))?;
        d.set_item(
            "min_explored_fraction",
            col(&|m| m.record.min_explored_fraction),
        )?;
        if self.adaptive {
            d.set_item("lyapunov", col(&|m| opt(m.record.lyapunov)))?;
            d.set_item(
                "mean_estimated_error",
                col(&|m| opt(m.record.mean_estimated_error)),
            )?;
            d.set_item(
                "min_pe_eigenvalue",
                col(&|m| opt(m.record.min_pe_eigenvalue)),
            )?;
            d.set_item(
                "pe_robots",
                PyArray1::from_vec(
                    py,
                    records
                        .iter()
                        .map(|m| m.record.pe_robots.unwrap_or(0) as i64)
                        .collect(),
                ),
            )?;
            d.set_item(
                "mean_parameter_error",
                col(&|m| opt(m.record.mean_parameter_error)),
            )?;
            let pe: Vec<f64> = records
                .iter()
                .flat_map(|m| {
                    m.pe_eigenvalues
                        .clone()
                        .unwrap_or_else(|| vec![f64::NAN; n])
                })
                .collect();
            d.set_item(
                "pe_eigenvalues",
                PyArray1::from_vec(py, pe).reshape([rows, n])?,
            )?;
        }
        d.set_item(
            "trajectories",
            PyArray1::from_vec(py, trajectory).reshape([rows, n, 2])?,
        )?;
        Ok(d)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let t = guarded(py, || Ok(self.lock()?.time()))?;
        Ok(format!(
            "Simulation({:?}, robots={}, t={t})",
            self.name, self.robots
        ))
    }
}

/// The built-in scenarios' names.
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    BUILTIN_NAMES.to_vec()
}

/// A built-in scenario as TOML (the CLI's `ladybug scenarios show NAME`).
#[pyfunction]
fn scenario_toml(name: &str) -> PyResult<String> {
    builtin(name)
        .map(|s| s.to_toml())
        .ok_or_else(|| error(ScenarioError::UnknownBuiltin(name.to_string())))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Simulation>()?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_toml, m)?)?;
    Ok(())
}
