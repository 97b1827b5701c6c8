//! Tolerances, as one documented value type instead of bare constants in function bodies.

/// Relative tolerances used by the geometry crate.
///
/// All of them are *relative to the scale of the region*: `scale = max(width, height)`
/// of the polygon's bounding box, so the same defaults work for a region of size 1e-6
/// and one of size 1e6.
///
/// | field | default | meaning |
/// |---|---|---|
/// | `vertex_merge` | 1e-12 | vertices closer than `vertex_merge * scale` are merged |
/// | `collinear` | 1e-12 | a vertex whose turn `|cross(a, b)| <= collinear * |a| |b|` is dropped as collinear |
/// | `area` | 1e-24 | a polygon with `|area| <= area * scale^2` has zero area |
/// | `boundary` | 1e-12 | a point within `boundary * scale` of the boundary is *on* it (and counts as inside) |
/// | `coincident` | 1e-12 | generators closer than `coincident * scale` are rejected as coincident |
/// | `edge_length` | 1e-10 | a cell edge shorter than `edge_length * scale` has zero length: it makes no Voronoi neighbour and no boundary contact (its vertices are kept, so areas still tile exactly) |
///
/// `edge_length` is larger than the others on purpose: where four or more generators are
/// cocircular (a regular lattice), the exact diagram has a vertex of degree four, and the
/// floating-point one has a spurious edge of length a few ulps of the scale. Treating such
/// an edge as a point keeps the neighbour relation symmetric and lattice-correct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative distance below which two vertices are the same vertex.
    pub vertex_merge: f64,
    /// Relative sine of the turning angle below which a vertex is collinear.
    pub collinear: f64,
    /// Relative area below which a polygon is degenerate.
    pub area: f64,
    /// Relative distance within which a point is on the boundary.
    pub boundary: f64,
    /// Relative distance below which two generators coincide.
    pub coincident: f64,
    /// Relative length below which a cell edge is a point.
    pub edge_length: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            vertex_merge: 1e-12,
            collinear: 1e-12,
            area: 1e-24,
            boundary: 1e-12,
            coincident: 1e-12,
            edge_length: 1e-10,
        }
    }
}
