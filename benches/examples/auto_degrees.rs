//! What the accuracy-driven rule (`Rule::Auto` at `DEFAULT_TOLERANCE`) picks on a
//! partition of seeded uniform robots in the unit square (seed 3, as the loop examples)
//! for the paper's density (eq. 11): how many cells get each (degree, subdivision levels),
//! and how many fall back to the adaptive rule, with the mean number of evaluations per
//! cell against degree 8's:
//! `cargo run --release -p ladybug-benches --example auto_degrees -- N [oracle] [learned]`
//! (`learned`: the learned-density scenarios' true density instead, eq. 35 with the
//! paper's parameters, `BasisDensity::paper()`: ten basis functions).
//! With `oracle`, also the smallest plain-fan degree that actually meets the tolerance on
//! each cell (centroid error over the cell's size, twice its largest distance from the
//! robot, and the mass error relative, against the exact Gaussian integrals of
//! `ladybug_testkit::gaussian_exact`): what a perfect a-priori rule would evaluate, the
//! most a sharper bound could save.
use ladybug_benches::uniform_unit_square;
use ladybug_control::{BasisDensity, GaussianMixture, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point, PolygonView, VoronoiPartition};
use ladybug_quadrature::triangle_tables::xiao_gimbutas;
use ladybug_quadrature::{DEFAULT_TOLERANCE, DensityScale, Rule, coverage_moments};
use ladybug_testkit::gaussian_exact;
use std::collections::BTreeMap;

/// The exact mass and centroid on a cell of the density `scale` describes,
/// `c + Σ_j P_j exp(−‖q − μ_j‖²/(2σ_j²))` (eq. 11 for the paper's mixture).
fn exact(cell: PolygonView<'_>, scale: &DensityScale<'_>) -> (f64, Point) {
    let terms = scale.terms.iter().map(|t| (t.mean, t.sigma, t.peak));
    gaussian_exact::mixture_mass_centroid(cell.vertices(), scale.offset, terms)
}

/// The smallest degree (2..=30, plain fan) whose centroid and mass errors on `cell` are
/// within `tolerance` (as `docs/quadrature.md` measures them), if any.
fn smallest_sufficient_degree(
    cell: PolygonView<'_>,
    robot: Point,
    phi: &impl SensoryFunction,
    scale: &DensityScale<'_>,
    tolerance: f64,
) -> Option<u32> {
    let (mass, centroid) = exact(cell, scale);
    let size = 2.0 * cell.max_distance_from(robot);
    (2..=30).find(|&d| {
        let rule = Rule::triangle(d).expect("a tabulated degree");
        let got = coverage_moments(cell, robot, &rule, |q| phi.value(q)).expect("a valid cell");
        (got.centroid - centroid).norm() / size <= tolerance
            && ((got.mass - mass) / mass).abs() <= tolerance
    })
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(1000, |a| a.parse().expect("integer"));
    let args: Vec<String> = std::env::args().skip(2).collect();
    let oracle = args.iter().any(|a| a == "oracle");
    if args.iter().any(|a| a == "learned") {
        run(n, oracle, &BasisDensity::paper());
    } else {
        run(n, oracle, &GaussianMixture::paper());
    }
}

/// The table (and with `oracle` the smallest sufficient degrees) for density `phi`.
fn run(n: usize, oracle: bool, phi: &impl SensoryFunction) {
    let q = ConvexPolygon::unit_square();
    let robots = uniform_unit_square(n, 3);
    let cells = VoronoiPartition::new(&q, &robots).expect("partition");
    let scale = phi.length_scales().expect("Gaussian terms");
    let auto = Rule::auto(DEFAULT_TOLERANCE).expect("valid");
    let points = |degree: u32| xiao_gimbutas(degree).expect("degree").points.len();
    let mut chosen: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    let mut sufficient: BTreeMap<u32, usize> = BTreeMap::new();
    let (mut adaptive, mut auto_points, mut d8_points) = (0usize, 0usize, 0usize);
    let mut oracle_points = 0usize;
    for (i, &robot) in robots.iter().enumerate() {
        let cell = cells.cell(i);
        let triangles = cell.vertices().len() - 2;
        d8_points += triangles * points(8);
        if oracle {
            let d = smallest_sufficient_degree(cell, robot, phi, &scale, DEFAULT_TOLERANCE)
                .expect("degree 30 suffices on these cells");
            *sufficient.entry(d).or_default() += 1;
            oracle_points += triangles * points(d);
        }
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
    if oracle {
        println!(
            "  smallest sufficient degree -> cells: {sufficient:?}; points per cell {:.1}",
            oracle_points as f64 / n as f64
        );
    }
}
