//! The adaptive network: every robot's position and learner state, stepped together.

use crate::AdaptationGains;
use crate::robot::{
    AdaptiveContext, AdaptiveRobotInput, LearnerView, Neighbour, RobotEstimates, RobotWorkspace,
    block_len, compact_len, packed_index, packed_len, robot_rates, robot_terms,
};
use ladybug_control::{
    BasisNetwork, ControlError, Dynamics, Integrator, LadybugLaw, SensoryFunction, Stepper,
    network_coverage, positions_in_region,
};
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::Rule;
use nalgebra::SymmetricEigen;
use rayon::prelude::*;
use std::cell::RefCell;

/// Robots per parallel task (smaller networks run on the calling thread).
pub const MIN_ROBOTS_PER_TASK: usize = 32;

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
    static SOLVE: RefCell<(Vec<f64>, Vec<f64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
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

/// Solve `A x = r` in place for a symmetric positive definite `A` (m × m, row-major; only
/// its lower triangle is read): Cholesky `A = L Lᵀ` into `a`'s lower triangle, with the
/// *reciprocals* of L's diagonal on the diagonal (m divisions instead of m (m + 1) / 2 + 2m),
/// then two triangular solves into `r`. Returns `false` (leaving `r` unspecified) when a
/// pivot is not positive.
fn cholesky_solve(a: &mut [f64], r: &mut [f64], m: usize) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        a[j * m + j] = inv;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s * inv;
        }
    }
    for i in 0..m {
        let mut s = r[i];
        for k in 0..i {
            s -= a[i * m + k] * r[k];
        }
        r[i] = s * a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = r[i];
        for k in i + 1..m {
            s -= a[k * m + i] * r[k];
        }
        r[i] = s * a[i * m + i];
    }
    true
}

/// How the adaptive system is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdaptiveIntegrator {
    /// Explicit Euler for positions, Λ, λ and the explicit part of the adaptation law,
    /// implicit in the stiff linear term `−γ Γ Λ_i â_i`:
    /// `(Γ⁻¹ + dt γ Λ_i⁺) â_i⁺ = Γ⁻¹ â_i + dt (−F_i â_i + γ λ_i⁺ − ζ Σ_j l_ij (â_i − â_j))`,
    /// then the projection. Unconditionally stable in that term (the matrix is SPD).
    SemiImplicitEuler,
    /// The shared explicit integrators on the whole state; each step checks the
    /// stiffness bound `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))` for every robot.
    Explicit(Integrator),
}

/// The adaptive network as a [`Dynamics`] on the flat state (one block per robot, see
/// [`block_len`]).
pub struct AdaptiveSystem<S: SensoryFunction> {
    region: ConvexPolygon,
    truth: S,
    basis: BasisNetwork,
    gains: AdaptationGains,
    law: LadybugLaw,
    rule: Rule,
    dt: Option<f64>,
    partition: VoronoiPartition,
    positions: Vec<Point>,
    /// Per robot: `F_i â_i` (m) and the consensus sum (m) of the last evaluation.
    f_times_a: Vec<f64>,
    consensus: Vec<f64>,
    estimates: Vec<RobotEstimates>,
    projections: usize,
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

    /// How often a robot had to be projected back onto Q (RK4 only; see
    /// `ladybug_control::CoverageNetwork`).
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
    fn evaluate(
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
            .with_min_len(MIN_ROBOTS_PER_TASK)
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
            .with_min_len(MIN_ROBOTS_PER_TASK)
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

/// The metrics of the adaptive run at one instant (sec. IV).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveMetrics {
    /// `V = Σ_i (∫_{V_i} ½‖q − p_i‖² φ + ½ ã_iᵀ Γ⁻¹ ã_i)` (eq. 27), true φ.
    pub lyapunov: f64,
    /// `H(P)` with the true φ (eq. 1).
    pub cost: f64,
    /// Mean of the true `‖e_i‖ = ‖C_i − p_i‖` (eq. 4).
    pub mean_true_error: f64,
    /// Mean of the estimated `‖ê_i‖` (eq. 17).
    pub mean_estimated_error: f64,
    /// Mean of `‖ã_i‖ = ‖â_i − a‖` (eq. 15).
    pub mean_parameter_error: f64,
    /// `mineig(Λ_i)` per robot (eq. 34).
    pub pe_eigenvalues: Vec<f64>,
}

impl AdaptiveMetrics {
    /// `min_i mineig(Λ_i)`.
    pub fn min_pe_eigenvalue(&self) -> f64 {
        self.pe_eigenvalues
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Robots whose `Λ_i` is positive definite to the threshold: `mineig(Λ_i) > threshold`.
    pub fn pe_robots(&self, threshold: f64) -> usize {
        self.pe_eigenvalues
            .iter()
            .filter(|&&e| e > threshold)
            .count()
    }
}

/// A validated adaptive run.
pub struct AdaptiveSimulation<S: SensoryFunction> {
    sys: AdaptiveSystem<S>,
    method: AdaptiveIntegrator,
    allow_unstable: bool,
    stepper: Stepper,
    state: Vec<f64>,
    scratch: Vec<f64>,
    /// Full rate blocks (explicit steps and [`AdaptiveSimulation::evaluate`] only; empty
    /// until needed, so that a semi-implicit run of 10⁵ robots does not carry them).
    rates: Vec<f64>,
    /// Compact rates ([`compact_len`] per robot) of the semi-implicit step.
    compact: Vec<f64>,
    /// Whether `compact` and the system's buffers (partition, estimates, F â) hold the
    /// semi-implicit evaluation at the current time and state, so that the next
    /// semi-implicit step need not repeat it (a run that records metrics between steps
    /// evaluates each recorded state once, not twice).
    fresh: bool,
    truth_parameters: Vec<f64>,
    time: f64,
    dt: f64,
}

impl<S: SensoryFunction> AdaptiveSimulation<S> {
    /// Set up a run: robots at `positions`, every `â_i = a_min`, `Λ_i = 0`, `λ_i = 0`
    /// (the paper's initial conditions), truth `truth` with true parameters
    /// `truth_parameters` (used for the metrics only, never by the robots).
    ///
    /// # Errors
    /// [`ControlError::LengthMismatch`], [`ControlError::NotPositive`],
    /// [`ControlError::StepTooLarge`] (unless `allow_unstable`), [`ControlError::Geometry`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        region: ConvexPolygon,
        positions: &[Point],
        truth: S,
        truth_parameters: Vec<f64>,
        basis: BasisNetwork,
        gains: AdaptationGains,
        law: LadybugLaw,
        rule: Rule,
        method: AdaptiveIntegrator,
        dt: f64,
        allow_unstable: bool,
    ) -> Result<Self, ControlError> {
        let m = basis.len();
        let n = positions.len();
        if law.exploration_gains().len() != n {
            return Err(ControlError::LengthMismatch {
                name: "exploration gains",
                got: law.exploration_gains().len(),
                robots: n,
            });
        }
        if gains.gain().len() != m {
            return Err(ControlError::LengthMismatch {
                name: "Gamma diagonal (one per basis function)",
                got: gains.gain().len(),
                robots: m,
            });
        }
        if truth_parameters.len() != m {
            return Err(ControlError::LengthMismatch {
                name: "true parameters a",
                got: truth_parameters.len(),
                robots: m,
            });
        }
        truth.check_positive_on(&region)?;
        let integrator = match method {
            AdaptiveIntegrator::SemiImplicitEuler => Integrator::Euler,
            AdaptiveIntegrator::Explicit(i) => i,
        };
        integrator.check_step(dt, law.k(), law.max_exploration(), allow_unstable)?;
        let b = block_len(m);
        let mut state = vec![0.0; n * b];
        for (blk, p) in state.chunks_exact_mut(b).zip(positions) {
            blk[0] = p.x;
            blk[1] = p.y;
            blk[2..2 + m].fill(gains.a_min());
        }
        let mut sys = AdaptiveSystem {
            region,
            truth,
            basis,
            gains,
            law,
            rule,
            dt: Some(dt),
            partition: VoronoiPartition::default(),
            positions: Vec::new(),
            f_times_a: Vec::new(),
            consensus: Vec::new(),
            estimates: Vec::new(),
            projections: 0,
        };
        let mut compact = vec![0.0; n * compact_len(m)];
        sys.evaluate(0.0, &state, &mut compact, true)?;
        Ok(Self {
            sys,
            method,
            allow_unstable,
            stepper: Stepper::new(integrator),
            scratch: Vec::new(),
            state,
            rates: Vec::new(),
            compact,
            fresh: true,
            truth_parameters,
            time: 0.0,
            dt,
        })
    }

    /// One step of `dt`.
    ///
    /// # Errors
    /// As the evaluation ([`ControlError::Geometry`], [`ControlError::Quadrature`]) and
    /// [`ControlError::AdaptationStiff`] for an explicit step over the stiffness bound;
    /// the state is unchanged on error.
    pub fn step(&mut self) -> Result<(), ControlError> {
        match self.method {
            AdaptiveIntegrator::Explicit(_) => {
                if !self.allow_unstable {
                    self.check_stiffness()?;
                }
                // Step a copy in the reused scratch buffer (no allocation once warm),
                // keep it on success.
                let mut x = std::mem::take(&mut self.scratch);
                x.clear();
                x.extend_from_slice(&self.state);
                self.fresh = false;
                let result = self.stepper.step(&mut self.sys, self.time, self.dt, &mut x);
                if result.is_ok() {
                    std::mem::swap(&mut self.state, &mut x);
                    self.time += self.dt;
                }
                self.scratch = x;
                result
            }
            AdaptiveIntegrator::SemiImplicitEuler => {
                // Every rate is evaluated before the state changes, so the update can be
                // made in place (no copy of the state) and an error leaves it unchanged.
                let mut rates = std::mem::take(&mut self.compact);
                let result = if self.fresh {
                    Ok(())
                } else {
                    self.sys.evaluate(self.time, &self.state, &mut rates, true)
                };
                self.fresh = false;
                if result.is_ok() {
                    let mut x = std::mem::take(&mut self.state);
                    self.semi_implicit_update(&mut x, &rates);
                    self.sys.after_step(&mut x);
                    self.state = x;
                    self.time += self.dt;
                }
                self.compact = rates;
                result
            }
        }
    }

    fn semi_implicit_update(&self, x: &mut [f64], rates: &[f64]) {
        let m = self.sys.basis.len();
        let b = block_len(m);
        let dt = self.dt;
        let g = &self.sys.gains;
        let (fa_all, cons_all) = (&self.sys.f_times_a, &self.sys.consensus);
        x.par_chunks_mut(b)
            .zip(rates.par_chunks(compact_len(m)))
            .enumerate()
            .with_min_len(MIN_ROBOTS_PER_TASK)
            .for_each(|(i, (blk, r))| {
                // Positions, Λ and λ: explicit Euler, from the compact rates
                // [u | w K_i | K_i | φ_i]: Λ̇[j][c] = (w K_i)[j] K_i[c] (upper triangle,
                // packed), λ̇[j] = (w K_i)[j] φ_i.
                blk[0] += dt * r[0];
                blk[1] += dt * r[1];
                let (wk, kp, phi) = (&r[2..2 + m], &r[2 + m..2 + 2 * m], r[2 + 2 * m]);
                let (big, small) = blk[2 + m..].split_at_mut(packed_len(m));
                for j in 0..m {
                    for c in j..m {
                        big[packed_index(m, j, c)] += dt * (wk[j] * kp[c]);
                    }
                    small[j] += dt * (wk[j] * phi);
                }
                // â: (Γ⁻¹ + dt γ Λ⁺) â⁺ = Γ⁻¹ â + dt (−F â + γ λ⁺ − ζ cons), by Cholesky.
                SOLVE.with(|cell| {
                    let mut buf = cell.borrow_mut();
                    let (lhs, rhs) = &mut *buf;
                    lhs.resize(m * m, 0.0);
                    rhs.resize(m, 0.0);
                    let fa = &fa_all[i * m..(i + 1) * m];
                    let cons = &cons_all[i * m..(i + 1) * m];
                    let big = &blk[2 + m..2 + m + packed_len(m)];
                    let small = &blk[2 + m + packed_len(m)..];
                    let a = &blk[2..2 + m];
                    for j in 0..m {
                        let gi = 1.0 / g.gain()[j];
                        // Lower triangle only (what the Cholesky reads): Λ[j][c] = Λ[c][j].
                        for c in 0..=j {
                            lhs[j * m + c] = dt * g.gamma() * big[packed_index(m, c, j)];
                        }
                        lhs[j * m + j] += gi;
                        rhs[j] = gi * a[j]
                            + dt * (-fa[j] + g.gamma() * small[j] - g.consensus() * cons[j]);
                    }
                    // Γ⁻¹ is positive definite and Λ⁺ positive semidefinite, so the matrix is
                    // SPD; if rounding makes a pivot non-positive, â keeps its explicit value.
                    if cholesky_solve(lhs, rhs, m) {
                        blk[2..2 + m].copy_from_slice(rhs);
                    }
                });
            });
    }

    /// Check `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))` for every robot (explicit steps).
    fn check_stiffness(&self) -> Result<(), ControlError> {
        let m = self.sys.basis.len();
        let g = &self.sys.gains;
        let gmax = g.gain().iter().copied().fold(0.0, f64::max);
        for i in 0..self.sys.robots() {
            let l = self.learner(i);
            // Gershgorin's bound first (cheap, conservative), the exact eigenvalue if needed.
            let gersh = (0..m)
                .map(|j| (0..m).map(|c| l.lambda(j, c).abs()).sum::<f64>())
                .fold(0.0, f64::max);
            let bound = 2.0 / (g.gamma() * gmax * gersh);
            if self.dt < bound {
                continue;
            }
            let lmax = SymmetricEigen::new(l.lambda_matrix()).eigenvalues.max();
            let bound = 2.0 / (g.gamma() * gmax * lmax);
            if self.dt >= bound {
                return Err(ControlError::AdaptationStiff {
                    robot: i,
                    dt: self.dt,
                    bound,
                });
            }
        }
        Ok(())
    }

    /// Evaluate every robot's rates at the current state (as the next step would) and
    /// return them, one block per robot (`[ṗ | â̇ | Λ̇ | λ̇]`).
    ///
    /// # Errors
    /// As the evaluation.
    pub fn evaluate(&mut self) -> Result<&[f64], ControlError> {
        self.rates.resize(self.state.len(), 0.0);
        self.fresh = false;
        self.sys
            .evaluate(self.time, &self.state, &mut self.rates, false)?;
        Ok(&self.rates)
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The flat state (one [`block_len`] block per robot).
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// Replace the state (for tests and restarts). The length must match.
    ///
    /// # Errors
    /// [`ControlError::LengthMismatch`].
    pub fn set_state(&mut self, state: &[f64]) -> Result<(), ControlError> {
        if state.len() != self.state.len() {
            return Err(ControlError::LengthMismatch {
                name: "state",
                got: state.len(),
                robots: self.state.len(),
            });
        }
        self.state.copy_from_slice(state);
        self.fresh = false;
        Ok(())
    }

    /// Current positions.
    pub fn positions(&self) -> Vec<Point> {
        self.state
            .chunks_exact(block_len(self.sys.basis.len()))
            .map(|b| Point::new(b[0], b[1]))
            .collect()
    }

    /// Robot i's `â_i`, `Λ_i` (row-major) and `λ_i`.
    pub fn learner(&self, i: usize) -> LearnerView<'_> {
        let m = self.sys.basis.len();
        let blk = &self.state[i * block_len(m)..(i + 1) * block_len(m)];
        LearnerView {
            a_hat: &blk[2..2 + m],
            big_lambda: &blk[2 + m..2 + m + packed_len(m)],
            small_lambda: &blk[2 + m + packed_len(m)..],
        }
    }

    /// The system (estimates, partition, gains).
    pub fn system(&self) -> &AdaptiveSystem<S> {
        &self.sys
    }

    /// The metrics at the current state.
    ///
    /// # Errors
    /// As the evaluation.
    pub fn metrics(&mut self) -> Result<AdaptiveMetrics, ControlError> {
        if !self.fresh {
            let mut rates = std::mem::take(&mut self.compact);
            rates.resize(self.sys.robots() * compact_len(self.sys.basis.len()), 0.0);
            let result = self.sys.evaluate(self.time, &self.state, &mut rates, true);
            self.compact = rates;
            result?;
            self.fresh = true;
        }
        let m = self.sys.basis.len();
        let n = self.sys.robots();
        let mut cells = Vec::with_capacity(n);
        let cost = network_coverage(
            &self.sys.partition,
            &self.sys.truth,
            &self.sys.rule,
            &mut cells,
        )?;
        let mut lyapunov = cost;
        let mut param_err = 0.0;
        let mut pe = Vec::with_capacity(n);
        for i in 0..n {
            let l = self.learner(i);
            let mut q = 0.0;
            let mut e2 = 0.0;
            for j in 0..m {
                let d = l.a_hat[j] - self.truth_parameters[j];
                q += d * d / self.sys.gains.gain()[j];
                e2 += d * d;
            }
            lyapunov += 0.5 * q;
            param_err += e2.sqrt();
            pe.push(SymmetricEigen::new(l.lambda_matrix()).eigenvalues.min());
        }
        let est = self.sys.estimates();
        Ok(AdaptiveMetrics {
            lyapunov,
            cost,
            mean_true_error: cells.iter().map(|c| c.error.norm()).sum::<f64>() / n as f64,
            mean_estimated_error: est.iter().map(|e| e.error_hat.norm()).sum::<f64>() / n as f64,
            mean_parameter_error: param_err / n as f64,
            pe_eigenvalues: pe,
        })
    }
}
