//! Limits of a scenario, so that no input can make validation run out of memory or time,
//! and no validated input can overflow or underflow in a run.
//!
//! Sizes are checked before anything is allocated or computed.
//! Each bound is well above what the program is measured at (`docs/performance.md`: up to
//! 10⁵ robots, the paper's 2 to 10 Gaussians) and below what would take validation longer
//! than a second or two: validating the start positions clips every boundary cell by Q,
//! which costs about 0.27 s with 5 robots for a 1000-vertex region and grows with the square
//! of the vertex count (4.5 s at 10⁴, more than two minutes at 10⁵).
//!
//! Magnitudes: every real number of a scenario is zero (where zero is allowed) or between
//! [`MIN_MAGNITUDE`] and [`MAX_MAGNITUDE`] in absolute value (coordinates may be smaller,
//! not larger), and φ is at least [`DENSITY_FLOOR`] on Q. Within them the quantities of a
//! run stay normal numbers: φ ≤ 1000 · 10³⁰ / 10⁻³⁰ ≈ 10⁶³, H ≤ φ · diam(Q)² · |Q| ≈ 10¹⁸⁴,
//! V's parameter term ≤ n m ã² / Γ ≈ 10⁹⁹, Λ ≤ w K² t ≲ 10¹³⁰ (w = ‖ṗ‖² ≤ (k diam Q)²,
//! t ≤ 10⁸ stable steps), and a cell mass is at least 10⁻¹⁵⁰ times its area (10⁻⁸⁴ for robots
//! 10⁻¹² of Q's size apart in a 10⁻³⁰ region). Outside them (found by the front-door fuzz
//! suite: σ = 5e-324 made φ's normalisation infinite, a = a_min = 5e-324 made a cell mass
//! underflow to 0) a valid-looking scenario failed inside the run. Units can always be
//! rescaled into this range.

use crate::ScenarioError;
use crate::scenario::{DataWeightSpec, Density, DensitySpec, GainSpec, Scenario};
use ladybug_control::SensoryFunction;
use ladybug_geometry::ConvexPolygon;

/// At most this many robots (`robots.count`, `robots.positions`, `--robots`).
pub const MAX_ROBOTS: usize = 1_000_000;
/// At most this many vertices of the region Q.
pub const MAX_REGION_VERTICES: usize = 1000;
/// At most this many Gaussian terms (a mixture's `gaussians`, a basis network's grid or
/// centres; so also this many adaptation parameters).
pub const MAX_DENSITY_TERMS: usize = 1000;
/// The smallest magnitude of a non-zero real parameter (σ, weights, gains, dt, …).
pub const MIN_MAGNITUDE: f64 = 1e-30;
/// The largest magnitude of any real number (parameters and coordinates).
pub const MAX_MAGNITUDE: f64 = 1e30;
/// The least φ may be anywhere on Q (its lower bound there).
pub const DENSITY_FLOOR: f64 = 1e-150;

const RANGE: &str = "between 1e-30 and 1e30 (or 0 where 0 is allowed): rescale the units";

/// A parameter: 0 (when `zero` allows it) or of magnitude within the range. Non-finite or
/// negative values are the other checks' to report.
fn magnitude(field: &str, v: f64, zero: bool) -> Result<(), ScenarioError> {
    let a = v.abs();
    if !a.is_finite() || (zero && a == 0.0) || (MIN_MAGNITUDE..=MAX_MAGNITUDE).contains(&a) {
        return Ok(());
    }
    Err(ScenarioError::Invalid {
        field: field.to_string(),
        value: v.to_string(),
        requirement: RANGE,
    })
}

/// Points whose coordinates are at most [`MAX_MAGNITUDE`] in magnitude.
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `field[i]`.
pub fn check_points(field: &str, points: &[[f64; 2]]) -> Result<(), ScenarioError> {
    for (i, p) in points.iter().enumerate() {
        if p.iter().any(|c| c.is_finite() && c.abs() > MAX_MAGNITUDE) {
            return Err(ScenarioError::Invalid {
                field: format!("{field}[{i}]"),
                value: format!("[{}, {}]", p[0], p[1]),
                requirement: "coordinates at most 1e30 in magnitude: rescale the units",
            });
        }
    }
    Ok(())
}

/// The density's numbers within the magnitudes.
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the field.
pub fn check_density_magnitudes(d: &DensitySpec) -> Result<(), ScenarioError> {
    match d {
        DensitySpec::GaussianMixture { offset, gaussians } => {
            magnitude("density.offset", *offset, true)?;
            for (i, g) in gaussians.iter().enumerate() {
                check_points(&format!("density.gaussians[{i}].mean"), &[g.mean])?;
                magnitude(&format!("density.gaussians[{i}].sigma"), g.sigma, false)?;
                magnitude(&format!("density.gaussians[{i}].weight"), g.weight, true)?;
            }
        }
        DensitySpec::BasisNetwork {
            centres,
            sigma,
            parameters,
            a_min,
            ..
        } => {
            magnitude("density.sigma", *sigma, false)?;
            if let Some(c) = centres {
                check_points("density.centres", c)?;
            }
            for (j, &p) in parameters.iter().enumerate() {
                magnitude(&format!("density.parameters[{j}]"), p, false)?;
            }
            if let Some(a) = a_min {
                magnitude("density.a-min", *a, false)?;
            }
        }
    }
    Ok(())
}

/// Every real number of `s` within the magnitudes (the other checks have passed: the
/// numbers are finite and of the right sign).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the first field out of range.
pub fn check_magnitudes(s: &Scenario) -> Result<(), ScenarioError> {
    check_points("region", &s.region)?;
    if let Some(p) = &s.robots.positions {
        check_points("robots.positions", p)?;
    }
    if let Some(b) = &s.robots.draw_box {
        check_points("robots.box", b)?;
    }
    check_density_magnitudes(&s.density)?;
    magnitude("controller.k", s.controller.k, false)?;
    magnitude("controller.f", s.controller.f, true)?;
    if let Some(a) = &s.adaptation {
        magnitude("adaptation.gamma", a.gamma, false)?;
        magnitude("adaptation.a-min", a.a_min, false)?;
        magnitude("adaptation.consensus", a.consensus, true)?;
        match &a.gain {
            GainSpec::Scalar(g) => magnitude("adaptation.gain", *g, false)?,
            GainSpec::Diagonal(v) => {
                for (i, &g) in v.iter().enumerate() {
                    magnitude(&format!("adaptation.gain[{i}]"), g, false)?;
                }
            }
        }
        match a.data_weight {
            DataWeightSpec::SpeedSquared => {}
            DataWeightSpec::Constant(c) => {
                magnitude("adaptation.data-weight.constant", c, true)?;
            }
            DataWeightSpec::Until(t) => magnitude("adaptation.data-weight.until", t, true)?,
        }
    }
    magnitude("integrator.dt", s.integrator.dt, false)?;
    magnitude("integrator.duration", s.integrator.duration, false)
}

/// φ at least [`DENSITY_FLOOR`] on Q (by its lower bound there).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `density`, with the bound and where it is reached.
pub fn check_density_floor(d: &Density, region: &ConvexPolygon) -> Result<(), ScenarioError> {
    let (bound, at) = d.lower_bound_on(region);
    if bound >= DENSITY_FLOOR {
        return Ok(());
    }
    Err(ScenarioError::Invalid {
        field: "density".into(),
        value: format!("{bound:e} at ({}, {})", at.x, at.y),
        requirement: "at least 1e-150 everywhere on the region (add an offset or widen the Gaussians)",
    })
}

fn too_many(field: &str, count: usize, requirement: &'static str) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.to_string(),
        value: format!("{count} entries"),
        requirement,
    }
}

/// The region's vertex count is within [`MAX_REGION_VERTICES`].
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `field`.
pub fn check_region(field: &str, vertices: usize) -> Result<(), ScenarioError> {
    if vertices > MAX_REGION_VERTICES {
        return Err(too_many(field, vertices, "at most 1000 vertices"));
    }
    Ok(())
}

/// The robot count is within [`MAX_ROBOTS`].
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `field`.
pub fn check_robots(field: &str, robots: usize) -> Result<(), ScenarioError> {
    if robots > MAX_ROBOTS {
        return Err(ScenarioError::Invalid {
            field: field.to_string(),
            value: robots.to_string(),
            requirement: "at most 1000000 robots",
        });
    }
    Ok(())
}

/// The density's term counts are within [`MAX_DENSITY_TERMS`] (the grid's product without
/// overflow).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the field (`density.gaussians`, `density.grid`, …).
pub fn check_density(d: &DensitySpec) -> Result<(), ScenarioError> {
    const TERMS: &str = "at most 1000 Gaussian terms";
    match d {
        DensitySpec::GaussianMixture { gaussians, .. } => {
            if gaussians.len() > MAX_DENSITY_TERMS {
                return Err(too_many("density.gaussians", gaussians.len(), TERMS));
            }
        }
        DensitySpec::BasisNetwork {
            grid,
            centres,
            parameters,
            ..
        } => {
            if let Some([nx, ny]) = grid
                && nx.checked_mul(*ny).is_none_or(|m| m > MAX_DENSITY_TERMS)
            {
                return Err(ScenarioError::Invalid {
                    field: "density.grid".into(),
                    value: format!("[{nx}, {ny}]"),
                    requirement: "at most 1000 Gaussians (nx ny <= 1000)",
                });
            }
            if let Some(c) = centres
                && c.len() > MAX_DENSITY_TERMS
            {
                return Err(too_many("density.centres", c.len(), TERMS));
            }
            if parameters.len() > MAX_DENSITY_TERMS + 1 {
                return Err(too_many(
                    "density.parameters",
                    parameters.len(),
                    "one value per basis function (at most 1001)",
                ));
            }
        }
    }
    Ok(())
}

/// Every size of `s` within the limits above.
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the first field over its limit.
pub fn check_scenario(s: &Scenario) -> Result<(), ScenarioError> {
    check_region("region", s.region.len())?;
    if let Some(p) = &s.robots.positions {
        check_robots("robots.positions", p.len())?;
    } else if let Some(n) = s.robots.count {
        check_robots("robots.count", n)?;
    }
    check_density(&s.density)?;
    if let Some(a) = &s.adaptation
        && let GainSpec::Diagonal(g) = &a.gain
        && g.len() > MAX_DENSITY_TERMS + 1
    {
        return Err(too_many(
            "adaptation.gain",
            g.len(),
            "one entry per basis function (at most 1001)",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin;

    #[test]
    fn limits_name_the_field() {
        let mut s = builtin("adaptive-basic").unwrap();
        assert!(check_scenario(&s).is_ok());
        s.robots.count = Some(MAX_ROBOTS + 1);
        let e = check_scenario(&s).unwrap_err();
        assert!(e.to_string().contains("robots.count"), "{e}");
        s.robots.count = Some(10);
        s.region = vec![[0.0, 0.0]; MAX_REGION_VERTICES + 1];
        assert!(
            check_scenario(&s)
                .unwrap_err()
                .to_string()
                .contains("region")
        );
        let mut s = builtin("adaptive-basic").unwrap();
        if let DensitySpec::BasisNetwork { grid, .. } = &mut s.density {
            *grid = Some([usize::MAX, 2]);
        }
        let e = check_scenario(&s).unwrap_err();
        assert!(e.to_string().contains("density.grid"), "{e}");
        // The limits are validation's first step: prepare() reports them too.
        assert!(
            s.prepare()
                .unwrap_err()
                .to_string()
                .contains("density.grid")
        );
    }

    /// Magnitudes outside 1e-30..1e30 and a φ below 1e-150 on Q are refused by prepare(),
    /// naming the field; the values found by the front-door suite among them.
    #[test]
    fn magnitudes_name_the_field() {
        let mut s = builtin("nonadaptive-basic").unwrap();
        assert!(s.prepare().is_ok());
        if let DensitySpec::GaussianMixture { gaussians, .. } = &mut s.density {
            gaussians[0].sigma = 5e-324;
        }
        let e = check_magnitudes(&s).unwrap_err().to_string();
        assert!(e.contains("density.gaussians[0].sigma"), "{e}");
        let mut s = builtin("nonadaptive-basic").unwrap();
        s.region[2] = [1e31, 1.0];
        let e = check_magnitudes(&s).unwrap_err().to_string();
        assert!(e.contains("region[2]"), "{e}");
        let mut s = builtin("adaptive-basic").unwrap();
        s.adaptation.as_mut().unwrap().gamma = 1e-31;
        let e = s.prepare().unwrap_err().to_string();
        assert!(e.contains("adaptation.gamma"), "{e}");
        // A far Gaussian and no offset: φ's lower bound on Q underflows past 1e-150.
        let mut s = builtin("nonadaptive-basic").unwrap();
        if let DensitySpec::GaussianMixture { gaussians, .. } = &mut s.density {
            gaussians.truncate(1);
            gaussians[0].mean = [0.0, 0.0];
            // φ(1, 1) = 100 / (0.05 √(2π)) e^{-400} ≈ 1.5e-171: positive, below the floor.
            gaussians[0].sigma = 0.05;
        }
        let e = s.prepare().unwrap_err().to_string();
        assert!(e.contains("density") && e.contains("1e-150"), "{e}");
    }
}
