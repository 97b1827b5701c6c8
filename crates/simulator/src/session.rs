//! A run stepped by the caller (the Python bindings' `Simulation`): the same simulation,
//! steps, explored-area tracking and checked records as [`crate::run`]'s loop, so a caller
//! that steps and measures at the same steps gets the same bits (tested against
//! `ladybug run` by `python/tests/test_simulation.py`).

use crate::SimError;
use crate::explore::Explored;
use crate::output::Record;
use crate::run::{Runner, checked, to_xy};
use crate::scenario::Prepared;
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};

/// The metrics of one state, as [`crate::run`] records them, with what a record leaves out.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// The record (checked: every value finite).
    pub record: Record,
    /// `mineig(Λ_i)` per robot (eq. 34), learned-density runs only.
    pub pe_eigenvalues: Option<Vec<f64>>,
}

/// A run of a prepared scenario stepped by the caller; it tracks every robot's explored
/// area step by step, as [`crate::run`] does.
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
    /// Set up the scenario's simulation at t = 0 (known density: sec. III; learned: sec. IV),
    /// with the arguments [`crate::run`] gives it.
    ///
    /// # Errors
    /// [`SimError::Step`] at t = 0 when the simulation cannot start.
    pub fn start(p: &Prepared) -> Result<Self, SimError> {
        let sim = crate::run::start(p).map_err(|e| SimError::Step {
            time: 0.0,
            source: e,
        })?;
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
    /// [`SimError::Step`] with the time when the step fails.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.sim.step().map_err(|e| SimError::Step {
            time: self.sim.time(),
            source: e,
        })?;
        self.sim.positions_into(&mut self.next);
        self.explored.add_steps(&self.now, &self.next);
        std::mem::swap(&mut self.now, &mut self.next);
        self.steps += 1;
        Ok(())
    }

    /// The simulated time t.
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Whether a step's parallel loops split: a caller taking many steps enters rayon's
    /// pool once for all of them with [`ladybug_control::on_thread_pool`] and this (each
    /// step then starts its loops from inside the pool, as [`crate::run`]'s do, instead
    /// of handing itself to the pool and back, two context switches per step).
    pub fn loops(&self) -> ladybug_control::Loops {
        self.sim.loops()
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
        let fail = |sim: &dyn Runner, e| SimError::Step {
            time: sim.time(),
            source: e,
        };
        let mut record = self.sim.metrics().map_err(|e| fail(&*self.sim, e))?;
        record.min_explored_fraction = self.explored.min_fraction();
        let record = checked(record)?;
        let pe_eigenvalues = self.sim.pe_eigenvalues().map_err(|e| fail(&*self.sim, e))?;
        if pe_eigenvalues.iter().flatten().any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite { time: record.time });
        }
        Ok(Measurement {
            record,
            pe_eigenvalues,
        })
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

/// The number of steps of `dt` in `duration` (rounded to the nearest), as [`crate::run`]
/// takes.
pub fn step_count(duration: f64, dt: f64) -> usize {
    (duration / dt).round() as usize
}
