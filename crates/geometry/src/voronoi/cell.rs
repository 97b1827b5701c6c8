//! One robot's certified cell: Q clipped by the bisectors of the robots it knows, nearest
//! first, until the security radius covers every robot it has not heard from.

use super::EdgeSource;
use super::edges::{neighbors_of, touches_boundary};
use crate::clip::{HalfPlane, clip_convex};
use crate::polygon::PolygonView;
use crate::{ConvexPolygon, GeometryError, Point};

/// Reusable scratch space for computing one cell (no allocation once warm).
#[derive(Debug, Default, Clone)]
pub struct CellWorkspace {
    pub(super) vertices: Vec<Point>,
    pub(super) sources: Vec<EdgeSource>,
    pub(super) tmp_vertices: Vec<Point>,
    pub(super) tmp_sources: Vec<EdgeSource>,
    pub(super) values: Vec<f64>,
    pub(super) keys: Vec<u64>,
    pub(super) candidates: Vec<(f64, Point, usize)>,
    pub(super) radius2: f64,
}

impl CellWorkspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    pub(super) fn reset(&mut self, region: &ConvexPolygon, p: Point) {
        // Every list emptied first (candidates left by an error, `clip_candidates`
        // returning early, must not leak into the next cell), then room for cells of
        // high degree, so that a new largest cell does not allocate. (`reserve` counts
        // from the length: with the previous cell's scratch still in `values`, `keys` and
        // the `tmp_` lists it grew them now and then in steady state, `tests/allocations.rs`
        // with blocks of 128 sites.)
        for v in [&mut self.vertices, &mut self.tmp_vertices] {
            v.clear();
        }
        for s in [&mut self.sources, &mut self.tmp_sources] {
            s.clear();
        }
        self.values.clear();
        self.candidates.clear();
        self.keys.clear();
        let room = region.vertices().len() + 64;
        for v in [&mut self.vertices, &mut self.tmp_vertices] {
            v.reserve(room);
        }
        for s in [&mut self.sources, &mut self.tmp_sources] {
            s.reserve(room);
        }
        self.values.reserve(room);
        self.candidates.reserve(64);
        self.keys.reserve(64);
        self.vertices.extend_from_slice(region.vertices());
        self.sources
            .extend((0..region.vertices().len()).map(EdgeSource::Boundary));
        self.radius2 = max_dist2(&self.vertices, p);
    }

    /// Clip by every queued candidate nearer than the security radius, nearest first.
    /// Candidates are ordered by (distance², x, y), which depends on positions only, so
    /// the cell does not depend on how the robots are numbered.
    pub(super) fn clip_candidates(
        &mut self,
        robot: usize,
        p: Point,
        coincident: f64,
        merge: f64,
    ) -> Result<(), GeometryError> {
        // Sort 8-byte keys, not the 32-byte candidates: the bits of d² (non-negative
        // floats order like their bit patterns) with the low bits replaced by the
        // candidate's slot. Distances equal to within 2^(bits-52) relative tie-break
        // by slot, i.e. by gather order, which depends on positions only (rows of
        // buckets in order, bucket contents sorted by position), so the cell does not
        // depend on how the robots are numbered. Any order gives the same cell up to
        // rounding; nearest-first just makes the security radius shrink fastest.
        let len = self.candidates.len();
        let bits = usize::BITS - len.leading_zeros();
        let mask = (1u64 << bits) - 1;
        self.keys.clear();
        self.keys.extend(
            self.candidates
                .iter()
                .enumerate()
                .map(|(slot, c)| (c.0.to_bits() & !mask) | slot as u64),
        );
        let keys = &mut self.keys;
        if keys.len() > SMALL_SORT {
            // Many candidates (a robot that heard from a crowd, a high-degree site):
            // O(k log k), in place. The keys are distinct, so any sort gives one order.
            keys.sort_unstable();
        } else {
            for k in 1..keys.len() {
                let item = keys[k];
                let mut m = k;
                while m > 0 && item < keys[m - 1] {
                    keys[m] = keys[m - 1];
                    m -= 1;
                }
                keys[m] = item;
            }
        }
        let coincident2 = coincident * coincident;
        for k in 0..self.keys.len() {
            let (d2, q, j) = self.candidates[(self.keys[k] & mask) as usize];
            if d2 <= coincident2 {
                return Err(GeometryError::CoincidentGenerators {
                    first: robot.min(j),
                    second: robot.max(j),
                    distance: d2.sqrt(),
                });
            }
            if d2 >= 4.0 * self.radius2 {
                break;
            }
            self.cut(p, q, j, merge);
        }
        self.candidates.clear();
        Ok(())
    }

    /// Clip by the bisector of `p` and generator `j` at `q`.
    #[inline]
    pub(super) fn cut(&mut self, p: Point, q: Point, j: usize, merge: f64) {
        let plane = HalfPlane::bisector(p, q);
        if clip_convex(
            (&self.vertices, &self.sources),
            (&plane, EdgeSource::Generator(j)),
            merge,
            &mut self.values,
            (&mut self.tmp_vertices, &mut self.tmp_sources),
        ) {
            std::mem::swap(&mut self.vertices, &mut self.tmp_vertices);
            std::mem::swap(&mut self.sources, &mut self.tmp_sources);
            self.radius2 = max_dist2(&self.vertices, p);
        }
    }

    /// Clip the cell so far by `plane`, labelling the new edge `label`.
    pub(super) fn clip_by(&mut self, plane: &HalfPlane, label: EdgeSource, merge: f64) {
        if clip_convex(
            (&self.vertices, &self.sources),
            (plane, label),
            merge,
            &mut self.values,
            (&mut self.tmp_vertices, &mut self.tmp_sources),
        ) {
            std::mem::swap(&mut self.vertices, &mut self.tmp_vertices);
            std::mem::swap(&mut self.sources, &mut self.tmp_sources);
        }
    }

    /// Clip by every queued candidate (a site's Delaunay neighbours, which contain all
    /// of its bounded Voronoi neighbours) nearest first, stopping at the security
    /// radius. The order is by (distance², x, y), which depends on positions only.
    /// Coincident candidates have been ruled out by the caller.
    pub(super) fn clip_neighbors(&mut self, p: Point, merge: f64) {
        let c = &mut self.candidates;
        if c.len() > SMALL_SORT {
            // A site of high Delaunay degree (the centre of cocircular sites): O(d log d),
            // in place; (distance², x, y) is a total order on distinct sites, so any sort
            // gives one order.
            c.sort_unstable_by(|a, b| {
                if candidate_before(a, b) {
                    std::cmp::Ordering::Less
                } else {
                    std::cmp::Ordering::Greater
                }
            });
        } else {
            for k in 1..c.len() {
                let item = c[k];
                let mut m = k;
                while m > 0 && candidate_before(&item, &c[m - 1]) {
                    c[m] = c[m - 1];
                    m -= 1;
                }
                c[m] = item;
            }
        }
        for k in 0..self.candidates.len() {
            let (d2, q, j) = self.candidates[k];
            if d2 >= 4.0 * self.radius2 {
                break;
            }
            self.cut(p, q, j, merge);
        }
        self.candidates.clear();
    }

    /// The security radius `2 R_i` of the cell computed so far.
    pub(super) fn security_radius(&self) -> f64 {
        2.0 * self.radius2.sqrt()
    }
}

/// Lists up to this long are sorted by insertion (short, and mostly in order); longer
/// ones by the standard library's in-place unstable sort, so that a site of degree d
/// costs O(d log d), not O(d²).
pub(super) const SMALL_SORT: usize = 32;

/// Whether candidate `a` sorts before `b`: by distance², then position.
#[inline]
fn candidate_before(a: &(f64, Point, usize), b: &(f64, Point, usize)) -> bool {
    a.0.total_cmp(&b.0)
        .then_with(|| a.1.x.total_cmp(&b.1.x))
        .then_with(|| a.1.y.total_cmp(&b.1.y))
        .is_lt()
}

fn max_dist2(vertices: &[Point], p: Point) -> f64 {
    vertices
        .iter()
        .map(|&v| (v - p).norm_squared())
        .fold(0.0, f64::max)
}

/// One robot's bounded Voronoi cell, computed from the robots it knows about, with the
/// certificate that no robot it does not know about can change it.
#[derive(Debug, Clone, PartialEq)]
pub struct VoronoiCell {
    robot: usize,
    position: Point,
    vertices: Vec<Point>,
    sources: Vec<EdgeSource>,
    security_radius: f64,
    edge_tolerance: f64,
}

impl VoronoiCell {
    /// The robot this cell belongs to.
    pub fn robot(&self) -> usize {
        self.robot
    }

    /// The robot's position `p_i` (the generator).
    pub fn position(&self) -> Point {
        self.position
    }

    /// The cell `V_i` as a polygon view (counter-clockwise).
    pub fn polygon(&self) -> PolygonView<'_> {
        PolygonView::new_unchecked(&self.vertices)
    }

    /// What made each edge (edge k runs from vertex k to k + 1).
    pub fn edge_sources(&self) -> &[EdgeSource] {
        &self.sources
    }

    /// `2 R_i`, twice the distance from `p_i` to the cell's farthest vertex. Every robot
    /// nearer than this must have been a candidate for the cell to be exact; robots
    /// farther away cannot cut it.
    pub fn security_radius(&self) -> f64 {
        self.security_radius
    }

    /// The Voronoi neighbours: robots whose bisector contributes an edge of positive
    /// length (longer than `Tolerances::edge_length × scale`), sorted by index.
    pub fn neighbors(&self) -> Vec<usize> {
        let mut out = Vec::new();
        neighbors_of(
            &self.vertices,
            &self.sources,
            self.edge_tolerance,
            &mut out,
            None,
        );
        out
    }

    /// Whether the cell shares a segment of positive length with the boundary of Q.
    pub fn touches_boundary(&self) -> bool {
        touches_boundary(&self.vertices, &self.sources, self.edge_tolerance)
    }
}

/// Robot `robot`'s bounded Voronoi cell from the robots it has heard from.
///
/// `candidates` holds `(index, position)` of other robots, in any order (robot `robot`
/// itself is ignored if present). `unseen_distance` is a lower bound on the distance
/// from `position` to every robot *not* in `candidates` (`f64::INFINITY` if the list is
/// complete). The cell is returned only if it is certified: `security_radius() <=
/// unseen_distance`, so that no unseen robot can cut it. A robot running Cortés et al.'s
/// algorithm widens its communication radius until this holds.
///
/// # Errors
/// [`GeometryError::NonFiniteGenerator`] or [`GeometryError::GeneratorOutside`] for the
/// robot's own position, [`GeometryError::CoincidentGenerators`] for a candidate within
/// `Tolerances::coincident × scale`, and [`GeometryError::NotCertified`] when more robots
/// must be heard from.
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point, voronoi_cell};
/// let q = ConvexPolygon::unit_square();
/// let others = [(1, Point::new(0.75, 0.5))];
/// let cell = voronoi_cell(&q, 0, Point::new(0.25, 0.5), &others, f64::INFINITY).unwrap();
/// assert!((cell.polygon().area() - 0.5).abs() < 1e-15);
/// assert_eq!(cell.neighbors(), vec![1]);
/// ```
pub fn voronoi_cell(
    region: &ConvexPolygon,
    robot: usize,
    position: Point,
    candidates: &[(usize, Point)],
    unseen_distance: f64,
) -> Result<VoronoiCell, GeometryError> {
    let request = CellRequest {
        robot,
        position,
        candidates,
        unseen_distance,
    };
    voronoi_cell_with(region, &request, &mut CellWorkspace::new())
}

/// What robot i knows when it computes its own cell (sec. III): its index and position
/// `p_i`, the robots it has heard from, and a lower bound on the distance to every robot
/// it has not heard from. The arguments of [`voronoi_cell`], as one value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellRequest<'a> {
    /// The robot i whose cell is computed.
    pub robot: usize,
    /// Its position `p_i` (the generator).
    pub position: Point,
    /// `(index, position)` of the robots it has heard from, in any order (robot i
    /// itself is ignored if present).
    pub candidates: &'a [(usize, Point)],
    /// A lower bound on `‖p_j − p_i‖` for every robot j not in `candidates`
    /// (`f64::INFINITY` when the list is complete).
    pub unseen_distance: f64,
}

/// [`voronoi_cell`] with caller-owned scratch space, for a control loop that recomputes
/// the cell every step (no allocation in the clipping once the workspace is warm).
///
/// # Errors
/// As [`voronoi_cell`].
///
/// # Example
/// ```
/// use ladybug_geometry::{CellRequest, CellWorkspace, ConvexPolygon, Point, voronoi_cell_with};
/// let q = ConvexPolygon::unit_square();
/// let mut ws = CellWorkspace::new();
/// let others = [(1, Point::new(0.75, 0.5))];
/// let request = CellRequest {
///     robot: 0,
///     position: Point::new(0.25, 0.5),
///     candidates: &others,
///     unseen_distance: f64::INFINITY,
/// };
/// let cell = voronoi_cell_with(&q, &request, &mut ws).unwrap();
/// assert!((cell.polygon().area() - 0.5).abs() < 1e-15);
/// ```
pub fn voronoi_cell_with(
    region: &ConvexPolygon,
    request: &CellRequest<'_>,
    ws: &mut CellWorkspace,
) -> Result<VoronoiCell, GeometryError> {
    let &CellRequest {
        robot,
        position,
        candidates,
        unseen_distance,
    } = request;
    check_generator(region, robot, position)?;
    let tol = region.tolerances();
    let scale = region.scale();
    ws.reset(region, position);
    ws.candidates.clear();
    for &(j, q) in candidates {
        if j == robot {
            continue;
        }
        if !(q.x.is_finite() && q.y.is_finite()) {
            return Err(GeometryError::NonFiniteGenerator {
                index: j,
                x: q.x,
                y: q.y,
            });
        }
        ws.candidates.push(((q - position).norm_squared(), q, j));
    }
    ws.clip_candidates(
        robot,
        position,
        tol.coincident * scale,
        tol.vertex_merge * scale,
    )?;
    let security_radius = ws.security_radius();
    if security_radius > unseen_distance {
        return Err(GeometryError::NotCertified {
            robot,
            security_radius,
            unseen_distance,
        });
    }
    Ok(VoronoiCell {
        robot,
        position,
        vertices: ws.vertices.clone(),
        sources: ws.sources.clone(),
        security_radius,
        edge_tolerance: tol.edge_length * scale,
    })
}

pub(super) fn check_generator(
    region: &ConvexPolygon,
    index: usize,
    p: Point,
) -> Result<(), GeometryError> {
    if !(p.x.is_finite() && p.y.is_finite()) {
        return Err(GeometryError::NonFiniteGenerator {
            index,
            x: p.x,
            y: p.y,
        });
    }
    let sd = region.signed_distance(p);
    if sd < -region.boundary_tolerance() {
        return Err(GeometryError::GeneratorOutside {
            index,
            x: p.x,
            y: p.y,
            distance: -sd,
        });
    }
    Ok(())
}
