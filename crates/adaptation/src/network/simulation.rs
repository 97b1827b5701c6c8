//! A validated adaptive run and its stepping.

use super::{AdaptiveBuilder, AdaptiveIntegrator, AdaptiveSystem};
use crate::AdaptationGains;
use crate::robot::{LearnerView, block_len, compact_len, packed_len};
use ladybug_control::{
    BasisNetwork, ControlError, Dynamics, Integrator, SensoryFunction, StepBound, Stepper,
};
use ladybug_geometry::{Point, VoronoiPartition};
use nalgebra::SymmetricEigen;

/// A validated adaptive run. Set one up with [`AdaptiveSimulation::builder`].
pub struct AdaptiveSimulation<S: SensoryFunction> {
    pub(super) sys: AdaptiveSystem<S>,
    pub(super) method: AdaptiveIntegrator,
    pub(super) step_bound: StepBound,
    pub(super) stepper: Stepper,
    pub(super) state: Vec<f64>,
    pub(super) scratch: Vec<f64>,
    /// Full rate blocks (explicit steps and [`AdaptiveSimulation::evaluate`] only; empty
    /// until needed, so that a semi-implicit run of 10⁵ robots does not carry them).
    pub(super) rates: Vec<f64>,
    /// Compact rates ([`compact_len`] per robot) of the semi-implicit step.
    pub(super) compact: Vec<f64>,
    /// Whether `compact` and the system's buffers (partition, estimates, F â) hold the
    /// semi-implicit evaluation at the current time and state, so that the next
    /// semi-implicit step need not repeat it (a run that records metrics between steps
    /// evaluates each recorded state once, not twice).
    pub(super) fresh: bool,
    pub(super) truth_parameters: Vec<f64>,
    /// `1/Γ_jj`, for the semi-implicit step.
    pub(super) inv_gain: Vec<f64>,
    pub(super) time: f64,
    pub(super) dt: f64,
}

impl<S: SensoryFunction> AdaptiveSimulation<S> {
    /// Set up a run ([`AdaptiveBuilder::build`]): robots at `positions`, every
    /// `â_i = a_min`, `Λ_i = 0`, `λ_i = 0` (the paper's initial conditions), truth `truth`
    /// with true parameters `truth_parameters` (used for the metrics only, never by the
    /// robots).
    pub(super) fn start(setup: AdaptiveBuilder<S>) -> Result<Self, ControlError> {
        let AdaptiveBuilder {
            region,
            positions,
            truth,
            truth_parameters,
            truth_network,
            basis,
            gains,
            k,
            exploration,
            rule,
            method,
            dt,
            step_bound,
        } = setup;
        let basis = basis.or(truth_network).unwrap_or_else(BasisNetwork::paper);
        let gains = gains.unwrap_or_else(|| AdaptationGains::paper(basis.len()));
        let law = exploration.law(k, positions.len())?;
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
        integrator.check_step(dt, law.k(), law.max_exploration(), step_bound)?;
        let b = block_len(m);
        let mut state = vec![0.0; n * b];
        for (blk, p) in state.chunks_exact_mut(b).zip(&positions) {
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
        let inv_gain = sys.gains.gain().iter().map(|g| 1.0 / g).collect();
        Ok(Self {
            sys,
            inv_gain,
            method,
            step_bound,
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
        // On the pool, entered once for the whole step ([`ladybug_control::on_thread_pool`]).
        ladybug_control::on_thread_pool(self.loops(), || self.step_on_this_thread())
    }

    /// [`AdaptiveSimulation::step`] on the calling thread.
    fn step_on_this_thread(&mut self) -> Result<(), ControlError> {
        match self.method {
            AdaptiveIntegrator::Explicit(_) => {
                if self.step_bound == StepBound::Checked {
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

    /// Whether a step's parallel loops split (each takes at least `MIN_ROBOTS_PER_TASK`
    /// robots per task), for [`ladybug_control::on_thread_pool`]: a caller stepping many
    /// times may enter once.
    pub fn loops(&self) -> ladybug_control::Loops {
        ladybug_control::Loops::of(self.sys.robots(), super::MIN_ROBOTS_PER_TASK)
    }
}
