//! The collinear route: generators that all lie on one line (exactly) have slabs for
//! cells, each bounded by the bisectors with its two neighbours along the line.
//!
//! On a line, the bisector of `p_k` with any generator beyond its neighbour `p_{k+1}`
//! is parallel to the bisector with `p_{k+1}` and farther from `p_k`, so
//! `V_k = Q ∩ H(p_k, p_{k−1}) ∩ H(p_k, p_{k+1})` exactly. Sorting along the line makes
//! the route O(n log n); the clipping route would cut every slab, whose security radius
//! spans Q, by every generator: O(n²).

use super::partition::VoronoiPartition;
use crate::{ConvexPolygon, GeometryError};

impl VoronoiPartition {
    /// The collinear route, one block in order along the line (lexicographic order of
    /// the positions, which is the order along any line, ties by index so that exact
    /// duplicates are named in order).
    ///
    /// # Errors
    /// [`GeometryError::CoincidentGenerators`] for the first pair along the line closer
    /// than `coincident` (close generators on a line are adjacent in its order).
    pub(super) fn cells_from_line(
        &mut self,
        region: &ConvexPolygon,
        coincident: f64,
        merge: f64,
        edge_tol: f64,
    ) -> Result<(), GeometryError> {
        let n = self.generators.len();
        self.line.clear();
        self.line.extend(self.generators.iter().copied().zip(0..n));
        self.line.sort_unstable_by(|a, b| {
            a.0.x
                .total_cmp(&b.0.x)
                .then(a.0.y.total_cmp(&b.0.y))
                .then(a.1.cmp(&b.1))
        });
        let coincident2 = coincident * coincident;
        for w in self.line.windows(2) {
            let d2 = (w[1].0 - w[0].0).norm_squared();
            if d2 <= coincident2 {
                let (a, b) = (w[0].1, w[1].1);
                return Err(GeometryError::CoincidentGenerators {
                    first: a.min(b),
                    second: a.max(b),
                    distance: d2.sqrt(),
                });
            }
        }
        self.use_blocks(1, n, region.vertices().len());
        let block = &mut self.blocks[0];
        for k in 0..n {
            let (p, i) = self.line[k];
            let ws = &mut block.work;
            ws.reset(region, p);
            // The nearer neighbour first (the security radius shrinks fastest), ties
            // to the one before: the order, like the cell, depends on positions only.
            let before = k.checked_sub(1).map(|m| self.line[m]);
            let after = self.line.get(k + 1).copied();
            let d2 = |q: Option<(crate::Point, usize)>| {
                q.map_or(f64::INFINITY, |q| (q.0 - p).norm_squared())
            };
            let (first, second) = if d2(after) < d2(before) {
                (after, before)
            } else {
                (before, after)
            };
            for (q, j) in [first, second].into_iter().flatten() {
                ws.cut(p, q, j, merge);
            }
            block.push_workspace_cell(i, edge_tol, false);
        }
        Ok(())
    }
}
