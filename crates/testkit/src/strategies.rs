//! Named proptest strategies that build *valid* inputs directly (no rejection filters):
//! random convex polygons at any scale, generator sets inside them, and the classic
//! near-degenerate sets (almost collinear, almost cocircular, lattices).

use ladybug_geometry::{ConvexPolygon, Point, Vector};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
use std::f64::consts::TAU;

/// The suite's proptest configuration: a fixed seed (so a run is reproducible and CI is
/// deterministic) unless `PROPTEST_RNG_SEED` is set, and `cases` cases unless
/// `PROPTEST_CASES` is set (more cases in a soak run, never by editing code).
/// Failures are persisted to `regressions` (a path relative to the test's package
/// directory, e.g. `"proptest-regressions/geometry.txt"`); those files are committed, and
/// every case in them is replayed first on each run.
pub fn config(cases: u32, seed: u64, regressions: &'static str) -> Config {
    let mut c = Config {
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..Config::default()
    };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = RngSeed::Fixed(seed);
    }
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    c
}

/// A convex polygon with 3 to 12 vertices inscribed in a rotated ellipse of aspect
/// ratio 0.2..1, of size `scale`, centred within `scale` of `(offset, offset)`.
///
/// Angular gaps are at least a tenth of an even share, so no vertex is collinear
/// with its neighbours at the default tolerances.
pub fn convex_polygon_at(scale: f64, offset: f64) -> impl Strategy<Value = ConvexPolygon> {
    (
        3usize..=12,
        proptest::collection::vec(0.1f64..1.0, 12),
        0.0..TAU,
        0.2f64..=1.0,
        (-1.0f64..1.0, -1.0f64..1.0),
    )
        .prop_map(move |(k, gaps, rotation, aspect, (cx, cy))| {
            let total: f64 = gaps[..k].iter().sum();
            let (s, c) = rotation.sin_cos();
            let centre = Vector::new(offset + cx * scale, offset + cy * scale);
            let mut theta = 0.0_f64;
            let vertices: Vec<Point> = gaps[..k]
                .iter()
                .map(|g| {
                    let (y, x) = theta.sin_cos();
                    theta += g / total * TAU;
                    let (ex, ey) = (0.5 * scale * x, 0.5 * scale * aspect * y);
                    Point::from(centre + Vector::new(c * ex - s * ey, s * ex + c * ey))
                })
                .collect();
            ConvexPolygon::new(&vertices)
                .expect("an inscribed polygon with spread angles is convex")
        })
}

/// A convex polygon of unit size near the origin.
pub fn convex_polygon() -> impl Strategy<Value = ConvexPolygon> {
    convex_polygon_at(1.0, 0.0)
}

/// `n` points in `q` from a fixed seed, for tests that need a deterministic
/// configuration outside proptest: xorshift64 (state `seed | 1`) drives [`point_in`].
pub fn seeded_points(q: &ConvexPolygon, n: usize, seed: u64) -> Vec<Point> {
    let mut s = seed | 1;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| point_in(q, next(), next(), next()))
        .collect()
}

/// Map `(u, v, t)` in the unit cube to a point of `q`, uniformly by area: pick the fan
/// triangle by `t`, then a uniform point in it by the folded `(u, v)`.
pub fn point_in(q: &ConvexPolygon, u: f64, v: f64, t: f64) -> Point {
    let vs = q.vertices();
    let o = vs[0];
    let areas: Vec<f64> = (1..vs.len() - 1)
        .map(|k| {
            let (a, b) = (vs[k] - o, vs[k + 1] - o);
            0.5 * (a.x * b.y - a.y * b.x)
        })
        .collect();
    let total: f64 = areas.iter().sum();
    let mut acc = 0.0;
    let mut k = areas.len() - 1;
    for (i, a) in areas.iter().enumerate() {
        acc += a / total;
        if t < acc {
            k = i;
            break;
        }
    }
    let (mut u, mut v) = (u, v);
    if u + v > 1.0 {
        u = 1.0 - u;
        v = 1.0 - v;
    }
    o + (vs[k + 1] - o) * u + (vs[k + 2] - o) * v
}

/// `n` generators drawn uniformly (by area) in `q`.
pub fn generators_in(q: ConvexPolygon, n: usize) -> impl Strategy<Value = Vec<Point>> {
    proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), n)
        .prop_map(move |uvt| uvt.iter().map(|&(u, v, t)| point_in(&q, u, v, t)).collect())
}

/// A convex polygon of unit size and 1 to `max_n` generators in it.
pub fn region_and_generators(max_n: usize) -> impl Strategy<Value = (ConvexPolygon, Vec<Point>)> {
    region_and_generators_at(1.0, 0.0, max_n)
}

/// A convex polygon of size `scale` near `(offset, offset)` and 1 to `max_n` generators in it.
pub fn region_and_generators_at(
    scale: f64,
    offset: f64,
    max_n: usize,
) -> impl Strategy<Value = (ConvexPolygon, Vec<Point>)> {
    (convex_polygon_at(scale, offset), 1..=max_n).prop_flat_map(|(q, n)| {
        let q2 = q.clone();
        generators_in(q, n).prop_map(move |g| (q2.clone(), g))
    })
}

/// `n` points on a segment through the unit square, each moved off the line by at most
/// `jitter` (relative): almost collinear generators.
pub fn almost_collinear(n: usize, jitter: f64) -> impl Strategy<Value = Vec<Point>> {
    (
        0.0..std::f64::consts::PI,
        proptest::collection::vec((0.0f64..1.0, -1.0f64..1.0), n),
    )
        .prop_map(move |(angle, ts)| {
            let d = Vector::new(angle.cos(), angle.sin());
            let normal = Vector::new(-d.y, d.x);
            let c = Point::new(0.5, 0.5);
            ts.iter()
                .map(|&(t, j)| c + d * (0.45 * (2.0 * t - 1.0)) + normal * (jitter * j))
                .collect()
        })
}

/// `n` points on a circle of radius 0.4 about the centre of the unit square, radius
/// perturbed by at most `jitter` (relative), plus optionally the centre itself: almost
/// cocircular generators, whose Voronoi vertices nearly coincide.
pub fn almost_cocircular(n: usize, jitter: f64) -> impl Strategy<Value = Vec<Point>> {
    (
        proptest::collection::vec((0.0f64..TAU, -1.0f64..1.0), n),
        any::<bool>(),
    )
        .prop_map(move |(pts, with_centre)| {
            let c = Point::new(0.5, 0.5);
            let mut out: Vec<Point> = pts
                .iter()
                .map(|&(a, j)| c + Vector::new(a.cos(), a.sin()) * (0.4 * (1.0 + jitter * j)))
                .collect();
            if with_centre {
                out.push(c);
            }
            out
        })
}

/// A `k × k` regular lattice in the unit square (every interior Voronoi vertex has
/// degree four), with a random uniform offset so it is not aligned to the square's edges.
pub fn lattice(k: usize) -> impl Strategy<Value = Vec<Point>> {
    (0.05f64..0.95, 0.05f64..0.95).prop_map(move |(ox, oy)| {
        let h = 1.0 / k as f64;
        let mut out = Vec::with_capacity(k * k);
        for i in 0..k {
            for j in 0..k {
                out.push(Point::new((i as f64 + ox) * h, (j as f64 + oy) * h));
            }
        }
        out
    })
}
