//! The validated convex polygon and its measures.

use crate::clip::{HalfPlane, clip_convex};
use crate::{GeometryError, Point, Tolerances, Vector};

/// `a × b`, the z component of the cross product.
#[inline]
pub(crate) fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Width or height of the bounding box, whichever is larger; the length scale that
/// every relative tolerance is multiplied by.
pub(crate) fn scale_of(vertices: &[Point]) -> f64 {
    let (lo, hi) = bounding_box(vertices);
    (hi.x - lo.x).max(hi.y - lo.y)
}

pub(crate) fn bounding_box(vertices: &[Point]) -> (Point, Point) {
    let mut lo = vertices[0];
    let mut hi = vertices[0];
    for v in vertices {
        lo.x = lo.x.min(v.x);
        lo.y = lo.y.min(v.y);
        hi.x = hi.x.max(v.x);
        hi.y = hi.y.max(v.y);
    }
    (lo, hi)
}

/// A borrowed view of a convex polygon's counter-clockwise vertices.
///
/// It can only be made from a [`ConvexPolygon`] or a cell of a
/// [`VoronoiPartition`](crate::VoronoiPartition), so the vertices are known to be
/// counter-clockwise and convex (cells may carry edges as short as the merge
/// tolerance and vertices collinear to rounding; every measure here is exact for them).
/// It is what the quadrature crate integrates over.
#[derive(Debug, Clone, Copy)]
pub struct PolygonView<'a> {
    vertices: &'a [Point],
}

impl<'a> PolygonView<'a> {
    pub(crate) fn new_unchecked(vertices: &'a [Point]) -> Self {
        debug_assert!(vertices.len() >= 3);
        Self { vertices }
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &'a [Point] {
        self.vertices
    }

    /// Area by the shoelace formula, `A = 1/2 Σ_k (v_k - v_0) × (v_{k+1} - v_0)`.
    /// The origin is shifted to `v_0` so that far-from-origin polygons keep their digits.
    pub fn area(&self) -> f64 {
        let v = self.vertices;
        let o = v[0];
        let mut twice = 0.0;
        for k in 1..v.len() - 1 {
            twice += cross(v[k] - o, v[k + 1] - o);
        }
        0.5 * twice
    }

    /// Area centroid `(1/A) ∫_P q dq`, from the fan of triangles at `v_0`.
    pub fn centroid(&self) -> Point {
        let v = self.vertices;
        let o = v[0];
        let mut twice_area = 0.0;
        let mut acc = Vector::zeros();
        for k in 1..v.len() - 1 {
            let a = v[k] - o;
            let b = v[k + 1] - o;
            let w = cross(a, b);
            twice_area += w;
            acc += (a + b) * w;
        }
        o + acc / (3.0 * twice_area)
    }

    /// Signed distance from `p` to the boundary: positive inside, negative outside.
    ///
    /// Inside a convex polygon the distance to the boundary is the smallest distance
    /// to an edge's supporting line; outside it is the distance to the closest point.
    pub fn signed_distance(&self, p: Point) -> f64 {
        let mut min_line = f64::INFINITY;
        for (a, d) in edges(self.vertices) {
            let len = d.norm();
            if len == 0.0 {
                continue;
            }
            min_line = min_line.min(cross(d, p - a) / len);
        }
        if min_line >= 0.0 {
            min_line
        } else {
            -(p - self.closest_point(p)).norm()
        }
    }

    /// Distance from `p` to the boundary (whether `p` is inside or outside).
    pub fn distance_to_boundary(&self, p: Point) -> f64 {
        self.signed_distance(p).abs()
    }

    /// The point of the polygon closest to `p` (the Euclidean projection onto the
    /// polygon): `p` itself when `p` is inside, otherwise the closest point of the
    /// closest edge.
    pub fn closest_point(&self, p: Point) -> Point {
        let v = self.vertices;
        if inside_every_line(v, p) {
            return p;
        }
        let mut best = v[0];
        let mut best_d2 = f64::INFINITY;
        for (a, d) in edges(v) {
            let len2 = d.norm_squared();
            let t = if len2 > 0.0 {
                ((p - a).dot(&d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = a + d * t;
            let d2 = (p - q).norm_squared();
            if d2 < best_d2 {
                best_d2 = d2;
                best = q;
            }
        }
        best
    }

    /// Largest distance from `p` to a vertex: the radius of the smallest disc centred
    /// at `p` that holds the polygon.
    pub fn max_distance_from(&self, p: Point) -> f64 {
        self.vertices
            .iter()
            .map(|&v| (v - p).norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
    }
}

/// A convex polygon with finite vertices, stored counter-clockwise, strictly convex
/// (no repeated and no collinear vertices), with at least 3 vertices and positive area.
///
/// # Construction
/// [`ConvexPolygon::new`] (or `TryFrom<Vec<Point>>`) validates the vertices *in the
/// order given* (either orientation: clockwise input is reversed). Repeated vertices
/// (closer than `Tolerances::vertex_merge × scale`) and collinear vertices are removed
/// first; what remains must turn left at every vertex exactly once around.
///
/// # Errors
/// [`GeometryError::NonFiniteVertex`], [`GeometryError::TooFewVertices`],
/// [`GeometryError::ZeroArea`], [`GeometryError::SelfIntersecting`] (the boundary crosses
/// itself, e.g. a bow-tie or a pentagram) or [`GeometryError::NotConvex`] (a reflex
/// vertex or a spike that doubles back).
///
/// # Example
/// ```
/// use ladybug_geometry::{ConvexPolygon, Point};
/// // Clockwise, with a repeated and a collinear vertex: all cleaned up.
/// let q = ConvexPolygon::new(&[
///     Point::new(0.0, 0.0), Point::new(0.0, 1.0), Point::new(1.0, 1.0),
///     Point::new(1.0, 1.0), Point::new(1.0, 0.5), Point::new(1.0, 0.0),
/// ]).unwrap();
/// assert_eq!(q.vertices().len(), 4);
/// assert!((q.area() - 1.0).abs() < 1e-15);
/// // A bow-tie is rejected with a reason.
/// let bad = ConvexPolygon::new(&[
///     Point::new(0.0, 0.0), Point::new(1.0, 1.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0),
/// ]);
/// assert!(bad.is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Point>,
    scale: f64,
    tolerances: Tolerances,
}

impl TryFrom<Vec<Point>> for ConvexPolygon {
    type Error = GeometryError;
    fn try_from(vertices: Vec<Point>) -> Result<Self, Self::Error> {
        Self::new(&vertices)
    }
}

impl ConvexPolygon {
    /// Validate `vertices` with the default [`Tolerances`]. See the type's documentation.
    pub fn new(vertices: &[Point]) -> Result<Self, GeometryError> {
        Self::new_with(vertices, Tolerances::default())
    }

    /// The axis-aligned rectangle `[x0, x1] × [y0, y1]`.
    ///
    /// # Errors
    /// As [`ConvexPolygon::new`]: non-finite or degenerate bounds are rejected.
    pub fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Result<Self, GeometryError> {
        Self::new(&[
            Point::new(x0, y0),
            Point::new(x1, y0),
            Point::new(x1, y1),
            Point::new(x0, y1),
        ])
    }

    /// The unit square `[0, 1]²`, the paper's region Q.
    pub fn unit_square() -> Self {
        Self::rectangle(0.0, 0.0, 1.0, 1.0).expect("the unit square is a valid polygon")
    }

    /// Validate `vertices` with the given tolerances. See the type's documentation.
    pub fn new_with(vertices: &[Point], tolerances: Tolerances) -> Result<Self, GeometryError> {
        for (index, v) in vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite()) {
                return Err(GeometryError::NonFiniteVertex {
                    index,
                    x: v.x,
                    y: v.y,
                });
            }
        }
        if vertices.len() < 3 {
            return Err(GeometryError::TooFewVertices {
                count: vertices.len(),
            });
        }
        let scale = scale_of(vertices);
        if scale == 0.0 {
            return Err(GeometryError::ZeroArea { area: 0.0 });
        }
        let merge = tolerances.vertex_merge * scale;
        // 1. Drop repeated vertices (cyclically), remembering input indices.
        let mut pts: Vec<(Point, usize)> = Vec::with_capacity(vertices.len());
        for (i, &v) in vertices.iter().enumerate() {
            if pts.last().is_none_or(|&(u, _)| (v - u).norm() > merge) {
                pts.push((v, i));
            }
        }
        while pts.len() > 1 && (pts[0].0 - pts[pts.len() - 1].0).norm() <= merge {
            pts.pop();
        }
        if pts.len() < 3 {
            return Err(GeometryError::TooFewVertices { count: pts.len() });
        }
        // 2. Orientation and area.
        let o = pts[0].0;
        let mut twice = 0.0;
        for k in 1..pts.len() - 1 {
            twice += cross(pts[k].0 - o, pts[k + 1].0 - o);
        }
        let area = 0.5 * twice;
        if area.abs() <= tolerances.area * scale * scale {
            if let Some((first, second)) = first_crossing(&pts) {
                return Err(GeometryError::SelfIntersecting { first, second });
            }
            return Err(GeometryError::ZeroArea { area: area.abs() });
        }
        if area < 0.0 {
            pts.reverse();
        }
        // 3. Remove collinear vertices until none is left; reject spikes.
        loop {
            let n = pts.len();
            if n < 3 {
                return Err(GeometryError::TooFewVertices { count: n });
            }
            let mut removed = false;
            let mut kept: Vec<(Point, usize)> = Vec::with_capacity(n);
            for k in 0..n {
                let prev = kept.last().map_or(pts[(k + n - 1) % n].0, |&(p, _)| p);
                let (cur, idx) = pts[k];
                let next = pts[(k + 1) % n].0;
                let a = cur - prev;
                let b = next - cur;
                let c = cross(a, b);
                if c.abs() <= tolerances.collinear * a.norm() * b.norm() {
                    if a.dot(&b) < 0.0 {
                        return Err(GeometryError::NotConvex {
                            vertex: idx,
                            x: cur.x,
                            y: cur.y,
                        });
                    }
                    removed = true;
                } else {
                    kept.push((cur, idx));
                }
            }
            pts = kept;
            if !removed {
                break;
            }
        }
        // 4. Every turn must be a strict left turn, and the boundary must wind once.
        let n = pts.len();
        let mut turning = 0.0;
        for k in 0..n {
            let prev = pts[(k + n - 1) % n].0;
            let (cur, idx) = pts[k];
            let next = pts[(k + 1) % n].0;
            let a = cur - prev;
            let b = next - cur;
            let c = cross(a, b);
            if c < 0.0 {
                if let Some((first, second)) = first_crossing(&pts) {
                    return Err(GeometryError::SelfIntersecting { first, second });
                }
                return Err(GeometryError::NotConvex {
                    vertex: idx,
                    x: cur.x,
                    y: cur.y,
                });
            }
            turning += c.atan2(a.dot(&b));
        }
        if turning > 3.0 * std::f64::consts::PI {
            let (first, second) = first_crossing(&pts).unwrap_or((pts[0].1, pts[1].1));
            return Err(GeometryError::SelfIntersecting { first, second });
        }
        let vertices: Vec<Point> = pts.into_iter().map(|(p, _)| p).collect();
        let scale = scale_of(&vertices);
        Ok(Self {
            vertices,
            scale,
            tolerances,
        })
    }

    /// The polygon as a borrowed view (what the quadrature crate integrates over).
    pub fn view(&self) -> PolygonView<'_> {
        PolygonView::new_unchecked(&self.vertices)
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// The tolerances this polygon was validated with (and that relative tests on it use).
    pub fn tolerances(&self) -> &Tolerances {
        &self.tolerances
    }

    /// The length scale: `max(width, height)` of the bounding box.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The axis-aligned bounding box as (lower-left, upper-right).
    pub fn bounding_box(&self) -> (Point, Point) {
        bounding_box(&self.vertices)
    }

    /// Area `A = ∫_P dq` (shoelace formula).
    pub fn area(&self) -> f64 {
        self.view().area()
    }

    /// Area centroid `(1/A) ∫_P q dq`.
    pub fn centroid(&self) -> Point {
        self.view().centroid()
    }

    /// Whether `p` is in the closed polygon, counting points within
    /// `Tolerances::boundary × scale` outside the boundary as inside.
    pub fn contains(&self, p: Point) -> bool {
        // (Most calls: a robot inside Q, known without the distance's roots and divisions.)
        inside_every_line(self.vertices(), p)
            || self.signed_distance(p) >= -self.boundary_tolerance()
    }

    /// Whether `p` lies within `Tolerances::boundary × scale` of the boundary (either side).
    pub fn on_boundary(&self, p: Point) -> bool {
        // (Most calls: a robot well inside Q, known without the distance's roots and
        // divisions.)
        let tol = self.boundary_tolerance();
        !farther_inside_than(self.vertices(), p, tol) && self.distance_to_boundary(p) <= tol
    }

    /// The absolute boundary tolerance, `Tolerances::boundary × scale`.
    pub fn boundary_tolerance(&self) -> f64 {
        self.tolerances.boundary * self.scale
    }

    /// Signed distance to the boundary: positive inside, negative outside.
    pub fn signed_distance(&self, p: Point) -> f64 {
        self.view().signed_distance(p)
    }

    /// Distance from `p` to the boundary.
    pub fn distance_to_boundary(&self, p: Point) -> f64 {
        self.view().distance_to_boundary(p)
    }

    /// The closest point of the polygon to `p` (projection onto the polygon).
    pub fn closest_point(&self, p: Point) -> Point {
        self.view().closest_point(p)
    }

    /// The intersection with a half-plane, or `None` when it is empty or has zero area.
    ///
    /// Sutherland–Hodgman specialised to convex input: O(vertices), one pass.
    pub fn clip(&self, plane: &HalfPlane) -> Option<ConvexPolygon> {
        let labels = vec![(); self.vertices.len()];
        let mut out = Vec::with_capacity(self.vertices.len() + 1);
        let mut out_labels = Vec::with_capacity(self.vertices.len() + 1);
        let merge = self.tolerances.vertex_merge * self.scale;
        let mut values = Vec::with_capacity(self.vertices.len());
        if !clip_convex(
            (&self.vertices, &labels),
            (plane, ()),
            merge,
            &mut values,
            (&mut out, &mut out_labels),
        ) {
            return Some(self.clone());
        }
        if out.len() < 3 {
            return None;
        }
        ConvexPolygon::new_with(&out, self.tolerances).ok()
    }
}

/// The first pair of non-adjacent edges that properly cross, as input indices of their
/// start vertices. O(n²): only used to name the error.
fn first_crossing(pts: &[(Point, usize)]) -> Option<(usize, usize)> {
    let n = pts.len();
    for a in 0..n {
        let (a0, a1) = (pts[a].0, pts[(a + 1) % n].0);
        for b in a + 2..n {
            if (b + 1) % n == a {
                continue;
            }
            let (b0, b1) = (pts[b].0, pts[(b + 1) % n].0);
            let d1 = cross(a1 - a0, b0 - a0);
            let d2 = cross(a1 - a0, b1 - a0);
            let d3 = cross(b1 - b0, a0 - b0);
            let d4 = cross(b1 - b0, a1 - b0);
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                return Some((pts[a].1.min(pts[b].1), pts[a].1.max(pts[b].1)));
            }
        }
    }
    None
}

/// Whether `p` is inside the convex polygon `v` (counter-clockwise) by more than `tol`
/// from the line of every edge, decided without roots or divisions and with a margin:
/// `c = cross(d, p − a) > 0` and `c² > tol² ‖d‖² (1 + 10⁻¹¹)` for every edge `d` from
/// `a`. Then each of `signed_distance`'s quotients `c/‖d‖` (the same `c` and `d`)
/// exceeds `tol (1 + 5·10⁻¹²)` before rounding, more than a few ulps, so it rounds above
/// `tol` and so does their minimum: `distance_to_boundary(p) > tol`, the same answer.
/// `false` (the distance decides) where the margin does not hold, and where a square
/// would leave the normal range (`tol²` or `tol² ‖d‖²` below it, `c²` infinite), so the
/// relative margins are real. (`‖d‖` is `signed_distance`'s own: the root of the same
/// `d.norm_squared()`.)
fn farther_inside_than(v: &[Point], p: Point, tol: f64) -> bool {
    let tol2 = tol * tol;
    tol2 >= f64::MIN_POSITIVE
        && edges(v).all(|(a, d)| {
            let c = cross(d, p - a);
            let bar = tol2 * d.norm_squared() * (1.0 + 1e-11);
            let c2 = c * c;
            c > 0.0 && bar >= f64::MIN_POSITIVE && c2 < f64::INFINITY && c2 > bar
        })
}

/// Whether `p` is on the inner side of, or on, the line of every edge of the convex
/// polygon `v` (counter-clockwise): then it is in the polygon, and its signed distance
/// (the smallest of `cross(d, p − a)/‖d‖` over the edges) is not negative, since each
/// quotient has its cross product's sign. The same answer as `signed_distance(p) ≥ 0`
/// where this is `true` (where it is `false`, the distance decides).
fn inside_every_line(v: &[Point], p: Point) -> bool {
    edges(v).all(|(a, d)| cross(d, p - a) >= 0.0)
}

/// The edges of the closed polygon `v`: each start vertex `a` and its vector `d` to the
/// next vertex (the last edge back to the first).
fn edges(v: &[Point]) -> impl Iterator<Item = (Point, Vector)> + '_ {
    let n = v.len();
    (0..n).map(move |k| (v[k], v[if k + 1 < n { k + 1 } else { 0 }] - v[k]))
}
