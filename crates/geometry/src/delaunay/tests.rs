//! The mesh against brute force: closed and consistent, counter-clockwise, empty
//! circumcircles, closed counter-clockwise fans.

use super::predicates::{coord, orient};
use super::*;
use robust::incircle;

/// `n` points of the unit square from xorshift64 with state `s` (also the grid route's
/// test layouts, `voronoi/partition.rs`).
pub(crate) fn pseudo_random(n: usize, mut s: u64) -> Vec<Point> {
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| Point::new(next(), next())).collect()
}

/// The mesh is a closed, consistent triangulation whose finite triangles are
/// counter-clockwise and empty of other points (checked by brute force), with
/// closed, counter-clockwise fans.
fn check_mesh(pts: &[Point]) {
    let q = ConvexPolygon::unit_square();
    let mut mesh = Mesh::default();
    mesh.set_region(&q);
    assert_eq!(mesh.build(&q, pts, 1e-12), Ok(()));
    validate(&mesh, pts);
}

/// The checks of [`check_mesh`] on a mesh made for `pts` (by a build or an update),
/// with every hull edge having all points on its inner side (a convex hull) and the
/// positions those of `pts`.
fn validate(mesh: &Mesh, pts: &[Point]) {
    let ntri = mesh.tris.len();
    assert_eq!(mesh.ntri, ntri, "slots in use");
    for (r, &p) in mesh.pos.iter().enumerate() {
        assert_eq!(p, pts[mesh.robot[r]], "position of rank {r}");
        let (t, k) = split(mesh.out[r]);
        assert_eq!(mesh.tris[t].v[k], r as u32, "outgoing halfedge of rank {r}");
    }
    // Euler: a triangulated sphere with n + 1 vertices has 2(n + 1) - 4 triangles.
    assert_eq!(ntri, 2 * (pts.len() + 1) - 4);
    let vert = |e: u32| {
        let (t, k) = split(e);
        mesh.tris[t].v[k]
    };
    let twin = |e: u32| {
        let (t, k) = split(e);
        mesh.tris[t].twin[k]
    };
    let next = |e: u32| {
        let (t, k) = split(e);
        4 * t as u32 + NEXT[k] as u32
    };
    for e in (0..4 * ntri as u32).filter(|e| e & 3 != 3) {
        let o = twin(e);
        assert_eq!(twin(o), e);
        assert_eq!(vert(o), vert(next(e)));
        assert_eq!(vert(next(o)), vert(e));
    }
    let mut used = vec![false; pts.len()];
    for t in 0..ntri {
        let v = &mesh.tris[t].v;
        if v[2] == GHOST {
            // Every point on the inner side of (or on) the hull edge v0 -> v1 (the ghost
            // side is its left).
            let (a, b) = (mesh.pos[v[0] as usize], mesh.pos[v[1] as usize]);
            for &p in &mesh.pos {
                assert!(orient(a, b, p) <= 0.0, "hull edge {t} not convex");
            }
            continue;
        }
        let (a, b, c) = (
            mesh.pos[v[0] as usize],
            mesh.pos[v[1] as usize],
            mesh.pos[v[2] as usize],
        );
        assert!(orient(a, b, c) > 0.0);
        for (k, &p) in mesh.pos.iter().enumerate() {
            if !v.contains(&(k as u32)) {
                assert!(
                    incircle(coord(a), coord(b), coord(c), coord(p)) <= 0.0,
                    "triangle {t} not Delaunay"
                );
            }
        }
        for &i in v {
            used[i as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u));
    for r in 0..pts.len() {
        let mut ring = Vec::new();
        let fan = mesh.fan(r, &mut ring, ntri).expect("a closed fan");
        if !fan.on_hull {
            let p = mesh.pos[r];
            let mut twice_area = 0.0;
            for k in 0..ring.len() {
                let (u, v) = (ring[k].0 - p, ring[(k + 1) % ring.len()].0 - p);
                twice_area += u.x * v.y - u.y * v.x;
            }
            assert!(twice_area > 0.0);
        }
    }
}

#[test]
fn random_points_give_a_delaunay_mesh() {
    for (n, seed) in [(3, 1), (4, 2), (10, 3), (57, 4), (400, 5)] {
        check_mesh(&pseudo_random(n, seed));
    }
}

#[test]
fn degenerate_points_give_a_delaunay_mesh() {
    // A lattice (cocircular quadruples, collinear rows) with points on Q's edges.
    let mut pts = Vec::new();
    for i in 0..9 {
        for j in 0..9 {
            pts.push(Point::new(i as f64 / 8.0, j as f64 / 8.0));
        }
    }
    check_mesh(&pts);
    // Collinear first points, then one off the line.
    let mut pts: Vec<Point> = (0..20).map(|k| Point::new(0.05 * k as f64, 0.5)).collect();
    pts.push(Point::new(0.3, 0.9));
    check_mesh(&pts);
    // A lattice of rounded coordinates (i / 10: cocircular up to rounding, decided by the
    // exact predicates), points on a slanted line and on a circle (collinear and
    // cocircular up to rounding), a line with 1e-12 jitter (inserted along its axis), a
    // cluster of side 1e-6, the exact integer points of a circle and its centre.
    let lattice: Vec<Point> = (0..121)
        .map(|m| Point::new((m / 11) as f64 / 10.0, (m % 11) as f64 / 10.0))
        .collect();
    check_mesh(&lattice);
    let slanted: Vec<Point> = (0..150)
        .map(|k| Point::new(0.1 + 0.8 * k as f64 / 149.0, 0.2 + 0.55 * k as f64 / 149.0))
        .collect();
    check_mesh(&slanted);
    let circle: Vec<Point> = (0..150)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 150.0;
            Point::new(0.5 + 0.4 * a.cos(), 0.5 + 0.4 * a.sin())
        })
        .collect();
    check_mesh(&circle);
    let jitter = pseudo_random(150, 11);
    let jittered: Vec<Point> = (0..150)
        .map(|k| Point::new(k as f64 / 150.0, 0.5 + 1e-12 * (jitter[k].x - 0.5)))
        .collect();
    check_mesh(&jittered);
    let cluster: Vec<Point> = pseudo_random(150, 12)
        .iter()
        .map(|p| Point::new(0.5 + 1e-6 * p.x, 0.5 + 1e-6 * p.y))
        .collect();
    check_mesh(&cluster);
    let mut pythagorean: Vec<Point> = Vec::new();
    for x in -25i32..=25 {
        for y in -25i32..=25 {
            if x * x + y * y == 625 {
                pythagorean.push(Point::new(
                    0.5 + f64::from(x) / 64.0,
                    0.5 + f64::from(y) / 64.0,
                ));
            }
        }
    }
    pythagorean.push(Point::new(0.5, 0.5));
    check_mesh(&pythagorean);
    // All collinear, and exact duplicates: no mesh.
    let mut mesh = Mesh::default();
    mesh.set_region(&ConvexPolygon::unit_square());
    let line: Vec<Point> = (0..5)
        .map(|k| Point::new(0.1 * k as f64, 0.2 * k as f64))
        .collect();
    assert_eq!(
        mesh.build(&ConvexPolygon::unit_square(), &line, 1e-12),
        Err(Unusable::Collinear)
    );
    let mut dup = pseudo_random(30, 9);
    dup.push(dup[7]);
    assert_eq!(
        mesh.build(&ConvexPolygon::unit_square(), &dup, 1e-12),
        Err(Unusable::Coincident(7, 30))
    );
}

/// The finite triangles as sorted triples of generator indices.
fn triangles(mesh: &Mesh) -> Vec<[usize; 3]> {
    let mut out: Vec<[usize; 3]> = mesh.tris[..mesh.ntri]
        .iter()
        .filter(|t| t.v[2] != GHOST)
        .map(|t| {
            let mut v = t.v.map(|r| mesh.robot[r as usize]);
            v.sort_unstable();
            v
        })
        .collect();
    out.sort_unstable();
    out
}

/// Updates carried through small motions, large jumps, points leaving and joining the
/// hull and crossing many triangles: after each, a valid Delaunay mesh of the new
/// positions (brute force), with the same triangles as a fresh build (the Delaunay
/// triangulation of points in general position is unique).
#[test]
fn updates_keep_a_delaunay_mesh() {
    let q = ConvexPolygon::unit_square();
    for (n, seed) in [(20, 1), (60, 2), (300, 3)] {
        let mut pts = pseudo_random(n, seed);
        let mut mesh = Mesh::default();
        mesh.set_region(&q);
        assert_eq!(mesh.build(&q, &pts, 1e-12), Ok(()));
        let noise = pseudo_random(40 * n, seed + 100);
        let mut updated = 0;
        for step in 0..40 {
            // Step sizes from a hundredth of the spacing to several spacings; some
            // steps move only a few points far (across the square).
            let spacing = 1.0 / (n as f64).sqrt();
            let size = spacing * [0.01, 0.1, 0.3, 1.0, 3.0][step % 5];
            for (k, p) in pts.iter_mut().enumerate() {
                let w = noise[step * n + k];
                let (dx, dy) = ((w.x - 0.5) * size, (w.y - 0.5) * size);
                let far = step % 7 == 3 && k % 11 == 0;
                *p = if far {
                    Point::new(w.y, w.x)
                } else {
                    // Reflected at the square's edges (clamping would stack points in
                    // the corners).
                    let reflect = |x: f64| {
                        if x < 0.0 {
                            -x
                        } else if x > 1.0 {
                            2.0 - x
                        } else {
                            x
                        }
                    };
                    Point::new(reflect(p.x + dx), reflect(p.y + dy))
                };
            }
            match mesh.update(&q, &pts, 1e-12) {
                Ok(()) => updated += 1,
                // A large motion: the caller builds afresh.
                Err(Unusable::Other) => assert_eq!(mesh.build(&q, &pts, 1e-12), Ok(())),
                Err(e) => panic!("step {step}: {e:?}"),
            }
            validate(&mesh, &pts);
            let mut fresh = Mesh::default();
            fresh.set_region(&q);
            assert_eq!(fresh.build(&q, &pts, 1e-12), Ok(()));
            assert_eq!(triangles(&mesh), triangles(&fresh), "n = {n}, step {step}");
        }
        // Most steps are carried, not rebuilt.
        assert!(updated >= 20, "n = {n}: only {updated} of 40 steps carried");
    }
}

/// Updates of degenerate configurations: a lattice with its boundary (cocircular
/// quadruples, collinear hull points) shifted and sheared a little each step, and
/// points sliding along the hull: valid Delaunay meshes (not necessarily the same
/// triangles as a build: cocircular points have several).
#[test]
fn updates_of_degenerate_configurations() {
    let q = ConvexPolygon::unit_square();
    let k = 12;
    let lattice: Vec<Point> = (0..k * k)
        .map(|m| {
            Point::new(
                (m / k) as f64 / (k - 1) as f64,
                (m % k) as f64 / (k - 1) as f64,
            )
        })
        .collect();
    let mut mesh = Mesh::default();
    mesh.set_region(&q);
    assert_eq!(mesh.build(&q, &lattice, 1e-12), Ok(()));
    let mut updated = 0;
    for step in 1..30 {
        let s = step as f64 * 1e-3;
        let pts: Vec<Point> = lattice
            .iter()
            .enumerate()
            .map(|(m, p)| {
                // Interior points sheared; points of the bottom and top edges slide along
                // them (less than a spacing: no two meet); the rest stay.
                let (i, j) = (m / k, m % k);
                let inside = |x: usize| x > 0 && x < k - 1;
                if inside(i) && inside(j) {
                    Point::new(p.x + s * (p.y - 0.5), p.y)
                } else if inside(i) {
                    Point::new(p.x + s * (m % 3) as f64, p.y)
                } else {
                    *p
                }
            })
            .collect();
        match mesh.update(&q, &pts, 1e-12) {
            Ok(()) => updated += 1,
            Err(Unusable::Other) => assert_eq!(mesh.build(&q, &pts, 1e-12), Ok(())),
            Err(e) => panic!("step {step}: {e:?}"),
        }
        validate(&mesh, &pts);
    }
    assert!(updated >= 20, "only {updated} of 29 steps carried");
}

/// The update's safety net recognises a triangulation whose triangles are all
/// counter-clockwise but which folds over itself: a pentagon around its centre, its
/// vertices moved to the points of a pentagram (each fan triangle turns by 144°, so all
/// stay counter-clockwise, and the link winds twice around the centre).
#[test]
fn a_folded_triangulation_is_recognised() {
    let q = ConvexPolygon::unit_square();
    let at = |deg: f64| {
        let a = deg.to_radians();
        Point::new(0.5 + 0.4 * a.cos(), 0.5 + 0.4 * a.sin())
    };
    let mut pts: Vec<Point> = (0..5).map(|k| at(72.0 * k as f64)).collect();
    pts.push(Point::new(0.5, 0.5));
    let mut mesh = Mesh::default();
    mesh.set_region(&q);
    assert_eq!(mesh.build(&q, &pts, 1e-12), Ok(()));
    assert!(mesh.is_embedded());
    for r in 0..mesh.pos.len() {
        let i = mesh.robot[r];
        if i < 5 {
            mesh.pos[r] = at(144.0 * i as f64);
        }
    }
    for tr in &mesh.tris {
        if tr.v[2] != GHOST {
            let [a, b, c] = tr.v.map(|v| mesh.pos[v as usize]);
            assert!(orient(a, b, c) > 0.0, "the fold keeps every triangle ccw");
        }
    }
    assert!(!mesh.is_embedded());
}
