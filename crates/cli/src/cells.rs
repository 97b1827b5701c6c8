//! `ladybug cells`: cells, neighbours, masses, centroids and costs of a configuration.

use crate::error::{CliError, InternalError};
use ladybug_control::SensoryFunction;
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::{Rule, coverage_moments_batched};
use ladybug_simulator::{DensitySpec, limits};
use serde::{Deserialize, Serialize};
use std::io::Read;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    region: Vec<[f64; 2]>,
    positions: Vec<[f64; 2]>,
    density: DensitySpec,
}

#[derive(Serialize)]
struct CellOut {
    vertices: Vec<[f64; 2]>,
    neighbors: Vec<usize>,
    area: f64,
    mass: f64,
    centroid: [f64; 2],
    cost: f64,
    /// The rule's error estimate (centroid error relative to the cell's size, and mass
    /// relative; the adaptive fallback's per-component relative estimate).
    error_estimate: Option<f64>,
    /// The tolerance was below what floating point can deliver on this cell: the rule
    /// stopped at the attainable accuracy, `error_estimate` (see `spec/quadrature.md`).
    at_floor: bool,
}

#[derive(Serialize)]
struct Output {
    cells: Vec<CellOut>,
    cost: f64,
}

/// The text of `input`: a file, or standard input for `-`.
///
/// # Errors
/// [`CliError::ReadInput`] (exit status 2: the input named cannot be read, or is not UTF-8).
pub fn read_input(input: &str) -> Result<String, CliError> {
    let read = |source| CliError::ReadInput {
        path: input.to_string(),
        source,
    };
    if input == "-" {
        let mut s = String::new();
        std::io::stdin().read_to_string(&mut s).map_err(read)?;
        Ok(s)
    } else {
        std::fs::read_to_string(input).map_err(read)
    }
}

/// The `cells` JSON of the configuration in `text` (`input` names it in messages).
///
/// # Errors
/// Bad input (exit status 2): [`CliError::CellsJson`], [`CliError::Invalid`] (a
/// non-finite point, a non-positive density, a size over the limits, `--tolerance`),
/// [`CliError::CellsGeometry`], [`CliError::Scenario`] (the density); a failed integral is
/// [`InternalError::Cells`].
pub fn cells_json(input: &str, text: &str, tolerance: f64) -> Result<String, CliError> {
    let bad_density = |source| CliError::Scenario {
        origin: input.to_string(),
        source,
    };
    let inp: Input = serde_json::from_str(text).map_err(|source| CliError::CellsJson {
        input: input.to_string(),
        source,
    })?;
    limits::check_region("region", inp.region.len()).map_err(bad_density)?;
    limits::check_robots("positions", inp.positions.len()).map_err(bad_density)?;
    limits::check_density(&inp.density).map_err(bad_density)?;
    let pts = |field: &str, v: &[[f64; 2]]| -> Result<Vec<Point>, CliError> {
        v.iter()
            .enumerate()
            .map(|(i, p)| {
                if p[0].is_finite() && p[1].is_finite() {
                    Ok(Point::new(p[0], p[1]))
                } else {
                    Err(CliError::Invalid {
                        name: format!("{field}[{i}] ="),
                        value: format!("[{}, {}]", p[0], p[1]),
                        requirement: "finite",
                    })
                }
            })
            .collect()
    };
    let region = ConvexPolygon::new(&pts("region", &inp.region)?).map_err(|source| {
        CliError::CellsGeometry {
            field: "region",
            source,
        }
    })?;
    let positions = pts("positions", &inp.positions)?;
    let density = inp.density.build(&region, None).map_err(bad_density)?;
    density
        .check_positive_on(&region)
        .map_err(|e| CliError::Invalid {
            name: "density".into(),
            value: e.to_string(),
            requirement: "strictly positive on the region",
        })?;
    limits::check_points("region", &inp.region).map_err(bad_density)?;
    limits::check_points("positions", &inp.positions).map_err(bad_density)?;
    limits::check_density_magnitudes(&inp.density).map_err(bad_density)?;
    limits::check_density_floor(&density, &region).map_err(bad_density)?;
    let rule = Rule::auto(tolerance).map_err(|_| CliError::Invalid {
        name: "--tolerance".into(),
        value: tolerance.to_string(),
        requirement: "positive and finite",
    })?;
    let v =
        VoronoiPartition::new(&region, &positions).map_err(|source| CliError::CellsGeometry {
            field: "positions",
            source,
        })?;
    let mut cells = Vec::with_capacity(positions.len());
    let mut total = 0.0;
    for (i, &p) in positions.iter().enumerate() {
        let cell = v.cell(i);
        let rule = rule.for_cell(cell, density.length_scales().as_ref());
        let m = coverage_moments_batched(cell, p, &rule, |b, out| density.values_chunk(b, out))
            .map_err(|source| InternalError::Cells { robot: i, source })?;
        total += m.cost;
        cells.push(CellOut {
            vertices: cell.vertices().iter().map(|q| [q.x, q.y]).collect(),
            neighbors: v.neighbors(i).to_vec(),
            area: cell.area(),
            mass: m.mass,
            centroid: [m.centroid.x, m.centroid.y],
            cost: m.cost,
            error_estimate: m.report.error_estimate,
            at_floor: m.report.at_floor,
        });
    }
    let out = Output { cells, cost: total };
    crate::outputs::to_json(&out)
}
