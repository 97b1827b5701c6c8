//! What the explored-area update (sec. IV-B, the 50 × 50 grid) costs per robot-step, on
//! the calling thread: `cargo run --release -p ladybug-benches --example explore_cost --
//! [N] [STEPS] [STEP]` (defaults 1000 robots, 2000 steps, a step of 0.002: about what
//! `ladybug run nonadaptive-ladybug --robots 1000 --dt 0.01` moves a robot, a tenth of a
//! grid square). Robots start seeded-uniform in the unit square and walk straight with
//! seeded headings, reflected at the walls; each step is one `Explored::add_steps`
//! (below 512 robots, or on a one-thread pool, it does not split). Prints the median of
//! five passes in ns per robot-step, with the caches hot and cold (an 8 MB buffer
//! streamed between two updates, untimed, as a step's cell work would), and the explored
//! fraction (so the work is not dead).
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_simulator::Explored;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(1000, |a| a.parse().expect("integer N"));
    let steps: usize = args
        .get(1)
        .map_or(2000, |a| a.parse().expect("integer STEPS"));
    let step: f64 = args
        .get(2)
        .map_or(0.002, |a| a.parse().expect("number STEP"));
    let q = ConvexPolygon::unit_square();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let start: Vec<Point> = (0..n)
        .map(|_| Point::new(rng.random::<f64>(), rng.random::<f64>()))
        .collect();
    let headings: Vec<(f64, f64)> = (0..n)
        .map(|_| {
            let a = rng.random::<f64>() * std::f64::consts::TAU;
            (step * a.cos(), step * a.sin())
        })
        .collect();
    // The path, precomputed, so that the timing is the update's alone.
    let mut path = vec![start.clone()];
    let mut v = headings.clone();
    for _ in 0..steps {
        let last = path.last().expect("start");
        let next = last
            .iter()
            .zip(&mut v)
            .map(|(p, d)| {
                let (mut x, mut y) = (p.x + d.0, p.y + d.1);
                if !(0.0..=1.0).contains(&x) {
                    d.0 = -d.0;
                    x = p.x + d.0;
                }
                if !(0.0..=1.0).contains(&y) {
                    d.1 = -d.1;
                    y = p.y + d.1;
                }
                Point::new(x, y)
            })
            .collect();
        path.push(next);
    }
    // Between two updates a step of `ladybug run` computes every cell, which evicts the
    // visited words from the core's caches: "cold" streams through a buffer larger than
    // the L2 cache between updates (untimed), "hot" does not.
    let mut evict = vec![0u64; 1 << 20];
    for cold in [false, true] {
        let mut times = Vec::new();
        let mut fraction = 0.0;
        for _ in 0..5 {
            let mut e = Explored::new(&q, &start);
            let mut spent = 0.0;
            for w in path.windows(2) {
                if cold {
                    for (k, x) in evict.iter_mut().enumerate() {
                        *x = x.wrapping_add(k as u64);
                    }
                }
                let t0 = Instant::now();
                e.add_steps(&w[0], &w[1]);
                spent += t0.elapsed().as_secs_f64();
            }
            times.push(spent * 1e9 / (n * steps) as f64);
            fraction = (0..n).map(|i| e.fraction(i)).sum::<f64>() / n as f64;
        }
        times.sort_by(f64::total_cmp);
        println!(
            "n = {n}, {steps} steps of {step}, {}: {:.1} ns per robot-step (median of 5: {:.1}..{:.1}); mean explored fraction {fraction:.4}",
            if cold { "cold" } else { "hot" },
            times[2],
            times[0],
            times[4]
        );
    }
    std::hint::black_box(&evict);
}
