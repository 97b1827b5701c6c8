//! Running a validated scenario and recording its metrics.

use crate::SimError;
use crate::explore::Explored;
use crate::output::{PE_THRESHOLD, Record, RunOutput};
use crate::scenario::{Density, Prepared};
use ladybug_adaptation::AdaptiveSimulation;
use ladybug_control::{BasisDensity, NonAdaptiveSimulation};
use ladybug_geometry::{Point, VoronoiPartition};

pub(crate) fn to_xy(p: &[Point]) -> Vec<[f64; 2]> {
    p.iter().map(|p| [p.x, p.y]).collect()
}

fn gaussian_centres(d: &Density) -> Vec<[f64; 2]> {
    match d {
        Density::Mixture(m) => m
            .gaussians()
            .iter()
            .filter(|g| g.weight > 0.0)
            .map(|g| [g.mean.x, g.mean.y])
            .collect(),
        Density::Basis(b) => {
            let off = usize::from(b.network().has_constant());
            let a = b.parameters();
            let big = a[off..].iter().copied().fold(0.0, f64::max);
            b.network()
                .gaussians()
                .iter()
                .zip(&a[off..])
                .filter(|(_, w)| **w >= 0.1 * big)
                .map(|(g, _)| [g.mean.x, g.mean.y])
                .collect()
        }
    }
}

/// What the recording loop needs from either kind of simulation (also `Session`'s).
pub(crate) trait Runner: Send {
    fn step(&mut self) -> Result<(), ladybug_control::ControlError>;
    fn time(&self) -> f64;
    /// The current positions into `out` (reused: no allocation once warm).
    fn positions_into(&self, out: &mut Vec<Point>);
    /// The metrics at the current state (the explored fraction is filled in by the loop).
    fn metrics(&mut self) -> Result<Record, ladybug_control::ControlError>;
    /// `mineig(Λ_i)` per robot (eq. 34), learned-density runs only.
    fn pe_eigenvalues(&mut self) -> Result<Option<Vec<f64>>, ladybug_control::ControlError> {
        Ok(None)
    }
}

impl Runner for NonAdaptiveSimulation<Density> {
    fn step(&mut self) -> Result<(), ladybug_control::ControlError> {
        NonAdaptiveSimulation::step(self)
    }
    fn time(&self) -> f64 {
        NonAdaptiveSimulation::time(self)
    }
    fn positions_into(&self, out: &mut Vec<Point>) {
        out.clear();
        out.extend(self.state().chunks_exact(2).map(|c| Point::new(c[0], c[1])));
    }
    fn metrics(&mut self) -> Result<Record, ladybug_control::ControlError> {
        let s = self.snapshot()?;
        Ok(Record {
            time: self.time(),
            cost: s.cost,
            lyapunov: None,
            mean_true_error: s.mean_error,
            mean_estimated_error: None,
            min_pe_eigenvalue: None,
            pe_robots: None,
            mean_parameter_error: None,
            min_explored_fraction: 0.0,
        })
    }
}

impl Runner for AdaptiveSimulation<BasisDensity> {
    fn step(&mut self) -> Result<(), ladybug_control::ControlError> {
        AdaptiveSimulation::step(self)
    }
    fn time(&self) -> f64 {
        AdaptiveSimulation::time(self)
    }
    fn positions_into(&self, out: &mut Vec<Point>) {
        let b = ladybug_adaptation::block_len(self.system().basis_len());
        out.clear();
        out.extend(self.state().chunks_exact(b).map(|c| Point::new(c[0], c[1])));
    }
    fn metrics(&mut self) -> Result<Record, ladybug_control::ControlError> {
        let m = AdaptiveSimulation::metrics(self)?;
        Ok(Record {
            time: self.time(),
            cost: m.cost,
            lyapunov: Some(m.lyapunov),
            mean_true_error: m.mean_true_error,
            mean_estimated_error: Some(m.mean_estimated_error),
            min_pe_eigenvalue: Some(m.min_pe_eigenvalue()),
            pe_robots: Some(m.pe_robots(PE_THRESHOLD)),
            mean_parameter_error: Some(m.mean_parameter_error),
            min_explored_fraction: 0.0,
        })
    }
    fn pe_eigenvalues(&mut self) -> Result<Option<Vec<f64>>, ladybug_control::ControlError> {
        Ok(Some(AdaptiveSimulation::metrics(self)?.pe_eigenvalues))
    }
}

/// A record, checked: no NaN or infinity ever reaches an output.
pub(crate) fn checked(r: Record) -> Result<Record, SimError> {
    let vals = [
        Some(r.cost),
        r.lyapunov,
        Some(r.mean_true_error),
        r.mean_estimated_error,
        r.min_pe_eigenvalue,
        r.mean_parameter_error,
        Some(r.min_explored_fraction),
    ];
    if vals.iter().flatten().all(|v| v.is_finite()) {
        Ok(r)
    } else {
        Err(SimError::NonFinite { time: r.time })
    }
}

/// Records, recorded positions, final positions.
type Driven = (Vec<Record>, Vec<Vec<[f64; 2]>>, Vec<Point>);

/// Step `sim` `steps` times, tracking the explored area every step and recording every
/// `every` steps (and at t = 0 and the end). Returns the records, the recorded positions
/// and the final positions.
fn drive(
    sim: &mut dyn Runner,
    steps: usize,
    every: usize,
    explored: &mut Explored,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<Driven, SimError> {
    let fail = |sim: &dyn Runner, e| SimError::Step {
        time: sim.time(),
        source: e,
    };
    let mut records = Vec::with_capacity(steps / every + 2);
    let mut trajectory = Vec::with_capacity(steps / every + 2);
    let mut record =
        |sim: &mut dyn Runner, explored: &Explored, at: &[Point]| -> Result<(), SimError> {
            let mut r = sim.metrics().map_err(|e| fail(sim, e))?;
            r.min_explored_fraction = explored.min_fraction();
            records.push(checked(r)?);
            trajectory.push(to_xy(at));
            Ok(())
        };
    let (mut prev, mut now) = (Vec::new(), Vec::new());
    sim.positions_into(&mut prev);
    record(sim, explored, &prev)?;
    for k in 1..=steps {
        sim.step().map_err(|e| fail(sim, e))?;
        sim.positions_into(&mut now);
        for (i, (a, b)) in prev.iter().zip(&now).enumerate() {
            explored.add_segment(i, *a, *b);
        }
        std::mem::swap(&mut prev, &mut now);
        if k % every == 0 || k == steps {
            record(sim, explored, &prev)?;
            progress(k as f64 / steps as f64);
        }
    }
    Ok((records, trajectory, prev))
}

/// Run a prepared scenario to its duration, calling `progress(fraction)` now and then.
///
/// # Errors
/// [`SimError::Step`] when a step fails (with its time), [`SimError::NonFinite`] if a
/// metric came out NaN or infinite (never written to an output).
pub fn run(p: &Prepared, progress: &(dyn Fn(f64) + Sync)) -> Result<RunOutput, SimError> {
    let it = &p.scenario.integrator;
    let steps = (it.duration / it.dt).round() as usize;
    let mut explored = Explored::new(&p.region, &p.positions);
    let n = p.positions.len();
    let start_error = |e| SimError::Step {
        time: 0.0,
        source: e,
    };
    let (records, trajectory, final_positions) = match &p.adaptive {
        None => {
            let mut sim = NonAdaptiveSimulation::new(
                p.region.clone(),
                &p.positions,
                p.density.clone(),
                p.rule,
                p.law.clone(),
                p.integrator,
                it.dt,
                it.allow_unstable,
            )
            .map_err(start_error)?;
            drive(&mut sim, steps, it.record_every, &mut explored, progress)?
        }
        Some(a) => {
            let Density::Basis(truth) = &p.density else {
                unreachable!("prepare() requires a basis density for adaptive runs")
            };
            let mut sim = AdaptiveSimulation::new(
                p.region.clone(),
                &p.positions,
                truth.clone(),
                a.parameters.clone(),
                a.basis.clone(),
                a.gains.clone(),
                p.law.clone(),
                p.rule,
                a.method,
                it.dt,
                it.allow_unstable,
            )
            .map_err(start_error)?;
            drive(&mut sim, steps, it.record_every, &mut explored, progress)?
        }
    };
    let cells = VoronoiPartition::new(&p.region, &final_positions).map_err(|e| SimError::Step {
        time: it.duration,
        source: e.into(),
    })?;
    Ok(RunOutput {
        scenario: p.scenario.name.clone(),
        adaptive: p.adaptive.is_some(),
        robots: n,
        steps,
        dt: it.dt,
        duration: steps as f64 * it.dt,
        exploration_gains: p.law.exploration_gains().to_vec(),
        region: to_xy(p.region.vertices()),
        gaussian_centres: gaussian_centres(&p.density),
        records,
        trajectory,
        final_cells: (0..n).map(|i| to_xy(cells.cell(i).vertices())).collect(),
    })
}
