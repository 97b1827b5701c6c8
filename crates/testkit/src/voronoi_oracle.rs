//! The plain O(n²) bounded Voronoi partition, and the invariant checker shared by tests.
//!
//! The oracle clips Q by every other generator's bisector, in index order, with its own
//! Sutherland–Hodgman (it shares no code with the library). It is slow on purpose.

use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};

fn cross(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    ax * by - ay * bx
}

/// Cell `i` by brute force: Q ∩ ⋂_{j≠i} { q : |q - p_i| <= |q - p_j| }.
pub fn brute_force_cell(q: &ConvexPolygon, generators: &[Point], i: usize) -> Vec<Point> {
    let mut poly: Vec<Point> = q.vertices().to_vec();
    let p = generators[i];
    for (j, &g) in generators.iter().enumerate() {
        if j == i || poly.is_empty() {
            continue;
        }
        // value(x) = (g - p) · (x - m) <= 0 inside
        let (nx, ny) = (g.x - p.x, g.y - p.y);
        let (mx, my) = (0.5 * (g.x + p.x), 0.5 * (g.y + p.y));
        let val = |x: &Point| nx * (x.x - mx) + ny * (x.y - my);
        let mut out = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let a = poly[k];
            let b = poly[(k + 1) % poly.len()];
            let (va, vb) = (val(&a), val(&b));
            if va <= 0.0 {
                out.push(a);
            }
            if (va < 0.0 && vb > 0.0) || (va > 0.0 && vb < 0.0) {
                let t = va / (va - vb);
                out.push(Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)));
            }
        }
        poly = out;
    }
    poly
}

/// All cells by brute force.
pub fn brute_force_partition(q: &ConvexPolygon, generators: &[Point]) -> Vec<Vec<Point>> {
    (0..generators.len())
        .map(|i| brute_force_cell(q, generators, i))
        .collect()
}

/// Remove vertices within `tol` of their predecessor and vertices within `tol` of the
/// line through their neighbours: a canonical vertex list for comparing polygons.
pub fn canonical(poly: &[Point], tol: f64) -> Vec<Point> {
    let mut v: Vec<Point> = Vec::with_capacity(poly.len());
    for &p in poly {
        if v.last().is_none_or(|&l: &Point| (p - l).norm() > tol) {
            v.push(p);
        }
    }
    while v.len() > 1 && (v[0] - v[v.len() - 1]).norm() <= tol {
        v.pop();
    }
    loop {
        let n = v.len();
        if n < 3 {
            return v;
        }
        // Drop the vertex nearest to the chord of its neighbours (ties by position), not
        // the first one found: the result must not depend on where the polygon starts.
        let mut drop: Option<(usize, f64)> = None;
        for k in 0..n {
            let (a, b, c) = (v[(k + n - 1) % n], v[k], v[(k + 1) % n]);
            let ac = c - a;
            let len = ac.norm();
            if len > 0.0 {
                let dev = cross(ac.x, ac.y, b.x - a.x, b.y - a.y).abs() / len;
                let better = match drop {
                    None => true,
                    Some((j, d)) => {
                        // Exact total order on (deviation, x, y): any rotation picks the same.
                        (dev, b.x, b.y).partial_cmp(&(d, v[j].x, v[j].y))
                            == Some(std::cmp::Ordering::Less)
                    }
                };
                if dev <= tol && better {
                    drop = Some((k, dev));
                }
            }
        }
        let drop = drop.map(|(k, _)| k);
        match drop {
            Some(k) => {
                v.remove(k);
            }
            None => return v,
        }
    }
}

/// Whether two polygons have the same vertices in the same cyclic order, vertex by
/// vertex within `tol`, after [`canonical`] cleaning with the same `tol`.
pub fn same_polygon(a: &[Point], b: &[Point], tol: f64) -> bool {
    let (a, b) = (canonical(a, tol), canonical(b, tol));
    if a.len() != b.len() || a.is_empty() {
        return a.len() == b.len();
    }
    let n = a.len();
    (0..n).any(|shift| (0..n).all(|k| (a[k] - b[(k + shift) % n]).norm() <= 2.0 * tol))
}

/// Check every invariant of a bounded Voronoi partition; `Err` names the first failure.
///
/// - the cells tile Q: `|Σ area(V_i) - area(Q)| <= area_rel × area(Q)`;
/// - every cell is convex and counter-clockwise (every vertex left of, or within
///   `dist_tol` of, every edge's line) and inside Q (within `dist_tol`);
/// - every cell contains its generator (within `dist_tol`);
/// - sampled points of cell i (vertices, centroid, and points between them) are no
///   farther from `p_i` than from any other generator, up to `dist_tol`;
/// - the neighbour relation is symmetric, and j is a neighbour of i only if cells i and
///   j share points (some vertex of one is within `dist_tol` of the other).
pub fn check_partition(
    q: &ConvexPolygon,
    generators: &[Point],
    v: &VoronoiPartition,
    area_rel: f64,
    dist_tol: f64,
) -> Result<(), String> {
    let n = generators.len();
    if v.len() != n {
        return Err(format!("{} cells for {} generators", v.len(), n));
    }
    let total: f64 = (0..n).map(|i| v.cell(i).area()).sum();
    if (total - q.area()).abs() > area_rel * q.area() {
        return Err(format!(
            "areas sum to {total:e}, region has {:e} (rel. diff {:e})",
            q.area(),
            (total - q.area()).abs() / q.area()
        ));
    }
    for i in 0..n {
        let cell = v.cell(i);
        let vs = cell.vertices();
        let m = vs.len();
        if m < 3 {
            return Err(format!("cell {i} has {m} vertices"));
        }
        for k in 0..m {
            let (a, b) = (vs[k], vs[(k + 1) % m]);
            let d = b - a;
            let len = d.norm();
            if len <= dist_tol {
                continue;
            }
            for &w in vs {
                let side = cross(d.x, d.y, w.x - a.x, w.y - a.y) / len;
                if side < -dist_tol {
                    return Err(format!(
                        "cell {i} is not convex at edge {k} (side {side:e})"
                    ));
                }
            }
        }
        for &w in vs {
            if q.signed_distance(w) < -dist_tol {
                return Err(format!("cell {i} has vertex {w:?} outside Q"));
            }
        }
        if cell.signed_distance(generators[i]) < -dist_tol {
            return Err(format!("cell {i} does not contain its generator"));
        }
        let c = cell.centroid();
        let mut samples: Vec<Point> = vs.to_vec();
        samples.push(c);
        for &w in vs {
            samples.push(c + (w - c) * 0.5);
            samples.push(c + (w - c) * 0.999);
        }
        for s in samples {
            let di = (s - generators[i]).norm();
            for (j, &g) in generators.iter().enumerate() {
                if j != i && (s - g).norm() < di - dist_tol {
                    return Err(format!(
                        "point {s:?} of cell {i} is nearer generator {j} ({:e} < {di:e})",
                        (s - g).norm()
                    ));
                }
            }
        }
        for &j in v.neighbors(i) {
            if !v.neighbors(j).contains(&i) {
                return Err(format!("{j} is a neighbour of {i} but not vice versa"));
            }
            let cj = v.cell(j);
            let touching = vs.iter().any(|&w| cj.distance_to_boundary(w) <= dist_tol);
            if !touching {
                return Err(format!(
                    "{i} and {j} are neighbours but their cells do not touch"
                ));
            }
        }
    }
    Ok(())
}
