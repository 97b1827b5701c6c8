//! Hilbert-curve order of the generators over a bucket grid of Q: the insertion order of
//! the triangulation and the storage order of the cells.

use super::Mesh;
use crate::Point;

/// Cell `(x, y)` at distance `d` along the Hilbert curve of a `side × side` grid
/// (`side` a power of two).
fn hilbert_cell(d: usize, side: usize) -> (usize, usize) {
    let (mut x, mut y, mut t) = (0, 0, d);
    let mut s = 1;
    while s < side {
        let rx = 1 & (t / 2);
        let ry = 1 & (t ^ rx);
        if ry == 0 {
            if rx == 1 {
                x = s - 1 - x;
                y = s - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        x += s * rx;
        y += s * ry;
        t /= 4;
        s *= 2;
    }
    (x, y)
}

impl Mesh {
    /// Put the generators in Hilbert-curve order of a bucket grid over their bounding
    /// box (about one site per bucket; within a bucket in input order), as
    /// `pos`/`robot` by rank. The generators' box, not Q's: robots launched from one
    /// spot or lined up on a road fill the grid as well as robots spread over Q, so that
    /// consecutive insertions stay near each other (a grid over Q would put them all in
    /// a few buckets, in input order, and every walk would cross the cluster).
    pub(super) fn order_sites(&mut self, generators: &[Point]) {
        let n = generators.len();
        let (mut lo, mut hi) = (generators[0], generators[0]);
        for p in generators {
            lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        if self.order_along_axis(generators, lo) {
            return;
        }
        let (w, ht) = (hi.x - lo.x, hi.y - lo.y);
        let h = (w * ht / n as f64).sqrt().max(w.max(ht) * 1e-4);
        // All generators equal (the triangulation then reports the duplicates).
        let h = if h > 0.0 { h } else { 1.0 };
        let nx = ((w / h).ceil() as usize).clamp(1, 1 << 12);
        let ny = ((ht / h).ceil() as usize).clamp(1, 1 << 12);
        let nb = nx * ny;
        if self.curve_shape != (nx, ny) || self.curve_rank.len() != nb {
            // Walk the Hilbert curve of the enclosing 2^bits square, numbering the
            // buckets it passes in order.
            let bits = usize::BITS - (nx.max(ny) - 1).leading_zeros();
            let side = 1usize << bits;
            self.curve_rank.clear();
            self.curve_rank.resize(nb, 0);
            if side * side <= 16 * nb {
                let mut rank = 0u32;
                for d in 0..side * side {
                    let (x, y) = hilbert_cell(d, side);
                    if x < nx && y < ny {
                        self.curve_rank[y * nx + x] = rank;
                        rank += 1;
                    }
                }
            } else {
                // A long thin region: the enclosing square would be mostly empty, and
                // rows back and forth (along the long side) are as local.
                let (long, short) = (nx.max(ny), nx.min(ny));
                for r in 0..short {
                    for c in 0..long {
                        let along = if r % 2 == 0 { c } else { long - 1 - c };
                        let b = if nx >= ny {
                            r * nx + along
                        } else {
                            along * nx + r
                        };
                        self.curve_rank[b] = (r * long + c) as u32;
                    }
                }
            }
            self.curve_shape = (nx, ny);
        }
        let inv_h = 1.0 / h;
        let bucket = |p: Point| {
            let bx = (((p.x - lo.x) * inv_h).max(0.0) as usize).min(nx - 1);
            let by = (((p.y - lo.y) * inv_h).max(0.0) as usize).min(ny - 1);
            by * nx + bx
        };
        self.count.clear();
        self.count.resize(nb + 1, 0);
        for &p in generators {
            self.count[self.curve_rank[bucket(p)] as usize + 1] += 1;
        }
        for b in 0..nb {
            self.count[b + 1] += self.count[b];
        }
        self.pos.clear();
        self.pos.resize(n, Point::origin());
        self.robot.clear();
        self.robot.resize(n, 0);
        for (i, &p) in generators.iter().enumerate() {
            let slot = &mut self.count[self.curve_rank[bucket(p)] as usize];
            self.pos[*slot as usize] = p;
            self.robot[*slot as usize] = i;
            *slot += 1;
        }
    }
}

impl Mesh {
    /// If the generators lie on a line up to a width below [`THIN`] of their length
    /// (robots lined up on a wall or a road, collinear up to rounding), put them in
    /// order along it (by projection on the principal axis, ties by position) and return
    /// `true`. In any two-dimensional order, consecutive insertions would jump along the
    /// line and each walk would cross a long chain of slivers; in order along the line
    /// every insertion lands next to the previous one.
    fn order_along_axis(&mut self, generators: &[Point], lo: Point) -> bool {
        let n = generators.len() as f64;
        let (mut mx, mut my) = (0.0, 0.0);
        for p in generators {
            mx += p.x - lo.x;
            my += p.y - lo.y;
        }
        let (mx, my) = (mx / n, my / n);
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for p in generators {
            let (dx, dy) = (p.x - lo.x - mx, p.y - lo.y - my);
            sxx += dx * dx;
            syy += dy * dy;
            sxy += dx * dy;
        }
        let half = 0.5 * (sxx - syy);
        let root = (half * half + sxy * sxy).sqrt();
        let mean = 0.5 * (sxx + syy);
        let (major, minor) = (mean + root, mean - root);
        if major <= 0.0 || minor > THIN * THIN * major {
            return false;
        }
        // The major axis: of the two forms of the eigenvector, the better conditioned.
        let (a, b) = ((sxy, major - sxx), (major - syy, sxy));
        let axis = if a.0 * a.0 + a.1 * a.1 >= b.0 * b.0 + b.1 * b.1 {
            a
        } else {
            b
        };
        self.keys.clear();
        self.keys.extend(
            generators
                .iter()
                .enumerate()
                .map(|(i, p)| ((p.x - lo.x) * axis.0 + (p.y - lo.y) * axis.1, i)),
        );
        self.keys.sort_unstable_by(|&(s, i), &(t, j)| {
            let (p, q) = (generators[i], generators[j]);
            s.total_cmp(&t)
                .then(p.x.total_cmp(&q.x))
                .then(p.y.total_cmp(&q.y))
                .then(i.cmp(&j))
        });
        self.pos.clear();
        self.robot.clear();
        for &(_, i) in &self.keys {
            self.pos.push(generators[i]);
            self.robot.push(i);
        }
        true
    }
}

/// The relative width (minor over major standard deviation) below which the generators
/// are inserted in order along their principal axis.
const THIN: f64 = 1e-3;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vector;

    #[test]
    fn hilbert_curve_visits_every_cell_by_unit_steps() {
        let side = 16;
        let mut seen = vec![false; side * side];
        let mut last = hilbert_cell(0, side);
        for d in 0..side * side {
            let (x, y) = hilbert_cell(d, side);
            assert!(!seen[y * side + x]);
            seen[y * side + x] = true;
            assert!(d == 0 || x.abs_diff(last.0) + y.abs_diff(last.1) == 1);
            last = (x, y);
        }
    }

    /// The distances between sites of consecutive rank.
    fn steps(mesh: &Mesh) -> impl Iterator<Item = f64> + '_ {
        mesh.pos.windows(2).map(|w| (w[1] - w[0]).norm())
    }

    /// `order_sites` ranked every one of `n` generators exactly once.
    fn assert_ranks_a_permutation(mesh: &Mesh, n: usize) {
        let mut robots = mesh.robot.clone();
        robots.sort_unstable();
        assert!(robots.iter().copied().eq(0..n), "a permutation");
    }

    /// Robots spread over a long thin box (100 × 1, 400 of them): the bucket grid is
    /// 200 × 2, whose enclosing Hilbert square would be mostly empty, so the buckets are
    /// numbered in rows back and forth. Back and forth is what keeps consecutive
    /// insertions near each other: at the end of a row the next rank is in the bucket
    /// above, not 100 units back at the row's start. About one site per bucket of side
    /// 0.5, so a jump of 10 would take a run of some 20 empty buckets (at a mean of one
    /// per bucket, about e^-20 at each place).
    #[test]
    fn thin_boxes_are_walked_back_and_forth() {
        let g: Vec<Point> = crate::delaunay::tests::pseudo_random(400, 7)
            .into_iter()
            .map(|p| Point::new(100.0 * p.x, p.y))
            .collect();
        let mut mesh = Mesh::default();
        mesh.order_sites(&g);
        assert_ranks_a_permutation(&mesh, g.len());
        let jump = steps(&mesh).fold(0.0, f64::max);
        assert!(jump < 10.0, "a jump of {jump} between consecutive ranks");
    }

    /// Robots nearly on a line (width 1e-7 of its length, below `THIN`) that does not
    /// point at the corner `lo` of their box: they are put in order along the line (the
    /// scatter is taken about their mean, so the line's direction is the major axis
    /// wherever it lies). Checked: the axis route is taken, and the ranks are in order
    /// of the parameter along the line, one way or the other (either is as local).
    #[test]
    fn nearly_collinear_robots_are_ordered_along_their_line() {
        let t = crate::delaunay::tests::pseudo_random(300, 5);
        let (origin, dir, normal) = (
            Point::new(0.1, 0.7),
            Vector::new(0.8, -0.4),
            Vector::new(0.4, 0.8),
        );
        let g: Vec<Point> = t
            .iter()
            .map(|p| origin + dir * p.x + normal * (1e-7 * (p.y - 0.5)))
            .collect();
        let mut mesh = Mesh::default();
        let lo = g
            .iter()
            .fold(g[0], |lo, p| Point::new(lo.x.min(p.x), lo.y.min(p.y)));
        assert!(
            mesh.order_along_axis(&g, lo),
            "a line of width 1e-7 is thin"
        );
        let along: Vec<f64> = mesh.robot.iter().map(|&i| t[i].x).collect();
        assert!(
            along.windows(2).all(|w| w[0] <= w[1]) || along.windows(2).all(|w| w[0] >= w[1]),
            "ranks out of order along the line"
        );
    }

    /// Robots spread uniformly over the unit square (2000 of them): consecutive ranks
    /// are near each other, which is what the order is for (each insertion's walk starts
    /// at the site inserted before it). The buckets have side h = √(1/n), about one site
    /// each, and the Hilbert curve steps between adjacent buckets, so a step between
    /// consecutive sites spans a bucket or two on average (a run of empty buckets is
    /// rare at a mean of one site per bucket): its mean is a small multiple of h. An
    /// order that ignores position (input order, one bucket for all) has the mean
    /// distance of two independent uniform points of the unit square,
    /// (2 + √2 + 5 ln(1 + √2))/15 ≈ 0.521 ≈ 23 h. Measured on this set: 1.07 h, and
    /// 0.521 with the buckets merged into one (the mutant `hilbert.rs:50:22`, which
    /// changes no cell, only the cost of every insertion's walk); the bound 4 h lies
    /// well between the two.
    #[test]
    fn squares_are_walked_by_short_steps() {
        let g = crate::delaunay::tests::pseudo_random(2000, 11);
        let mut mesh = Mesh::default();
        mesh.order_sites(&g);
        assert_ranks_a_permutation(&mesh, g.len());
        let mean = steps(&mesh).sum::<f64>() / (g.len() - 1) as f64;
        let h = (1.0 / g.len() as f64).sqrt();
        // Printed for docs/testing.md: `cargo test -p ladybug-geometry --lib
        // squares_are_walked -- --nocapture`.
        eprintln!("mean step between consecutive ranks: {:.2} h", mean / h);
        assert!(
            mean < 4.0 * h,
            "mean step {mean} between consecutive ranks, h = {h}"
        );
    }
}
