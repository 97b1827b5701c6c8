//! The adaptive network as a [`Dynamics`] on the flat state.

use super::{MIN_ROBOTS_PER_TASK, ROBOTS_PER_CELL_TASK};
use crate::AdaptationGains;
use crate::robot::{
    AdaptiveContext, AdaptiveRobotInput, LearnerView, Neighbour, RobotEstimates, RobotWorkspace,
    block_len, compact_len, packed_len, robot_rates, robot_terms,
};
use ladybug_control::{
    BasisNetwork, ControlError, Dynamics, LadybugLaw, SensoryFunction, positions_in_region,
};
use ladybug_geometry::{ConvexPolygon, Point, TasksOf, VoronoiPartition};
use ladybug_quadrature::Rule;
use rayon::prelude::*;
use std::cell::RefCell;

const PLACEHOLDER: RobotEstimates = RobotEstimates {
    mass_hat: 0.0,
    centroid_hat: Point::new(0.0, 0.0),
    error_hat: ladybug_geometry::Vector::new(0.0, 0.0),
    velocity: ladybug_geometry::Vector::new(0.0, 0.0),
    effective_gain: 0.0,
    weight: 0.0,
};

/// Per-thread scratch: the robot workspace, the neighbour list, the semi-implicit solve.
#[derive(Default)]
struct Scratch {
    ws: RobotWorkspace,
    neighbours: Vec<(usize, f64)>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
    /// The projected state of an explicit stage that left the feasible set (reused).
    static PROJECTED: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// Call `f` with the neighbours as [`Neighbour`] views into the state `x`. A fixed-size
/// stack array holds up to 32 neighbours (a Voronoi cell has about 6); more spill to the heap.
fn with_neighbours<R>(
    x: &[f64],
    b: usize,
    m: usize,
    list: &[(usize, f64)],
    f: impl FnOnce(&[Neighbour<'_>]) -> R,
) -> R {
    let view = |&(j, l): &(usize, f64)| Neighbour {
        index: j,
        a_hat: &x[j * b + 2..j * b + 2 + m],
        shared_edge: l,
    };
    if list.len() <= 32 {
        let empty = Neighbour {
            index: 0,
            a_hat: &[],
            shared_edge: 0.0,
        };
        let mut arr = [empty; 32];
        for (slot, item) in arr.iter_mut().zip(list) {
            *slot = view(item);
        }
        f(&arr[..list.len()])
    } else {
        let v: Vec<Neighbour<'_>> = list.iter().map(view).collect();
        f(&v)
    }
}

/// The adaptive network as a [`Dynamics`] on the flat state (one block per robot, see
/// [`block_len`]).
pub struct AdaptiveSystem<S: SensoryFunction> {
    pub(super) region: ConvexPolygon,
    pub(super) truth: S,
    pub(super) basis: BasisNetwork,
    pub(super) gains: AdaptationGains,
    pub(super) law: LadybugLaw,
    pub(super) rule: Rule,
    pub(super) dt: Option<f64>,
    pub(super) partition: VoronoiPartition,
    pub(super) positions: Vec<Point>,
    /// Per robot: `F_i â_i` (m) and the consensus sum (m) of the last evaluation.
    pub(super) f_times_a: Vec<f64>,
    pub(super) consensus: Vec<f64>,
    pub(super) estimates: Vec<RobotEstimates>,
    pub(super) projections: usize,
}

impl<S: SensoryFunction> AdaptiveSystem<S> {
    /// m.
    pub fn basis_len(&self) -> usize {
        self.basis.len()
    }

    /// The number of robots.
    pub fn robots(&self) -> usize {
        self.law.exploration_gains().len()
    }

    /// Per-robot estimates of the last evaluation.
    pub fn estimates(&self) -> &[RobotEstimates] {
        &self.estimates
    }

    /// The partition of the last evaluation.
    pub fn partition(&self) -> &VoronoiPartition {
        &self.partition
    }

    /// How often a robot had to be projected back onto Q after a step (an RK4 step, or a
    /// state set outside Q; see `ladybug_control::CoverageNetwork`).
    pub fn projections(&self) -> usize {
        self.projections
    }

    /// The gains.
    pub fn gains(&self) -> &AdaptationGains {
        &self.gains
    }

    /// Per robot, `Σ_j l_ij (â_i − â_j)` of the last evaluation (robot i's m values at
    /// `[i m, (i + 1) m)`). Summed over the network it vanishes (l_ij = l_ji).
    pub fn consensus_terms(&self) -> &[f64] {
        &self.consensus
    }

    /// Every robot's rates at state `x` into `dx`, in parallel over robots (rayon's global
    /// pool, thread-local scratch). Each robot writes only its own blocks and the first
    /// error is chosen by robot index, so results do not depend on the thread count.
    /// `compact`: `dx` holds [`compact_len`] numbers per robot (`[u | w K_i | K_i | φ_i]`,
    /// see [`robot_terms`]) instead of a full rate block.
    ///
    /// The rates are those of the projected state: as a position outside Q is replaced by
    /// its closest point of Q ([`positions_in_region`]), every `â_i(j) < a_min` is replaced
    /// by `a_min` (the discrete projection of eq. 13). Steps start from projected states
    /// (the clamp of [`Dynamics::after_step`]), so only an explicit integrator's inner
    /// stages (RK4's) can be outside: there a stage with `â_i(j) < 0` would make the
    /// estimate `φ̂_i = K(q)ᵀ â_i` negative and its cell mass `M̂_i` (eq. 14) meaningless
    /// (found by the front-door fuzz suite: an RK4 stage at dt = 1 gave `M̂ = −81.5`).
    pub(super) fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        compact: bool,
    ) -> Result<(), ControlError> {
        let m = self.basis.len();
        let b = block_len(m);
        let a_min = self.gains.a_min();
        let below = |blk: &[f64]| blk[2..2 + m].iter().any(|&a| a < a_min);
        if !x.chunks_exact(b).any(below) {
            return self.evaluate_projected(t, x, dx, compact);
        }
        PROJECTED.with(|cell| {
            let mut y = cell.take();
            y.clear();
            y.extend_from_slice(x);
            for blk in y.chunks_exact_mut(b) {
                for a in &mut blk[2..2 + m] {
                    if *a < a_min {
                        *a = a_min;
                    }
                }
            }
            let result = self.evaluate_projected(t, &y, dx, compact);
            cell.replace(y);
            result
        })
    }

    /// [`AdaptiveSystem::evaluate`] at a state whose every `â_i(j) >= a_min`.
    fn evaluate_projected(
        &mut self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        compact: bool,
    ) -> Result<(), ControlError> {
        let m = self.basis.len();
        let b = block_len(m);
        let width = if compact { compact_len(m) } else { b };
        let n = self.robots();
        positions_in_region(&self.region, x, b, &mut self.positions);
        self.partition.recompute(&self.region, &self.positions)?;
        self.f_times_a.resize(n * m, 0.0);
        self.consensus.resize(n * m, 0.0);
        self.estimates.resize(n, PLACEHOLDER);
        let ctx = AdaptiveContext {
            region: &self.region,
            basis: &self.basis,
            gains: &self.gains,
            k: self.law.k(),
            rule: &self.rule,
            dt: self.dt,
        };
        let (partition, positions, truth, law_gains) = (
            &self.partition,
            &self.positions,
            &self.truth,
            self.law.exploration_gains(),
        );
        let consensus_on = self.gains.consensus() > 0.0;
        let first_error = dx
            .par_chunks_mut(width)
            .zip(self.f_times_a.par_chunks_mut(m))
            .zip(self.consensus.par_chunks_mut(m))
            .zip(self.estimates.par_iter_mut())
            .enumerate()
            .small_tasks_of(ROBOTS_PER_CELL_TASK, MIN_ROBOTS_PER_TASK)
            .filter_map(|(i, (((out, f_out), cons_out), est_out))| {
                SCRATCH.with(|cell| {
                    let mut scratch = cell.borrow_mut();
                    let Scratch { ws, neighbours } = &mut *scratch;
                    neighbours.clear();
                    if consensus_on {
                        for &j in partition.neighbors(i) {
                            neighbours.push((j, partition.shared_edge_length(i, j)));
                        }
                    }
                    let blk = &x[i * b..(i + 1) * b];
                    let p = positions[i];
                    with_neighbours(x, b, m, neighbours, |nb| {
                        let input = AdaptiveRobotInput {
                            time: t,
                            position: p,
                            exploration_gain: law_gains[i],
                            cell: partition.cell(i),
                            learner: LearnerView {
                                a_hat: &blk[2..2 + m],
                                big_lambda: &blk[2 + m..2 + m + packed_len(m)],
                                small_lambda: &blk[2 + m + packed_len(m)..],
                            },
                            measurement: truth.value(p),
                            neighbours: nb,
                        };
                        let result = if compact {
                            robot_terms(&ctx, &input, ws).inspect(|est| {
                                out[0] = est.velocity.x;
                                out[1] = est.velocity.y;
                                out[2..2 + m].copy_from_slice(&ws.weighted_basis);
                                out[2 + m..2 + 2 * m].copy_from_slice(&ws.basis_at_position);
                                out[2 + 2 * m] = input.measurement;
                            })
                        } else {
                            robot_rates(&ctx, &input, ws, out)
                        };
                        match result {
                            Ok(est) => {
                                f_out.copy_from_slice(&ws.f_times_a);
                                cons_out.copy_from_slice(&ws.consensus);
                                *est_out = est;
                                None
                            }
                            Err(source) => Some((i, source)),
                        }
                    })
                })
            })
            .min_by_key(|(i, _)| *i);
        match first_error {
            Some((robot, source)) => Err(ControlError::Quadrature { robot, source }),
            None => Ok(()),
        }
    }
}

impl<S: SensoryFunction> Dynamics for AdaptiveSystem<S> {
    fn dim(&self) -> usize {
        self.robots() * block_len(self.basis.len())
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ControlError> {
        self.evaluate(t, x, dx, false)
    }

    /// The discrete projection: every `â_i(j)` below `a_min` is set to `a_min`; robots
    /// outside Q are projected onto Q.
    fn after_step(&mut self, x: &mut [f64]) {
        let m = self.basis.len();
        let a_min = self.gains.a_min();
        let region = &self.region;
        // Per robot, in parallel; the count of projections is an integer sum (exact, so
        // independent of how the work was split).
        let projected: usize = x
            .par_chunks_mut(block_len(m))
            .tasks_of(MIN_ROBOTS_PER_TASK)
            .map(|blk| {
                for a in &mut blk[2..2 + m] {
                    if *a < a_min {
                        *a = a_min;
                    }
                }
                let p = Point::new(blk[0], blk[1]);
                if region.contains(p) {
                    0
                } else {
                    let q = region.closest_point(p);
                    blk[0] = q.x;
                    blk[1] = q.y;
                    1
                }
            })
            .sum();
        self.projections += projected;
    }
}
