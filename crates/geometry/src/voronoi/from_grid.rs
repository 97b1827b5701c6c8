//! The bucket-grid route of the partition: every cell is Q clipped by the sites within
//! its security radius, found ring by ring in a uniform grid of buckets.

use super::partition::VoronoiPartition;
use crate::{ConvexPolygon, GeometryError, Point};

/// What a grid query looks for: the sites nearer to `p` than `limit2.sqrt()`, except
/// site `skip` (the cell's own generator).
#[derive(Debug, Clone, Copy)]
struct Query {
    p: Point,
    limit2: f64,
    skip: usize,
}

/// Uniform bucket grid over the region's bounding box.
#[derive(Debug, Default, Clone)]
pub(super) struct Grid {
    origin: Point,
    h: f64,
    inv_h: f64,
    nx: usize,
    ny: usize,
    start: Vec<usize>,
    cursor: Vec<usize>,
    items: Vec<(Point, usize)>,
}

impl Grid {
    /// Sites per bucket the grid aims for. Two keeps the first 3×3 block (about 18
    /// candidates) large enough that the security radius is usually covered after it.
    const SITES_PER_BUCKET: f64 = 2.0;

    /// Bucket the generators (in bucket order; within a bucket in input order until
    /// [`Grid::sort_buckets`]).
    fn build(&mut self, region: &ConvexPolygon, generators: &[Point]) {
        let (lo, hi) = region.bounding_box();
        let (w, ht) = (hi.x - lo.x, hi.y - lo.y);
        let buckets = (generators.len() as f64 / Self::SITES_PER_BUCKET).max(1.0);
        let h = (w * ht / buckets)
            .sqrt()
            .max(w.max(ht) / buckets.max(1.0).sqrt() * 1e-3);
        self.origin = lo;
        self.h = h;
        self.inv_h = 1.0 / h;
        self.nx = ((w / h).ceil() as usize).clamp(1, 1 << 15);
        self.ny = ((ht / h).ceil() as usize).clamp(1, 1 << 15);
        let nb = self.nx * self.ny;
        self.start.clear();
        self.start.resize(nb + 1, 0);
        for &p in generators {
            let b = self.bucket_of(p);
            self.start[b.1 * self.nx + b.0 + 1] += 1;
        }
        for b in 0..nb {
            self.start[b + 1] += self.start[b];
        }
        self.items.clear();
        self.items.resize(generators.len(), (Point::origin(), 0));
        // Fill using a running cursor per bucket (reuse `start` shifted by one).
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[..nb]);
        for (i, &p) in generators.iter().enumerate() {
            let b = self.bucket_of(p);
            let slot = &mut self.cursor[b.1 * self.nx + b.0];
            self.items[*slot] = (p, i);
            *slot += 1;
        }
    }

    /// Bucket contents in position order (not index order), so that the candidate
    /// order, and with it every rounding, depends on positions only.
    fn sort_buckets(&mut self) {
        for b in 0..self.nx * self.ny {
            let bucket = &mut self.items[self.start[b]..self.start[b + 1]];
            if bucket.len() > 1 {
                bucket.sort_unstable_by(|a, c| {
                    a.0.x
                        .total_cmp(&c.0.x)
                        .then_with(|| a.0.y.total_cmp(&c.0.y))
                });
            }
        }
    }

    #[inline]
    fn bucket_of(&self, p: Point) -> (usize, usize) {
        let fx = ((p.x - self.origin.x) * self.inv_h).floor();
        let fy = ((p.y - self.origin.y) * self.inv_h).floor();
        let bx = (fx.max(0.0) as usize).min(self.nx - 1);
        let by = (fy.max(0.0) as usize).min(self.ny - 1);
        (bx, by)
    }

    /// A lower bound on the distance from `p` (in bucket `(bx, by)`) to every site outside
    /// the block of rings `0..=r`.
    fn unseen_distance(&self, p: Point, bx: usize, by: usize, r: usize) -> f64 {
        let mut d = f64::INFINITY;
        if bx > r {
            d = d.min(p.x - (self.origin.x + (bx - r) as f64 * self.h));
        }
        if bx + r + 1 < self.nx {
            d = d.min(self.origin.x + (bx + r + 1) as f64 * self.h - p.x);
        }
        if by > r {
            d = d.min(p.y - (self.origin.y + (by - r) as f64 * self.h));
        }
        if by + r + 1 < self.ny {
            d = d.min(self.origin.y + (by + r + 1) as f64 * self.h - p.y);
        }
        d.max(0.0)
    }

    /// Queue the sites of buckets `x0..=x1` of row `y` (clamped to the grid) that are
    /// nearer to `q.p` than `q.limit2.sqrt()`, except `q.skip`. A row's buckets are
    /// contiguous in `items`, so this is one slice.
    #[inline]
    fn queue_row(
        &self,
        q: Query,
        (x0, x1): (isize, isize),
        y: isize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        let Query { p, limit2, skip } = q;
        if y < 0 || y >= self.ny as isize {
            return;
        }
        let (x0, x1) = (x0.max(0), x1.min(self.nx as isize - 1));
        if x0 > x1 {
            return;
        }
        let row = y as usize * self.nx;
        let items = &self.items[self.start[row + x0 as usize]..self.start[row + x1 as usize + 1]];
        for &(q, j) in items {
            let d2 = (q - p).norm_squared();
            if d2 < limit2 && j != skip {
                out.push((d2, q, j));
            }
        }
    }

    /// Queue the sites of the block of rings `0..=r` around `(bx, by)`.
    fn queue_block(
        &self,
        p: Point,
        bx: usize,
        by: usize,
        r: usize,
        skip: usize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        let (bx, by, r) = (bx as isize, by as isize, r as isize);
        let q = Query {
            p,
            limit2: f64::INFINITY,
            skip,
        };
        for y in by - r..=by + r {
            self.queue_row(q, (bx - r, bx + r), y, out);
        }
    }

    /// Queue the sites of ring `r` around bucket `(bx, by)` (the buckets at Chebyshev
    /// distance exactly r) nearer than `q.limit2.sqrt()`, skipping rows and columns that
    /// are entirely farther.
    fn queue_ring(
        &self,
        q: Query,
        (bx, by): (usize, usize),
        r: usize,
        out: &mut Vec<(f64, Point, usize)>,
    ) {
        let Query { p, limit2, .. } = q;
        let (bxi, byi, ri) = (bx as isize, by as isize, r as isize);
        // Distances from p to the ring's four sides (lines), to prune whole sides.
        let left = p.x - (self.origin.x + (bxi - ri) as f64 * self.h + self.h);
        let right = self.origin.x + (bxi + ri) as f64 * self.h - p.x;
        let below = p.y - (self.origin.y + (byi - ri) as f64 * self.h + self.h);
        let above = self.origin.y + (byi + ri) as f64 * self.h - p.y;
        let near = |d: f64| d <= 0.0 || d * d < limit2;
        if near(below) {
            self.queue_row(q, (bxi - ri, bxi + ri), byi - ri, out);
        }
        if near(above) {
            self.queue_row(q, (bxi - ri, bxi + ri), byi + ri, out);
        }
        for y in byi - ri + 1..=byi + ri - 1 {
            if near(left) {
                self.queue_row(q, (bxi - ri, bxi - ri), y, out);
            }
            if near(right) {
                self.queue_row(q, (bxi + ri, bxi + ri), y, out);
            }
        }
    }
}

impl VoronoiPartition {
    /// The bucket-grid route: every cell is Q clipped by the sites within its security
    /// radius, found ring by ring. One block, in bucket order.
    pub(super) fn cells_from_grid(
        &mut self,
        region: &ConvexPolygon,
        coincident: f64,
        merge: f64,
        edge_tol: f64,
    ) -> Result<(), GeometryError> {
        let n = self.generators.len();
        self.use_blocks(1, n, region.vertices().len());
        self.grid.build(region, &self.generators);
        self.grid.sort_buckets();
        let grid = &self.grid;
        let block = &mut self.blocks[0];
        // Sites in bucket order: neighbouring sites' buckets stay in cache.
        for &(p, i) in &grid.items {
            let ws = &mut block.work;
            ws.reset(region, p);
            let (bx, by) = grid.bucket_of(p);
            // Rings 0 and 1 together first, then one ring at a time, each filtered by
            // the security radius of the cell so far. Coincident generators are always
            // in rings 0..=1 (they share or neighbour a bucket), so they are always seen.
            grid.queue_block(p, bx, by, 1, i, &mut ws.candidates);
            ws.clip_candidates(i, p, coincident, merge)?;
            let mut r = 1;
            while grid.unseen_distance(p, bx, by, r) < ws.security_radius() {
                r += 1;
                let q = Query {
                    p,
                    limit2: 4.0 * ws.radius2,
                    skip: i,
                };
                grid.queue_ring(q, (bx, by), r, &mut ws.candidates);
                ws.clip_candidates(i, p, coincident, merge)?;
            }
            block.push_workspace_cell(i, edge_tol, false);
        }
        Ok(())
    }
}
