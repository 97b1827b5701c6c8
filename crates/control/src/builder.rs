//! Setting up a non-adaptive run by named parameters, with the paper's values as defaults.

use crate::integrator::{Integrator, StepBound};
use crate::law::{Exploration, LadybugLaw};
use crate::network::NonAdaptiveSimulation;
use crate::{ControlError, GaussianMixture, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::Rule;

/// The step of a run unless set: `dt = 0.01`, below explicit Euler's bound
/// `2k / (k² + f²) ≈ 0.0198` for the paper's k = 1, f = 10 (the paper names no step).
pub const DEFAULT_DT: f64 = 0.01;

/// A [`NonAdaptiveSimulation`] by named parameters ([`NonAdaptiveSimulation::builder`]).
/// Every parameter has a default, the paper's value where the paper gives one (sec. III-B):
///
/// | parameter | set by | default |
/// |---|---|---|
/// | the region Q | [`region`](Self::region) | the unit square |
/// | the sensory function φ (Assumption 1) | [`density`](Self::density) | [`GaussianMixture::paper`], eq. 11 |
/// | the control gain k (eq. 7) | [`control_gain`](Self::control_gain) | 1 |
/// | the exploration gains f_i (eq. 7, sec. III-A) | [`ladybug`](Self::ladybug), [`basic`](Self::basic), [`exploration`](Self::exploration) | `f_i = ±10`, signs from seed 1 ([`Exploration::default`]) |
/// | the cell integrals' rule | [`rule`](Self::rule) | [`Rule::default()`] |
/// | the fixed-step method | [`integrator`](Self::integrator) | [`Integrator::Euler`] |
/// | the step dt | [`dt`](Self::dt) | [`DEFAULT_DT`] = 0.01 |
/// | the step's bounds | [`step_bound`](Self::step_bound) | [`StepBound::Checked`] |
///
/// [`law`](Self::law) sets k and the f_i at once from a [`LadybugLaw`]. Nothing is
/// validated before [`build`](Self::build).
#[derive(Debug, Clone)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct NonAdaptiveBuilder<S> {
    pub(crate) region: ConvexPolygon,
    pub(crate) positions: Vec<Point>,
    pub(crate) phi: S,
    pub(crate) k: f64,
    pub(crate) exploration: Exploration,
    pub(crate) rule: Rule,
    pub(crate) integrator: Integrator,
    pub(crate) dt: f64,
    pub(crate) step_bound: StepBound,
}

impl NonAdaptiveSimulation<GaussianMixture> {
    /// A run of one robot per entry of `positions` (the initial `p_i`), every other
    /// parameter at its default (see [`NonAdaptiveBuilder`]).
    pub fn builder(positions: &[Point]) -> NonAdaptiveBuilder<GaussianMixture> {
        NonAdaptiveBuilder {
            region: ConvexPolygon::unit_square(),
            positions: positions.to_vec(),
            phi: GaussianMixture::paper(),
            k: 1.0,
            exploration: Exploration::default(),
            rule: Rule::default(),
            integrator: Integrator::Euler,
            dt: DEFAULT_DT,
            step_bound: StepBound::Checked,
        }
    }
}

impl<S: SensoryFunction> NonAdaptiveBuilder<S> {
    /// The region Q (bounded and convex, sec. II).
    pub fn region(mut self, q: ConvexPolygon) -> Self {
        self.region = q;
        self
    }

    /// The sensory function φ the robots know (Assumption 1).
    pub fn density<T: SensoryFunction>(self, phi: T) -> NonAdaptiveBuilder<T> {
        NonAdaptiveBuilder {
            region: self.region,
            positions: self.positions,
            phi,
            k: self.k,
            exploration: self.exploration,
            rule: self.rule,
            integrator: self.integrator,
            dt: self.dt,
            step_bound: self.step_bound,
        }
    }

    /// The control gain `k > 0` of eq. 7.
    pub fn control_gain(mut self, k: f64) -> Self {
        self.k = k;
        self
    }

    /// The ladybug law (sec. III-A): `f_i = ±f`, the sign of each robot drawn from
    /// `sign_seed`.
    pub fn ladybug(self, f: f64, sign_seed: u64) -> Self {
        self.exploration(Exploration::Ladybug { f, sign_seed })
    }

    /// The basic law of Cortés et al.: `f_i = 0` for every robot.
    pub fn basic(self) -> Self {
        self.exploration(Exploration::Basic)
    }

    /// How the exploration gains `f_i` are chosen.
    pub fn exploration(mut self, exploration: Exploration) -> Self {
        self.exploration = exploration;
        self
    }

    /// k and the f_i of `law` (one per robot).
    pub fn law(mut self, law: LadybugLaw) -> Self {
        self.k = law.k();
        self.exploration = Exploration::PerRobot(law.exploration_gains().to_vec());
        self
    }

    /// The quadrature rule of the cell integrals (eq. 2).
    pub fn rule(mut self, rule: Rule) -> Self {
        self.rule = rule;
        self
    }

    /// The fixed-step method.
    pub fn integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// The step `dt > 0`.
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// Whether `dt` is checked against the stability and invariance bounds.
    pub fn step_bound(mut self, bound: StepBound) -> Self {
        self.step_bound = bound;
        self
    }

    /// Validate and set up the run: the robots are partitioned and their controls
    /// evaluated once.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the parameter (`control gain k`,
    /// `exploration gain f`, `time step dt`, …), [`ControlError::LengthMismatch`]
    /// (exploration gains vs robots), [`ControlError::NotPositive`] (φ on Q),
    /// [`ControlError::StepTooLarge`] (under [`StepBound::Checked`]),
    /// [`ControlError::Geometry`] (no robots, a robot outside Q, coincident robots, NaN).
    pub fn build(self) -> Result<NonAdaptiveSimulation<S>, ControlError> {
        NonAdaptiveSimulation::start(self)
    }
}
