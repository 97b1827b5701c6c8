//! Running a validated scenario and recording its metrics.

use crate::SimError;
use crate::explore::Explored;
use crate::output::{PE_THRESHOLD, Record, RunOutput};
use crate::scenario::{Density, Prepared};
use ladybug_adaptation::AdaptiveSimulation;
use ladybug_control::{BasisDensity, NonAdaptiveSimulation};
use ladybug_geometry::{Point, VoronoiPartition};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub(crate) fn to_xy(p: &[Point]) -> Vec<[f64; 2]> {
    p.iter().map(|p| [p.x, p.y]).collect()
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
    /// Whether a step's parallel loops split ([`ladybug_control::Loops`]).
    fn loops(&self) -> ladybug_control::Loops;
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
    fn loops(&self) -> ladybug_control::Loops {
        NonAdaptiveSimulation::loops(self)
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
    fn loops(&self) -> ladybug_control::Loops {
        AdaptiveSimulation::loops(self)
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

/// Which robots' positions a run keeps at every record, in [`RunOutput::trajectory`] (the
/// figures draw them; an observer sees every robot whatever this says).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Track {
    /// Every robot.
    #[default]
    All,
    /// At most this many: every robot when there are no more, else a subset drawn
    /// uniformly without replacement from the scenario's robot seed ([`tracked_subset`]).
    AtMost(usize),
}

/// `max` of the robots `0..n` drawn uniformly without replacement (a partial
/// Fisher–Yates shuffle driven by ChaCha8 from `seed`), in increasing order; all of them
/// when `n <= max`. The same `(n, max, seed)` always gives the same subset.
pub fn tracked_subset(n: usize, max: usize, seed: u64) -> Vec<usize> {
    let mut all: Vec<usize> = (0..n).collect();
    if n <= max {
        return all;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..max {
        let j = rng.random_range(i..n);
        all.swap(i, j);
    }
    all.truncate(max);
    all.sort_unstable();
    all
}

/// A callback that sees every record with every robot's position (called on a worker
/// thread of rayon's pool, where the run goes: [`run_with`]).
pub type RecordObserver<'a> = &'a mut (dyn FnMut(&Record, &[Point]) + Send);

/// How to run: which positions to keep, whom to tell about progress and records.
pub struct RunOptions<'a> {
    /// The robots whose positions are kept at every record.
    pub track: Track,
    /// Called with the fraction done after every record.
    pub progress: &'a (dyn Fn(f64) + Sync),
    /// Called at every record (t = 0, every `record-every` steps and at the end) with the
    /// record and every robot's position, e.g. to stream them to a file as the run goes.
    pub on_record: Option<RecordObserver<'a>>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            track: Track::All,
            progress: &|_| {},
            on_record: None,
        }
    }
}

/// Records, recorded positions of the tracked robots, final positions.
type Driven = (Vec<Record>, Vec<Vec<[f64; 2]>>, Vec<Point>);

/// Step `sim` `steps` times, tracking the explored area every step and recording every
/// `every` steps (and at t = 0 and the end). Returns the records, the recorded positions
/// of the `tracked` robots and the final positions.
fn drive(
    sim: &mut dyn Runner,
    steps: usize,
    every: usize,
    explored: &mut Explored,
    tracked: &[usize],
    options: &mut RunOptions<'_>,
) -> Result<Driven, SimError> {
    let fail = |sim: &dyn Runner, e| SimError::Step {
        time: sim.time(),
        source: e,
    };
    let mut records = Vec::with_capacity(steps / every + 2);
    let mut trajectory = Vec::with_capacity(steps / every + 2);
    let mut record = |sim: &mut dyn Runner,
                      explored: &Explored,
                      at: &[Point],
                      options: &mut RunOptions<'_>|
     -> Result<(), SimError> {
        let mut r = sim.metrics().map_err(|e| fail(sim, e))?;
        r.min_explored_fraction = explored.min_fraction();
        let r = checked(r)?;
        if let Some(f) = options.on_record.as_mut() {
            f(&r, at);
        }
        records.push(r);
        trajectory.push(tracked.iter().map(|&i| [at[i].x, at[i].y]).collect());
        Ok(())
    };
    let (mut prev, mut now) = (Vec::new(), Vec::new());
    sim.positions_into(&mut prev);
    record(sim, explored, &prev, options)?;
    for k in 1..=steps {
        sim.step().map_err(|e| fail(sim, e))?;
        sim.positions_into(&mut now);
        explored.add_steps(&prev, &now);
        std::mem::swap(&mut prev, &mut now);
        if k % every == 0 || k == steps {
            record(sim, explored, &prev, options)?;
            (options.progress)(k as f64 / steps as f64);
        }
    }
    Ok((records, trajectory, prev))
}

/// Run a prepared scenario to its duration, keeping every robot's positions at every
/// record, calling `progress(fraction)` now and then.
///
/// # Errors
/// As [`run_with`].
pub fn run(p: &Prepared, progress: &(dyn Fn(f64) + Sync)) -> Result<RunOutput, SimError> {
    run_with(
        p,
        RunOptions {
            progress,
            ..RunOptions::default()
        },
    )
}

/// The simulation a prepared scenario describes, at t = 0.
pub enum Simulation {
    /// Known density (sec. III): the non-adaptive ladybug law (eq. 7, 10).
    Known(Box<NonAdaptiveSimulation<Density>>),
    /// Learned density (sec. IV): the adaptive law with its projected learner (eq. 12-24).
    Learned(Box<AdaptiveSimulation<BasisDensity>>),
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (kind, time) = match self {
            Simulation::Known(s) => ("Known", s.time()),
            Simulation::Learned(s) => ("Learned", s.time()),
        };
        f.debug_struct("Simulation")
            .field("kind", &kind)
            .field("time", &time)
            .finish_non_exhaustive()
    }
}

impl Prepared {
    /// The scenario's simulation at t = 0 with the prepared region, start, density, law,
    /// rule, integrator, step and step bound: the one constructor that [`run_with`],
    /// [`crate::Session`] and the benches share.
    ///
    /// # Errors
    /// The simulation's error at t = 0 (a start outside Q, a step above the stability
    /// bound).
    pub fn simulation(&self) -> Result<Simulation, ladybug_control::ControlError> {
        let it = &self.scenario.integrator;
        Ok(match &self.adaptive {
            None => Simulation::Known(Box::new(
                NonAdaptiveSimulation::builder(&self.positions)
                    .region(self.region.clone())
                    .density(self.density.clone())
                    .rule(self.rule)
                    .law(self.law.clone())
                    .integrator(self.integrator)
                    .dt(it.dt)
                    .step_bound(it.step_bound())
                    .build()?,
            )),
            Some(a) => {
                let Density::Basis(truth) = &self.density else {
                    unreachable!("prepare() requires a basis density for adaptive runs")
                };
                Simulation::Learned(Box::new(
                    AdaptiveSimulation::builder(&self.positions)
                        .region(self.region.clone())
                        .sensory_function(truth.clone(), a.parameters.clone())
                        .basis(a.basis.clone())
                        .gains(a.gains.clone())
                        .law(self.law.clone())
                        .rule(self.rule)
                        .integrator(a.method)
                        .dt(it.dt)
                        .step_bound(it.step_bound())
                        .build()?,
                ))
            }
        })
    }
}

/// [`Prepared::simulation`] behind what the recording loop needs.
pub(crate) fn start(p: &Prepared) -> Result<Box<dyn Runner>, ladybug_control::ControlError> {
    Ok(match p.simulation()? {
        Simulation::Known(s) => s,
        Simulation::Learned(s) => s,
    })
}

/// Run a prepared scenario to its duration as `options` say.
///
/// # Errors
/// [`SimError::Step`] when a step fails (with its time), [`SimError::NonFinite`] if a
/// metric came out NaN or infinite (never written to an output).
pub fn run_with(p: &Prepared, options: RunOptions<'_>) -> Result<RunOutput, SimError> {
    // The whole run on the pool, entered once ([`ladybug_control::on_thread_pool`]): each
    // step and record then starts its parallel loops from inside it; entered whatever the
    // size, one hand-over per run.
    ladybug_control::on_thread_pool(ladybug_control::Loops::Split, || run_here(p, options))
}

/// [`run_with`] on the calling thread.
fn run_here(p: &Prepared, mut options: RunOptions<'_>) -> Result<RunOutput, SimError> {
    let it = &p.scenario.integrator;
    let steps = (it.duration / it.dt).round() as usize;
    let mut explored = Explored::new(&p.region, &p.positions);
    let n = p.positions.len();
    let tracked = match options.track {
        Track::All => (0..n).collect(),
        Track::AtMost(max) => tracked_subset(n, max, p.scenario.robots.seed),
    };
    let mut sim = start(p).map_err(|e| SimError::Step {
        time: 0.0,
        source: e,
    })?;
    let (records, trajectory, final_positions) = drive(
        sim.as_mut(),
        steps,
        it.record_every,
        &mut explored,
        &tracked,
        &mut options,
    )?;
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
        gaussian_centres: p.density.weighted_centres(),
        records,
        tracked,
        trajectory,
        final_positions: to_xy(&final_positions),
        final_cells: (0..n).map(|i| to_xy(cells.cell(i).vertices())).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{IntegratorKind, builtin};

    fn final_bits(name: &str, kind: IntegratorKind, record_every: usize) -> Vec<u64> {
        let mut s = builtin(name).unwrap();
        s.robots.count = Some(40);
        s.robots.draw_box = None;
        s.integrator.kind = kind;
        s.integrator.duration = 0.12;
        s.integrator.record_every = record_every;
        s.quadrature = crate::QuadratureSpec::Triangle { degree: 6 };
        let out = run(&s.prepare().unwrap(), &|_| {}).unwrap();
        out.final_positions
            .iter()
            .flat_map(|p| [p[0].to_bits(), p[1].to_bits()])
            .collect()
    }

    /// Recording metrics between steps (which the evaluation memos of the simulations make
    /// cheap: a recorded state is evaluated once) leaves the trajectory bit for bit as it
    /// is without them, for each kind of step.
    #[test]
    fn records_do_not_change_the_trajectory() {
        for (name, kind) in [
            ("nonadaptive-ladybug", IntegratorKind::Euler),
            ("nonadaptive-ladybug", IntegratorKind::Rk4),
            ("adaptive-ladybug", IntegratorKind::SemiImplicitEuler),
            ("adaptive-ladybug", IntegratorKind::Rk4),
        ] {
            let every_step = final_bits(name, kind, 1);
            let rarely = final_bits(name, kind, 1000);
            assert_eq!(every_step, rarely, "{name} with {kind:?}");
        }
    }

    fn prepared(name: &str, kind: IntegratorKind) -> Prepared {
        let mut s = builtin(name).unwrap();
        s.robots.count = Some(30);
        s.robots.draw_box = None;
        s.integrator.kind = kind;
        s.quadrature = crate::QuadratureSpec::Triangle { degree: 6 };
        s.prepare().unwrap()
    }

    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    /// The evaluation memos against an oracle without them: each step of a run that reads
    /// the metrics between steps equals, bit for bit, one step of a fresh simulation set
    /// to the same state (whose first evaluation cannot come from a memo). A memo that
    /// served a stale evaluation would make the two differ.
    #[test]
    fn memoised_steps_equal_fresh_steps() {
        for kind in [IntegratorKind::Euler, IntegratorKind::Rk4] {
            let p = prepared("nonadaptive-ladybug", kind);
            let fresh = |x: &[f64]| {
                let at: Vec<Point> = x.chunks_exact(2).map(|c| Point::new(c[0], c[1])).collect();
                NonAdaptiveSimulation::builder(&at)
                    .region(p.region.clone())
                    .density(p.density.clone())
                    .rule(p.rule)
                    .law(p.law.clone())
                    .integrator(p.integrator)
                    .dt(p.scenario.integrator.dt)
                    .build()
                    .unwrap()
            };
            let mut a = fresh(
                &p.positions
                    .iter()
                    .flat_map(|q| [q.x, q.y])
                    .collect::<Vec<_>>(),
            );
            for _ in 0..4 {
                let x = a.state().to_vec();
                a.snapshot().unwrap();
                a.step().unwrap();
                let mut b = fresh(&x);
                b.step().unwrap();
                assert!(
                    bits(a.state()) == bits(b.state()),
                    "{kind:?}: the states differ"
                );
            }
        }
        for kind in [IntegratorKind::SemiImplicitEuler, IntegratorKind::Rk4] {
            let p = prepared("adaptive-ladybug", kind);
            let fresh = || match p.simulation().unwrap() {
                Simulation::Learned(s) => s,
                Simulation::Known(_) => unreachable!("a learned-density scenario"),
            };
            let mut a = fresh();
            for _ in 0..4 {
                let x = a.state().to_vec();
                a.metrics().unwrap();
                a.step().unwrap();
                let mut b = fresh();
                b.set_state(&x).unwrap();
                b.step().unwrap();
                assert!(
                    bits(a.state()) == bits(b.state()),
                    "{kind:?}: the states differ"
                );
            }
        }
    }

    #[test]
    fn tracked_subsets_are_seeded_samples() {
        assert_eq!(tracked_subset(5, 10, 1), vec![0, 1, 2, 3, 4]);
        let a = tracked_subset(100_000, 2000, 7);
        assert_eq!(a.len(), 2000);
        assert!(a.windows(2).all(|w| w[0] < w[1]), "sorted and distinct");
        assert!(*a.last().unwrap() < 100_000);
        assert_eq!(
            a,
            tracked_subset(100_000, 2000, 7),
            "same seed, same subset"
        );
        assert_ne!(a, tracked_subset(100_000, 2000, 8));
        // Uniform: about a fifth of the sample in each fifth of the range (binomial
        // standard deviation √(2000 · 0.2 · 0.8) ≈ 18; 6σ ≈ 108).
        for k in 0..5 {
            let inside = a.iter().filter(|&&i| i / 20_000 == k).count() as i64;
            assert!((inside - 400).abs() < 108, "fifth {k}: {inside}");
        }
    }

    /// The observer sees every record with every robot; the output keeps only the tracked.
    #[test]
    fn observer_sees_every_robot_and_tracking_keeps_a_subset() {
        let mut s = builtin("nonadaptive-basic").unwrap();
        s.robots.count = Some(50);
        s.robots.draw_box = None;
        s.integrator.duration = 0.05;
        s.integrator.record_every = 2;
        let p = s.prepare().unwrap();
        let mut seen = Vec::new();
        let out = run_with(
            &p,
            RunOptions {
                track: Track::AtMost(7),
                on_record: Some(&mut |r, at| seen.push((r.time, at.to_vec()))),
                ..RunOptions::default()
            },
        )
        .unwrap();
        assert_eq!(seen.len(), out.records.len());
        assert_eq!(out.tracked, tracked_subset(50, 7, s.robots.seed));
        for ((t, all), (r, kept)) in seen.iter().zip(out.records.iter().zip(&out.trajectory)) {
            assert_eq!(t.to_bits(), r.time.to_bits());
            assert_eq!(all.len(), 50);
            let expect: Vec<[f64; 2]> = out.tracked.iter().map(|&i| [all[i].x, all[i].y]).collect();
            assert_eq!(kept, &expect);
        }
        let last = &seen.last().unwrap().1;
        assert_eq!(out.final_positions, to_xy(last));
    }
}
