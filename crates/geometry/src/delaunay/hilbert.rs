//! Hilbert-curve order of the generators over a bucket grid of Q: the insertion order of
//! the triangulation and the storage order of the cells.

use super::Mesh;
use crate::{ConvexPolygon, Point};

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
    /// Put the generators in Hilbert-curve order of a bucket grid over Q (about one
    /// site per bucket; within a bucket in input order), as `pos`/`robot` by rank.
    pub(super) fn order_sites(&mut self, region: &ConvexPolygon, generators: &[Point]) {
        let n = generators.len();
        let (lo, hi) = region.bounding_box();
        let (w, ht) = (hi.x - lo.x, hi.y - lo.y);
        let h = (w * ht / n as f64).sqrt().max(w.max(ht) * 1e-4);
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
