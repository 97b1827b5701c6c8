//! Size limits of a scenario, checked before anything is allocated or computed, so that no
//! input can make validation itself run out of memory or time.
//!
//! Each bound is well above what the program is measured at (`docs/performance.md`: up to
//! 10⁵ robots, the paper's 2 to 10 Gaussians) and below what would take validation longer
//! than a second or two: validating the start positions clips every boundary cell by Q,
//! which costs about 0.27 s with 5 robots for a 1000-vertex region and grows with the square
//! of the vertex count (4.5 s at 10⁴, more than two minutes at 10⁵).

use crate::ScenarioError;
use crate::scenario::{DensitySpec, GainSpec, Scenario};

/// At most this many robots (`robots.count`, `robots.positions`, `--robots`).
pub const MAX_ROBOTS: usize = 1_000_000;
/// At most this many vertices of the region Q.
pub const MAX_REGION_VERTICES: usize = 1000;
/// At most this many Gaussian terms (a mixture's `gaussians`, a basis network's grid or
/// centres; so also this many adaptation parameters).
pub const MAX_DENSITY_TERMS: usize = 1000;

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
            if let Some([nx, ny]) = grid {
                if nx.checked_mul(*ny).is_none_or(|m| m > MAX_DENSITY_TERMS) {
                    return Err(ScenarioError::Invalid {
                        field: "density.grid".into(),
                        value: format!("[{nx}, {ny}]"),
                        requirement: "at most 1000 Gaussians (nx ny <= 1000)",
                    });
                }
            }
            if let Some(c) = centres {
                if c.len() > MAX_DENSITY_TERMS {
                    return Err(too_many("density.centres", c.len(), TERMS));
                }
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
    if let Some(a) = &s.adaptation {
        if let GainSpec::Diagonal(g) = &a.gain {
            if g.len() > MAX_DENSITY_TERMS + 1 {
                return Err(too_many(
                    "adaptation.gain",
                    g.len(),
                    "one entry per basis function (at most 1001)",
                ));
            }
        }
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
}
