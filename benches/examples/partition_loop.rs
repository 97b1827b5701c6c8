//! Runs the bounded partition repeatedly, for profiling:
//! `cargo run --release -p ladybug-benches --example partition_loop -- N REPS [LAYOUT]`,
//! LAYOUT one of `ladybug_testkit::strategies::Layout`'s names (default `uniform`:
//! the benches' seeded uniform sites). Prints the time per site of a recompute.
use ladybug_benches::uniform_unit_square;
use ladybug_geometry::{ConvexPolygon, VoronoiPartition};
use ladybug_testkit::strategies::Layout;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let int = |k: usize, default: usize| {
        args.get(k)
            .map_or(default, |a| a.parse().expect("an integer"))
    };
    let (n, reps) = (int(0, 10_000), int(1, 20));
    let layout = args.get(2).map_or("uniform", String::as_str);
    let q = ConvexPolygon::unit_square();
    let sites = match layout {
        "uniform" => uniform_unit_square(n, 7),
        name => Layout::from_name(name)
            .unwrap_or_else(|| panic!("unknown layout {name}"))
            .points(n, 7),
    };
    let mut v = VoronoiPartition::new(&q, &sites).expect("valid sites");
    let t = std::time::Instant::now();
    for _ in 0..reps {
        v.recompute(&q, &sites).expect("valid sites");
    }
    let per_site = t.elapsed().as_secs_f64() / (reps * sites.len()) as f64;
    println!(
        "{layout}, n = {}: {:.0} ns per site",
        sites.len(),
        per_site * 1e9
    );
}
