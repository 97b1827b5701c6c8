//! The scenario file's schema: the serde types of the TOML format (unknown keys rejected),
//! parsing, printing and the command-line overrides. Validation into a runnable scenario
//! is in `prepare`.

use crate::ScenarioError;
use ladybug_control::StepBound;
use serde::{Deserialize, Serialize};

/// A whole scenario: region, robots, density, controller, optional adaptation,
/// integrator and quadrature rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Scenario {
    /// Name (used for output files and summary keys).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Vertices of the convex region Q, in order (either orientation).
    pub region: Vec<[f64; 2]>,
    /// Robot placement.
    pub robots: RobotsSpec,
    /// The true sensory function φ.
    pub density: DensitySpec,
    /// The control law's gains.
    pub controller: ControllerSpec,
    /// Present: the robots learn φ (adaptive controller, sec. IV); absent: they know it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptation: Option<AdaptationSpec>,
    /// Time stepping.
    pub integrator: IntegratorSpec,
    /// Cell integrals.
    #[serde(default)]
    pub quadrature: QuadratureSpec,
}

/// Where the robots start: explicit `positions`, or `count` robots drawn uniformly in
/// `box` (default: the whole region) from `seed`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct RobotsSpec {
    /// Number of robots to draw (ignored when `positions` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Explicit initial positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub positions: Option<Vec<[f64; 2]>>,
    /// `[[x0, y0], [x1, y1]]`: draw in this axis-aligned box (must lie in Q).
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub draw_box: Option<[[f64; 2]; 2]>,
    /// Seed of the draw.
    #[serde(default)]
    pub seed: u64,
}

/// One Gaussian term `weight / (sigma √(2π)) exp(−‖q − mean‖² / (2 sigma²))`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussianSpec {
    /// Centre.
    pub mean: [f64; 2],
    /// Width > 0.
    pub sigma: f64,
    /// Weight ≥ 0.
    pub weight: f64,
}

/// The true sensory function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DensitySpec {
    /// `φ(q) = offset + Σ weight / (sigma √(2π)) exp(−‖q − mean‖² / (2 sigma²))` (eq. 11).
    GaussianMixture {
        /// Constant c ≥ 0.
        #[serde(default)]
        offset: f64,
        /// The terms.
        gaussians: Vec<GaussianSpec>,
    },
    /// `φ = K(q)ᵀ a` (eq. 12, 35) with true parameters a.
    BasisNetwork {
        /// Whether K starts with the constant 1.
        #[serde(default = "yes")]
        constant: bool,
        /// `[nx, ny]`: Gaussians centred in an nx × ny grid over Q's bounding box.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        grid: Option<[usize; 2]>,
        /// Or explicit centres.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        centres: Option<Vec<[f64; 2]>>,
        /// Width of every Gaussian.
        sigma: f64,
        /// The true a (m values, each ≥ a_min).
        parameters: Vec<f64>,
        /// Lower bound a_min for a known-density run (adaptive runs use `adaptation.a-min`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        a_min: Option<f64>,
    },
}

fn yes() -> bool {
    true
}

/// `u_i = K e_i`, `K = [[k, −f_i], [f_i, k]]`, `f_i = ±f` with signs from `sign-seed`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ControllerSpec {
    /// Control gain k > 0.
    pub k: f64,
    /// Exploration gain magnitude f ≥ 0 (0: the basic controller).
    #[serde(default)]
    pub f: f64,
    /// Seed of the exploration signs.
    #[serde(default)]
    pub sign_seed: u64,
}

/// Γ as one number (Γ = g I) or its diagonal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GainSpec {
    /// `Γ = g I`.
    Scalar(f64),
    /// `Γ = diag(g_1, ..., g_m)`.
    Diagonal(Vec<f64>),
}

/// `w(t)`: `"speed-squared"`, `{ constant = c }` or `{ until = t }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum DataWeightSpec {
    /// `w = ‖ṗ_i‖²`.
    SpeedSquared,
    /// `w = c`.
    Constant(f64),
    /// `w = 1` until this time, then 0.
    Until(f64),
}

/// The adaptation law's gains (eq. 19–24).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct AdaptationSpec {
    /// γ > 0.
    pub gamma: f64,
    /// Γ.
    pub gain: GainSpec,
    /// a_min > 0.
    pub a_min: f64,
    /// w(t).
    #[serde(default = "speed_squared")]
    pub data_weight: DataWeightSpec,
    /// Consensus gain ζ ≥ 0 (0: off).
    #[serde(default)]
    pub consensus: f64,
}

fn speed_squared() -> DataWeightSpec {
    DataWeightSpec::SpeedSquared
}

/// Time stepping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct IntegratorSpec {
    /// `"euler"`, `"rk4"` or (adaptive only) `"semi-implicit-euler"`.
    pub kind: IntegratorKind,
    /// Step > 0, below the stability bound.
    pub dt: f64,
    /// Simulated time > 0.
    pub duration: f64,
    /// Record every this many steps (≥ 1).
    #[serde(default = "one")]
    pub record_every: usize,
    /// Allow a step above the stability and invariance bounds.
    #[serde(default)]
    pub allow_unstable: bool,
}

fn one() -> usize {
    1
}

impl IntegratorSpec {
    /// `allow-unstable` as the library's [`StepBound`]: `false` (the default) is
    /// [`StepBound::Checked`], `true` the explicit override [`StepBound::Unchecked`].
    pub fn step_bound(&self) -> StepBound {
        if self.allow_unstable {
            StepBound::Unchecked
        } else {
            StepBound::Checked
        }
    }
}

/// The integrator's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Explicit Euler.
    Euler,
    /// Classical RK4.
    Rk4,
    /// Explicit Euler, implicit in the adaptation law's stiff term (adaptive runs).
    SemiImplicitEuler,
}

/// The cell-integral rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum QuadratureSpec {
    /// Fan triangulation with the Xiao–Gimbutas rule of this degree (1–30).
    Triangle {
        /// Degree.
        degree: u32,
    },
    /// Adaptive subdivision to a relative tolerance.
    Adaptive {
        /// Relative tolerance.
        tolerance: f64,
    },
    /// The paper's 7 × 7 grid.
    PaperGrid,
    /// Accuracy-driven: per cell, the triangle-rule degree (and a fixed subdivision where
    /// degree 30 would not do) chosen a priori from the density's length scales, so that
    /// the centroid is within `tolerance` of the cell's size and the mass within
    /// `tolerance` relative (or the cell's round-off floor, when that is larger).
    Auto {
        /// Centroid error relative to the cell's size, and mass error relative
        /// (default `ladybug_quadrature::DEFAULT_TOLERANCE`, 1e-10).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tolerance: Option<f64>,
    },
}

impl Default for QuadratureSpec {
    fn default() -> Self {
        QuadratureSpec::Triangle { degree: 8 }
    }
}

/// Overrides from the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Exploration-sign seed.
    pub seed: Option<u64>,
    /// Draw this many robots uniformly in Q (from the robots' seed).
    pub robots: Option<usize>,
    /// Step.
    pub dt: Option<f64>,
    /// Duration.
    pub duration: Option<f64>,
    /// Integrator.
    pub integrator: Option<IntegratorKind>,
}

impl Scenario {
    /// Parse TOML.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] with the parser's message (line, column, unknown key).
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| {
            // One line: "line L, column C: message" (the parser's own text spans several
            // lines with a source excerpt).
            let msg = e.message().replace('\n', " ");
            match e.span() {
                Some(span) => {
                    let before = &text[..span.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    ScenarioError::Parse(format!("line {line}, column {column}: {msg}"))
                }
                None => ScenarioError::Parse(msg),
            }
        })
    }

    /// As TOML, ready to copy and edit.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Apply command-line overrides.
    pub fn with_overrides(mut self, o: &Overrides) -> Self {
        if let Some(s) = o.seed {
            self.controller.sign_seed = s;
        }
        if let Some(n) = o.robots {
            self.robots.count = Some(n);
            self.robots.positions = None;
            self.robots.draw_box = None;
        }
        if let Some(dt) = o.dt {
            self.integrator.dt = dt;
        }
        if let Some(d) = o.duration {
            self.integrator.duration = d;
        }
        if let Some(k) = o.integrator {
            self.integrator.kind = k;
        }
        self
    }
}
