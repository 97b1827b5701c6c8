//! What one robot knows: the scenario's region, its own start, the gains, its own
//! exploration gain `f_i`, the rule and the step, and either φ itself (Assumption 1, known
//! density) or the basis `K(q)` with a sensor that measures `φ(p_i)` at its own position
//! only (Assumption 2, learned density). Nothing about the other robots: their states
//! reach it only through the transport (see [`crate::RobotNode`]).

use crate::RuntimeError;
use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator};
use ladybug_control::{BasisNetwork, Integrator, SensoryFunction, StepBound};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::Rule;
use ladybug_simulator::{Density, Prepared};

/// A sensor that measures the true density at the robot's own position (Assumption 2:
/// "the robots are able to measure φ(p_i)"). The density inside is private: the robot
/// can read `φ(p_i)`, never `φ` elsewhere nor its parameters `a`.
#[derive(Debug, Clone)]
pub struct Sensor {
    truth: Density,
}

impl Sensor {
    /// `φ(p_i)`, the measurement at the robot's own position.
    pub fn measure(&self, own_position: Point) -> f64 {
        self.truth.value(own_position)
    }
}

/// How the robot computes its control.
#[derive(Debug, Clone)]
pub enum RobotLaw {
    /// Known density (sec. III): `u_i = K e_i` (eq. 7) with the boundary rule (eq. 10),
    /// explicit Euler.
    Known {
        /// φ, known to every robot (Assumption 1).
        phi: Density,
    },
    /// Learned density (sec. IV): `u_i = K ê_i` (eq. 18) with the adaptation law
    /// (eq. 19–24), semi-implicit or explicit Euler.
    Learned {
        /// `K(q)` (Assumption 3: known to each robot).
        basis: BasisNetwork,
        /// γ, Γ, a_min, w, ζ.
        gains: AdaptationGains,
        /// The robot's sensor of `φ(p_i)`.
        sensor: Sensor,
        /// Semi-implicit (the built-ins) or explicit Euler.
        semi_implicit: bool,
        /// Whether the explicit step checks its stiffness bound first
        /// ([`StepBound::Unchecked`]: the scenario's `allow-unstable`).
        step_bound: StepBound,
    },
}

/// Everything robot i knows before it hears from anyone.
#[derive(Debug, Clone)]
pub struct RobotKnowledge {
    /// Its index i.
    pub index: usize,
    /// How many robots the swarm was started with (indices `0..robots`).
    pub robots: usize,
    /// Q.
    pub region: ConvexPolygon,
    /// Its own start `p_i(0)`.
    pub start: Point,
    /// Control gain k.
    pub k: f64,
    /// Its own exploration gain `f_i` (drawn from the scenario's sign seed).
    pub exploration_gain: f64,
    /// The largest `|f_j|` of the swarm (the scenario's f): bounds every robot's speed.
    pub max_exploration: f64,
    /// The cell integrals' rule (the scenario's, never a default of ours).
    pub rule: Rule,
    /// Step dt.
    pub dt: f64,
    /// Rounds to run: `round(duration / dt)`, as the centralised run.
    pub horizon: u64,
    /// Telemetry carries `Λ_i` every this many rounds (the scenario's `record-every`).
    pub record_every: u64,
    /// The law.
    pub law: RobotLaw,
}

impl RobotKnowledge {
    /// Robot `index`'s share of a validated scenario. The other robots' starts, which
    /// `prepare` computed, are dropped here.
    ///
    /// # Errors
    /// [`RuntimeError::Unsupported`] for an integrator the distributed run cannot mirror
    /// (RK4), [`RuntimeError::InvalidOption`] for an index out of range.
    pub fn from_prepared(p: &Prepared, index: usize) -> Result<Self, RuntimeError> {
        let robots = p.positions.len();
        if index >= robots {
            return Err(RuntimeError::InvalidOption {
                option: "--index",
                value: index.to_string(),
                requirement: "below the number of robots",
            });
        }
        let it = &p.scenario.integrator;
        let law = match &p.adaptive {
            None => {
                if p.integrator != Integrator::Euler {
                    return Err(rk4_unsupported());
                }
                RobotLaw::Known {
                    phi: p.density.clone(),
                }
            }
            Some(a) => {
                let semi_implicit = match a.method {
                    AdaptiveIntegrator::SemiImplicitEuler => true,
                    AdaptiveIntegrator::Explicit(Integrator::Euler) => false,
                    AdaptiveIntegrator::Explicit(Integrator::Rk4) => return Err(rk4_unsupported()),
                };
                RobotLaw::Learned {
                    basis: a.basis.clone(),
                    gains: a.gains.clone(),
                    sensor: Sensor {
                        truth: p.density.clone(),
                    },
                    semi_implicit,
                    step_bound: it.step_bound(),
                }
            }
        };
        Ok(Self {
            index,
            robots,
            region: p.region.clone(),
            start: p.positions[index],
            k: p.law.k(),
            exploration_gain: p.law.exploration_gains()[index],
            max_exploration: p.law.max_exploration(),
            rule: p.rule,
            dt: it.dt,
            horizon: (it.duration / it.dt).round() as u64,
            record_every: it.record_every as u64,
            law,
        })
    }

    /// m, the number of learned parameters (0 for a known density).
    pub fn basis_len(&self) -> usize {
        match &self.law {
            RobotLaw::Known { .. } => 0,
            RobotLaw::Learned { basis, .. } => basis.len(),
        }
    }

    /// The largest distance any robot can move in one step: `dt ‖K‖ diam(Q)`, where
    /// `‖K‖ = √(k² + f²)` (K of eq. 7 is √(k² + f²) times a rotation) and `‖e_i‖ ≤ diam(Q)`
    /// (the centroid, true or estimated, lies in the cell, hence in Q). The projection back
    /// onto Q after a step does not lengthen it (projection onto a convex set is
    /// non-expansive). A state of age a rounds may be off by up to `a` times this.
    pub fn max_step(&self) -> f64 {
        let v = self.region.vertices();
        let mut diam: f64 = 0.0;
        for (i, a) in v.iter().enumerate() {
            for b in &v[i + 1..] {
                diam = diam.max((a - b).norm());
            }
        }
        let gain = (self.k * self.k + self.max_exploration * self.max_exploration).sqrt();
        // A relative 1e-12 above the bound: the computed step is a rounded product of
        // numbers each within an ulp of these.
        self.dt * gain * diam * (1.0 + 1e-12)
    }
}

fn rk4_unsupported() -> RuntimeError {
    RuntimeError::Unsupported {
        field: "integrator.kind",
        value: "rk4".into(),
        requirement: "a distributed run needs a one-stage step (euler, or semi-implicit-euler for adaptive runs): RK4's stages would need every neighbour's intermediate positions",
    }
}
