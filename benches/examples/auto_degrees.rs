//! What the accuracy-driven rule (`Rule::Auto` at `DEFAULT_TOLERANCE`) picks on a
//! partition of seeded uniform robots in the unit square (seed 3, as the loop examples)
//! for the paper's density (eq. 11): how many cells get each (degree, subdivision levels),
//! and how many fall back to the adaptive rule, with the mean number of evaluations per
//! cell against degree 8's:
//! `cargo run --release -p ladybug-benches --example auto_degrees -- N`.
use ladybug_benches::uniform_unit_square;
use ladybug_control::{GaussianMixture, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, VoronoiPartition};
use ladybug_quadrature::triangle_tables::xiao_gimbutas;
use ladybug_quadrature::{DEFAULT_TOLERANCE, Rule};
use std::collections::BTreeMap;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(1000, |a| a.parse().expect("integer"));
    let q = ConvexPolygon::unit_square();
    let cells = VoronoiPartition::new(&q, &uniform_unit_square(n, 3)).expect("partition");
    let phi = GaussianMixture::paper();
    let scale = phi.length_scales().expect("Gaussian terms");
    let auto = Rule::auto(DEFAULT_TOLERANCE).expect("valid");
    let points = |degree: u32| xiao_gimbutas(degree).expect("degree").points.len();
    let mut chosen: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    let (mut adaptive, mut auto_points, mut d8_points) = (0usize, 0usize, 0usize);
    for i in 0..n {
        let cell = cells.cell(i);
        let triangles = cell.vertices().len() - 2;
        d8_points += triangles * points(8);
        match auto.for_cell(cell, Some(&scale)) {
            Rule::Cell(r) if r.choice().is_some() => {
                let c = r.choice().expect("a fixed rule");
                *chosen.entry((c.degree(), c.levels())).or_default() += 1;
                auto_points += (triangles << (2 * c.levels())) * points(c.degree());
            }
            _ => adaptive += 1,
        }
    }
    println!("n = {n}: (degree, levels) -> cells: {chosen:?}; adaptive rule: {adaptive}");
    println!(
        "  points per cell: auto {:.1} (fixed-rule cells), degree 8 {:.1}",
        auto_points as f64 / (n - adaptive).max(1) as f64,
        d8_points as f64 / n as f64
    );
}
