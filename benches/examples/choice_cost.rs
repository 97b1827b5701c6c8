//! What the accuracy-driven rule's choice alone costs: `Rule::for_cell` (`Rule::Auto` at
//! `DEFAULT_TOLERANCE`) on every cell of a partition of seeded uniform robots in the unit
//! square (seed 3, as the loop examples), `REPS` times, for the paper's density (eq. 11,
//! two terms) or with `learned` its true sensory function as a basis density (eq. 35, ten
//! terms and the constant). Prints ns per cell and a hash of every choice's bits
//! (degree, levels, estimate, at the floor or not), equal across builds exactly when the
//! choices are:
//! `cargo run --release -p ladybug-benches --example choice_cost -- N REPS [learned]`.
use ladybug_benches::uniform_unit_square;
use ladybug_control::{BasisDensity, GaussianMixture, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, VoronoiPartition};
use ladybug_quadrature::{DEFAULT_TOLERANCE, Rule};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(1000, |a| a.parse().expect("integer"));
    let reps: usize = args.get(1).map_or(200, |a| a.parse().expect("integer"));
    let learned = args.get(2).is_some_and(|a| a == "learned");
    let q = ConvexPolygon::unit_square();
    let cells = VoronoiPartition::new(&q, &uniform_unit_square(n, 3)).expect("partition");
    let (mixture, basis) = (GaussianMixture::paper(), BasisDensity::paper());
    let phi: &dyn SensoryFunction = if learned { &basis } else { &mixture };
    let scale = phi.length_scales().expect("Gaussian terms");
    let auto = Rule::auto(DEFAULT_TOLERANCE).expect("valid");
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let mut mix = |v: u64| hash = (hash ^ v).wrapping_mul(0x0100_0000_01b3);
    for i in 0..n {
        match auto.for_cell(cells.cell(i), Some(&scale)) {
            Rule::Cell(r) => match r.choice() {
                Some(c) => {
                    mix(u64::from(c.degree()));
                    mix(u64::from(c.levels()));
                    mix(c.estimate().to_bits());
                    mix(u64::from(c.at_floor()));
                }
                None => mix(u64::MAX),
            },
            other => panic!("auto resolved to {other:?}"),
        }
    }
    let t = std::time::Instant::now();
    let mut kept = 0usize;
    for _ in 0..reps {
        for i in 0..n {
            let r = auto.for_cell(cells.cell(i), Some(&scale));
            kept += usize::from(matches!(r, Rule::Cell(_)));
        }
    }
    let ns = t.elapsed().as_secs_f64() / (reps * n) as f64 * 1e9;
    assert_eq!(kept, reps * n);
    println!(
        "n = {n}, {}: {ns:.1} ns per cell; choices hash {hash:016x}",
        if learned { "learned" } else { "known" }
    );
}
