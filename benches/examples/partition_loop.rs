//! Runs the bounded partition repeatedly, for profiling (`cargo run --release -p ladybug-benches --example partition_loop -- N REPS`).
use ladybug_benches::uniform_unit_square;
use ladybug_geometry::{ConvexPolygon, VoronoiPartition};

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer"))
        .collect();
    let (n, reps) = (
        args.first().copied().unwrap_or(10_000),
        args.get(1).copied().unwrap_or(20),
    );
    let q = ConvexPolygon::unit_square();
    let sites = uniform_unit_square(n, 7);
    let mut v = VoronoiPartition::new(&q, &sites).expect("valid sites");
    let t = std::time::Instant::now();
    for _ in 0..reps {
        v.recompute(&q, &sites).expect("valid sites");
    }
    let per_site = t.elapsed().as_secs_f64() / (reps * n) as f64;
    println!("n = {n}: {:.0} ns per site", per_site * 1e9);
}
