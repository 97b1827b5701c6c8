//! Runs the bounded partition repeatedly, for profiling:
//! `cargo run --release -p ladybug-benches --example partition_loop -- N REPS [LAYOUT] [STEP] [fresh|carried]`.
//!
//! LAYOUT is one of `ladybug_testkit::strategies::Layout`'s names (default `uniform`: the
//! benches' seeded uniform sites). STEP (default 0) moves every site before each
//! recompute by a seeded random displacement of up to STEP times the mean spacing
//! `1/√N` (reflected at the square's edges), as a control step moves the robots; the
//! last argument says how the triangulation is got (default `fresh`: triangulated
//! afresh, what a first step or `ladybug cells` costs; `carried`: the last one carried
//! to the new positions, what a control loop costs). Prints the time per site of one
//! recompute (the moves excluded).
use ladybug_benches::uniform_unit_square;
use ladybug_geometry::{ConvexPolygon, Point, Triangulation, VoronoiPartition};
use ladybug_testkit::strategies::Layout;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let int = |k: usize, default: usize| {
        args.get(k)
            .map_or(default, |a| a.parse().expect("an integer"))
    };
    let (n, reps) = (int(0, 10_000), int(1, 20));
    let layout = args.get(2).map_or("uniform", String::as_str);
    let step: f64 = args.get(3).map_or(0.0, |a| a.parse().expect("a number"));
    let triangulation = match args.get(4).map_or("fresh", String::as_str) {
        "fresh" => Triangulation::Fresh,
        "carried" => Triangulation::Carried,
        other => panic!("unknown triangulation {other}: fresh or carried"),
    };
    let q = ConvexPolygon::unit_square();
    let mut sites = match layout {
        "uniform" => uniform_unit_square(n, 7),
        name => Layout::from_name(name)
            .unwrap_or_else(|| panic!("unknown layout {name}"))
            .points(n, 7),
    };
    let mut v = VoronoiPartition::new(&q, &sites).expect("valid sites");
    v.set_triangulation(triangulation);
    let moves = uniform_unit_square(2 * sites.len() * reps.max(1), 11);
    let size = step / (sites.len() as f64).sqrt();
    let reflect = |x: f64| {
        if x < 0.0 {
            -x
        } else if x > 1.0 {
            2.0 - x
        } else {
            x
        }
    };
    let mut elapsed = std::time::Duration::ZERO;
    for rep in 0..reps {
        if step > 0.0 {
            let m = &moves[2 * sites.len() * rep..];
            for (k, p) in sites.iter_mut().enumerate() {
                let (dx, dy) = (m[k].x - 0.5, m[k].y - 0.5);
                *p = Point::new(reflect(p.x + size * dx), reflect(p.y + size * dy));
            }
        }
        let t = std::time::Instant::now();
        v.recompute(&q, &sites).expect("valid sites");
        elapsed += t.elapsed();
    }
    let per_site = elapsed.as_secs_f64() / (reps * sites.len()) as f64;
    println!(
        "{layout}, n = {}, step {step}, {triangulation:?}: {:.0} ns per site",
        sites.len(),
        per_site * 1e9
    );
}
