//! Seeded inputs shared by the benches.

use ladybug_geometry::Point;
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
