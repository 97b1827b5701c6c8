//! Fixed-step integrators (explicit Euler as in the paper, classical RK4), shared by the
//! non-adaptive and adaptive laws, with their stability bounds.

use crate::ControlError;

/// A system `ẋ = F(t, x)` on a flat state vector.
pub trait Dynamics {
    /// The state's length.
    fn dim(&self) -> usize;

    /// `dx = F(t, x)`.
    ///
    /// # Errors
    /// Whatever the system's evaluation can fail with.
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ControlError>;

    /// Called on the state after every completed step: a hook to restore invariants
    /// (e.g. the projection that keeps parameter estimates at or above a_min).
    fn after_step(&mut self, _x: &mut [f64]) {}
}

/// Which fixed-step method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Explicit Euler, `x ← x + dt F(x)` (a fixed-step solver as in the paper).
    Euler,
    /// Classical fourth-order Runge–Kutta.
    Rk4,
}

impl Integrator {
    /// The name used in errors and scenario files.
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::Rk4 => "rk4",
        }
    }

    /// The largest stable step for the linearised error dynamics `ė = −K e` with
    /// `K = [[k, −f], [f, k]]`, whose eigenvalues are `−k ± i f`.
    ///
    /// - Euler: `|1 + z| < 1` for `z = −dt (k ± i f)` ⇔ `dt < 2k / (k² + f²)`.
    /// - RK4: `|1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1`, found by bisection along the ray
    ///   `z = −dt (k + i f)` (the region is not a disc; about 2.785/|λ| on the imaginary
    ///   axis and 2.785/k on the real axis).
    pub fn max_stable_step(&self, k: f64, f: f64) -> f64 {
        match self {
            Integrator::Euler => 2.0 * k / (k * k + f * f),
            Integrator::Rk4 => {
                let amp = |dt: f64| {
                    let (zr, zi) = (-dt * k, -dt * f);
                    // 1 + z + z²/2 + z³/6 + z⁴/24 by Horner in complex arithmetic.
                    let (mut r, mut i) = (1.0 / 24.0, 0.0);
                    for c in [1.0 / 6.0, 0.5, 1.0, 1.0] {
                        let nr = r * zr - i * zi + c;
                        let ni = r * zi + i * zr;
                        r = nr;
                        i = ni;
                    }
                    (r * r + i * i).sqrt()
                };
                let (mut lo, mut hi) = (0.0, 4.0 / (k * k + f * f).sqrt());
                while amp(hi) <= 1.0 {
                    hi *= 2.0;
                }
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if amp(mid) <= 1.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                lo
            }
        }
    }

    /// Check a step: `dt` positive and finite and, under [`StepBound::Checked`], below
    /// [`Integrator::max_stable_step`] and with `dt k ≤ 1` (the bound under which the
    /// boundary rule keeps every robot in Q, see [`crate::effective_exploration_gain`]).
    /// [`StepBound::Unchecked`] skips the two bounds (the user's explicit override), never
    /// the positivity check.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] or [`ControlError::StepTooLarge`].
    pub fn check_step(
        &self,
        dt: f64,
        k: f64,
        f: f64,
        bound: StepBound,
    ) -> Result<(), ControlError> {
        crate::error::positive("time step dt", dt)?;
        if bound == StepBound::Unchecked {
            return Ok(());
        }
        let bound = self.max_stable_step(k, f);
        if dt >= bound {
            return Err(ControlError::StepTooLarge {
                integrator: self.name(),
                dt,
                bound,
                k,
                f,
                reason: "stability of the linearised error dynamics",
            });
        }
        if dt * k > 1.0 {
            return Err(ControlError::StepTooLarge {
                integrator: self.name(),
                dt,
                bound: 1.0 / k,
                k,
                f,
                reason: "dt k <= 1 keeps every robot in Q",
            });
        }
        Ok(())
    }
}

/// Whether a run checks its step `dt` against the explicit methods' bounds.
///
/// - [`StepBound::Checked`] (the default): setting up a run rejects a `dt` at or above the
///   stability bound of the linearised error dynamics `ė = −K e` (eigenvalues `−k ± i f`),
///   [`Integrator::max_stable_step`] (explicit Euler: `dt < 2k / (k² + f²)`, 0.0198 for the
///   paper's k = 1, f = 10), and a `dt` with `dt k > 1`, above which the boundary rule no
///   longer keeps every robot in Q ([`crate::effective_exploration_gain`]); see
///   [`Integrator::check_step`]. An adaptive run stepped explicitly also checks the
///   stiffness bound `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))` of the adaptation law before every
///   step (the semi-implicit step needs no such bound).
/// - [`StepBound::Unchecked`]: the user's explicit override; those bounds are not checked
///   (a positive, finite `dt` is still required).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum StepBound {
    /// Reject a step above the stability and invariance bounds.
    #[default]
    Checked,
    /// Allow it (the explicit override).
    Unchecked,
}

/// A reusable stepper: the stage buffers live here, so a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Stepper {
    kind: Integrator,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Stepper {
    /// A stepper of the given kind.
    pub fn new(kind: Integrator) -> Self {
        Self {
            kind,
            k: Default::default(),
            tmp: Vec::new(),
        }
    }

    /// The method.
    pub fn kind(&self) -> Integrator {
        self.kind
    }

    /// Advance `x` from `t` to `t + dt`.
    ///
    /// # Errors
    /// Whatever the system's evaluation fails with; `x` is then unchanged.
    pub fn step<D: Dynamics>(
        &mut self,
        sys: &mut D,
        t: f64,
        dt: f64,
        x: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = sys.dim();
        for k in &mut self.k {
            k.resize(n, 0.0);
        }
        self.tmp.resize(n, 0.0);
        match self.kind {
            Integrator::Euler => {
                sys.derivative(t, x, &mut self.k[0])?;
                for (xi, ki) in x.iter_mut().zip(&self.k[0]) {
                    *xi += dt * ki;
                }
            }
            Integrator::Rk4 => {
                let [k1, k2, k3, k4] = &mut self.k;
                sys.derivative(t, x, k1)?;
                stage(&mut self.tmp, x, k1, 0.5 * dt);
                sys.derivative(t + 0.5 * dt, &self.tmp, k2)?;
                stage(&mut self.tmp, x, k2, 0.5 * dt);
                sys.derivative(t + 0.5 * dt, &self.tmp, k3)?;
                stage(&mut self.tmp, x, k3, dt);
                sys.derivative(t + dt, &self.tmp, k4)?;
                for i in 0..n {
                    x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
        }
        sys.after_step(x);
        Ok(())
    }
}

fn stage(out: &mut [f64], x: &[f64], k: &[f64], h: f64) {
    for ((o, xi), ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + h * ki;
    }
}
