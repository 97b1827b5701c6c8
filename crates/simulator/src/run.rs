//! Running a validated scenario and recording its metrics.

use crate::SimError;
use crate::explore::Explored;
use crate::output::{PE_THRESHOLD, Record, RunOutput};
use crate::scenario::{Density, Prepared};
use ladybug_adaptation::AdaptiveSimulation;
use ladybug_control::{BasisDensity, NonAdaptiveSimulation};
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};

fn to_xy(p: &[Point]) -> Vec<[f64; 2]> {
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

/// What the recording loop needs from either kind of simulation.
trait Runner: Send {
    fn step(&mut self) -> Result<(), ladybug_control::ControlError>;
    fn time(&self) -> f64;
    /// The current positions into `out` (reused: no allocation once warm).
    fn positions_into(&self, out: &mut Vec<Point>);
    /// The metrics at the current state (the explored fraction is filled in by the loop),
    /// and for a learned density `mineig(Λ_i)` per robot (eq. 34).
    fn metrics(&mut self) -> Result<Measurement, ladybug_control::ControlError>;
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
    fn metrics(&mut self) -> Result<Measurement, ladybug_control::ControlError> {
        let s = self.snapshot()?;
        let record = Record {
            time: self.time(),
            cost: s.cost,
            lyapunov: None,
            mean_true_error: s.mean_error,
            mean_estimated_error: None,
            min_pe_eigenvalue: None,
            pe_robots: None,
            mean_parameter_error: None,
            min_explored_fraction: 0.0,
        };
        Ok(Measurement {
            record,
            pe_eigenvalues: None,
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
    fn metrics(&mut self) -> Result<Measurement, ladybug_control::ControlError> {
        let m = AdaptiveSimulation::metrics(self)?;
        let record = Record {
            time: self.time(),
            cost: m.cost,
            lyapunov: Some(m.lyapunov),
            mean_true_error: m.mean_true_error,
            mean_estimated_error: Some(m.mean_estimated_error),
            min_pe_eigenvalue: Some(m.min_pe_eigenvalue()),
            pe_robots: Some(m.pe_robots(PE_THRESHOLD)),
            mean_parameter_error: Some(m.mean_parameter_error),
            min_explored_fraction: 0.0,
        };
        Ok(Measurement {
            record,
            pe_eigenvalues: Some(m.pe_eigenvalues),
        })
    }
}

/// A record, checked: no NaN or infinity ever reaches an output.
fn checked(r: Record) -> Result<Record, SimError> {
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

/// The metrics of one state, as recorded by [`run`], with what a record leaves out.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// The record (checked: every value finite).
    pub record: Record,
    /// `mineig(Λ_i)` per robot (eq. 34), learned-density runs only.
    pub pe_eigenvalues: Option<Vec<f64>>,
}

/// A run of a prepared scenario stepped by the caller: the loop [`run`] drives (so a
/// caller that steps and measures at the same steps gets the same bits). It tracks every
/// robot's explored area step by step.
pub struct Session {
    sim: Box<dyn Runner>,
    region: ConvexPolygon,
    explored: Explored,
    /// Positions now, and scratch for the next step's.
    now: Vec<Point>,
    next: Vec<Point>,
    steps: usize,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("time", &self.sim.time())
            .field("steps", &self.steps)
            .field("robots", &self.now.len())
            .finish_non_exhaustive()
    }
}

impl Session {
    /// Set up the scenario's simulation at t = 0 (known density: sec. III; learned: sec. IV).
    ///
    /// # Errors
    /// [`SimError::Step`] at t = 0 when the simulation cannot start.
    pub fn start(p: &Prepared) -> Result<Self, SimError> {
        let it = &p.scenario.integrator;
        let start_error = |e| SimError::Step {
            time: 0.0,
            source: e,
        };
        let sim: Box<dyn Runner> = match &p.adaptive {
            None => Box::new(
                NonAdaptiveSimulation::new(
                    p.region.clone(),
                    &p.positions,
                    p.density.clone(),
                    p.rule,
                    p.law.clone(),
                    p.integrator,
                    it.dt,
                    it.allow_unstable,
                )
                .map_err(start_error)?,
            ),
            Some(a) => {
                let Density::Basis(truth) = &p.density else {
                    unreachable!("prepare() requires a basis density for adaptive runs")
                };
                Box::new(
                    AdaptiveSimulation::new(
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
                    .map_err(start_error)?,
                )
            }
        };
        let mut now = Vec::with_capacity(p.positions.len());
        sim.positions_into(&mut now);
        Ok(Self {
            sim,
            region: p.region.clone(),
            explored: Explored::new(&p.region, &p.positions),
            next: Vec::with_capacity(now.len()),
            now,
            steps: 0,
        })
    }

    /// One integration step of `dt`, and every robot's explored area along it.
    ///
    /// # Errors
    /// [`SimError::Step`] with the time when the step fails (the state is then unchanged
    /// or partly advanced, as the controller's step leaves it).
    pub fn step(&mut self) -> Result<(), SimError> {
        self.sim.step().map_err(|e| SimError::Step {
            time: self.sim.time(),
            source: e,
        })?;
        self.sim.positions_into(&mut self.next);
        for (i, (a, b)) in self.now.iter().zip(&self.next).enumerate() {
            self.explored.add_segment(i, *a, *b);
        }
        std::mem::swap(&mut self.now, &mut self.next);
        self.steps += 1;
        Ok(())
    }

    /// The simulated time t.
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The robots' positions `p_i` now.
    pub fn positions(&self) -> &[Point] {
        &self.now
    }

    /// The metrics at the current state, checked (no NaN or infinity).
    ///
    /// # Errors
    /// [`SimError::Step`] when they cannot be computed, [`SimError::NonFinite`].
    pub fn measure(&mut self) -> Result<Measurement, SimError> {
        let mut m = self.sim.metrics().map_err(|e| SimError::Step {
            time: self.sim.time(),
            source: e,
        })?;
        m.record.min_explored_fraction = self.explored.min_fraction();
        m.record = checked(m.record)?;
        if m.pe_eigenvalues.iter().flatten().any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                time: m.record.time,
            });
        }
        Ok(m)
    }

    /// The Voronoi cells of the current positions, robot by robot (counter-clockwise).
    ///
    /// # Errors
    /// [`SimError::Step`] when the partition fails.
    pub fn cells(&self) -> Result<Vec<Vec<[f64; 2]>>, SimError> {
        let cells = VoronoiPartition::new(&self.region, &self.now).map_err(|e| SimError::Step {
            time: self.sim.time(),
            source: e.into(),
        })?;
        Ok((0..self.now.len())
            .map(|i| to_xy(cells.cell(i).vertices()))
            .collect())
    }
}

/// Records and recorded positions.
type Driven = (Vec<Record>, Vec<Vec<[f64; 2]>>);

/// Step `sim` `steps` times, recording every `every` steps (and at the start and the
/// end). Returns the records and the recorded positions.
fn drive(
    sim: &mut Session,
    steps: usize,
    every: usize,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<Driven, SimError> {
    let mut records = Vec::with_capacity(steps / every + 2);
    let mut trajectory = Vec::with_capacity(steps / every + 2);
    let mut record = |sim: &mut Session| -> Result<(), SimError> {
        records.push(sim.measure()?.record);
        trajectory.push(to_xy(sim.positions()));
        Ok(())
    };
    record(sim)?;
    for k in 1..=steps {
        sim.step()?;
        if k % every == 0 || k == steps {
            record(sim)?;
            progress(k as f64 / steps as f64);
        }
    }
    Ok((records, trajectory))
}

/// The number of steps of `dt` in `duration` (rounded to the nearest), as [`run`] takes.
pub fn step_count(duration: f64, dt: f64) -> usize {
    (duration / dt).round() as usize
}

/// Run a prepared scenario to its duration, calling `progress(fraction)` now and then.
///
/// # Errors
/// [`SimError::Step`] when a step fails (with its time), [`SimError::NonFinite`] if a
/// metric came out NaN or infinite (never written to an output).
pub fn run(p: &Prepared, progress: &(dyn Fn(f64) + Sync)) -> Result<RunOutput, SimError> {
    let it = &p.scenario.integrator;
    let steps = step_count(it.duration, it.dt);
    let n = p.positions.len();
    let mut sim = Session::start(p)?;
    let (records, trajectory) = drive(&mut sim, steps, it.record_every, progress)?;
    let final_cells = sim.cells()?;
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
        final_cells,
    })
}
