//! The mesh against brute force: closed and consistent, counter-clockwise, empty
//! circumcircles, closed counter-clockwise fans.

use super::predicates::{coord, orient};
use super::*;
use robust::incircle;

fn pseudo_random(n: usize, mut s: u64) -> Vec<Point> {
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
    let ntri = mesh.tris.len();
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
        let fan = mesh.fan(r, &mut ring, ntri).unwrap();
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
