//! The ladybug control law `u_i = K e_i` (eq. 7) and its boundary rule (eq. 10).

use crate::ControlError;
use crate::error::{non_negative, positive};
use ladybug_geometry::{ConvexPolygon, Point, Vector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The gain matrix `K = [[k, −f_i], [f_i, k]]` of eq. 7: positive definite (`k > 0`) with a
/// skew-symmetric part. `K e = k e + f_i e^⊥`, where `e^⊥` is `e` turned by +90°.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainMatrix {
    /// Control gain `k > 0`.
    pub k: f64,
    /// Exploration gain `f_i` (any sign; 0 gives the basic controller of Cortés et al.).
    pub f: f64,
}

impl GainMatrix {
    /// `K e = (k e_x − f e_y, f e_x + k e_y)`.
    #[inline]
    pub fn apply(&self, e: Vector) -> Vector {
        Vector::new(self.k * e.x - self.f * e.y, self.f * e.x + self.k * e.y)
    }

    /// `Kᵀ e = (k e_x + f e_y, −f e_x + k e_y)`.
    #[inline]
    pub fn apply_transpose(&self, e: Vector) -> Vector {
        Vector::new(self.k * e.x + self.f * e.y, -self.f * e.x + self.k * e.y)
    }
}

/// `e^⊥`: `e` rotated by +90°, the same length (the direction of the exploration force,
/// Fig. 2). `e · e^⊥ = 0` exactly in floating point: `e_x (−e_y) + e_y e_x`.
#[inline]
pub fn perpendicular(e: Vector) -> Vector {
    Vector::new(-e.y, e.x)
}

/// The exploration gains `f_i = ±f` with the sign drawn per robot at initialisation
/// (sec. III-A: "assigning the sign of f_i randomly"), from a ChaCha8 stream seeded by
/// `seed`: the same seed gives the same signs on every platform. Robot i's sign is the
/// low bit of the i-th `u64` of the stream.
///
/// # Errors
/// [`ControlError::InvalidParameter`] unless `f` is finite and non-negative.
pub fn exploration_gains(robots: usize, f: f64, seed: u64) -> Result<Vec<f64>, ControlError> {
    non_negative("exploration gain f", f)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Ok((0..robots)
        .map(|_| if rng.random::<u64>() & 1 == 1 { f } else { -f })
        .collect())
}

/// How each robot's exploration gain `f_i` is chosen, before the robots are counted
/// (sec. III-A). The default is the paper's ladybug law, `f = 10` with the sign of each
/// robot drawn at random (sec. III-B), here from seed 1 (the built-in scenarios' seed).
#[derive(Debug, Clone, PartialEq)]
pub enum Exploration {
    /// `f_i = 0` for every robot: the basic controller of Cortés et al. ("the controller
    /// from [1] can be recovered simply by setting f_i = 0", sec. III).
    Basic,
    /// `f_i = ±f`, the same magnitude for every robot, the sign of each drawn at
    /// initialisation from `sign_seed` ([`exploration_gains`]).
    Ladybug {
        /// The magnitude `f ≥ 0` (the paper's 10).
        f: f64,
        /// The seed of the signs.
        sign_seed: u64,
    },
    /// Given gains `f_i`, one per robot in robot order.
    PerRobot(Vec<f64>),
}

impl Default for Exploration {
    fn default() -> Self {
        Exploration::Ladybug {
            f: 10.0,
            sign_seed: 1,
        }
    }
}

impl Exploration {
    /// The law with control gain `k` for `robots` robots: [`LadybugLaw::basic`],
    /// [`LadybugLaw::ladybug`] or [`LadybugLaw::new`].
    ///
    /// # Errors
    /// As those constructors (a non-positive `k`, a negative or non-finite `f`, a
    /// non-finite `f_i`, each named).
    pub fn law(&self, k: f64, robots: usize) -> Result<LadybugLaw, ControlError> {
        match self {
            Exploration::Basic => LadybugLaw::basic(k, robots),
            Exploration::Ladybug { f, sign_seed } => LadybugLaw::ladybug(k, *f, robots, *sign_seed),
            Exploration::PerRobot(gains) => LadybugLaw::new(k, gains.clone()),
        }
    }
}

/// The non-adaptive ladybug law: control gain `k` and each robot's exploration gain.
#[derive(Debug, Clone, PartialEq)]
pub struct LadybugLaw {
    k: f64,
    exploration: Vec<f64>,
}

impl LadybugLaw {
    /// The law with control gain `k > 0` and exploration gains `f_i` (one per robot).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a non-positive `k` or a non-finite `f_i`.
    pub fn new(k: f64, exploration: Vec<f64>) -> Result<Self, ControlError> {
        positive("control gain k", k)?;
        for &f in &exploration {
            if !f.is_finite() {
                return Err(ControlError::InvalidParameter {
                    name: "exploration gain f_i",
                    requirement: "finite",
                    value: f,
                });
            }
        }
        Ok(Self { k, exploration })
    }

    /// The basic controller of Cortés et al. (`f_i = 0`).
    ///
    /// # Errors
    /// As [`LadybugLaw::new`].
    pub fn basic(k: f64, robots: usize) -> Result<Self, ControlError> {
        Self::new(k, vec![0.0; robots])
    }

    /// The ladybug controller of the paper: `f_i = ±f`, signs from `seed`.
    ///
    /// # Errors
    /// As [`LadybugLaw::new`] and [`exploration_gains`].
    pub fn ladybug(k: f64, f: f64, robots: usize, seed: u64) -> Result<Self, ControlError> {
        Self::new(k, exploration_gains(robots, f, seed)?)
    }

    /// Control gain k.
    pub fn k(&self) -> f64 {
        self.k
    }

    /// The exploration gains f_i, in robot order.
    pub fn exploration_gains(&self) -> &[f64] {
        &self.exploration
    }

    /// `max_i |f_i|`.
    pub fn max_exploration(&self) -> f64 {
        self.exploration.iter().fold(0.0, |m, f| m.max(f.abs()))
    }
}

/// The exploration gain robot i actually uses this step: the boundary rule.
///
/// Continuous time (eq. 10): `f_i = 0` if `p_i ∈ ∂Q`, otherwise `±f`. Discrete time (a
/// step `dt` given): also `f_i = 0` when the ladybug step `p_i + dt K e_i` would leave Q.
///
/// Why this keeps every robot in Q (explicit Euler, `0 < dt k ≤ 1`): the step is
/// either the ladybug step, which stays in Q by the check, or the pure coverage step
/// `p_i + dt k (C_i − p_i) = (1 − dt k) p_i + dt k C_i`, a convex combination of
/// `p_i ∈ Q` and the centroid `C_i ∈ V_i ⊂ Q` (a centroid of a positive density over a
/// convex cell lies in the cell; a quadrature centroid is a positively weighted mean of
/// points of the cell). Q is convex, so the new position is in Q, whatever f is.
pub fn effective_exploration_gain(
    region: &ConvexPolygon,
    position: Point,
    error: Vector,
    gain: GainMatrix,
    dt: Option<f64>,
) -> f64 {
    if gain.f == 0.0 || region.on_boundary(position) {
        return 0.0;
    }
    if let Some(dt) = dt
        && !region.contains(position + gain.apply(error) * dt)
    {
        return 0.0;
    }
    gain.f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented contract of the signs (the same seed gives the same signs on every
    /// platform): robot i's sign is `+` exactly when the i-th `u64` of
    /// `ChaCha8Rng::seed_from_u64(seed)` is odd. Recomputed here from the stream itself.
    #[test]
    fn signs_are_the_low_bits_of_the_seeded_stream() {
        for seed in [0, 1, 42, u64::MAX] {
            let gains = exploration_gains(100, 2.5, seed).unwrap();
            let mut stream = ChaCha8Rng::seed_from_u64(seed);
            for (i, &g) in gains.iter().enumerate() {
                let odd = stream.random::<u64>() % 2 == 1;
                assert_eq!(g > 0.0, odd, "seed {seed}, robot {i}: f_i = {g}");
            }
        }
    }

    /// `max_i |f_i|` of given gains, and 0 for the basic controller (no robot explores).
    /// Exact: a maximum of magnitudes involves no arithmetic.
    #[test]
    #[allow(clippy::float_cmp)]
    fn max_exploration_is_the_largest_magnitude() {
        let law = LadybugLaw::new(1.0, vec![3.0, -7.5, 0.0, 2.0]).unwrap();
        assert_eq!(law.max_exploration(), 7.5);
        let law = LadybugLaw::new(1.0, vec![-0.25; 3]).unwrap();
        assert_eq!(law.max_exploration(), 0.25);
        assert_eq!(LadybugLaw::basic(2.0, 5).unwrap().max_exploration(), 0.0);
    }
}
