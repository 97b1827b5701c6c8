//! Removing a vertex from the triangulation (at positions where it is valid), for the
//! update: the triangles around the vertex are replaced by a triangulation of the hole.
//!
//! - An interior vertex p: its link (the ring of its neighbours, counter-clockwise) is a
//!   polygon star-shaped from p. It is cut into triangles by ears: a link vertex whose
//!   ear triangle is strictly counter-clockwise, with p not strictly inside it. Such an
//!   ear lies in the two triangles of p around it, so it contains no other vertex and the
//!   rest stays star-shaped from p. (Ears with p strictly outside are taken first; p on
//!   the ear's diagonal only where no other is left, as in a lattice.)
//! - A hull vertex p: its neighbours from one hull neighbour to the other form a chain,
//!   ordered by angle around p. The new hull there is the chain's convex hull, found by
//!   a Graham scan along the chain; every vertex it pops leaves a triangle in the pocket
//!   between the chain and the new hull, and the new hull edges get ghost triangles.
//!
//! Every triangle made is checked counter-clockwise by the exact orientation test. The
//! hole of a vertex of degree d holds d triangles and is filled with d − 2: the first
//! slots are reused, the last two freed (marked [`DEAD`]) for the insertions to come.

use super::predicates::orient;
use super::update::DEAD;
use super::{GHOST, Mesh, NEXT, PREV, Tri, Unusable, split};

impl Mesh {
    /// Remove vertex `r` (see the module documentation).
    ///
    /// # Errors
    /// [`Unusable::Other`] if its star cannot be walked or no ear is found (the caller
    /// then rebuilds).
    pub(super) fn remove_vertex(&mut self, r: u32) -> Result<(), Unusable> {
        self.walk_star(r)?;
        let ghost_at = self.motion.link.iter().position(|&(v, _)| v == GHOST);
        let hint = self
            .motion
            .link
            .iter()
            .map(|&(v, _)| v)
            .find(|&v| v != GHOST && !self.is_suspect(v));
        self.set_hint(r, hint.unwrap_or(GHOST));
        match ghost_at {
            None => self.fill_interior_hole(r)?,
            Some(g) => self.fill_hull_hole(g)?,
        }
        // The star's slots not reused are freed.
        let used = self.motion.fresh_in_hole;
        for k in used..self.motion.star.len() {
            let t = self.motion.star[k];
            self.tris[t as usize].v = DEAD;
            self.motion.free.push(t);
        }
        Ok(())
    }

    /// The star of `r`: `motion.link` gets its link, counter-clockwise, as (vertex,
    /// halfedge on the far side of the link edge from this vertex to the next), and
    /// `motion.star` the triangles around it.
    fn walk_star(&mut self, r: u32) -> Result<(), Unusable> {
        let m = &mut self.motion;
        m.link.clear();
        m.star.clear();
        let e0 = self.out[r as usize];
        let mut e = e0;
        for _ in 0..self.ntri {
            let (t, k) = split(e);
            let tr = self.tris[t];
            if tr.v == DEAD || tr.v[k] != r {
                return Err(Unusable::Other);
            }
            // The triangle is (r, a, b) counter-clockwise, a = v[k + 1], b = v[k + 2];
            // the link edge a -> b is its edge k + 1.
            m.link.push((tr.v[NEXT[k]], tr.twin[NEXT[k]]));
            m.star.push(t as u32);
            e = tr.twin[PREV[k]];
            if e == e0 {
                return Ok(());
            }
        }
        Err(Unusable::Other)
    }

    /// The next slot for a triangle of the hole: the star's own first.
    fn hole_slot(&mut self) -> Result<usize, Unusable> {
        let m = &mut self.motion;
        let k = m.fresh_in_hole;
        let t = *m.star.get(k).ok_or(Unusable::Other)?;
        m.fresh_in_hole += 1;
        m.fresh.push(t);
        Ok(t as usize)
    }

    /// Write triangle `v` (counter-clockwise, a ghost last) with the far halfedges
    /// `twin` into slot t, link the far sides back, and point the vertices' outgoing
    /// halfedges at it. `twin[k] == GHOST` leaves edge k to be linked later.
    fn put(&mut self, t: usize, v: [u32; 3], twin: [u32; 3]) {
        self.tris[t] = Tri { v, twin };
        for k in 0..3 {
            if twin[k] != GHOST {
                let (ot, ok) = split(twin[k]);
                self.tris[ot].twin[ok] = 4 * t as u32 + k as u32;
            }
            if v[k] != GHOST {
                self.out[v[k] as usize] = 4 * t as u32 + k as u32;
            }
        }
    }

    /// Ear-cut the link polygon of interior vertex `r`.
    fn fill_interior_hole(&mut self, r: u32) -> Result<(), Unusable> {
        let p = self.pos[r as usize];
        self.motion.fresh_in_hole = 0;
        // (vertex, far halfedge of the polygon edge from it to the next)
        let mut poly = std::mem::take(&mut self.motion.poly);
        poly.clear();
        poly.extend_from_slice(&self.motion.link);
        let result = (|| {
            while poly.len() > 3 {
                let len = poly.len();
                let ear = |strict: bool| {
                    (0..len).find(|&j| {
                        let (a, b, c) = (
                            poly[(j + len - 1) % len].0,
                            poly[j].0,
                            poly[(j + 1) % len].0,
                        );
                        let (pa, pb, pc) = (
                            self.pos[a as usize],
                            self.pos[b as usize],
                            self.pos[c as usize],
                        );
                        let side = orient(pa, pc, p);
                        orient(pa, pb, pc) > 0.0 && if strict { side > 0.0 } else { side >= 0.0 }
                    })
                };
                let j = ear(true).or_else(|| ear(false)).ok_or(Unusable::Other)?;
                let i = (j + len - 1) % len;
                let (a, ha) = poly[i];
                let (b, hb) = poly[j];
                let c = poly[(j + 1) % len].0;
                let t = self.hole_slot()?;
                // Edges a -> b (far ha), b -> c (far hb), c -> a (the rest, later).
                self.put(t, [a, b, c], [ha, hb, GHOST]);
                poly[i].1 = 4 * t as u32 + 2;
                poly.remove(j);
            }
            let t = self.hole_slot()?;
            let ([a, ha], [b, hb], [c, hc]) = (
                [poly[0].0, poly[0].1],
                [poly[1].0, poly[1].1],
                [poly[2].0, poly[2].1],
            );
            if orient(
                self.pos[a as usize],
                self.pos[b as usize],
                self.pos[c as usize],
            ) <= 0.0
            {
                return Err(Unusable::Other);
            }
            self.put(t, [a, b, c], [ha, hb, hc]);
            Ok(())
        })();
        self.motion.poly = poly;
        result
    }

    /// Close the hole of a hull vertex whose link has the ghost at position `g`.
    fn fill_hull_hole(&mut self, g: usize) -> Result<(), Unusable> {
        self.motion.fresh_in_hole = 0;
        let link = std::mem::take(&mut self.motion.link);
        let d = link.len();
        // The chain c_0 .. c_m: the link after the ghost, up to the entry before it.
        let chain = |i: usize| link[(g + 1 + i) % d];
        let m = d - 2;
        // Far halfedges of the ghost edges G -> c_0 and c_m -> G.
        let (g_c0, cm_g) = (link[g].1, link[(g + d - 1) % d].1);
        let mut stack = std::mem::take(&mut self.motion.poly);
        stack.clear();
        // (vertex, far halfedge of the edge from the previous stack vertex to it)
        stack.push((chain(0).0, GHOST));
        let result = (|| {
            for i in 1..=m {
                let ci = chain(i).0;
                // The far side of the chain edge c_{i-1} -> c_i.
                let mut h = chain(i - 1).1;
                while stack.len() >= 2 {
                    let (top, h_top) = stack[stack.len() - 1];
                    let prev = stack[stack.len() - 2].0;
                    let turn = orient(
                        self.pos[prev as usize],
                        self.pos[top as usize],
                        self.pos[ci as usize],
                    );
                    if turn <= 0.0 {
                        break;
                    }
                    // A dent: the pocket triangle (prev, top, c_i).
                    stack.pop();
                    let t = self.hole_slot()?;
                    self.put(t, [prev, top, ci], [h_top, h, GHOST]);
                    h = 4 * t as u32 + 2;
                }
                stack.push((ci, h));
            }
            // Ghost triangles on the new hull edges s_k -> s_{k+1}.
            let first = self.motion.fresh.len();
            for k in 0..stack.len() - 1 {
                let t = self.hole_slot()?;
                let (a, b) = (stack[k].0, stack[k + 1].0);
                self.put(t, [a, b, GHOST], [stack[k + 1].1, GHOST, GHOST]);
            }
            // Link the ghost edges: consecutive ghosts, and the ends to the old ghosts.
            let ghosts = self.motion.fresh.len() - first;
            for k in 0..ghosts {
                let t = self.motion.fresh[first + k] as usize;
                let before = if k == 0 {
                    g_c0
                } else {
                    4 * self.motion.fresh[first + k - 1] + 1
                };
                let after = if k + 1 == ghosts {
                    cm_g
                } else {
                    4 * self.motion.fresh[first + k + 1] + 2
                };
                // Edge 2 (G -> s_k) faces the previous ghost's edge 1, edge 1 the next's 2.
                self.tris[t].twin[2] = before;
                self.tris[t].twin[1] = after;
                for (own, far) in [(4 * t as u32 + 2, before), (4 * t as u32 + 1, after)] {
                    let (ot, ok) = split(far);
                    self.tris[ot].twin[ok] = own;
                }
            }
            Ok(())
        })();
        self.motion.poly = stack;
        self.motion.link = link;
        result
    }
}
