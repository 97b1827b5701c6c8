//! Bowyer–Watson insertion: the first triangle, the visibility walk that locates a
//! point, and the cavity of the triangles whose circumcircles contain it.

use super::predicates::{in_circle, orient};
use super::{GHOST, Mesh, NEXT, PREV, Tri, Unusable, split};
use crate::Point;

impl Mesh {
    /// Insert every site, in rank order.
    ///
    /// # Errors
    /// [`Unusable::Collinear`] when no site is off the line of the first two,
    /// [`Unusable::Coincident`] for an exact duplicate, [`Unusable::Other`] for a walk or
    /// cavity that does not close.
    pub(super) fn triangulate(&mut self) -> Result<(), Unusable> {
        let n = self.pos.len();
        // A triangulated sphere with n + 1 vertices (the ghost included) has 2n - 2
        // triangles, and each insertion adds exactly two, so the final size is known.
        let cap = 2 * n - 2;
        self.tris.clear();
        self.tris.resize(cap, Tri::default());
        self.spoke.clear();
        self.spoke.resize(n + 1, 0);
        self.motion.free.clear();
        self.out.clear();
        self.out.resize(n, u32::MAX);
        // Cavities are a handful of triangles; room for large ones, so that a new
        // largest cavity does not allocate.
        self.cavity.reserve(64);
        self.boundary.reserve(64);
        self.work.reserve(128);
        // The first triangle: points 0, 1 and the first point off their line.
        let (p0, p1) = (self.pos[0], self.pos[1]);
        if p0 == p1 {
            return Err(Unusable::Coincident(self.robot[0], self.robot[1]));
        }
        let Some(k) = (2..n).find(|&k| orient(p0, p1, self.pos[k]) != 0.0) else {
            return Err(Unusable::Collinear);
        };
        let (a, b) = if orient(p0, p1, self.pos[k]) > 0.0 {
            (0, 1)
        } else {
            (1, 0)
        };
        let c = k as u32;
        self.ntri = 4;
        // Finite [a, b, c]; ghosts [b, a, G], [c, b, G], [a, c, G].
        let tri = |v: [u32; 3], twin: [u32; 3]| Tri { v, twin };
        self.tris[0] = tri([a, b, c], [4, 8, 12]);
        self.tris[1] = tri([b, a, GHOST], [0, 14, 9]);
        self.tris[2] = tri([c, b, GHOST], [1, 6, 13]);
        self.tris[3] = tri([a, c, GHOST], [2, 10, 5]);
        (self.out[a as usize], self.out[b as usize], self.out[k]) = (0, 1, 2);
        let mut last = 0usize;
        for r in 2..n {
            if r == k {
                continue;
            }
            last = self.insert(r as u32, last)?;
        }
        if self.ntri == cap {
            Ok(())
        } else {
            Err(Unusable::Other)
        }
    }

    /// Whether triangle `t` is in conflict with `p`: `p` strictly inside its
    /// circumcircle (for a ghost triangle: strictly outside its hull edge, or on the
    /// edge's line strictly between its ends).
    #[inline(always)]
    fn conflict(&self, t: usize, p: Point) -> bool {
        let tr = &self.tris[t];
        let [u, v, w] = tr.v;
        let (pu, pv) = (self.pos[u as usize], self.pos[v as usize]);
        if w != GHOST {
            return in_circle(pu, pv, self.pos[w as usize], p);
        }
        let o = orient(pu, pv, p);
        if o != 0.0 {
            return o > 0.0;
        }
        // On the hull edge's line: in conflict iff inside the finite neighbour's circle.
        let (f, fk) = split(tr.twin[0]);
        let x = self.tris[f].v[PREV[fk]];
        in_circle(pv, pu, self.pos[x as usize], p)
    }

    /// Locate `p` by a visibility walk from finite triangle `start`: the finite
    /// triangle containing it (possibly on its boundary), or the ghost triangle of a
    /// hull edge it is strictly outside of, and whether it is certainly in conflict
    /// with it (strictly inside, or a ghost). `None` if the walk does not end.
    fn locate(&self, p: Point, start: usize) -> Option<(usize, bool)> {
        let mut t = start;
        for _ in 0..self.ntri + 8 {
            let tr = &self.tris[t];
            let [i0, i1, i2] = tr.v;
            if i2 == GHOST {
                return Some((t, true));
            }
            let (a, b, c) = (
                self.pos[i0 as usize],
                self.pos[i1 as usize],
                self.pos[i2 as usize],
            );
            let mut strict = true;
            let mut exit = usize::MAX;
            // (The edge walked in through, if any, has `p` strictly inside: testing it
            // again is cheaper than a mispredicted branch to skip it.)
            for (k, u, v) in [(0, a, b), (1, b, c), (2, c, a)] {
                let o = orient(u, v, p);
                if o < 0.0 {
                    exit = k;
                    break;
                }
                strict &= o > 0.0;
            }
            if exit == usize::MAX {
                return Some((t, strict));
            }
            t = split(tr.twin[exit]).0;
        }
        None
    }

    /// Insert point `r` by Bowyer–Watson, starting the walk at `last`. Returns a finite
    /// new triangle (the next walk's start).
    ///
    /// # Errors
    /// [`Unusable::Coincident`] for an exact duplicate, [`Unusable::Other`] for a walk or
    /// a cavity that does not close.
    pub(super) fn insert(&mut self, r: u32, last: usize) -> Result<usize, Unusable> {
        let p = self.pos[r as usize];
        let (seed, certain) = self.locate(p, last).ok_or(Unusable::Other)?;
        if !certain && !self.conflict(seed, p) {
            // `p` is a vertex of the triangle that contains it: an exact duplicate.
            let twin = self.tris[seed]
                .v
                .into_iter()
                .find(|&v| v != GHOST && self.pos[v as usize] == p);
            return Err(twin.map_or(Unusable::Other, |v| {
                Unusable::Coincident(self.robot[v as usize], self.robot[r as usize])
            }));
        }
        // The cavity (the triangles whose circumcircle contains `p`) is a triangulated
        // polygon without interior vertices, so its dual graph is a tree: a depth-first
        // search from the seed enters every cavity triangle through exactly one edge and
        // needs no visited marks. (A triangle outside the cavity that borders it along
        // two edges is tested twice, and gives two boundary edges, as it should.)
        self.cavity.clear();
        self.boundary.clear();
        self.work.clear();
        self.cavity.push(seed as u32);
        self.work
            .extend_from_slice(&[(seed as u32, 0), (seed as u32, 1), (seed as u32, 2)]);
        while let Some((t, k)) = self.work.pop() {
            let (t, k) = (t as usize, k as usize);
            let tr = &self.tris[t];
            let o = tr.twin[k];
            let (a, b) = (tr.v[k], tr.v[NEXT[k]]);
            let (u, ku) = split(o);
            if self.conflict(u, p) {
                if self.cavity.len() > self.ntri {
                    return Err(Unusable::Other);
                }
                self.cavity.push(u as u32);
                self.work.push((u as u32, NEXT[ku] as u8));
                self.work.push((u as u32, PREV[ku] as u8));
            } else {
                self.boundary.push((a, b, o));
            }
        }
        // A disk of k triangles has k + 2 boundary edges.
        if self.boundary.len() != self.cavity.len() + 2 {
            return Err(Unusable::Other);
        }
        let ghost_slot = self.pos.len();
        let key = |v: u32| if v == GHOST { ghost_slot } else { v as usize };
        let mut finite = None;
        // The cavity's slots, then two more: freed by removals (an update), else new.
        for _ in 0..2 {
            let t = match self.motion.free.pop() {
                Some(t) => t,
                None if self.ntri < self.tris.len() => {
                    self.ntri += 1;
                    self.ntri as u32 - 1
                }
                None => return Err(Unusable::Other),
            };
            self.cavity.push(t);
        }
        for m in 0..self.boundary.len() {
            let (a, b, o) = self.boundary[m];
            let t = self.cavity[m] as usize;
            // The new triangle (a, b, p), rotated so that a ghost vertex comes last, and
            // the positions of its edges a->b (outer), b->p and p->a.
            let (v, outer, bp, pa) = if b == GHOST {
                ([r, a, GHOST], 1, 2, 0)
            } else if a == GHOST {
                ([b, r, GHOST], 2, 0, 1)
            } else {
                finite = Some(t);
                ([a, b, r], 0, 1, 2)
            };
            let e = 4 * t as u32;
            let tr = &mut self.tris[t];
            tr.v = v;
            tr.twin[outer] = o;
            let (ot, ok) = split(o);
            self.tris[ot].twin[ok] = e + outer as u32;
            self.spoke[key(a)] = e + pa;
            // Outgoing halfedges stay valid through insertions (an update reads them).
            if a != GHOST {
                self.out[a as usize] = e + outer as u32;
            }
            self.out[r as usize] = e + pa;
            // Keep (b, b->p) for the linking pass.
            self.boundary[m] = (b, e + bp, 0);
        }
        for m in 0..self.boundary.len() {
            let (b, bp, _) = self.boundary[m];
            let pb = self.spoke[key(b)];
            let ((t1, k1), (t2, k2)) = (split(bp), split(pb));
            self.tris[t1].twin[k1] = pb;
            self.tris[t2].twin[k2] = bp;
        }
        finite.ok_or(Unusable::Other)
    }
}
