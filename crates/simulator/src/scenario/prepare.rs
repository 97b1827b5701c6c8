//! Validation of a scenario into a runnable one (`Scenario::prepare`): every field
//! checked, with an error that names it.

use super::{
    AdaptationSpec, DataWeightSpec, Density, DensitySpec, GainSpec, IntegratorKind, QuadratureSpec,
    Scenario,
};
use crate::ScenarioError;
use ladybug_adaptation::{AdaptationGains, AdaptiveIntegrator, DataWeight};
use ladybug_control::{
    BasisNetwork, ConstantTerm, Gaussian, GaussianMixture, Integrator, LadybugLaw, SensoryFunction,
};
use ladybug_geometry::{ConvexPolygon, GeometryError, Point, VoronoiPartition};
use ladybug_quadrature::{DEFAULT_TOLERANCE, Rule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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
                        BasisNetwork::grid(region, *nx, *ny, *sigma, constant_term(*constant))
                    }
                    (None, Some(c)) => {
                        let cs = c
                            .iter()
                            .enumerate()
                            .map(|(i, &p)| {
                                finite_pair(format!("density.centres[{i}]"), p).map(|p| (p, *sigma))
                            })
                            .collect::<Result<Vec<_>, _>>()?;
                        BasisNetwork::new(constant_term(*constant), &cs)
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
            QuadratureSpec::Auto { tolerance } => {
                let tolerance = tolerance.unwrap_or(DEFAULT_TOLERANCE);
                Rule::auto(tolerance).map_err(|_| {
                    invalid("quadrature.tolerance", tolerance, "positive and finite")
                })?
            }
        };
        let integrator = match it.kind {
            IntegratorKind::Euler | IntegratorKind::SemiImplicitEuler => Integrator::Euler,
            IntegratorKind::Rk4 => Integrator::Rk4,
        };
        integrator
            .check_step(it.dt, c.k, c.f, it.step_bound())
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
        crate::limits::check_magnitudes(self)?;
        crate::limits::check_density_floor(&density, &region)?;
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

/// The file's `constant = true | false` as the library's [`ConstantTerm`].
fn constant_term(constant: bool) -> ConstantTerm {
    if constant {
        ConstantTerm::Included
    } else {
        ConstantTerm::Omitted
    }
}
