//! The non-adaptive network: robots with integrator dynamics `ṗ_i = u_i` (eq. 6) under the
//! ladybug law (eq. 7, 10), as a [`Dynamics`] for the shared integrators.

use crate::builder::NonAdaptiveBuilder;
use crate::coverage::{CellCoverage, cell_coverage};
use crate::integrator::{Dynamics, Stepper};
use crate::law::{GainMatrix, LadybugLaw, effective_exploration_gain};
use crate::{ControlError, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point, PolygonView, TasksOf, Vector, VoronoiPartition};
use ladybug_quadrature::{QuadratureError, Rule};
use rayon::prelude::*;

/// Robots per parallel task: below this the per-robot work (a few µs) does not pay for
/// a task, so small networks run on the calling thread.
pub const MIN_ROBOTS_PER_TASK: usize = 64;

fn placeholder_update() -> RobotUpdate {
    RobotUpdate {
        velocity: Vector::zeros(),
        effective_gain: 0.0,
        coverage: CellCoverage {
            mass: 0.0,
            moment: Vector::zeros(),
            centroid: Point::origin(),
            error: Vector::zeros(),
            cost: 0.0,
            evaluations: 0,
        },
    }
}

/// What one robot knows when it computes its control: its own state and its own cell.
/// (The non-adaptive law needs nothing from its neighbours beyond the cell they shape.)
#[derive(Debug, Clone, Copy)]
pub struct RobotInput<'a> {
    /// `p_i`.
    pub position: Point,
    /// `f_i` as drawn at initialisation.
    pub exploration_gain: f64,
    /// `V_i`.
    pub cell: PolygonView<'a>,
}

/// One robot's control for this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotUpdate {
    /// `u_i = K e_i` with the effective `f_i`.
    pub velocity: Vector,
    /// The exploration gain used (0 under the boundary rule).
    pub effective_gain: f64,
    /// The cell's coverage quantities.
    pub coverage: CellCoverage,
}

/// The fixed, shared parts of the non-adaptive law: what every robot's control uses
/// besides its own position, gain and cell.
#[derive(Clone, Copy)]
pub struct CoverageContext<'a> {
    /// Q.
    pub region: &'a ConvexPolygon,
    /// φ, known to every robot (Assumption 1).
    pub phi: &'a dyn SensoryFunction,
    /// Control gain k.
    pub k: f64,
    /// The cell integrals' rule.
    pub rule: &'a Rule,
    /// The step the discrete boundary rule plans for (`None`: eq. 10 only).
    pub dt: Option<f64>,
}

/// Robot i's control `u_i = K e_i` (eq. 7) with the boundary rule (eq. 10, and its
/// discrete form when `ctx.dt` is given; see [`effective_exploration_gain`]).
///
/// # Errors
/// [`QuadratureError`] when the cell integrals fail.
pub fn robot_control(
    ctx: &CoverageContext<'_>,
    robot: RobotInput<'_>,
) -> Result<RobotUpdate, QuadratureError> {
    let CoverageContext {
        region,
        phi,
        k,
        rule,
        dt,
    } = *ctx;
    let coverage = cell_coverage(robot.cell, robot.position, phi, rule)?;
    let gain = GainMatrix {
        k,
        f: robot.exploration_gain,
    };
    let f = effective_exploration_gain(region, robot.position, coverage.error, gain, dt);
    Ok(RobotUpdate {
        velocity: GainMatrix { k, f }.apply(coverage.error),
        effective_gain: f,
        coverage,
    })
}

/// The network as a system `ṗ = u(p)` on the flat state `[x_0, y_0, x_1, y_1, ...]`.
///
/// Stage positions of a multi-stage method that fall outside Q (RK4 near the boundary)
/// are evaluated at their projection onto Q (the vector field extended continuously
/// outside Q), and a completed step that leaves a robot outside Q projects it back;
/// [`CoverageNetwork::projections`] counts how often. With explicit Euler and `dt k ≤ 1`
/// the boundary rule makes this never happen.
pub struct CoverageNetwork<S: SensoryFunction> {
    region: ConvexPolygon,
    phi: S,
    rule: Rule,
    law: LadybugLaw,
    dt: Option<f64>,
    partition: VoronoiPartition,
    positions: Vec<Point>,
    updates: Vec<RobotUpdate>,
    projections: usize,
    /// The positions of the last successful evaluation (what `partition` and `updates`
    /// hold), or empty when they hold nothing valid.
    evaluated: Vec<Point>,
}

impl<S: SensoryFunction> CoverageNetwork<S> {
    /// The network for `law.exploration_gains().len()` robots.
    pub fn new(region: ConvexPolygon, phi: S, rule: Rule, law: LadybugLaw) -> Self {
        Self {
            region,
            phi,
            rule,
            law,
            dt: None,
            partition: VoronoiPartition::default(),
            positions: Vec::new(),
            updates: Vec::new(),
            projections: 0,
            evaluated: Vec::new(),
        }
    }

    /// The step the discrete boundary rule plans for (`None`: the continuous rule only).
    pub fn set_step(&mut self, dt: Option<f64>) {
        self.dt = dt;
        self.evaluated.clear();
    }

    /// The region Q.
    pub fn region(&self) -> &ConvexPolygon {
        &self.region
    }

    /// The sensory function φ.
    pub fn phi(&self) -> &S {
        &self.phi
    }

    /// The quadrature rule of the cell integrals.
    pub fn rule(&self) -> &Rule {
        &self.rule
    }

    /// The law.
    pub fn law(&self) -> &LadybugLaw {
        &self.law
    }

    /// How many times a robot had to be projected back onto Q (see the type's doc).
    pub fn projections(&self) -> usize {
        self.projections
    }

    /// The partition and per-robot updates of the last evaluation.
    pub fn last_evaluation(&self) -> (&VoronoiPartition, &[RobotUpdate]) {
        (&self.partition, &self.updates)
    }

    /// Evaluate every robot's control at `positions` (partition, integrals, law).
    ///
    /// The robots' controls are computed in parallel (rayon's global pool); each robot's
    /// result depends only on its own inputs and lands in its own slot, and the first
    /// error is chosen by robot index, so the outcome does not depend on the thread count.
    ///
    /// An evaluation at the same positions (bit for bit) as the last successful one is not
    /// repeated: its partition and updates are still there. (A run that records metrics
    /// between Euler steps evaluates each recorded state once, not twice.)
    ///
    /// # Errors
    /// [`ControlError::Geometry`] or [`ControlError::Quadrature`].
    pub fn evaluate(&mut self, positions: &[Point]) -> Result<(), ControlError> {
        let same =
            |a: &Point, b: &Point| a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits();
        if !positions.is_empty()
            && self.evaluated.len() == positions.len()
            && self
                .evaluated
                .iter()
                .zip(positions)
                .all(|(a, b)| same(a, b))
        {
            return Ok(());
        }
        self.evaluated.clear();
        self.partition.recompute(&self.region, positions)?;
        let n = positions.len();
        self.updates.resize(n, placeholder_update());
        let ctx = CoverageContext {
            region: &self.region,
            phi: &self.phi,
            k: self.law.k(),
            rule: &self.rule,
            dt: self.dt,
        };
        let partition = &self.partition;
        let gains = self.law.exploration_gains();
        // Robots in tasks of ROBOTS_PER_CELL_TASK, taken by whichever thread is free
        // (each robot's update its own slot); the first failing robot by index.
        let first_error = std::sync::Mutex::new(None::<(usize, QuadratureError)>);
        let task = |(c, slots): (usize, &mut [RobotUpdate])| {
            for (k, slot) in slots.iter_mut().enumerate() {
                let i = c * ROBOTS_PER_CELL_TASK + k;
                let input = RobotInput {
                    position: positions[i],
                    exploration_gain: gains[i],
                    cell: partition.cell(i),
                };
                match robot_control(&ctx, input) {
                    Ok(u) => *slot = u,
                    Err(source) => {
                        let mut first = first_error
                            .lock()
                            .unwrap_or_else(std::sync::PoisonError::into_inner);
                        if first.as_ref().is_none_or(|(j, _)| i < *j) {
                            *first = Some((i, source));
                        }
                    }
                }
            }
        };
        let tasks = self.updates.chunks_mut(ROBOTS_PER_CELL_TASK).enumerate();
        if n >= 2 * MIN_ROBOTS_PER_TASK {
            ladybug_geometry::for_each_dynamic(tasks, task);
        } else {
            tasks.for_each(task);
        }
        let first_error = first_error
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        match first_error {
            Some((robot, source)) => Err(ControlError::Quadrature { robot, source }),
            None => {
                self.evaluated.extend_from_slice(positions);
                Ok(())
            }
        }
    }
}

impl<S: SensoryFunction> Dynamics for CoverageNetwork<S> {
    fn dim(&self) -> usize {
        2 * self.law.exploration_gains().len()
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ControlError> {
        let mut positions = std::mem::take(&mut self.positions);
        positions_in_region(&self.region, x, 2, &mut positions);
        let result = self.evaluate(&positions);
        self.positions = positions;
        result?;
        for (d, u) in dx.chunks_exact_mut(2).zip(&self.updates) {
            d[0] = u.velocity.x;
            d[1] = u.velocity.y;
        }
        Ok(())
    }

    fn after_step(&mut self, x: &mut [f64]) {
        // Per robot, in parallel; the count of projections is an integer sum (exact, so
        // independent of how the work was split).
        let region = &self.region;
        let project = |c: &mut [f64]| {
            let p = Point::new(c[0], c[1]);
            if region.contains(p) {
                0
            } else {
                let q = region.closest_point(p);
                c[0] = q.x;
                c[1] = q.y;
                1
            }
        };
        self.projections += if x.len() < 2 * PARALLEL_MIN_ROBOTS {
            x.chunks_exact_mut(2).map(project).sum::<usize>()
        } else {
            x.par_chunks_exact_mut(2)
                .tasks_of(PARALLEL_MIN_ROBOTS / 2)
                .map(project)
                .sum::<usize>()
        };
    }
}

/// The robots' positions from a flat state of `stride` numbers per robot (`[x, y, …]`)
/// into `out` (reused): a position outside Q (beyond the boundary tolerance, as an RK4
/// stage can leave it) is replaced by its closest point of Q, so that the partition is
/// always defined.
pub fn positions_in_region(
    region: &ConvexPolygon,
    state: &[f64],
    stride: usize,
    out: &mut Vec<Point>,
) {
    let position = |c: &[f64]| {
        let p = Point::new(c[0], c[1]);
        if region.contains(p) {
            p
        } else {
            region.closest_point(p)
        }
    };
    out.clear();
    if state.len() < stride * PARALLEL_MIN_ROBOTS {
        out.extend(state.chunks_exact(stride).map(position));
    } else {
        // In place (rayon writes an indexed iterator into the reserved capacity).
        out.par_extend(
            state
                .par_chunks_exact(stride)
                .tasks_of(PARALLEL_MIN_ROBOTS / 2)
                .map(position),
        );
    }
}

/// Below this many robots the O(n) bookkeeping passes (positions from the state, the
/// projection back onto Q: some 200 instructions a robot) run on the calling thread; from
/// it, splitting in a step (its workers kept awake) costs less than it saves.
const PARALLEL_MIN_ROBOTS: usize = 512;

/// Robots per task of a split loop over the robots' cells (each a cell's integrals and
/// law, about a microsecond): small, so that its threads finish within a few tens of
/// microseconds of each other ([`ladybug_geometry::for_each_dynamic`], `small_tasks_of`).
pub const ROBOTS_PER_CELL_TASK: usize = 16;

/// A validated non-adaptive run: the network, its stepper and its state. Set one up with
/// [`NonAdaptiveSimulation::builder`].
pub struct NonAdaptiveSimulation<S: SensoryFunction> {
    network: CoverageNetwork<S>,
    stepper: Stepper,
    state: Vec<f64>,
    scratch: Vec<f64>,
    time: f64,
    dt: f64,
}

/// The network's state at one instant, for metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// `H(P)` (eq. 1).
    pub cost: f64,
    /// Mean of `‖e_i‖` over the robots.
    pub mean_error: f64,
    /// `−Σ_i M_i k ‖e_i‖²`, the rate `dH/dt` predicted by eq. 9 (the exploration term
    /// contributing nothing).
    pub cost_rate: f64,
}

impl<S: SensoryFunction> NonAdaptiveSimulation<S> {
    /// Validate and set up a run ([`NonAdaptiveBuilder::build`]).
    pub(crate) fn start(setup: NonAdaptiveBuilder<S>) -> Result<Self, ControlError> {
        let NonAdaptiveBuilder {
            region,
            positions,
            phi,
            k,
            exploration,
            rule,
            integrator,
            dt,
            step_bound,
        } = setup;
        let law = exploration.law(k, positions.len())?;
        if law.exploration_gains().len() != positions.len() {
            return Err(ControlError::LengthMismatch {
                name: "exploration gains",
                got: law.exploration_gains().len(),
                robots: positions.len(),
            });
        }
        phi.check_positive_on(&region)?;
        integrator.check_step(dt, law.k(), law.max_exploration(), step_bound)?;
        let mut network = CoverageNetwork::new(region, phi, rule, law);
        network.set_step(Some(dt));
        network.evaluate(&positions)?;
        let state: Vec<f64> = positions.iter().flat_map(|p| [p.x, p.y]).collect();
        Ok(Self {
            network,
            stepper: Stepper::new(integrator),
            scratch: state.clone(),
            state,
            time: 0.0,
            dt,
        })
    }

    /// One step of `dt`.
    ///
    /// # Errors
    /// As [`CoverageNetwork::evaluate`]; the state is unchanged on error.
    pub fn step(&mut self) -> Result<(), ControlError> {
        // On the pool, entered once for the whole step ([`crate::on_thread_pool`]).
        crate::on_thread_pool(self.loops(), || {
            // Step a copy (allocation-free: the scratch buffer is reused), keep it on success.
            self.scratch.copy_from_slice(&self.state);
            self.stepper
                .step(&mut self.network, self.time, self.dt, &mut self.scratch)?;
            std::mem::swap(&mut self.state, &mut self.scratch);
            self.time += self.dt;
            Ok(())
        })
    }

    /// The flat state `[x_0, y_0, x_1, y_1, ...]` (no allocation, unlike `positions`).
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Current positions.
    pub fn positions(&self) -> Vec<Point> {
        self.state
            .chunks_exact(2)
            .map(|c| Point::new(c[0], c[1]))
            .collect()
    }

    /// The network (region, density, law, projection count).
    pub fn network(&self) -> &CoverageNetwork<S> {
        &self.network
    }

    /// Cost, mean error and predicted cost rate at the current positions.
    ///
    /// # Errors
    /// As [`CoverageNetwork::evaluate`].
    pub fn snapshot(&mut self) -> Result<Snapshot, ControlError> {
        let p = self.positions();
        self.network.evaluate(&p)?;
        let k = self.network.law().k();
        let (_, updates) = self.network.last_evaluation();
        let n = updates.len() as f64;
        Ok(Snapshot {
            cost: updates.iter().map(|u| u.coverage.cost).sum(),
            mean_error: updates.iter().map(|u| u.coverage.error.norm()).sum::<f64>() / n,
            cost_rate: -updates
                .iter()
                .map(|u| u.coverage.mass * k * u.coverage.error.norm_squared())
                .sum::<f64>(),
        })
    }

    /// Whether a step's parallel loops split (the cells go [`MIN_ROBOTS_PER_TASK`] per
    /// task), for [`crate::on_thread_pool`]: a caller stepping many times may enter once.
    pub fn loops(&self) -> crate::Loops {
        crate::Loops::of(self.state.len() / 2, MIN_ROBOTS_PER_TASK)
    }
}
