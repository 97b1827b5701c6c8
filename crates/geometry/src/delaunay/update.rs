//! The triangulation carried from one step to the next: robots move by `dt · u`, so the
//! previous Delaunay triangulation is almost that of the new positions.
//!
//! An update (i) finds the triangles whose motion is *safe*: none of their vertices
//! moves far enough for the triangle to degenerate at any time of the straight-line
//! motion, so the triangulation stays a valid one of the moving points throughout
//! (a bound, below); (ii) removes the vertices of the unsafe triangles from the old
//! triangulation (`removal.rs`), repeatedly, until every remaining triangle is safe;
//! (iii) moves the remaining vertices and restores the Delaunay property by Lawson's
//! flips, the hull's convexity included (flips of ghost edges at reflex hull vertices);
//! (iv) inserts the removed vertices again at their new positions by Bowyer–Watson. The
//! result is a Delaunay triangulation of the new positions: the same one a rebuild gives
//! wherever no four generators are cocircular (the triangulation is then unique), so the
//! cells are the same, bit for bit.
//!
//! Safety: a triangle with vertex a and edge vectors u = b − a, v = c − a has twice its
//! signed area `D = u × v`. If no vertex moves by more than δ, then at every time of the
//! motion u and v change by at most 2δ each, so
//! `D(t) ≥ D − 2δ(‖u‖ + ‖v‖) − 4δ² ≥ D − 4δ L − 4δ²` with L the longer of the two
//! edges. Taking a to be the vertex opposite the longest edge, the triangle is safe when
//! `(D − 4δ²) > 4 δ L` (with margins for the rounding of D, L and δ).
//!
//! Everything that decides the result is sequential (removal, flips, insertion, in a
//! fixed order); the per-triangle tests run in parallel over fixed runs of triangles and
//! only set flags, so the result does not depend on the thread count.

use super::predicates::{in_circle, orient};
use super::{
    GHOST, Mesh, NEXT, PARALLEL_MIN_TRIANGLES, PREV, TRIANGLES_PER_TASK, Tri, Unusable, split,
};
use crate::{ConvexPolygon, Point};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// `flag(t0, run, flags)` over the runs of [`TRIANGLES_PER_TASK`] triangles starting at
/// `t0`, each flagging its own triangles' slots of `flags` and returning how many it
/// flagged; the total. Split among the pool's threads from [`PARALLEL_MIN_TRIANGLES`]
/// (tasks taken by whichever thread is free, the count an integer sum: the same whatever
/// the split), on the calling thread below it or outside the pool.
fn flag_runs(
    tris: &[Tri],
    flags: &mut [u8],
    flag: impl Fn(usize, &[Tri], &mut [u8]) -> usize + Sync,
) -> usize {
    if tris.len() < PARALLEL_MIN_TRIANGLES || crate::outside_pool() {
        return flag(0, tris, flags);
    }
    let count = AtomicUsize::new(0);
    crate::for_each_dynamic(
        tris.chunks(TRIANGLES_PER_TASK)
            .zip(flags.chunks_mut(TRIANGLES_PER_TASK))
            .enumerate(),
        |(c, (run, flags))| {
            count.fetch_add(flag(c * TRIANGLES_PER_TASK, run, flags), Ordering::Relaxed);
        },
    );
    count.into_inner()
}

/// A slot of `Mesh::tris` that holds no triangle (freed by a removal, not yet reused).
pub(super) const DEAD: [u32; 3] = [GHOST; 3];

/// At most this fraction of the vertices is removed and inserted again; beyond it a
/// rebuild is cheaper (and the motion was no small step).
const MAX_SUSPECT_FRACTION: usize = 8;

/// Flips allowed per vertex before the update gives up (Lawson's algorithm terminates,
/// this only bounds the work of a large motion).
const MAX_FLIPS_PER_VERTEX: usize = 8;

/// The update's scratch space (reused: an update allocates nothing once warm).
#[derive(Debug, Default, Clone)]
pub(super) struct Motion {
    /// Whether the mesh is a Delaunay triangulation of `Mesh::pos` that an update may
    /// start from.
    pub(super) valid: bool,
    /// New positions by rank, and the squared displacements.
    next: Vec<Point>,
    disp2: Vec<f64>,
    /// Per triangle: unsafe (safety pass) or a non-Delaunay edge k (bit k, flip pass).
    flag: Vec<u8>,
    /// Vertices to remove and insert again (by rank), and whether each vertex is one.
    suspects: Vec<u32>,
    suspect: Vec<bool>,
    /// Slots freed by removals, and slots created by them (to be checked for safety).
    pub(super) free: Vec<u32>,
    pub(super) fresh: Vec<u32>,
    /// The halfedges to test by Lawson's algorithm.
    stack: Vec<u32>,
    /// Removal scratch: the link of the removed vertex, as (vertex, halfedge on the far
    /// side of the link edge that starts at it); and the triangles that held it.
    pub(super) link: Vec<(u32, u32)>,
    pub(super) star: Vec<u32>,
    /// The polygon being cut (or the Graham stack), and how many of the star's slots
    /// the current removal has reused.
    pub(super) poly: Vec<(u32, u32)>,
    pub(super) fresh_in_hole: usize,
    /// Per vertex, a neighbour from which to start the walk when it is inserted again.
    hint: Vec<u32>,
}

impl Mesh {
    /// Carry the triangulation to the new positions `generators` (same number, same
    /// order as the last successful build or update, same region).
    ///
    /// # Errors
    /// [`Unusable::Coincident`] when two generators are closer than `coincident`;
    /// [`Unusable::Other`] when the update gives up (a large motion, or its safety net):
    /// the caller then builds the triangulation afresh.
    pub(crate) fn update(
        &mut self,
        region: &ConvexPolygon,
        generators: &[Point],
        coincident: f64,
    ) -> Result<(), Unusable> {
        let result = self.carry(generators).and_then(|moved| {
            if moved {
                self.finish(region, coincident)?;
            }
            Ok(())
        });
        self.motion.valid = result.is_ok();
        result
    }

    /// Steps (i) to (iv) of the module documentation; `Ok(false)` if nothing moved.
    fn carry(&mut self, generators: &[Point]) -> Result<bool, Unusable> {
        let n = self.pos.len();
        if !self.motion.valid || generators.len() != n || n < 16 {
            return Err(Unusable::Other);
        }
        let m = &mut self.motion;
        m.next.resize(n, Point::origin());
        m.disp2.resize(n, 0.0);
        // The new positions by rank and the squared displacements, in parallel runs.
        let (pos, robot) = (&self.pos, &self.robot);
        let gather = |r0: usize, next: &mut [Point], disp2: &mut [f64]| -> bool {
            let mut moved = false;
            for (k, (q, d2)) in next.iter_mut().zip(disp2).enumerate() {
                let r = r0 + k;
                *q = generators[robot[r]];
                *d2 = (*q - pos[r]).norm_squared();
                moved |= *q != pos[r];
            }
            moved
        };
        let moved = if n < PARALLEL_MIN_TRIANGLES / 2 || crate::outside_pool() {
            gather(0, &mut m.next, &mut m.disp2)
        } else {
            let (run, moved) = (TRIANGLES_PER_TASK, AtomicBool::new(false));
            crate::for_each_dynamic(
                m.next
                    .chunks_mut(run)
                    .zip(m.disp2.chunks_mut(run))
                    .enumerate(),
                |(c, (q, d))| {
                    if gather(c * run, q, d) {
                        moved.store(true, Ordering::Relaxed);
                    }
                },
            );
            moved.into_inner()
        };
        if !moved {
            return Ok(false);
        }
        let ntri = self.ntri;
        m.flag.clear();
        m.flag.resize(ntri, 0);
        let (tris, pos, next, disp2) = (&self.tris[..ntri], &self.pos, &m.next, &m.disp2);
        let safety = |tris: &[Tri], flags: &mut [u8]| -> usize {
            let mut count = 0;
            for (tr, f) in tris.iter().zip(flags) {
                if tr.v[2] != GHOST && !safe(tr, pos, next, disp2) {
                    *f = 1;
                    count += 1;
                }
            }
            count
        };
        let unsafe_count = flag_runs(tris, &mut m.flag, |_, t, f| safety(t, f));
        // Room for the largest removal the update allows, so that a step with more
        // suspects than the last does not allocate.
        let most = (n / MAX_SUSPECT_FRACTION).max(8) + 3;
        m.suspects.clear();
        m.suspects.reserve(most);
        m.suspect.clear();
        m.suspect.resize(n, false);
        m.free.clear();
        m.free.reserve(2 * most);
        m.fresh.clear();
        m.fresh.reserve(8 * most);
        m.stack.reserve(ntri / 8 + 256);
        for list in [&mut m.link, &mut m.poly] {
            list.reserve(64);
        }
        m.star.reserve(64);
        if unsafe_count > 0 {
            for t in 0..ntri {
                if m.flag[t] != 0 {
                    let v = fastest(&self.tris[t], &m.disp2);
                    if !m.suspect[v as usize] {
                        m.suspect[v as usize] = true;
                        m.suspects.push(v);
                    }
                }
            }
            self.remove_suspects()?;
        }
        // (iii) Move, and flip to Delaunay.
        std::mem::swap(&mut self.pos, &mut self.motion.next);
        self.flip_to_delaunay()?;
        // (iv) Insert the removed vertices again, in rank order.
        self.motion.suspects.sort_unstable();
        let mut last = self.some_finite_triangle().ok_or(Unusable::Other)?;
        for k in 0..self.motion.suspects.len() {
            let r = self.motion.suspects[k];
            let start = self
                .start_near(self.motion.hint[r as usize])
                .unwrap_or(last);
            last = self.insert(r, start)?;
        }
        if self.motion.free.is_empty() {
            Ok(true)
        } else {
            Err(Unusable::Other)
        }
    }

    /// (ii) Remove every suspect from the old triangulation, then the vertices of any
    /// triangle the removals created that is not safe, until none is left.
    fn remove_suspects(&mut self) -> Result<(), Unusable> {
        let n = self.pos.len();
        let limit = (n / MAX_SUSPECT_FRACTION).max(8);
        self.motion.hint.resize(n, GHOST);
        let mut done = 0;
        loop {
            if self.motion.suspects.len() > limit {
                return Err(Unusable::Other);
            }
            // In rank order within each round.
            self.motion.suspects[done..].sort_unstable();
            for k in done..self.motion.suspects.len() {
                let r = self.motion.suspects[k];
                self.remove_vertex(r)?;
            }
            done = self.motion.suspects.len();
            // The triangles the removals made (and kept) must be safe too.
            let fresh = std::mem::take(&mut self.motion.fresh);
            for &t in &fresh {
                let tr = self.tris[t as usize];
                if tr.v == DEAD
                    || tr.v[2] == GHOST
                    || safe(&tr, &self.pos, &self.motion.next, &self.motion.disp2)
                {
                    continue;
                }
                let v = fastest(&tr, &self.motion.disp2);
                if !self.motion.suspect[v as usize] {
                    self.motion.suspect[v as usize] = true;
                    self.motion.suspects.push(v);
                }
            }
            self.motion.fresh = fresh;
            self.motion.fresh.clear();
            if done == self.motion.suspects.len() {
                break;
            }
        }
        // Something finite must remain (the rest not all on one line).
        if self.some_finite_triangle().is_none() {
            return Err(Unusable::Other);
        }
        // New positions for the removed vertices too (they are inserted there).
        Ok(())
    }

    /// Lawson's algorithm at the new positions: test every edge (in parallel), then flip
    /// every edge that is not locally Delaunay, testing the edges around each flip again,
    /// until none is left.
    fn flip_to_delaunay(&mut self) -> Result<(), Unusable> {
        let ntri = self.ntri;
        let m = &mut self.motion;
        m.flag.clear();
        m.flag.resize(ntri, 0);
        let (tris, pos) = (&self.tris[..ntri], &self.pos);
        // Flag the edges of a run of triangles starting at t0 (each edge once, from the
        // triangle of the smaller index).
        let test = |t0: usize, run: &[Tri], flags: &mut [u8]| -> usize {
            let mut count = 0;
            for (dt, (tr, f)) in run.iter().zip(flags).enumerate() {
                if tr.v == DEAD {
                    continue;
                }
                let t = t0 + dt;
                for k in 0..3 {
                    if (tr.twin[k] >> 2) as usize > t && !locally_delaunay(tris, pos, t, k) {
                        *f |= 1 << k;
                        count += 1;
                    }
                }
            }
            count
        };
        let bad = flag_runs(tris, &mut m.flag, test);
        if bad == 0 {
            return Ok(());
        }
        m.stack.clear();
        for t in 0..ntri {
            let f = m.flag[t];
            for k in 0..3 {
                if f & (1 << k) != 0 {
                    m.stack.push(4 * t as u32 + k);
                }
            }
        }
        let mut budget = MAX_FLIPS_PER_VERTEX * self.pos.len() + 64;
        while let Some(e) = self.motion.stack.pop() {
            let (t, k) = split(e);
            if self.tris[t].v == DEAD || locally_delaunay(&self.tris[..ntri], &self.pos, t, k) {
                continue;
            }
            if budget == 0 {
                return Err(Unusable::Other);
            }
            budget -= 1;
            self.flip(t, k);
        }
        Ok(())
    }

    /// Flip edge k of triangle t (not locally Delaunay: two finite triangles forming a
    /// convex quadrilateral, or two ghost triangles at a reflex hull vertex), and push
    /// the four edges around the new pair.
    fn flip(&mut self, t: usize, k: usize) {
        let o = self.tris[t].twin[k];
        let (u, ku) = split(o);
        let (t1, t2) = (self.tris[t], self.tris[u]);
        // T1 = (a, b, c) with the edge a -> b; T2 = (b, a, d).
        let (a, b, c) = (t1.v[k], t1.v[NEXT[k]], t1.v[PREV[k]]);
        let d = t2.v[PREV[ku]];
        // Outer halfedges: of b -> c and c -> a in T1, a -> d and d -> b in T2.
        let (bc, ca) = (t1.twin[NEXT[k]], t1.twin[PREV[k]]);
        let (ad, db) = (t2.twin[NEXT[ku]], t2.twin[PREV[ku]]);
        // New T1' = (c, a, d), T2' = (d, b, c), the ghost (if any) last in each.
        let (e1, e2) = (4 * t as u32, 4 * u as u32);
        let place = |v: [u32; 3], tw: [u32; 3]| -> ([u32; 3], [u32; 3], usize) {
            // Rotate so that a ghost vertex comes last; the shift s maps old edge i to
            // new position (i + 3 - s) % 3.
            let s = v
                .iter()
                .position(|&x| x == GHOST)
                .map_or(0, |g| (g + 1) % 3);
            (
                [v[s], v[(s + 1) % 3], v[(s + 2) % 3]],
                [tw[s], tw[(s + 1) % 3], tw[(s + 2) % 3]],
                s,
            )
        };
        // T1' edges: c->a (ca), a->d (ad), d->c (to T2'); T2': d->b (db), b->c (bc),
        // c->d (to T1'). Their own positions after rotation are found below.
        let (v1, w1, s1) = place([c, a, d], [ca, ad, 0]);
        let (v2, w2, s2) = place([d, b, c], [db, bc, 0]);
        let pos_of = |i: usize, s: usize| ((i + 3 - s) % 3) as u32;
        let (dc, cd) = (e1 + pos_of(2, s1), e2 + pos_of(2, s2));
        self.tris[t] = Tri { v: v1, twin: w1 };
        self.tris[u] = Tri { v: v2, twin: w2 };
        self.tris[t].twin[pos_of(2, s1) as usize] = cd;
        self.tris[u].twin[pos_of(2, s2) as usize] = dc;
        // The outer triangles point back at the new halfedges.
        for (outer, own) in [
            (ca, e1 + pos_of(0, s1)),
            (ad, e1 + pos_of(1, s1)),
            (db, e2 + pos_of(0, s2)),
            (bc, e2 + pos_of(1, s2)),
        ] {
            let (ot, ok) = split(outer);
            self.tris[ot].twin[ok] = own;
        }
        for (v, e) in [
            (c, e1 + pos_of(0, s1)),
            (a, e1 + pos_of(1, s1)),
            (d, e2 + pos_of(0, s2)),
            (b, e2 + pos_of(1, s2)),
        ] {
            if v != GHOST {
                self.out[v as usize] = e;
            }
        }
        for e in [
            e1 + pos_of(0, s1),
            e1 + pos_of(1, s1),
            e2 + pos_of(0, s2),
            e2 + pos_of(1, s2),
        ] {
            self.motion.stack.push(e);
        }
    }

    /// The safety net of an update, for the finished mesh (counter-clockwise triangles,
    /// locally Delaunay edges, a locally convex hull): every site's fan is embedded
    /// ([`super::Fan::embedded`]: an interior site's link winds once around it, counted
    /// by the link edges that cross the horizontal through it upwards, which with
    /// counter-clockwise triangles all lie to its right, so pure comparisons; a hull
    /// site's fan spans at most a half-turn). The cell pass checks the same on every fan
    /// it walks; this is the test's entry point.
    #[cfg(test)]
    pub(super) fn is_embedded(&self) -> bool {
        let mut ring = Vec::new();
        (0..self.pos.len()).all(|r| {
            ring.clear();
            self.fan(r, &mut ring, self.ntri)
                .is_some_and(|f| f.embedded)
        })
    }

    /// Whether vertex `r` is to be removed and inserted again.
    pub(super) fn is_suspect(&self, r: u32) -> bool {
        self.motion.suspect[r as usize]
    }

    /// Remember where to start the walk when `r` is inserted again.
    pub(super) fn set_hint(&mut self, r: u32, near: u32) {
        self.motion.hint[r as usize] = near;
    }

    /// A finite triangle in use, if any.
    fn some_finite_triangle(&self) -> Option<usize> {
        self.tris[..self.ntri]
            .iter()
            .position(|tr| tr.v != DEAD && tr.v[2] != GHOST)
    }

    /// A finite triangle at vertex `r`'s outgoing halfedge, if it is still one.
    fn start_near(&self, r: u32) -> Option<usize> {
        if r == GHOST || self.motion.suspect.get(r as usize).copied().unwrap_or(true) {
            return None;
        }
        let (t, k) = split(self.out[r as usize]);
        let tr = self.tris.get(t)?;
        (tr.v != DEAD && tr.v[k] == r && tr.v[2] != GHOST).then_some(t)
    }
}

/// Whether the edge k of triangle t is locally Delaunay at positions `pos`: between two
/// finite triangles, the far vertex is not strictly inside the circle; a hull edge (a
/// finite triangle and a ghost) always is; between two ghost triangles `[u, x, G]` and
/// `[x, w, G]` (the edge from x to the ghost), the hull does not turn left at x (hull
/// edges run clockwise, outside on their left, so a convex hull turns right, and a
/// straight one, collinear hull points, not at all).
#[inline]
fn locally_delaunay(tris: &[Tri], pos: &[Point], t: usize, k: usize) -> bool {
    let tr = &tris[t];
    let (u, ku) = split(tr.twin[k]);
    let far = &tris[u];
    let (a, b) = (tr.v[k], tr.v[NEXT[k]]);
    let (c, d) = (tr.v[PREV[k]], far.v[PREV[ku]]);
    if b == GHOST {
        // Edge x -> ghost with x = a: the hull runs c -> a -> d.
        orient(pos[c as usize], pos[a as usize], pos[d as usize]) <= 0.0
    } else if a == GHOST {
        // Edge ghost -> x with x = b: the hull runs d -> b -> c.
        orient(pos[d as usize], pos[b as usize], pos[c as usize]) <= 0.0
    } else if c == GHOST || d == GHOST {
        true
    } else {
        !in_circle(
            pos[a as usize],
            pos[b as usize],
            pos[c as usize],
            pos[d as usize],
        )
    }
}

/// The vertex of finite triangle `tr` that moves farthest (the first of equal ones):
/// the one removed when the triangle is not safe. Removing it removes the triangle;
/// the triangles that fill its hole are tested in turn.
#[inline]
fn fastest(tr: &Tri, disp2: &[f64]) -> u32 {
    let mut best = tr.v[0];
    for &v in &tr.v[1..] {
        if disp2[v as usize] > disp2[best as usize] {
            best = v;
        }
    }
    best
}

/// Whether triangle `tr`'s motion from `pos` to `next` is safe (see the module
/// documentation): the bound first, then, where it fails, the triangle's twice signed
/// area along the motion, the quadratic `D + L t + Q t²`, is tested positive on
/// [0, 1] (at both ends and at its minimum), with a margin of 1e-12 of its scale for
/// rounding. Only triangles that (nearly) degenerate during the motion are unsafe.
#[inline]
fn safe(tr: &Tri, pos: &[Point], next: &[Point], disp2: &[f64]) -> bool {
    let [ia, ib, ic] = tr.v.map(|v| v as usize);
    let (a, b, c) = (pos[ia], pos[ib], pos[ic]);
    let d2 = disp2[ia].max(disp2[ib]).max(disp2[ic]);
    if d2 == 0.0 {
        return true;
    }
    let l0 = (c - b).norm_squared();
    let l1 = (a - c).norm_squared();
    let l2 = (b - a).norm_squared();
    // L² is the middle of the three squared lengths (the longer edge at the vertex
    // opposite the longest).
    let mid = l0.max(l1).min(l0.max(l2)).min(l1.max(l2));
    let (u, v) = (b - a, c - a);
    let det = u.x * v.y - u.y * v.x;
    // Margins: D and the lengths carry a relative rounding of a few ulps (1e-13 of
    // ‖u‖ ‖v‖ ≤ L² covers it), δ a relative 1e-15 (1e-6 covers it with room).
    let delta2 = d2 * (1.0 + 1e-6);
    let m = det - 1e-13 * mid - 4.0 * delta2;
    if m > 0.0 && m * m > 16.0 * delta2 * mid {
        return true;
    }
    // The exact path of the motion.
    let (da, db, dc) = (next[ia] - a, next[ib] - b, next[ic] - c);
    let (du, dv) = (db - da, dc - da);
    let cross = |p: crate::Vector, q: crate::Vector| p.x * q.y - p.y * q.x;
    let lin = cross(u, dv) + cross(du, v);
    let quad = cross(du, dv);
    let scale = (u.norm() + du.norm()) * (v.norm() + dv.norm());
    let eps = 1e-12 * scale;
    if det <= eps || det + lin + quad <= eps {
        return false;
    }
    // An interior minimum at t = −L / 2Q when Q > 0 and 0 < −L < 2Q.
    if quad > 0.0 && lin < 0.0 && -lin < 2.0 * quad {
        return det - lin * lin / (4.0 * quad) > eps;
    }
    true
}
