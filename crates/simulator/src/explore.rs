//! The explored-area metric (sec. IV-B, Fig. 9(b)): Q's bounding box divided into a 50 × 50
//! grid; a square counts as visited by robot i when i's path passes through it.

use ladybug_geometry::{ConvexPolygon, Point, TasksOf};
use rayon::prelude::*;

/// Grid resolution per side.
pub const EXPLORE_GRID: usize = 50;

/// From this many robots [`Explored::add_steps`] splits them among the pool's threads
/// (a robot's step marks a few squares, tens of nanoseconds; 256 robots a task at least).
const PARALLEL_MIN_ROBOTS: usize = 512;

/// Squares of the grid, one bit each.
const SQUARES: usize = EXPLORE_GRID * EXPLORE_GRID;
/// 64-bit words per robot's visited set.
const WORDS: usize = SQUARES.div_ceil(64);

/// Per-robot visited squares of the 50 × 50 grid: one bit per square, one flat array for
/// all robots (40 words, 320 bytes, per robot: 32 MB for 10⁵ robots, where a `bool` per
/// square took 250 MB).
#[derive(Debug, Clone)]
pub struct Explored {
    grid: Grid,
    region_cells: usize,
    visited: Vec<u64>,
    counts: Vec<usize>,
}

impl Explored {
    /// The grid over `region`'s bounding box, with each robot's starting square visited.
    /// Only squares whose centre lies in Q count (for the unit square: all 2500).
    pub fn new(region: &ConvexPolygon, start: &[Point]) -> Self {
        let (lo, hi) = region.bounding_box();
        let cell = (
            (hi.x - lo.x) / EXPLORE_GRID as f64,
            (hi.y - lo.y) / EXPLORE_GRID as f64,
        );
        let mut in_region = vec![false; SQUARES];
        for j in 0..EXPLORE_GRID {
            for i in 0..EXPLORE_GRID {
                let c = Point::new(
                    lo.x + (i as f64 + 0.5) * cell.0,
                    lo.y + (j as f64 + 0.5) * cell.1,
                );
                in_region[j * EXPLORE_GRID + i] = region.contains(c);
            }
        }
        let region_cells = in_region.iter().filter(|&&b| b).count().max(1);
        let mut e = Self {
            grid: Grid {
                origin: lo,
                cell,
                in_region,
            },
            region_cells,
            visited: vec![0; WORDS * start.len()],
            counts: vec![0; start.len()],
        };
        for (i, &p) in start.iter().enumerate() {
            e.add_segment(i, p, p);
        }
        e
    }

    /// Mark every square the segment `a → b` of robot `robot`'s path passes through
    /// (grid traversal of Amanatides and Woo: exact for a straight segment).
    pub fn add_segment(&mut self, robot: usize, a: Point, b: Point) {
        let visited = &mut self.visited[robot * WORDS..(robot + 1) * WORDS];
        self.grid.walk(visited, &mut self.counts[robot], a, b);
    }

    /// [`Explored::add_segment`] for every robot, `from[i] → to[i]` for robot `i`. Each
    /// robot's squares and count are its own, so the robots go in parallel (from
    /// [`PARALLEL_MIN_ROBOTS`], on the calling thread's pool) with the same result as one
    /// by one: one by one, this pass ran on one thread while the other idled (1.9% of the
    /// samples of a 2-thread `ladybug run nonadaptive-ladybug --robots 1000`).
    ///
    /// # Panics
    /// If `from` and `to` do not both have one point per robot.
    pub fn add_steps(&mut self, from: &[Point], to: &[Point]) {
        let n = self.counts.len();
        assert!(from.len() == n && to.len() == n, "one point per robot");
        let grid = &self.grid;
        let walk = |((visited, count), (a, b)): ((&mut [u64], &mut usize), (&Point, &Point))| {
            grid.walk(visited, count, *a, *b);
        };
        if n < PARALLEL_MIN_ROBOTS {
            self.visited
                .chunks_exact_mut(WORDS)
                .zip(&mut self.counts)
                .zip(from.iter().zip(to))
                .for_each(walk);
        } else {
            self.visited
                .par_chunks_exact_mut(WORDS)
                .zip(self.counts.par_iter_mut())
                .zip(from.par_iter().zip(to))
                .tasks_of(PARALLEL_MIN_ROBOTS / 2)
                .for_each(walk);
        }
    }

    /// Fraction of Q's squares robot i has visited.
    pub fn fraction(&self, robot: usize) -> f64 {
        self.counts[robot] as f64 / self.region_cells as f64
    }

    /// `min_i` of [`Explored::fraction`].
    pub fn min_fraction(&self) -> f64 {
        (0..self.counts.len())
            .map(|i| self.fraction(i))
            .fold(f64::INFINITY, f64::min)
    }
}

/// The grid's geometry, shared by every robot's walk: its lower-left corner, a square's
/// size, and which squares count (centre in Q).
#[derive(Debug, Clone)]
struct Grid {
    origin: Point,
    cell: (f64, f64),
    in_region: Vec<bool>,
}

impl Grid {
    fn index(&self, p: Point) -> (usize, usize) {
        // `as usize` truncates toward zero and saturates (NaN and below 0 to 0): for
        // x ≥ 0 that is `floor`, and for x < 0 both give 0, the same index as
        // `floor().max(0.0)` without a call (the default target has no rounding
        // instruction, so `floor` is a library function).
        let fx = ((p.x - self.origin.x) / self.cell.0) as usize;
        let fy = ((p.y - self.origin.y) / self.cell.1) as usize;
        (fx.min(EXPLORE_GRID - 1), fy.min(EXPLORE_GRID - 1))
    }

    /// Mark square `(i, j)` in one robot's `visited` words, counting it if it is new and
    /// in Q.
    fn mark(&self, visited: &mut [u64], count: &mut usize, i: usize, j: usize) {
        let k = j * EXPLORE_GRID + i;
        let (word, bit) = (k / 64, 1u64 << (k % 64));
        if visited[word] & bit == 0 {
            visited[word] |= bit;
            if self.in_region[k] {
                *count += 1;
            }
        }
    }

    /// One robot's segment `a → b` (Amanatides and Woo), into its own words and count.
    fn walk(&self, visited: &mut [u64], count: &mut usize, a: Point, b: Point) {
        let (mut i, mut j) = self.index(a);
        let (ie, je) = self.index(b);
        self.mark(visited, count, i, j);
        // Most steps stay in their square (a step moves by dt·u, a square is 1/50 of Q's
        // box): nothing to walk, and the last mark below would be this one again.
        if (i, j) == (ie, je) {
            return;
        }
        let d = b - a;
        let step_i: isize = if d.x > 0.0 { 1 } else { -1 };
        let step_j: isize = if d.y > 0.0 { 1 } else { -1 };
        // Parameter t in [0, 1] at which the segment crosses the next vertical / horizontal line.
        let next_x = |i: usize| {
            self.origin.x + (i as f64 + if step_i > 0 { 1.0 } else { 0.0 }) * self.cell.0
        };
        let next_y = |j: usize| {
            self.origin.y + (j as f64 + if step_j > 0 { 1.0 } else { 0.0 }) * self.cell.1
        };
        let mut t_x = if d.x == 0.0 {
            f64::INFINITY
        } else {
            (next_x(i) - a.x) / d.x
        };
        let mut t_y = if d.y == 0.0 {
            f64::INFINITY
        } else {
            (next_y(j) - a.y) / d.y
        };
        let dt_x = if d.x == 0.0 {
            f64::INFINITY
        } else {
            self.cell.0 / d.x.abs()
        };
        let dt_y = if d.y == 0.0 {
            f64::INFINITY
        } else {
            self.cell.1 / d.y.abs()
        };
        let mut guard = 4 * EXPLORE_GRID;
        while (i, j) != (ie, je) && guard > 0 {
            guard -= 1;
            if t_x < t_y {
                if t_x > 1.0 {
                    break;
                }
                i = (i as isize + step_i).clamp(0, EXPLORE_GRID as isize - 1) as usize;
                t_x += dt_x;
            } else {
                if t_y > 1.0 {
                    break;
                }
                j = (j as isize + step_j).clamp(0, EXPLORE_GRID as isize - 1) as usize;
                t_y += dt_y;
            }
            self.mark(visited, count, i, j);
        }
        self.mark(visited, count, ie, je);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> ConvexPolygon {
        ConvexPolygon::unit_square()
    }

    #[test]
    fn explored_traversal() {
        // A horizontal segment across the whole square visits one row: 50 squares.
        let mut e = Explored::new(&unit(), &[Point::new(0.001, 0.5)]);
        e.add_segment(0, Point::new(0.001, 0.5), Point::new(0.999, 0.5));
        assert_eq!(e.counts[0], 50);
        // The diagonal visits 50 squares, plus the ones its corner crossings touch
        // (it passes exactly through grid corners: between 50 and 99 squares).
        let mut e = Explored::new(&unit(), &[Point::new(0.0, 0.0)]);
        e.add_segment(0, Point::new(0.0, 0.0), Point::new(1.0, 1.0));
        assert!((50..=99).contains(&e.counts[0]), "{}", e.counts[0]);
        // A segment inside one square visits one; revisiting adds nothing.
        let mut e = Explored::new(&unit(), &[Point::new(0.101, 0.101)]);
        e.add_segment(0, Point::new(0.101, 0.101), Point::new(0.109, 0.105));
        e.add_segment(0, Point::new(0.109, 0.105), Point::new(0.101, 0.101));
        assert_eq!(e.counts[0], 1);
        assert!((e.min_fraction() - 1.0 / 2500.0).abs() < 1e-15);
        // A slanted segment from square (0, 0) to square (3, 1) visits a 4-connected
        // chain: every step changes one index, so 3 + 1 + 1 = 5 squares.
        let mut e = Explored::new(&unit(), &[Point::new(0.01, 0.01)]);
        e.add_segment(0, Point::new(0.01, 0.01), Point::new(0.07, 0.03));
        assert_eq!(e.counts[0], 5);
    }

    /// The square index by truncation is `floor().max(0.0)`'s (the formula it replaced)
    /// at and beside every grid line, below the box, beyond it, and at NaN; and every
    /// index stays on the grid.
    #[test]
    fn the_index_is_the_floor_of_the_scaled_coordinate() {
        let grid = Explored::new(&unit(), &[Point::new(0.5, 0.5)]).grid;
        let reference = |p: Point| {
            let fx = ((p.x - grid.origin.x) / grid.cell.0).floor().max(0.0) as usize;
            let fy = ((p.y - grid.origin.y) / grid.cell.1).floor().max(0.0) as usize;
            (fx.min(EXPLORE_GRID - 1), fy.min(EXPLORE_GRID - 1))
        };
        let mut xs = vec![-1.0, -0.5, -1e-300, -0.0, 0.0, 1.0, 1.5, 1e300, f64::NAN];
        for k in 0..=EXPLORE_GRID {
            let line = k as f64 / EXPLORE_GRID as f64;
            xs.extend([line, line.next_up(), line.next_down()]);
        }
        for &x in &xs {
            for &y in &[0.3, x] {
                let p = Point::new(x, y);
                let (i, j) = grid.index(p);
                assert_eq!((i, j), reference(p), "at ({x:e}, {y:e})");
                assert!(i < EXPLORE_GRID && j < EXPLORE_GRID);
            }
        }
    }

    /// All robots' steps at once, split among two threads, against one `add_segment` per
    /// robot: the same squares and counts (2000 robots, past the parallel threshold;
    /// steps from a seeded xorshift, some long enough to cross many squares, some
    /// leaving the square to be clamped at its edge).
    #[test]
    fn all_robots_at_once_are_the_robots_one_by_one() {
        let n = 2000;
        assert!(n >= 2 * PARALLEL_MIN_ROBOTS);
        let mut r = ladybug_testkit::strategies::Xorshift::new(0x2545_f491_4f6c_dd1d);
        let mut next = || r.unit();
        let mut at: Vec<Point> = (0..n).map(|_| Point::new(next(), next())).collect();
        let (mut together, mut alone) = (Explored::new(&unit(), &at), Explored::new(&unit(), &at));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool");
        for round in 0..20 {
            let reach = if round % 5 == 0 { 0.5 } else { 0.02 };
            let to: Vec<Point> = at
                .iter()
                .map(|p| Point::new(p.x + reach * (next() - 0.45), p.y + reach * (next() - 0.45)))
                .collect();
            pool.install(|| together.add_steps(&at, &to));
            for (i, (a, b)) in at.iter().zip(&to).enumerate() {
                alone.add_segment(i, *a, *b);
            }
            at = to;
        }
        assert_eq!(together.counts, alone.counts);
        assert_eq!(together.visited, alone.visited);
        // Not a trivial agreement: the long steps crossed many squares.
        assert!(together.counts.iter().sum::<usize>() > 10 * n);
    }
}
