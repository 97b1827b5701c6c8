//! The Delaunay route of the partition: cells read off the fans of circumcentres, hull
//! cells closed by their Voronoi rays, and Q clipped by the Delaunay neighbours where
//! neither is certainly exact.

use super::EdgeSource;
use super::block::CellBlock;
use super::cell::CellWorkspace;
use super::partition::VoronoiPartition;
use crate::delaunay::{Fan, Mesh};
use crate::{ConvexPolygon, Point, Vector};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// Sites per block of the cell pass (fixed: the same blocks, and results, for any thread
/// count). Small enough that the blocks balance on two threads: with 512, a 1000-site
/// partition had two blocks, one per thread, and the thread with the cheaper one waited
/// for the other (`docs/performance.md`, fourteenth and sixteenth sessions).
pub(super) const SITES_PER_BLOCK: usize = 128;

/// From this many blocks (513 sites), and inside rayon's pool ([`crate::outside_pool`]),
/// the cell pass splits: it pays from there with the workers kept awake (measured with
/// blocks of 512, from two blocks).
pub(super) const PARALLEL_MIN_BLOCKS: usize = 5;

/// What every cell of the Delaunay route is computed from.
struct MeshCells<'a> {
    mesh: &'a Mesh,
    region: &'a ConvexPolygon,
    /// The vertex merge distance, and its square.
    merge: f64,
    merge2: f64,
    edge_tol: f64,
}

/// The edge label of the truncating chord of [`hull_fan`] (never a real edge of Q).
const CHORD: EdgeSource = EdgeSource::Boundary(usize::MAX);

/// A hull site's cell as its fan clipped by Q: the finite circumcentres (counter-
/// clockwise from the triangle on the next hull edge to the one on the previous), closed
/// by the two Voronoi rays (perpendicular to the hull edges, outwards) cut off far
/// beyond Q by a chord. Used only when it is certainly exact: every circumcentre near Q,
/// the polygon convex and Q entirely on the inner side of the chord; otherwise (and if
/// anything of the chord survived) `false`, and the caller clips Q by the bisectors.
/// The cell is left in `ws.vertices`/`ws.sources`.
fn hull_fan(
    cx: &MeshCells<'_>,
    ring: &[(Point, usize)],
    fan: &Fan,
    p: Point,
    ws: &mut CellWorkspace,
) -> bool {
    let MeshCells {
        mesh,
        region,
        merge,
        merge2,
        ..
    } = *cx;
    let m = ring.len();
    let g = fan.ghost_at;
    if g >= m || m < 2 {
        return false;
    }
    // Finite entries from g + 1 to g - 1 (cyclic); the ring's labels are ranks.
    let before = if g == 0 { m - 1 } else { g - 1 };
    let after = if g + 1 == m { 0 } else { g + 1 };
    let (p_rank_u, w_rank) = (ring[before].1, ring[g].1);
    let (c_u, c_w) = (ring[before].0, ring[after].0);
    let (u, w) = (mesh.pos[p_rank_u], mesh.pos[w_rank]);
    let outward = |a: Point, b: Point| {
        let d = b - a;
        Vector::new(d.y, -d.x) / d.norm()
    };
    let (n_u, n_w) = (outward(u, p), outward(p, w));
    // The exterior angle at p is at most 120 degrees: the chord then lies far out.
    if n_u.dot(&n_w) < -0.5 {
        return false;
    }
    let reach = 16.0 * region.scale();
    let (f1, f2) = (c_u + n_u * reach, c_w + n_w * reach);
    let cross = |a: Vector, b: Vector| a.x * b.y - a.y * b.x;
    let chord = f2 - f1;
    if cross(f1 - c_u, chord) <= 0.0
        || cross(chord, c_w - f2) <= 0.0
        || region
            .vertices()
            .iter()
            .any(|&v| cross(chord, v - f1) <= 0.0)
    {
        return false;
    }
    ws.vertices.clear();
    ws.sources.clear();
    let mut last = Point::new(f64::NAN, f64::NAN);
    for idx in 1..m {
        let k = (g + idx) % m;
        let (c, rj) = ring[k];
        // Centres within the merge distance (nearly cocircular sites): the rays would
        // start from a merged vertex, off their bisectors by up to the merge distance,
        // and disagree with the neighbours' cells by that much along their whole
        // length. Clipping by the bisectors places those edges exactly.
        if (c - last).norm_squared() <= merge2 {
            return false;
        }
        ws.vertices.push(c);
        ws.sources.push(EdgeSource::Generator(mesh.robot[rj]));
        last = c;
    }
    ws.vertices.push(f1);
    ws.sources.push(CHORD);
    ws.vertices.push(f2);
    ws.sources.push(EdgeSource::Generator(mesh.robot[w_rank]));
    for (k, plane) in mesh.planes.iter().enumerate() {
        ws.clip_by(plane, EdgeSource::Boundary(k), merge);
    }
    ws.vertices.len() >= 3 && !ws.sources.contains(&CHORD)
}

/// Append the fan of circumcentres `ring` (counter-clockwise; edge k, to the next
/// centre, lies on the bisector with the site of rank `ring[k].1`, generator
/// `robot[ring[k].1]`) as a cell, merging centres
/// closer than `merge2.sqrt()` as the clipper does (the surviving vertex takes the later
/// edge's label). The cell starts at its lexicographically smallest centre, `ring[k0]`
/// (backed up to the first of a run of equal ones), so that it depends on positions
/// only, not on where the walk began. Returns `false`, appending nothing, if fewer than three vertices remain.
fn emit_fan(
    ring: &[(Point, usize)],
    mut k0: usize,
    robot: &[usize],
    merge2: f64,
    vertices: &mut Vec<Point>,
    sources: &mut Vec<EdgeSource>,
) -> bool {
    let m = ring.len();
    if m < 3 {
        return false;
    }
    let lex = |a: Point, b: Point| a.x.total_cmp(&b.x).then_with(|| a.y.total_cmp(&b.y));
    let best = ring[k0].0;
    // Back up to the start of a run of centres equal to the smallest.
    for _ in 1..m {
        let prev = if k0 == 0 { m - 1 } else { k0 - 1 };
        if lex(ring[prev].0, best).is_ne() {
            break;
        }
        k0 = prev;
    }
    let start = vertices.len();
    let mut last = Point::new(f64::NAN, f64::NAN);
    for idx in 0..m {
        let k = if k0 + idx < m { k0 + idx } else { k0 + idx - m };
        let (c, rj) = ring[k];
        let label = EdgeSource::Generator(robot[rj]);
        // (NaN for the first vertex: the comparison is false.)
        if (c - last).norm_squared() <= merge2 {
            *sources.last_mut().expect("a vertex was pushed") = label;
            continue;
        }
        vertices.push(c);
        sources.push(label);
        last = c;
    }
    // A last vertex that duplicates the first is dropped with its (degenerate) edge.
    while vertices.len() > start + 1
        && (vertices[vertices.len() - 1] - vertices[start]).norm_squared() <= merge2
    {
        vertices.pop();
        sources.pop();
    }
    if vertices.len() < start + 3 {
        vertices.truncate(start);
        sources.truncate(start);
        return false;
    }
    true
}

impl MeshCells<'_> {
    /// The cells of the sites of ranks `ranks` into `block`, in rank order. Returns
    /// `false` if the mesh turns out inconsistent.
    fn block(&self, block: &mut CellBlock, ranks: Range<usize>) -> bool {
        let (mesh, merge, merge2) = (self.mesh, self.merge, self.merge2);
        let limit = mesh.centres.len();
        for r in ranks {
            let (p, i) = (mesh.pos[r], mesh.robot[r]);
            block.ring.clear();
            let Some(fan) = mesh.fan(r, &mut block.ring, limit) else {
                return false;
            };
            if !fan.embedded {
                return false;
            }
            let CellBlock {
                vertices,
                sources,
                work: ws,
                ring,
                ..
            } = block;
            let start = vertices.len();
            let mut done = false;
            let mut touches = true;
            if !fan.on_hull && fan.outside == 0 {
                done = emit_fan(ring, fan.smallest, &mesh.robot, merge2, vertices, sources);
                touches = !done;
            } else if !fan.on_hull && fan.all_near {
                ws.vertices.clear();
                ws.sources.clear();
                if emit_fan(
                    ring,
                    fan.smallest,
                    &mesh.robot,
                    merge2,
                    &mut ws.vertices,
                    &mut ws.sources,
                ) {
                    // Only the edges of Q that some centre is not inside of can cut.
                    for (k, plane) in mesh.planes.iter().enumerate() {
                        if fan.outside == u32::MAX || fan.outside & (1 << (k & 31)) != 0 {
                            ws.clip_by(plane, EdgeSource::Boundary(k), merge);
                        }
                    }
                    if ws.vertices.len() >= 3 {
                        vertices.extend_from_slice(&ws.vertices);
                        sources.extend_from_slice(&ws.sources);
                        done = true;
                    }
                }
            }
            if !done && fan.on_hull && fan.all_near {
                done = hull_fan(self, ring, &fan, p, ws);
                if done {
                    vertices.extend_from_slice(&ws.vertices);
                    sources.extend_from_slice(&ws.sources);
                }
            }
            if !done {
                ws.reset(self.region, p);
                for &(_, rj) in ring.iter() {
                    let q = mesh.pos[rj];
                    ws.candidates
                        .push(((q - p).norm_squared(), q, mesh.robot[rj]));
                }
                ws.clip_neighbors(p, merge);
                vertices.extend_from_slice(&ws.vertices);
                sources.extend_from_slice(&ws.sources);
            }
            block.finish_cell(i, start, self.edge_tol, true, touches);
        }
        true
    }
}

impl VoronoiPartition {
    /// The Delaunay route (see [`crate::delaunay`]). A site's cell is
    /// - interior, every circumcentre inside Q: the fan of its circumcentres;
    /// - interior, every circumcentre within `scale` of Q's bounding box (so accurate):
    ///   the fan clipped by Q's edges;
    /// - otherwise (on the hull, or a sliver's far circumcentre): Q clipped by the
    ///   bisectors of its Delaunay neighbours.
    ///
    /// Sites are taken in rank (Hilbert) order, in blocks of [`SITES_PER_BLOCK`]
    /// consecutive ranks, so that consecutive sites, their triangles and their cells are
    /// near each other in memory; blocks are computed in parallel (each cell depends on
    /// the mesh only). Returns `false` (output incomplete) if the mesh turns out
    /// inconsistent, or a fan is not embedded (a carried triangulation's safety net).
    pub(super) fn cells_from_mesh(
        &mut self,
        region: &ConvexPolygon,
        merge: f64,
        edge_tol: f64,
    ) -> bool {
        let n = self.generators.len();
        let blocks = n.div_ceil(SITES_PER_BLOCK);
        self.use_blocks(blocks, SITES_PER_BLOCK.min(n), region.vertices().len());
        let cx = MeshCells {
            mesh: &self.mesh,
            region,
            merge,
            merge2: merge * merge,
            edge_tol,
        };
        let ranks = |c: usize| c * SITES_PER_BLOCK..((c + 1) * SITES_PER_BLOCK).min(n);
        let blocks = &mut self.blocks[..blocks];
        if blocks.len() < PARALLEL_MIN_BLOCKS || crate::outside_pool() {
            blocks
                .iter_mut()
                .enumerate()
                .all(|(c, block)| cx.block(block, ranks(c)))
        } else {
            // Blocks taken by whichever thread is free (`for_each_dynamic`: no thread
            // asleep in a join at the pass's end); after a failure the rest are skipped.
            let complete = AtomicBool::new(true);
            crate::for_each_dynamic(blocks.iter_mut().enumerate(), |(c, block)| {
                if complete.load(Ordering::Relaxed) && !cx.block(block, ranks(c)) {
                    complete.store(false, Ordering::Relaxed);
                }
            });
            complete.into_inner()
        }
    }
}
