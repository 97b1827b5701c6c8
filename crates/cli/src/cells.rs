//! `ladybug cells`: cells, neighbours, masses, centroids and costs of a configuration.

use crate::CliError;
use ladybug_control::SensoryFunction;
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::{Rule, coverage_moments_batched};
use ladybug_simulator::DensitySpec;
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

fn bad(msg: String) -> CliError {
    CliError::Input(msg)
}

/// Read the configuration, compute, print JSON to standard output.
pub fn cells(input: &str, tolerance: f64) -> Result<(), CliError> {
    let text = if input == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| bad(format!("stdin: {e}")))?;
        s
    } else {
        std::fs::read_to_string(input).map_err(|e| bad(format!("{input}: {e}")))?
    };
    let inp: Input = serde_json::from_str(&text).map_err(|e| bad(format!("{input}: {e}")))?;
    let pts = |field: &str, v: &[[f64; 2]]| -> Result<Vec<Point>, CliError> {
        v.iter()
            .enumerate()
            .map(|(i, p)| {
                if p[0].is_finite() && p[1].is_finite() {
                    Ok(Point::new(p[0], p[1]))
                } else {
                    Err(bad(format!(
                        "{field}[{i}] = [{}, {}]: must be finite",
                        p[0], p[1]
                    )))
                }
            })
            .collect()
    };
    let region = ConvexPolygon::new(&pts("region", &inp.region)?)
        .map_err(|e| bad(format!("region: {e}")))?;
    let positions = pts("positions", &inp.positions)?;
    let density = inp
        .density
        .build(&region, None)
        .map_err(|e| bad(e.to_string()))?;
    let rule = Rule::auto(tolerance).map_err(|e| bad(format!("--tolerance {tolerance}: {e}")))?;
    let v =
        VoronoiPartition::new(&region, &positions).map_err(|e| bad(format!("positions: {e}")))?;
    let mut cells = Vec::with_capacity(positions.len());
    let mut total = 0.0;
    for (i, &p) in positions.iter().enumerate() {
        let cell = v.cell(i);
        let rule = rule.for_cell(cell, density.length_scales().as_ref());
        let m = coverage_moments_batched(cell, p, &rule, |b, out| density.values_chunk(b, out))
            .map_err(|e| CliError::Failure(format!("cell {i}: {e}")))?;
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
    println!(
        "{}",
        serde_json::to_string_pretty(&out).map_err(|e| CliError::Failure(e.to_string()))?
    );
    Ok(())
}
