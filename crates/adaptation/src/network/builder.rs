//! Setting up an adaptive run by named parameters, with the paper's values as defaults.

use super::{AdaptiveIntegrator, AdaptiveSimulation};
use crate::AdaptationGains;
use ladybug_control::{
    BasisDensity, BasisNetwork, ControlError, DEFAULT_DT, Exploration, LadybugLaw, SensoryFunction,
    StepBound,
};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::Rule;

/// An [`AdaptiveSimulation`] by named parameters ([`AdaptiveSimulation::builder`]). Every
/// parameter has a default, the paper's value where the paper gives one (sec. IV-B):
///
/// | parameter | set by | default |
/// |---|---|---|
/// | the region Q | [`region`](Self::region) | the unit square |
/// | the true φ = K(q)ᵀ a (eq. 12) and its a | [`truth`](Self::truth), [`sensory_function`](Self::sensory_function) | [`BasisDensity::paper`]: eq. 35, a = [a_min, 100, a_min, …, a_min, 100] |
/// | the robots' basis K(q) (Assumption 3) | [`basis`](Self::basis) | the truth's network ([`BasisNetwork::paper`], m = 10, when the truth has none) |
/// | γ, Γ, a_min, w(t), ζ (eq. 19–24) | [`gains`](Self::gains) | [`AdaptationGains::paper`]: γ = 5, Γ = I, a_min = 0.1, w = ‖ṗ_i‖², no consensus |
/// | the control gain k (eq. 18) | [`control_gain`](Self::control_gain) | 1 |
/// | the exploration gains f_i | [`ladybug`](Self::ladybug), [`basic`](Self::basic), [`exploration`](Self::exploration) | `f_i = ±10`, signs from seed 1 ([`Exploration::default`]) |
/// | the cell integrals' rule | [`rule`](Self::rule) | [`Rule::default()`] |
/// | the stepping | [`integrator`](Self::integrator) | [`AdaptiveIntegrator::SemiImplicitEuler`] |
/// | the step dt | [`dt`](Self::dt) | [`DEFAULT_DT`] = 0.01 |
/// | the step's bounds | [`step_bound`](Self::step_bound) | [`StepBound::Checked`] |
///
/// Every robot starts from the paper's initial conditions: `â_i = a_min`, `Λ_i = 0`,
/// `λ_i = 0`. [`law`](Self::law) sets k and the f_i at once from a [`LadybugLaw`].
/// Nothing is validated before [`build`](Self::build).
#[derive(Debug, Clone)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct AdaptiveBuilder<S> {
    pub(super) region: ConvexPolygon,
    pub(super) positions: Vec<Point>,
    pub(super) truth: S,
    pub(super) truth_parameters: Vec<f64>,
    /// The truth's own network, the robots' basis unless [`AdaptiveBuilder::basis`] is set.
    pub(super) truth_network: Option<BasisNetwork>,
    pub(super) basis: Option<BasisNetwork>,
    pub(super) gains: Option<AdaptationGains>,
    pub(super) k: f64,
    pub(super) exploration: Exploration,
    pub(super) rule: Rule,
    pub(super) method: AdaptiveIntegrator,
    pub(super) dt: f64,
    pub(super) step_bound: StepBound,
}

impl AdaptiveSimulation<BasisDensity> {
    /// A run of one robot per entry of `positions` (the initial `p_i`), every other
    /// parameter at its default (see [`AdaptiveBuilder`]).
    pub fn builder(positions: &[Point]) -> AdaptiveBuilder<BasisDensity> {
        let truth = BasisDensity::paper();
        AdaptiveBuilder {
            region: ConvexPolygon::unit_square(),
            positions: positions.to_vec(),
            truth_parameters: truth.parameters().to_vec(),
            truth_network: Some(truth.network().clone()),
            truth,
            basis: None,
            gains: None,
            k: 1.0,
            exploration: Exploration::default(),
            rule: Rule::default(),
            method: AdaptiveIntegrator::SemiImplicitEuler,
            dt: DEFAULT_DT,
            step_bound: StepBound::Checked,
        }
    }
}

impl<S: SensoryFunction> AdaptiveBuilder<S> {
    /// The region Q (bounded and convex, sec. II).
    pub fn region(mut self, q: ConvexPolygon) -> Self {
        self.region = q;
        self
    }

    /// The true sensory function under the matching conditions (Assumption 3):
    /// `φ = K(q)ᵀ a` with the network and the true parameters a of `truth`. The robots
    /// measure φ at their positions (Assumption 2) and learn a with a copy of the same
    /// network (sec. IV-B) unless [`basis`](Self::basis) gives another; a is used for the
    /// metrics only, never by the robots.
    pub fn truth(self, truth: BasisDensity) -> AdaptiveBuilder<BasisDensity> {
        let parameters = truth.parameters().to_vec();
        let network = truth.network().clone();
        self.with_truth(truth, parameters, Some(network))
    }

    /// Any true sensory function φ, with the parameter vector `a` (length m) that the
    /// parameter error `‖â_i − a‖` is measured against. The robots' basis is then
    /// [`basis`](Self::basis), [`BasisNetwork::paper`] unless set.
    pub fn sensory_function<T: SensoryFunction>(self, phi: T, a: Vec<f64>) -> AdaptiveBuilder<T> {
        self.with_truth(phi, a, None)
    }

    fn with_truth<T>(
        self,
        truth: T,
        truth_parameters: Vec<f64>,
        truth_network: Option<BasisNetwork>,
    ) -> AdaptiveBuilder<T> {
        AdaptiveBuilder {
            region: self.region,
            positions: self.positions,
            truth,
            truth_parameters,
            truth_network,
            basis: self.basis,
            gains: self.gains,
            k: self.k,
            exploration: self.exploration,
            rule: self.rule,
            method: self.method,
            dt: self.dt,
            step_bound: self.step_bound,
        }
    }

    /// The robots' basis network `K(q)` (m functions).
    pub fn basis(mut self, basis: BasisNetwork) -> Self {
        self.basis = Some(basis);
        self
    }

    /// The adaptation law's gains γ, Γ, a_min, w(t) and ζ (Γ with m entries).
    pub fn gains(mut self, gains: AdaptationGains) -> Self {
        self.gains = Some(gains);
        self
    }

    /// The control gain `k > 0` of eq. 18.
    pub fn control_gain(mut self, k: f64) -> Self {
        self.k = k;
        self
    }

    /// The ladybug law (sec. III-A): `f_i = ±f`, the sign of each robot drawn from
    /// `sign_seed`.
    pub fn ladybug(self, f: f64, sign_seed: u64) -> Self {
        self.exploration(Exploration::Ladybug { f, sign_seed })
    }

    /// The basic adaptive law of Schwager et al.: `f_i = 0` for every robot.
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

    /// The quadrature rule of the cell integrals (eq. 14, 21).
    pub fn rule(mut self, rule: Rule) -> Self {
        self.rule = rule;
        self
    }

    /// How the system is stepped.
    pub fn integrator(mut self, method: AdaptiveIntegrator) -> Self {
        self.method = method;
        self
    }

    /// The step `dt > 0`.
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// Whether `dt` is checked against the stability and invariance bounds (and, for an
    /// explicit method, the adaptation law's stiffness bound before every step).
    pub fn step_bound(mut self, bound: StepBound) -> Self {
        self.step_bound = bound;
        self
    }

    /// Validate and set up the run: the robots are partitioned and their rates evaluated
    /// once.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the parameter,
    /// [`ControlError::LengthMismatch`] (exploration gains vs robots, Γ or a vs m),
    /// [`ControlError::NotPositive`] (φ on Q), [`ControlError::StepTooLarge`] (under
    /// [`StepBound::Checked`]), [`ControlError::Geometry`] (no robots, a robot outside Q,
    /// coincident robots, NaN).
    pub fn build(self) -> Result<AdaptiveSimulation<S>, ControlError> {
        AdaptiveSimulation::start(self)
    }
}
