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

/// A tiny deterministic generator for tests outside proptest: xorshift64 (13, 7, 17)
/// from the state `seed | 1`, uniform in [0, 1) by its top 53 bits.
#[derive(Debug, Clone)]
pub struct Xorshift(u64);

impl Xorshift {
    /// The generator seeded with `seed` (state `seed | 1`: never the fixed point 0).
    pub fn new(seed: u64) -> Self {
        Self(seed | 1)
    }

    /// The next state of the generator (64 bits).
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// The next number, uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next number, uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// `n` points in `q` from a fixed seed, for tests that need a deterministic
/// configuration outside proptest: [`Xorshift`] drives [`point_in`].
pub fn seeded_points(q: &ConvexPolygon, n: usize, seed: u64) -> Vec<Point> {
    let mut r = Xorshift::new(seed);
    (0..n)
        .map(|_| {
            let (u, v, t) = (r.unit(), r.unit(), r.unit());
            point_in(q, u, v, t)
        })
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

/// 2 to `max_n` distinct points *exactly* on one line through the unit square (every
/// orientation test of three of them is exactly zero): horizontal, vertical, diagonal
/// (x = y), or the lattice line `(a, b) + k (dx, dy) / 64` with small integers dx, dy
/// (sums of dyadic numbers with few bits are exact). Sorted or shuffled.
pub fn exactly_collinear(max_n: usize) -> impl Strategy<Value = Vec<Point>> {
    (
        0usize..4,
        proptest::collection::btree_set(1u32..1023, 2..=max_n),
        0.0f64..1.0,
        (1i32..4, -3i32..4),
        any::<u64>(),
    )
        .prop_map(|(kind, ts, c, (dx, dy), shuffle)| {
            let mut pts: Vec<Point> = ts
                .iter()
                .map(|&step| {
                    let t = f64::from(step) / 1024.0;
                    match kind {
                        0 => Point::new(t, c),
                        1 => Point::new(c, t),
                        2 => Point::new(t, t),
                        _ => {
                            // From (1/2, 1/2) in steps of (dx, dy) / 2^12 (|offset| <
                            // 3/8: inside the square): dyadic numbers of a dozen bits,
                            // so the points are exactly on the line.
                            let k = (f64::from(step) - 512.0) / 4096.0;
                            Point::new(0.5 + k * f64::from(dx), 0.5 + k * f64::from(dy))
                        }
                    }
                })
                .collect();
            shuffle_with(&mut pts, shuffle);
            pts
        })
}

/// A seeded Fisher–Yates shuffle ([`Xorshift`]).
pub fn shuffle_with<T>(items: &mut [T], seed: u64) {
    let mut r = Xorshift::new(seed);
    for k in (1..items.len()).rev() {
        items.swap(k, (r.next_u64() % (k as u64 + 1)) as usize);
    }
}

/// A subset of the lattice points on a circle about (1/2, 1/2): the integer solutions of
/// `x² + y² = r²` for r = 5, 25 or 65 (12, 20 and 36 of them), scaled by a power of two
/// so that they are *exactly* cocircular in floating point, with optionally the centre.
/// Every Voronoi vertex among them is the centre, of degree up to 36.
pub fn exactly_cocircular() -> impl Strategy<Value = Vec<Point>> {
    (0usize..3, any::<u64>(), any::<bool>(), 3usize..=36).prop_map(
        |(which, mask, with_centre, keep)| {
            let (r, scale) = [(5i64, 1.0 / 16.0), (25, 1.0 / 64.0), (65, 1.0 / 256.0)][which];
            let mut pts = Vec::new();
            for x in -r..=r {
                for y in -r..=r {
                    if x * x + y * y == r * r {
                        pts.push(Point::new(0.5 + x as f64 * scale, 0.5 + y as f64 * scale));
                    }
                }
            }
            shuffle_with(&mut pts, mask);
            pts.truncate(keep.max(3));
            if with_centre {
                pts.push(Point::new(0.5, 0.5));
            }
            pts
        },
    )
}

/// A `k × k` lattice of spacing 1/(k − 1) covering the unit square *including its
/// boundary and corners* (collinear hull points, cocircular quadruples), k in 2..=max_k,
/// shuffled, with optionally one extra robot 1e-10 from a lattice point (a hundred
/// times the unit square's coincidence distance, 1e-12), inside Q.
pub fn boundary_lattice(max_k: usize) -> impl Strategy<Value = Vec<Point>> {
    (
        2..=max_k,
        any::<u64>(),
        proptest::option::of((0usize..10_000, 0.0..TAU)),
    )
        .prop_map(|(k, seed, extra)| {
            let h = 1.0 / (k - 1) as f64;
            let mut pts: Vec<Point> = (0..k * k)
                .map(|m| Point::new((m / k) as f64 * h, (m % k) as f64 * h))
                .collect();
            if let Some((at, angle)) = extra {
                let p = pts[at % pts.len()];
                let mut q = p + Vector::new(angle.cos(), angle.sin()) * 1e-10;
                if !ConvexPolygon::unit_square().contains(q) {
                    // Towards the centre instead: inside from any boundary point.
                    let inward = Point::new(0.5, 0.5) - p;
                    q = p + inward / inward.norm() * 1e-10;
                }
                pts.push(q);
            }
            shuffle_with(&mut pts, seed);
            pts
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

/// The configurations real swarms start in, and the classic degenerate inputs of a
/// Voronoi partition, in the unit square: deterministic point sets for tests and
/// benches (issue 15). [`Layout::points`] builds one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Uniform, from [`seeded_points`].
    Uniform,
    /// Evenly spaced on the horizontal line y = 1/2 (exactly collinear).
    Line,
    /// Evenly spaced on the diagonal x = y (exactly collinear).
    Diagonal,
    /// [`Layout::Line`] with every y moved by up to ±1e-12 (seeded): nearly collinear.
    JitteredLine,
    /// On the segment from (0.1, 0.2) to (0.9, 0.75): collinear up to the rounding of
    /// the coordinates (a slanted line has no exactly collinear floating-point points).
    SlantedLine,
    /// Evenly spaced on the circle of radius 0.4 about (1/2, 1/2): cocircular up to
    /// rounding, every Voronoi vertex near the centre.
    Circle,
    /// [`Layout::Circle`] and the centre itself.
    CircleAndCentre,
    /// A k × k lattice, k = ⌈√n⌉, spacing 1/(k − 1), including the boundary of Q and
    /// its corners (k² points, not n): cocircular quadruples everywhere and collinear
    /// hull points.
    BoundaryLattice,
    /// Uniform in the box of side 1e-6 about (1/2, 1/2): launched from one spot.
    Cluster,
}

impl Layout {
    /// Every layout, for sweeps.
    pub const ALL: [Layout; 9] = [
        Layout::Uniform,
        Layout::Line,
        Layout::Diagonal,
        Layout::JitteredLine,
        Layout::SlantedLine,
        Layout::Circle,
        Layout::CircleAndCentre,
        Layout::BoundaryLattice,
        Layout::Cluster,
    ];

    /// The layout's name (kebab case), as benches and examples take it.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Uniform => "uniform",
            Layout::Line => "line",
            Layout::Diagonal => "diagonal",
            Layout::JitteredLine => "jittered-line",
            Layout::SlantedLine => "slanted-line",
            Layout::Circle => "circle",
            Layout::CircleAndCentre => "circle-and-centre",
            Layout::BoundaryLattice => "boundary-lattice",
            Layout::Cluster => "cluster",
        }
    }

    /// The layout named `name` ([`Layout::name`]).
    pub fn from_name(name: &str) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.name() == name)
    }

    /// About `n` points (exactly `n`, except [`Layout::BoundaryLattice`]: k² points and
    /// [`Layout::CircleAndCentre`]: n + 1), from `seed` where the layout is random.
    pub fn points(self, n: usize, seed: u64) -> Vec<Point> {
        let even = |k: usize| (k as f64 + 0.5) / n as f64;
        let mut r = Xorshift::new(seed);
        let mut next = move || r.unit();
        let circle = |k: usize| {
            let a = TAU * k as f64 / n as f64;
            Point::new(0.5 + 0.4 * a.cos(), 0.5 + 0.4 * a.sin())
        };
        match self {
            Layout::Uniform => seeded_points(&ConvexPolygon::unit_square(), n, seed),
            Layout::Line => (0..n).map(|k| Point::new(even(k), 0.5)).collect(),
            Layout::Diagonal => (0..n).map(|k| Point::new(even(k), even(k))).collect(),
            Layout::JitteredLine => (0..n)
                .map(|k| Point::new(even(k), 0.5 + 1e-12 * (2.0 * next() - 1.0)))
                .collect(),
            Layout::SlantedLine => (0..n)
                .map(|k| Point::new(0.1 + 0.8 * even(k), 0.2 + 0.55 * even(k)))
                .collect(),
            Layout::Circle => (0..n).map(circle).collect(),
            Layout::CircleAndCentre => (0..n).map(circle).chain([Point::new(0.5, 0.5)]).collect(),
            Layout::BoundaryLattice => {
                let k = ((n as f64).sqrt().ceil() as usize).max(2);
                let h = 1.0 / (k - 1) as f64;
                (0..k * k)
                    .map(|m| Point::new((m / k) as f64 * h, (m % k) as f64 * h))
                    .collect()
            }
            Layout::Cluster => (0..n)
                .map(|_| Point::new(0.5 + 1e-6 * (next() - 0.5), 0.5 + 1e-6 * (next() - 0.5)))
                .collect(),
        }
    }
}
