//! Scenario files: TOML, unknown keys rejected, every field validated with an error that
//! names it. See `docs/scenarios.md` for the format.

use crate::ScenarioError;
use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator, DataWeight};
use ladybug_control::{
    BasisDensity, BasisNetwork, Gaussian, GaussianMixture, Integrator, LadybugLaw, SensoryFunction,
};
use ladybug_geometry::{ConvexPolygon, GeometryError, Point, VoronoiPartition};
use ladybug_quadrature::{BATCH, PointBatch, Rule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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
}

impl Default for QuadratureSpec {
    fn default() -> Self {
        QuadratureSpec::Triangle { degree: 8 }
    }
}

/// The true density, either form.
#[derive(Debug, Clone, PartialEq)]
pub enum Density {
    /// A Gaussian mixture (eq. 11).
    Mixture(GaussianMixture),
    /// A basis network with true parameters (eq. 12).
    Basis(BasisDensity),
}

impl SensoryFunction for Density {
    fn value(&self, q: Point) -> f64 {
        match self {
            Density::Mixture(d) => d.value(q),
            Density::Basis(d) => d.value(q),
        }
    }
    fn values(&self, batch: &PointBatch, out: &mut [f64; BATCH]) {
        match self {
            Density::Mixture(d) => d.values(batch, out),
            Density::Basis(d) => d.values(batch, out),
        }
    }
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point) {
        match self {
            Density::Mixture(d) => d.lower_bound_on(q),
            Density::Basis(d) => d.lower_bound_on(q),
        }
    }
}

/// A validated scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The scenario as given (after overrides).
    pub scenario: Scenario,
    /// Q.
    pub region: ConvexPolygon,
    /// Initial positions.
    pub positions: Vec<Point>,
    /// True φ.
    pub density: Density,
    /// The law (k and the drawn f_i).
    pub law: LadybugLaw,
    /// The rule.
    pub rule: Rule,
    /// Adaptive part, if any.
    pub adaptive: Option<PreparedAdaptation>,
    /// Integrator for known-density runs.
    pub integrator: Integrator,
}

/// The adaptive part of a validated scenario.
#[derive(Debug, Clone)]
pub struct PreparedAdaptation {
    /// K(q).
    pub basis: BasisNetwork,
    /// True a.
    pub parameters: Vec<f64>,
    /// Gains.
    pub gains: AdaptationGains,
    /// Stepping.
    pub method: AdaptiveIntegrator,
}

fn invalid(
    field: impl Into<String>,
    value: impl std::fmt::Display,
    requirement: &'static str,
) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        value: value.to_string(),
        requirement,
    }
}

fn finite_pair(field: String, p: [f64; 2]) -> Result<Point, ScenarioError> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(Point::new(p[0], p[1]))
    } else {
        Err(invalid(
            field,
            format!("[{}, {}]", p[0], p[1]),
            "finite coordinates",
        ))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "positive and finite"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "non-negative and finite"))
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

impl DensitySpec {
    /// Validate and build the density on `region`; `adaptation_a_min` is the adaptive run's
    /// a_min (the floor for a basis network's parameters), if any.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field (`density.…`).
    pub fn build(
        &self,
        region: &ConvexPolygon,
        adaptation_a_min: Option<f64>,
    ) -> Result<Density, ScenarioError> {
        match self {
            DensitySpec::GaussianMixture { offset, gaussians } => {
                non_negative("density.offset", *offset)?;
                let mut gs = Vec::with_capacity(gaussians.len());
                for (i, g) in gaussians.iter().enumerate() {
                    let mean = finite_pair(format!("density.gaussians[{i}].mean"), g.mean)?;
                    positive(&format!("density.gaussians[{i}].sigma"), g.sigma)?;
                    non_negative(&format!("density.gaussians[{i}].weight"), g.weight)?;
                    gs.push(Gaussian {
                        mean,
                        sigma: g.sigma,
                        weight: g.weight,
                    });
                }
                Ok(Density::Mixture(
                    GaussianMixture::new(*offset, gs)
                        .map_err(|e| invalid("density", e, "a valid mixture"))?,
                ))
            }
            DensitySpec::BasisNetwork {
                constant,
                grid,
                centres,
                sigma,
                parameters,
                a_min,
            } => {
                positive("density.sigma", *sigma)?;
                let network = match (grid, centres) {
                    (Some([nx, ny]), None) => {
                        if *nx == 0 || *ny == 0 {
                            return Err(invalid(
                                "density.grid",
                                format!("[{nx}, {ny}]"),
                                "at least [1, 1]",
                            ));
                        }
                        BasisNetwork::grid(region, *nx, *ny, *sigma, *constant)
                    }
                    (None, Some(c)) => {
                        let cs = c
                            .iter()
                            .enumerate()
                            .map(|(i, &p)| {
                                finite_pair(format!("density.centres[{i}]"), p).map(|p| (p, *sigma))
                            })
                            .collect::<Result<Vec<_>, _>>()?;
                        BasisNetwork::new(*constant, &cs)
                    }
                    _ => {
                        return Err(invalid(
                            "density",
                            "grid and centres",
                            "exactly one of grid or centres",
                        ));
                    }
                }
                .map_err(|e| invalid("density", e, "a valid basis network"))?;
                if parameters.len() != network.len() {
                    return Err(invalid(
                        "density.parameters",
                        format!("{} values", parameters.len()),
                        "one value per basis function (m)",
                    ));
                }
                let floor = match (adaptation_a_min, a_min) {
                    (Some(a), _) => a,
                    (None, Some(m)) => *m,
                    (None, None) => f64::MIN_POSITIVE,
                };
                positive("density.a-min", floor)?;
                for (j, &p) in parameters.iter().enumerate() {
                    if !(p.is_finite() && p >= floor) {
                        return Err(invalid(
                            format!("density.parameters[{j}]"),
                            p,
                            "finite and at least a_min (eq. 13)",
                        ));
                    }
                }
                Ok(Density::Basis(
                    network
                        .with_parameters(parameters.clone(), floor)
                        .map_err(|e| invalid("density.parameters", e, "valid parameters"))?,
                ))
            }
        }
    }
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

    /// Validate everything and build the runtime objects.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field and the value.
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        crate::limits::check_scenario(self)?;
        let region_pts = self
            .region
            .iter()
            .enumerate()
            .map(|(i, &p)| finite_pair(format!("region[{i}]"), p))
            .collect::<Result<Vec<_>, _>>()?;
        let region = ConvexPolygon::new(&region_pts)
            .map_err(|e| invalid("region", e, "a convex polygon with positive area"))?;
        let positions = self.initial_positions(&region)?;
        let density = self.density(&region)?;
        density
            .check_positive_on(&region)
            .map_err(|e| invalid("density", e, "strictly positive on the region"))?;
        let c = &self.controller;
        positive("controller.k", c.k)?;
        non_negative("controller.f", c.f)?;
        let law = LadybugLaw::ladybug(c.k, c.f, positions.len(), c.sign_seed)
            .map_err(|e| invalid("controller", e, "valid gains"))?;
        let it = &self.integrator;
        positive("integrator.dt", it.dt)?;
        positive("integrator.duration", it.duration)?;
        if it.record_every == 0 {
            return Err(invalid("integrator.record-every", 0, "at least 1"));
        }
        if it.duration / it.dt > 1e8 {
            return Err(invalid(
                "integrator.duration",
                it.duration,
                "at most 1e8 steps of dt",
            ));
        }
        let rule = match self.quadrature {
            QuadratureSpec::Triangle { degree } => Rule::triangle(degree)
                .map_err(|_| invalid("quadrature.degree", degree, "between 1 and 30"))?,
            QuadratureSpec::Adaptive { tolerance } => Rule::adaptive(tolerance)
                .map_err(|_| invalid("quadrature.tolerance", tolerance, "positive and finite"))?,
            QuadratureSpec::PaperGrid => Rule::PaperGrid,
        };
        let integrator = match it.kind {
            IntegratorKind::Euler | IntegratorKind::SemiImplicitEuler => Integrator::Euler,
            IntegratorKind::Rk4 => Integrator::Rk4,
        };
        integrator
            .check_step(it.dt, c.k, c.f, it.allow_unstable)
            .map_err(|e| invalid("integrator.dt", it.dt, match e {
                ladybug_control::ControlError::StepTooLarge { reason: "dt k <= 1 keeps every robot in Q", .. } => {
                    "dt k <= 1 (keeps every robot in Q); set allow-unstable = true to override"
                }
                _ => "below the integrator's stability bound (2k/(k^2+f^2) for Euler); set allow-unstable = true to override",
            }))?;
        let adaptive = match &self.adaptation {
            None => {
                if it.kind == IntegratorKind::SemiImplicitEuler {
                    return Err(invalid(
                        "integrator.kind",
                        "semi-implicit-euler",
                        "euler or rk4 for a known-density run (semi-implicit-euler needs [adaptation])",
                    ));
                }
                None
            }
            Some(a) => Some(self.adaptation_part(a, &density)?),
        };
        Ok(Prepared {
            scenario: self.clone(),
            region,
            positions,
            density,
            law,
            rule,
            adaptive,
            integrator,
        })
    }

    fn adaptation_part(
        &self,
        a: &AdaptationSpec,
        density: &Density,
    ) -> Result<PreparedAdaptation, ScenarioError> {
        let Density::Basis(truth) = density else {
            return Err(invalid(
                "density.kind",
                "gaussian-mixture",
                "basis-network when [adaptation] is present (the matching conditions, eq. 12)",
            ));
        };
        let m = truth.network().len();
        positive("adaptation.gamma", a.gamma)?;
        positive("adaptation.a-min", a.a_min)?;
        non_negative("adaptation.consensus", a.consensus)?;
        let gain = match &a.gain {
            GainSpec::Scalar(g) => vec![positive("adaptation.gain", *g)?; m],
            GainSpec::Diagonal(v) => {
                if v.len() != m {
                    return Err(invalid(
                        "adaptation.gain",
                        format!("{} entries", v.len()),
                        "one entry per basis function (m)",
                    ));
                }
                for (i, &g) in v.iter().enumerate() {
                    positive(&format!("adaptation.gain[{i}]"), g)?;
                }
                v.clone()
            }
        };
        for (j, &p) in truth.parameters().iter().enumerate() {
            if p < a.a_min {
                return Err(invalid(
                    format!("density.parameters[{j}]"),
                    p,
                    "at least adaptation.a-min (eq. 13)",
                ));
            }
        }
        let weight = match a.data_weight {
            DataWeightSpec::SpeedSquared => DataWeight::SpeedSquared,
            DataWeightSpec::Constant(c) => {
                DataWeight::Constant(non_negative("adaptation.data-weight.constant", c)?)
            }
            DataWeightSpec::Until(t) => {
                DataWeight::Until(non_negative("adaptation.data-weight.until", t)?)
            }
        };
        let gains = AdaptationGains::new(a.gamma, gain, a.a_min, weight, a.consensus)
            .map_err(|e| invalid("adaptation", e, "valid gains"))?;
        let method = match self.integrator.kind {
            IntegratorKind::SemiImplicitEuler => AdaptiveIntegrator::SemiImplicitEuler,
            IntegratorKind::Euler => AdaptiveIntegrator::Explicit(Integrator::Euler),
            IntegratorKind::Rk4 => AdaptiveIntegrator::Explicit(Integrator::Rk4),
        };
        Ok(PreparedAdaptation {
            basis: truth.network().clone(),
            parameters: truth.parameters().to_vec(),
            gains,
            method,
        })
    }

    fn density(&self, region: &ConvexPolygon) -> Result<Density, ScenarioError> {
        self.density
            .build(region, self.adaptation.as_ref().map(|a| a.a_min))
    }

    fn initial_positions(&self, region: &ConvexPolygon) -> Result<Vec<Point>, ScenarioError> {
        let r = &self.robots;
        let positions: Vec<Point> = if let Some(ps) = &r.positions {
            ps.iter()
                .enumerate()
                .map(|(i, &p)| finite_pair(format!("robots.positions[{i}]"), p))
                .collect::<Result<_, _>>()?
        } else {
            let n = r.count.ok_or_else(|| {
                invalid(
                    "robots",
                    "neither count nor positions",
                    "count or positions",
                )
            })?;
            let (lo, hi) = match r.draw_box {
                Some([a, b]) => {
                    let lo = finite_pair("robots.box[0]".into(), a)?;
                    let hi = finite_pair("robots.box[1]".into(), b)?;
                    if !(hi.x > lo.x && hi.y > lo.y) {
                        return Err(invalid(
                            "robots.box",
                            format!("[[{}, {}], [{}, {}]]", lo.x, lo.y, hi.x, hi.y),
                            "[[x0, y0], [x1, y1]] with x1 > x0 and y1 > y0",
                        ));
                    }
                    for (k, c) in [lo, Point::new(hi.x, lo.y), hi, Point::new(lo.x, hi.y)]
                        .iter()
                        .enumerate()
                    {
                        if !region.contains(*c) {
                            return Err(invalid(
                                format!("robots.box (corner {k})"),
                                format!("[{}, {}]", c.x, c.y),
                                "inside the region",
                            ));
                        }
                    }
                    (lo, hi)
                }
                None => region.bounding_box(),
            };
            let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
            let mut out = Vec::with_capacity(n);
            let mut tries = 0usize;
            while out.len() < n {
                let p = Point::new(
                    lo.x + (hi.x - lo.x) * rng.random::<f64>(),
                    lo.y + (hi.y - lo.y) * rng.random::<f64>(),
                );
                tries += 1;
                if region.contains(p) {
                    out.push(p);
                } else if tries > 1000 * (n + 1) {
                    return Err(invalid(
                        "robots.count",
                        n,
                        "a number of robots that fits the region",
                    ));
                }
            }
            out
        };
        if positions.is_empty() {
            return Err(invalid("robots.count", 0, "at least 1 robot"));
        }
        match VoronoiPartition::new(region, &positions) {
            Ok(_) => Ok(positions),
            Err(GeometryError::GeneratorOutside { index, x, y, .. }) => Err(invalid(
                format!("robots.positions[{index}]"),
                format!("[{x}, {y}]"),
                "inside the region",
            )),
            Err(GeometryError::CoincidentGenerators {
                first,
                second,
                distance,
            }) => Err(invalid(
                format!("robots.positions[{first}] and robots.positions[{second}]"),
                format!("distance {distance:e}"),
                "distinct positions (farther apart than 1e-12 of the region's size)",
            )),
            Err(e) => Err(invalid("robots", e, "valid positions")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BUILTIN_NAMES, builtin};

    #[test]
    fn builtins_validate_and_round_trip_through_toml() {
        for name in BUILTIN_NAMES {
            let s = builtin(name).unwrap();
            let p = s.prepare().unwrap();
            assert_eq!(p.positions.len(), 10);
            assert!(p.positions.iter().all(|q| q.x <= 0.1 && q.y <= 0.1));
            assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s, "{name}");
        }
        // One shared initial configuration for all four.
        let a = builtin("nonadaptive-basic")
            .unwrap()
            .prepare()
            .unwrap()
            .positions;
        let b = builtin("adaptive-ladybug")
            .unwrap()
            .prepare()
            .unwrap()
            .positions;
        assert_eq!(a, b);
    }

    /// A batch of 16 points in the box `[lo, lo + side]²` (a fixed pattern), with that box
    /// as the batch's bounds, as the quadrature hands it to `values`.
    fn batch_in(lo: f64, side: f64) -> PointBatch {
        let mut b = PointBatch {
            len: BATCH,
            x: [0.0; BATCH],
            y: [0.0; BATCH],
            w: [0.0; BATCH],
            bounds: (Point::new(lo, lo), Point::new(lo + side, lo + side)),
        };
        for k in 0..BATCH {
            b.x[k] = lo + side * ((k % 4) as f64 + 0.5) / 4.0;
            b.y[k] = lo + side * ((k / 4) as f64 + 0.5) / 4.0;
            b.w[k] = 1.0 / BATCH as f64;
        }
        b
    }

    fn per_point(phi: &dyn SensoryFunction, b: &PointBatch) -> [f64; BATCH] {
        let mut out = [0.0; BATCH];
        ladybug_control::values_per_point(phi, b, &mut out);
        out
    }

    fn batched(phi: &dyn SensoryFunction, b: &PointBatch) -> [f64; BATCH] {
        let mut out = [0.0; BATCH];
        phi.values(b, &mut out);
        out
    }

    /// Every sensory function of the workspace, the scenario's `Density` included, gives
    /// from `values` the same bits as from `value` where no term is cut off, and the
    /// scenario's type takes its inner density's batched route (issue 11: the enum once
    /// forwarded `value` only, so every run took a per-point default).
    #[test]
    fn every_density_is_batched_and_agrees_with_value() {
        let mixture = GaussianMixture::paper();
        let basis = BasisNetwork::paper()
            .with_parameters(
                vec![0.1, 100.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 100.0],
                0.1,
            )
            .unwrap();
        let all: [&dyn SensoryFunction; 4] = [
            &mixture,
            &basis,
            &Density::Mixture(mixture.clone()),
            &Density::Basis(basis.clone()),
        ];
        // Within 8σ of every centre (σ = 0.18, the box is central): nothing is cut, and
        // the batched evaluation is documented to be the same arithmetic lane by lane.
        let near = batch_in(0.4, 0.2);
        for phi in all {
            let (a, b) = (batched(phi, &near), per_point(phi, &near));
            assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        }

        // A term just beyond the 8σ cut-off of the box [0, 0.1]² with a huge weight: the
        // batched route skips it (a visible relative change ~1e-7), the per-point one does
        // not. So equal bits to the inner type's `values` *and* a difference from
        // `values_per_point` show that the wrapper takes the batched route.
        let far = batch_in(0.0, 0.1);
        let g = |x: f64, y: f64, sigma: f64, weight: f64| Gaussian {
            mean: Point::new(x, y),
            sigma,
            weight,
        };
        // Centre (0.5, 0.5), σ = 0.065: the box is 0.4√2 ≈ 0.566 > 8σ = 0.52 away.
        let mixture =
            GaussianMixture::new(0.0, vec![g(0.05, 0.05, 0.1, 1.0), g(0.5, 0.5, 0.065, 1e12)])
                .unwrap();
        // Far in x only (0.8 > 8σ = 0.72 from the box), near in y.
        let basis = BasisNetwork::new(
            true,
            &[(Point::new(0.05, 0.05), 0.1), (Point::new(0.9, 0.05), 0.09)],
        )
        .unwrap()
        .with_parameters(vec![0.1, 1.0, 1e12], 0.1)
        .unwrap();
        let pairs: [(&dyn SensoryFunction, Density); 2] = [
            (&mixture, Density::Mixture(mixture.clone())),
            (&basis, Density::Basis(basis.clone())),
        ];
        for (inner, wrapped) in pairs {
            let (w, i, p) = (
                batched(&wrapped, &far),
                batched(inner, &far),
                per_point(&wrapped, &far),
            );
            assert!(w.iter().zip(&i).all(|(x, y)| x.to_bits() == y.to_bits()));
            for (b, p) in w.iter().zip(&p) {
                // The skipped term is 6.6e-13 .. 5.7e-6 of φ at these points (mixture;
                // 8.7e-10 .. 2.3e-6 for the basis; computed in double precision from the
                // formula): above the few ulps (1e-15) by which the two routes could
                // otherwise differ, and small against φ.
                let rel = (p - b) / p;
                assert!(rel > 1e-14 && rel < 1e-5, "cut-off not taken: {b} vs {p}");
            }
        }
    }

    #[test]
    fn unknown_keys_and_bad_values_are_named() {
        let text = builtin("nonadaptive-basic").unwrap().to_toml();
        let e = Scenario::from_toml(&text.replace("[controller]", "[controller]\nspeed = 3"))
            .unwrap_err();
        assert!(e.to_string().contains("speed"), "{e}");
        assert!(!e.to_string().contains('\n'));
        let e = Scenario::from_toml(&text.replace("dt = 0.01", "dt = 0.0"))
            .unwrap()
            .prepare()
            .unwrap_err();
        assert!(
            matches!(&e, ScenarioError::Invalid { field, .. } if field == "integrator.dt"),
            "{e}"
        );
        let e = Scenario::from_toml(
            &text.replace("kind = \"euler\"", "kind = \"semi-implicit-euler\""),
        )
        .unwrap()
        .prepare()
        .unwrap_err();
        assert!(
            matches!(&e, ScenarioError::Invalid { field, .. } if field == "integrator.kind"),
            "{e}"
        );
    }
}
