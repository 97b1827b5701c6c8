//! Seeded inputs shared by the benches.

use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::simd::{self, SimdLevel};
use ladybug_quadrature::{Rule, coverage_moments};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The robot counts every scaling bench runs over.
pub const SIZES: [usize; 6] = [10, 20, 100, 1_000, 10_000, 100_000];

/// `n` points uniform in the unit square from a fixed seed.
pub fn uniform_unit_square(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Point::new(rng.random::<f64>(), rng.random::<f64>()))
        .collect()
}

/// The paper's Gaussian width (eq. 11, sec. III-B).
pub const SIGMA: f64 = 0.18;

/// The paper's Gaussian centres (sec. III-B).
pub const MEANS: [[f64; 2]; 2] = [[1.0 / 6.0, 1.0 / 6.0], [5.0 / 6.0, 5.0 / 6.0]];

/// The paper's sensory function (eq. 11), with its normalisation exactly as printed:
/// `φ(q) = Σ_j 100 / (σ √(2π)) exp(−‖q − μ_j‖² / (2σ²))`.
pub fn paper_density(q: Point) -> f64 {
    let norm = 100.0 / (SIGMA * (2.0 * std::f64::consts::PI).sqrt());
    MEANS
        .iter()
        .map(|m| {
            let (dx, dy) = (q.x - m[0], q.y - m[1]);
            norm * (-(dx * dx + dy * dy) / (2.0 * SIGMA * SIGMA)).exp()
        })
        .sum()
}

/// A "real" partition: `n` robots drawn uniformly from `seed`, then `iterations` Lloyd
/// steps (each robot moves to its cell's centroid under the paper's density, degree-20
/// rule), which is where the controllers drive the network. Returns the robots and cells.
pub fn lloyd_partition(n: usize, seed: u64, iterations: usize) -> (Vec<Point>, VoronoiPartition) {
    let q = ConvexPolygon::unit_square();
    let mut p = uniform_unit_square(n, seed);
    let rule = Rule::Triangle { degree: 20 };
    let mut v = VoronoiPartition::new(&q, &p).expect("distinct seeded points");
    for _ in 0..iterations {
        for (i, pi) in p.iter_mut().enumerate() {
            *pi = coverage_moments(v.cell(i), *pi, &rule, paper_density)
                .expect("positive density")
                .centroid;
        }
        v.recompute(&q, &p)
            .expect("centroids are distinct and inside Q");
    }
    (p, v)
}

/// The SIMD level for an example or bench run: `LADYBUG_SIMD=baseline|avx2|avx512` forces
/// it (for measuring the levels side by side), unset leaves the best available. Returns
/// the level that runs.
///
/// # Panics
/// On an unknown name or a level this CPU cannot run (a bench's input error).
pub fn simd_level_from_env() -> SimdLevel {
    if let Ok(name) = std::env::var("LADYBUG_SIMD") {
        let level: SimdLevel = name.parse().expect("LADYBUG_SIMD");
        simd::force_level(Some(level)).expect("LADYBUG_SIMD");
    }
    simd::active_level()
}

/// The built-in scenario `name` as `ladybug run NAME --robots n --dt 0.01` prepares it,
/// for `steps` steps: what the product benches run.
pub fn prepared(name: &str, n: usize, steps: usize) -> ladybug_simulator::Prepared {
    let args = ladybug_cli::run::RunArgs {
        scenario: name.into(),
        robots: Some(n),
        dt: Some(0.01),
        duration: Some(steps as f64 * 0.01),
        ..ladybug_cli::run::RunArgs::default()
    };
    ladybug_cli::run::prepare(&args)
        .expect("a valid built-in")
        .0
}

/// The library simulation of a prepared scenario (same region, start, density, law, rule,
/// integrator, dt and step bound as the program's), as one step to call: the product
/// benches' "library step" beside the whole run.
pub fn library_stepper(p: &ladybug_simulator::Prepared) -> Box<dyn FnMut()> {
    match p.simulation().expect("valid") {
        ladybug_simulator::Simulation::Known(mut sim) => {
            Box::new(move || sim.step().expect("step"))
        }
        ladybug_simulator::Simulation::Learned(mut sim) => {
            Box::new(move || sim.step().expect("step"))
        }
    }
}

/// The loop examples' two arguments, `N STEPS` (the number of robots and of steps), with
/// these defaults where absent.
///
/// # Panics
/// If an argument is not an integer (the examples are measurement tools).
pub fn robots_and_steps(default_n: usize, default_steps: usize) -> (usize, usize) {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer"))
        .collect();
    (
        args.first().copied().unwrap_or(default_n),
        args.get(1).copied().unwrap_or(default_steps),
    )
}

/// The loop examples' measurement: `steps` calls of `step` on `n` robots, timed; prints
/// `n = N: T us per robot-step (simd LEVEL)` (the level `LADYBUG_SIMD` forces, or the
/// best available).
pub fn time_steps(n: usize, steps: usize, mut step: impl FnMut()) {
    let level = simd_level_from_env();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        step();
    }
    println!(
        "n = {n}: {:.2} us per robot-step (simd {level})",
        t.elapsed().as_secs_f64() / (steps * n) as f64 * 1e6
    );
}

/// Prints `state hash H`, an FNV-1a hash of the state's bits: equal across builds (e.g.
/// with and without `-C target-cpu=native`) and thread counts exactly when the results
/// are identical.
pub fn print_state_hash(state: &[f64]) {
    let hash = state.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
    });
    println!("state hash {hash:016x}");
}

/// Robots per task of `CoverageNetwork::evaluate`'s parallel loop (`MIN_ROBOTS_PER_TASK` of
/// `crates/control/src/network.rs`, not exported), for the examples that split a loop the
/// way it does.
pub const EVALUATE_ROBOTS_PER_TASK: usize = 64;
