//! Property tests of the geometry crate: convex polygons and bounded Voronoi partitions,
//! checked against the brute-force oracle and the partition invariants.

use ladybug_geometry::{
    CellRequest, CellWorkspace, ConvexPolygon, GeometryError, HalfPlane, Point, Route, Vector,
    VoronoiPartition, voronoi_cell, voronoi_cell_with,
};
use ladybug_testkit::strategies::{
    Layout, Xorshift, almost_cocircular, almost_collinear, boundary_lattice, config,
    convex_polygon, exactly_cocircular, exactly_collinear, lattice, region_and_generators,
    region_and_generators_at, shuffle_with,
};
use ladybug_testkit::voronoi_oracle::{
    brute_force_cell, brute_force_partition, check_partition, same_polygon,
};
use proptest::prelude::*;

// Tolerances, relative to the region's scale L.
// - Area tiling: each cell's area is a shoelace sum of O(10) terms of size ~ L²/n, each
//   with relative rounding ~1e-16, and every vertex is an intersection computed to a few
//   ulps of L; the sum over n ≤ 60 cells is therefore exact to ~1e-14 relative. The
//   issue asks for 1e-12; we test at 1e-12.
const AREA_REL: f64 = 1e-12;
// - Distances: an intersection vertex is accurate to ~10 ulps of L relative to the
//   bisector lines that make it (condition number of two nearly parallel lines can
//   inflate this; the strategies keep generators at least ~1e-9 L apart in practice),
//   so points of a cell can be up to ~1e-12 L nearer another generator. 1e-9 L leaves
//   margin for mildly ill-conditioned vertices without hiding a wrong cell (a wrong cell
//   is off by ~L/sqrt(n) ≥ 0.1 L).
const DIST_REL: f64 = 1e-9;

fn check(q: &ConvexPolygon, g: &[Point]) -> Result<VoronoiPartition, TestCaseError> {
    let v = match VoronoiPartition::new(q, g) {
        Ok(v) => v,
        // Coincident generators are invalid input (tested separately); shrinking can
        // produce them from valid cases, so they are rejected, not failed.
        Err(e @ GeometryError::CoincidentGenerators { .. }) => {
            return Err(TestCaseError::reject(e.to_string()));
        }
        Err(e) => return Err(TestCaseError::fail(e.to_string())),
    };
    check_partition(q, g, &v, AREA_REL, DIST_REL * q.scale()).map_err(TestCaseError::fail)?;
    Ok(v)
}

fn agree_with_oracle(
    q: &ConvexPolygon,
    g: &[Point],
    v: &VoronoiPartition,
) -> Result<(), TestCaseError> {
    let oracle = brute_force_partition(q, g);
    for (i, cell) in oracle.iter().enumerate() {
        prop_assert!(
            same_polygon(v.cell(i).vertices(), cell, DIST_REL * q.scale()),
            "cell {i} differs: fast {:?} vs brute force {:?}",
            v.cell(i).vertices(),
            cell
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(256, 0x6c61_6479_6275_6701, "proptest-regressions/geometry.txt"))]

    #[test]
    fn partition_invariants_and_oracle((q, g) in region_and_generators(60)) {
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    // A region of size 1e-6 *near the origin*: its coordinates carry full relative
    // precision. (Placed at 0.3 it would not: ulp(0.3) = 5.6e-17 is 5.6e-11 of its size,
    // and no algorithm could tile it to 1e-12.)
    #[test]
    fn tiny_regions((q, g) in region_and_generators_at(1e-6, 0.0, 30)) {
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    #[test]
    fn huge_regions((q, g) in region_and_generators_at(1e6, 1e6, 30)) {
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    #[test]
    fn permuting_generators_permutes_cells((q, g) in region_and_generators(40), seed in any::<u64>()) {
        let v = check(&q, &g)?;
        // A seeded Fisher–Yates permutation.
        let mut perm: Vec<usize> = (0..g.len()).collect();
        shuffle_with(&mut perm, seed);
        let gp: Vec<Point> = perm.iter().map(|&k| g[k]).collect();
        let vp = VoronoiPartition::new(&q, &gp).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for (new, &old) in perm.iter().enumerate() {
            // Bit-identical geometry: the cell depends on positions only.
            prop_assert_eq!(vp.cell(new).vertices(), v.cell(old).vertices());
            let mut mapped: Vec<usize> = v.neighbors(old).iter()
                .map(|&j| perm.iter().position(|&x| x == j).unwrap()).collect();
            mapped.sort_unstable();
            prop_assert_eq!(vp.neighbors(new), &mapped[..]);
            prop_assert_eq!(vp.touches_boundary(new), v.touches_boundary(old));
        }
    }

    #[test]
    fn nearly_collinear_generators(g in almost_collinear(12, 1e-9)) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    // Exactly collinear generators (issue 15): the collinear route's slabs, against the
    // oracle vertex by vertex.
    #[test]
    fn exactly_collinear_generators(g in exactly_collinear(60)) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    // Collinear up to 1e-12: the triangulation of slivers, inserted along the line.
    #[test]
    fn collinear_up_to_rounding(g in almost_collinear(60, 1e-12)) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    // Exactly cocircular (integer points of a circle, scaled by a power of two), with
    // or without the centre: every exact in-circle test among them is zero.
    #[test]
    fn exactly_cocircular_generators(g in exactly_cocircular()) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    // Lattices covering Q up to its boundary and corners, one robot possibly 1e-10 from
    // a lattice point.
    #[test]
    fn lattices_including_the_boundary(g in boundary_lattice(12)) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    // The carried triangulation (the last step's moved to the new positions) against a
    // fresh one and the oracle, through random steps from a hundredth of the spacing to
    // several spacings: the same cells, bit for bit (random sites: the Delaunay
    // triangulation is unique), and the oracle's vertex by vertex.
    #[test]
    fn carried_partitions_match_fresh_ones(
        (q, g) in region_and_generators(150),
        steps in proptest::collection::vec((0.0f64..3.0, any::<u64>()), 1..6),
    ) {
        carried_matches_fresh(&q, &g, &steps)?;
    }

    // The same at 1000× the coordinates (a region of kilometres in metres): the carried
    // route's safety test compares squared areas with squared displacements times
    // squared lengths, so it must hold at any scale, not only near the unit square.
    #[test]
    fn carried_partitions_match_fresh_ones_at_scale(
        (q, g) in region_and_generators(150),
        steps in proptest::collection::vec((0.0f64..3.0, any::<u64>()), 1..6),
    ) {
        let scale = |p: &Point| Point::new(1000.0 * p.x, 1000.0 * p.y);
        let q = ConvexPolygon::new(&q.vertices().iter().map(scale).collect::<Vec<_>>()).unwrap();
        let g: Vec<Point> = g.iter().map(scale).collect();
        carried_matches_fresh(&q, &g, &steps)?;
    }

    #[test]
    fn nearly_cocircular_generators(g in almost_cocircular(10, 1e-12)) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    #[test]
    fn lattices_have_four_neighbours_inside(k in 2usize..9) {
        let q = ConvexPolygon::unit_square();
        let h = 1.0 / k as f64;
        let g: Vec<Point> = (0..k * k)
            .map(|m| Point::new((m / k) as f64 * h + 0.5 * h, (m % k) as f64 * h + 0.5 * h))
            .collect();
        let v = check(&q, &g)?;
        for i in 0..g.len() {
            let (a, b) = (i / k, i % k);
            let expected = [a > 0, a + 1 < k, b > 0, b + 1 < k].iter().filter(|&&x| x).count();
            // Diagonal lattice neighbours meet at a point only: not neighbours.
            prop_assert_eq!(v.neighbors(i).len(), expected, "cell {} of a {}x{} lattice", i, k, k);
            prop_assert!((v.cell(i).area() - h * h).abs() <= 1e-14);
        }
    }

    #[test]
    fn shifted_lattices(g in lattice(7)) {
        let q = ConvexPolygon::unit_square();
        let v = check(&q, &g)?;
        agree_with_oracle(&q, &g, &v)?;
    }

    #[test]
    fn per_robot_cell_matches_partition((q, g) in region_and_generators(40)) {
        let v = check(&q, &g)?;
        let mut ws = CellWorkspace::new();
        for i in 0..g.len() {
            // Candidates: only the robots within the certified radius, as a robot would hear.
            let all: Vec<(usize, Point)> = g.iter().copied().enumerate().collect();
            let full = voronoi_cell(&q, i, g[i], &all, f64::INFINITY)
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let r = full.security_radius();
            let near: Vec<(usize, Point)> = all.iter().copied()
                .filter(|&(j, p)| j != i && (p - g[i]).norm() < r).collect();
            let unseen = all.iter().filter(|&&(j, p)| j != i && (p - g[i]).norm() >= r)
                .map(|&(_, p)| (p - g[i]).norm()).fold(f64::INFINITY, f64::min);
            let local = voronoi_cell(&q, i, g[i], &near, unseen)
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            // The same request through one workspace reused from robot to robot: the
            // same cell, bit for bit (nothing carries over from the previous robot).
            let request = CellRequest { robot: i, position: g[i], candidates: &near, unseen_distance: unseen };
            let reused = voronoi_cell_with(&q, &request, &mut ws)
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(&reused, &local);
            // Same cell, vertex by vertex. Not bit-identical: the partition clips in ring
            // batches and this in one sorted pass, so vertices may differ in the last ulps
            // (and the list may start at another vertex). 1e-13 L is ~500 ulps of L.
            prop_assert!(same_polygon(local.polygon().vertices(), v.cell(i).vertices(), 1e-13 * q.scale()),
                "local {:?} vs partition {:?}", local.polygon().vertices(), v.cell(i).vertices());
            prop_assert_eq!(local.neighbors(), v.neighbors(i).to_vec());
            prop_assert_eq!(local.touches_boundary(), v.touches_boundary(i));
        }
    }

    #[test]
    fn clipping_matches_definition(q in convex_polygon(), nx in -1.0f64..1.0, ny in -1.0f64..1.0, t in -0.6f64..0.6) {
        prop_assume!(nx.abs() + ny.abs() > 1e-3);
        let plane = HalfPlane::new(Vector::new(nx, ny), q.centroid() + Vector::new(nx, ny) * t);
        match q.clip(&plane) {
            Some(c) => {
                let tol = 1e-12 * q.scale() * Vector::new(nx, ny).norm();
                for &w in c.vertices() {
                    prop_assert!(plane.value(w) <= tol);
                    prop_assert!(q.signed_distance(w) >= -1e-12 * q.scale());
                }
                // The clipped part and its complement add up to the whole.
                let other = HalfPlane::new(-plane.normal, plane.point);
                let rest = q.clip(&other).map_or(0.0, |r| r.area());
                prop_assert!((c.area() + rest - q.area()).abs() <= 1e-13 * q.area());
            }
            None => {
                for &w in q.vertices() { prop_assert!(plane.value(w) >= -1e-12 * q.scale()); }
            }
        }
    }

    #[test]
    fn closest_point_is_a_projection(q in convex_polygon(), x in -2.0f64..2.0, y in -2.0f64..2.0) {
        let p = Point::new(x, y);
        let c = q.closest_point(p);
        prop_assert!(q.contains(c));
        // Projection onto a convex set: (p - c)·(w - c) <= 0 for every w in the set.
        for &w in q.vertices() {
            prop_assert!((p - c).dot(&(w - c)) <= 1e-12 * q.scale() * q.scale());
        }
        if q.signed_distance(p) >= 0.0 { prop_assert_eq!(c, p); }
        prop_assert!(((p - c).norm() - q.signed_distance(p).min(0.0).abs()).abs() <= 1e-12 * q.scale());
    }

    /// `contains` is its definition, `signed_distance(p) ≥ −tolerance` (its shortcut for
    /// points inside every edge's line changes no answer): points around the polygon, its
    /// vertices, points on an edge (cross products 0 up to rounding) and beside it at a
    /// fraction of the tolerance either way, and at several tolerances either way.
    #[test]
    fn containment_is_the_signed_distance_test(
        q in convex_polygon(), x in -2.0f64..2.0, y in -2.0f64..2.0, s in 0.0f64..1.0,
        k in 0usize..64,
    ) {
        let tol = q.boundary_tolerance();
        let v = q.vertices();
        let (a, b) = (v[k % v.len()], v[(k + 1) % v.len()]);
        let on = a + (b - a) * s;
        let out = Vector::new(b.y - a.y, a.x - b.x).normalize();
        let mut points = vec![Point::new(x, y), a, on];
        for f in [-3.0, -1.0, -0.5, 0.5, 1.0, 3.0] {
            points.push(on + out * (f * tol));
        }
        for p in points {
            prop_assert_eq!(q.contains(p), q.signed_distance(p) >= -tol, "{:?}", p);
        }
    }
}

#[test]
fn degenerate_inputs_have_typed_errors() {
    let q = ConvexPolygon::unit_square();
    assert_eq!(
        VoronoiPartition::new(&q, &[]).unwrap_err(),
        GeometryError::NoGenerators
    );
    let e = VoronoiPartition::new(
        &q,
        &[
            Point::new(0.1, 0.1),
            Point::new(0.5, 0.5),
            Point::new(0.5, 0.5),
        ],
    );
    assert!(
        matches!(
            e,
            Err(GeometryError::CoincidentGenerators {
                first: 1,
                second: 2,
                ..
            })
        ),
        "{e:?}"
    );
    let e = VoronoiPartition::new(&q, &[Point::new(0.5, 0.5), Point::new(0.5 + 5e-13, 0.5)]);
    assert!(
        matches!(
            e,
            Err(GeometryError::CoincidentGenerators {
                first: 0,
                second: 1,
                ..
            })
        ),
        "{e:?}"
    );
    // Just above the coincidence tolerance the partition is defined.
    assert!(
        VoronoiPartition::new(&q, &[Point::new(0.5, 0.5), Point::new(0.5 + 1e-11, 0.5)]).is_ok()
    );
    let e = VoronoiPartition::new(&q, &[Point::new(0.5, 0.5), Point::new(1.5, 0.5)]);
    assert!(
        matches!(e, Err(GeometryError::GeneratorOutside { index: 1, .. })),
        "{e:?}"
    );
    let e = VoronoiPartition::new(&q, &[Point::new(f64::NAN, 0.5)]);
    assert!(
        matches!(e, Err(GeometryError::NonFiniteGenerator { index: 0, .. })),
        "{e:?}"
    );
}

#[test]
fn one_and_two_generators() {
    let q = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(2.0, 0.0),
        Point::new(1.0, 1.5),
    ])
    .unwrap();
    let v = VoronoiPartition::new(&q, &[Point::new(1.0, 0.5)]).unwrap();
    assert_eq!(v.cell(0).vertices(), q.vertices());
    assert!(v.neighbors(0).is_empty() && v.touches_boundary(0));
    // Two generators symmetric about x = 1 split the triangle in half.
    let v = VoronoiPartition::new(&q, &[Point::new(0.8, 0.3), Point::new(1.2, 0.3)]).unwrap();
    assert!((v.cell(0).area() - 0.75).abs() < 1e-15 && (v.cell(1).area() - 0.75).abs() < 1e-15);
    assert_eq!(v.neighbors(0), &[1]);
    assert!((v.shared_edge_length(0, 1) - 1.5).abs() < 1e-15);
}

#[test]
fn generators_on_the_boundary_and_in_corners() {
    let q = ConvexPolygon::unit_square();
    // Four corners, four edge midpoints and the centre: the centre's cell is [1/4, 3/4]².
    let g = [
        (0.0, 0.0),
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (0.5, 0.0),
        (1.0, 0.5),
        (0.5, 1.0),
        (0.0, 0.5),
        (0.5, 0.5),
    ]
    .map(|(x, y)| Point::new(x, y));
    let v = VoronoiPartition::new(&q, &g).unwrap();
    check_partition(&q, &g, &v, AREA_REL, DIST_REL).unwrap();
    for i in 0..8 {
        assert!(v.touches_boundary(i));
    }
    assert!(!v.touches_boundary(8));
    assert!((v.cell(8).area() - 0.25).abs() < 1e-15);
    assert_eq!(v.neighbors(8), &[4, 5, 6, 7]);
}

#[test]
fn per_robot_cell_refuses_without_certificate() {
    let q = ConvexPolygon::unit_square();
    // Robot 0 alone would own the whole square (security radius 2 sqrt(0.5)); a robot it has
    // not heard from at distance 0.5 could cut it.
    let e = voronoi_cell(&q, 0, Point::new(0.5, 0.5), &[], 0.5);
    assert!(
        matches!(e, Err(GeometryError::NotCertified { robot: 0, .. })),
        "{e:?}"
    );
}

#[test]
fn polygon_validation_errors() {
    let p = |v: &[(f64, f64)]| {
        ConvexPolygon::new(&v.iter().map(|&(x, y)| Point::new(x, y)).collect::<Vec<_>>())
    };
    assert!(matches!(
        p(&[(0.0, 0.0), (1.0, 0.0)]),
        Err(GeometryError::TooFewVertices { count: 2 })
    ));
    assert!(matches!(
        p(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]),
        Err(GeometryError::ZeroArea { .. } | GeometryError::TooFewVertices { .. })
    ));
    assert!(matches!(
        p(&[(0.0, 0.0), (1.0, f64::INFINITY), (2.0, 0.0)]),
        Err(GeometryError::NonFiniteVertex { index: 1, .. })
    ));
    assert!(matches!(
        p(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.3), (1.0, 2.0)]),
        Err(GeometryError::NotConvex { vertex: 2, .. })
    ));
    assert!(matches!(
        p(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]),
        Err(GeometryError::SelfIntersecting { .. })
    ));
    // A pentagram turns left at every vertex but winds twice.
    let star: Vec<(f64, f64)> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
            (a.cos(), a.sin())
        })
        .collect();
    assert!(
        matches!(p(&star), Err(GeometryError::SelfIntersecting { .. })),
        "{:?}",
        p(&star)
    );
    // Clockwise input is re-oriented; repeated and collinear vertices are dropped.
    let q = p(&[
        (0.0, 0.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (1.0, 1.0),
        (1.0, 0.5),
        (1.0, 0.0),
    ])
    .unwrap();
    assert_eq!(q.vertices().len(), 4);
    assert!(q.area() > 0.0);
    // Tiny and huge polygons validate at the same relative tolerances.
    assert!(p(&[(0.0, 0.0), (1e-6, 0.0), (0.0, 1e-6)]).is_ok());
    assert!(p(&[(1e6, 1e6), (2e6, 1e6), (1e6, 2e6)]).is_ok());
}

#[test]
fn boundary_queries() {
    let q = ConvexPolygon::unit_square();
    assert!(q.on_boundary(Point::new(0.0, 0.3)));
    assert!(q.on_boundary(Point::new(1.0 + 1e-13, 0.3)));
    assert!(!q.on_boundary(Point::new(0.5, 0.5)));
    assert!((q.distance_to_boundary(Point::new(0.25, 0.5)) - 0.25).abs() < 1e-15);
    assert!((q.distance_to_boundary(Point::new(2.0, 2.0)) - 2f64.sqrt()).abs() < 1e-15);
    assert!(q.contains(Point::new(1.0, 1.0)) && !q.contains(Point::new(1.0 + 1e-9, 0.5)));
    assert_eq!(q.closest_point(Point::new(2.0, 0.5)), Point::new(1.0, 0.5));
    assert!((q.centroid() - Point::new(0.5, 0.5)).norm() < 1e-15);
}

/// `on_boundary` (which first tries a test without roots or divisions, with a margin) is
/// its definition, `distance_to_boundary(p) <= boundary_tolerance()`, everywhere: random
/// points inside and around polygons of every scale and shape, vertices, and points at
/// `tol (1 + δ)` from each edge's midpoint on both sides, δ from −10⁻⁶ to 10⁻⁶, so close
/// to the tolerance that a margin of the fast test smaller than its rounding (or of the
/// wrong sign) gives a different answer.
#[test]
fn on_boundary_is_its_definition() {
    let p = |pts: &[(f64, f64)]| {
        ConvexPolygon::new(
            &pts.iter()
                .map(|&(x, y)| Point::new(x, y))
                .collect::<Vec<_>>(),
        )
        .unwrap()
    };
    let polygons = [
        ConvexPolygon::unit_square(),
        p(&[(0.1, 0.0), (0.9, 0.05), (1.0, 0.6), (0.55, 1.0), (0.0, 0.7)]),
        p(&[(0.0, 0.0), (1e-6, 0.0), (0.0, 1e-6)]),
        p(&[(1e6, 1e6), (3e6, 1e6), (2e6, 2.5e6)]),
        p(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.01), (0.0, 0.012)]),
        p(&[(-5.0, -1.0), (7.0, -1.5), (6.0, 4.0), (-4.0, 3.0)]),
    ];
    let deltas = [
        -1e-6, -1e-10, -1e-11, -3e-12, -1e-12, -1e-13, 0.0, 1e-13, 1e-12, 3e-12, 1e-11, 1e-10, 1e-6,
    ];
    let mut rnd = xorshift(17);
    let (mut checked, mut near) = (0, 0);
    for q in &polygons {
        let (tol, v) = (q.boundary_tolerance(), q.vertices());
        let (lo, hi) = v.iter().fold((v[0], v[0]), |(lo, hi), a| {
            (
                Point::new(lo.x.min(a.x), lo.y.min(a.y)),
                Point::new(hi.x.max(a.x), hi.y.max(a.y)),
            )
        });
        let mut points: Vec<Point> = v.to_vec();
        for _ in 0..2000 {
            let (s, t) = (1.2 * rnd() - 0.1, 1.2 * rnd() - 0.1);
            points.push(Point::new(
                lo.x + s * (hi.x - lo.x),
                lo.y + t * (hi.y - lo.y),
            ));
        }
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            let d = b - a;
            let inward = Vector::new(-d.y, d.x) / d.norm();
            let mid = a + d * 0.5;
            for &delta in &deltas {
                for side in [1.0, -1.0] {
                    points.push(mid + inward * (side * tol * (1.0 + delta)));
                }
            }
        }
        for &x in &points {
            let want = q.distance_to_boundary(x) <= tol;
            assert_eq!(q.on_boundary(x), want, "{x:?} in {v:?} (tolerance {tol:e})");
            checked += 1;
            near += usize::from(want);
        }
    }
    // Both answers occur, near the tolerance too.
    assert!(
        near > 100 && checked - near > 10_000,
        "{near} of {checked} on the boundary"
    );
}

// Large and degenerate inputs for the partition's triangulation route (n >= 3), checked
// against the invariants and the brute-force oracle (on a subset of cells where n is
// large: the oracle is O(n) clips per cell).

/// Uniform numbers in [0, 1) from xorshift64 with state `seed | 1`.
fn xorshift(seed: u64) -> impl FnMut() -> f64 {
    let mut r = Xorshift::new(seed);
    move || r.unit()
}

/// `n` points uniform in `q` from a fixed seed (xorshift; no proptest shrinking needed).
fn seeded_points(q: &ConvexPolygon, n: usize, seed: u64) -> Vec<Point> {
    let mut next = xorshift(seed);
    let (lo, hi) = q.bounding_box();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p = Point::new(lo.x + (hi.x - lo.x) * next(), lo.y + (hi.y - lo.y) * next());
        if q.signed_distance(p) > 0.0 {
            out.push(p);
        }
    }
    out
}

fn agree_with_oracle_on(
    q: &ConvexPolygon,
    g: &[Point],
    v: &VoronoiPartition,
    cells: impl Iterator<Item = usize>,
) {
    for i in cells {
        let oracle = brute_force_cell(q, g, i);
        assert!(
            same_polygon(v.cell(i).vertices(), &oracle, DIST_REL * q.scale()),
            "cell {i} differs: fast {:?} vs brute force {:?}",
            v.cell(i).vertices(),
            oracle
        );
    }
}

#[test]
fn many_random_sites_match_the_oracle() {
    let hexagon: Vec<Point> = (0..6)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 6.0 + 0.1;
            Point::new(0.5 + 0.5 * a.cos(), 0.5 + 0.45 * a.sin())
        })
        .collect();
    // The unit square, a hexagon, and a long thin strip (whose sites are ordered by
    // rows rather than the Hilbert curve of a mostly empty square).
    let strip = ConvexPolygon::rectangle(0.0, 0.0, 200.0, 1.0).unwrap();
    for q in [
        ConvexPolygon::unit_square(),
        ConvexPolygon::new(&hexagon).unwrap(),
        strip,
    ] {
        let g = seeded_points(&q, 2000, 0x5eed_2000);
        let v = VoronoiPartition::new(&q, &g).unwrap();
        check_partition(&q, &g, &v, AREA_REL, DIST_REL * q.scale()).unwrap();
        agree_with_oracle_on(&q, &g, &v, (0..g.len()).step_by(17));
    }
}

#[test]
fn large_lattice_has_lattice_cells() {
    // 40 x 40 = 1600 sites, every interior Voronoi vertex of degree four (cocircular
    // quadruples: the triangulation picks either diagonal, and the merge removes the
    // zero-length edge between the two circumcentres).
    let q = ConvexPolygon::unit_square();
    let k = 40;
    let h = 1.0 / k as f64;
    let g: Vec<Point> = (0..k * k)
        .map(|m| Point::new((m / k) as f64 * h + 0.5 * h, (m % k) as f64 * h + 0.5 * h))
        .collect();
    let v = VoronoiPartition::new(&q, &g).unwrap();
    check_partition(&q, &g, &v, AREA_REL, DIST_REL).unwrap();
    for i in 0..g.len() {
        let (a, b) = (i / k, i % k);
        let expected = [a > 0, a + 1 < k, b > 0, b + 1 < k]
            .iter()
            .filter(|&&x| x)
            .count();
        assert_eq!(v.neighbors(i).len(), expected, "cell {i}");
        assert_eq!(
            v.cell(i).vertices().len(),
            4,
            "cell {i}: {:?}",
            v.cell(i).vertices()
        );
        assert!((v.cell(i).area() - h * h).abs() <= 1e-15, "cell {i}");
        assert_eq!(v.touches_boundary(i), expected < 4, "cell {i}");
    }
    agree_with_oracle_on(&q, &g, &v, (0..g.len()).step_by(13));
}

#[test]
fn sites_on_the_hull_and_the_boundary_of_q() {
    // Q's corners, points on its edges (collinear hull sites) and random interior sites.
    let q = ConvexPolygon::unit_square();
    let mut g = vec![
        Point::new(0.0, 0.0),
        Point::new(1.0, 0.0),
        Point::new(1.0, 1.0),
        Point::new(0.0, 1.0),
    ];
    for k in 1..10 {
        let t = k as f64 / 10.0;
        g.extend([
            Point::new(t, 0.0),
            Point::new(1.0, t),
            Point::new(1.0 - t, 1.0),
            Point::new(0.0, 1.0 - t * t),
        ]);
    }
    // Generators just outside Q, within the boundary tolerance.
    g.push(Point::new(0.55, 1.0 + 5e-13));
    g.push(Point::new(-5e-13, 0.35));
    g.extend(seeded_points(&q, 150, 77));
    let v = check(&q, &g).unwrap();
    for i in 0..42 {
        assert!(v.touches_boundary(i), "boundary site {i}");
    }
    agree_with_oracle(&q, &g, &v).unwrap();
    // A triangle as Q, with sites along its edges only.
    let t = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(2.0, 0.0),
        Point::new(0.5, 1.5),
    ])
    .unwrap();
    let g: Vec<Point> = (1..12)
        .flat_map(|k| {
            let s = k as f64 / 12.0;
            [
                Point::new(2.0 * s, 0.0),
                Point::new(2.0 - 1.5 * s, 1.5 * s),
                Point::new(0.5 * s, 1.5 * s),
            ]
        })
        .collect();
    let v = check(&t, &g).unwrap();
    agree_with_oracle(&t, &g, &v).unwrap();
}

#[test]
fn near_duplicate_sites() {
    let q = ConvexPolygon::unit_square();
    let mut g = seeded_points(&q, 300, 4242);
    // Pairs 2e-12 apart (twice the coincidence tolerance), in several directions.
    for k in 0..20 {
        let a = 0.3 * k as f64;
        g.push(g[k] + Vector::new(a.cos(), a.sin()) * 2e-12);
    }
    let v = check(&q, &g).unwrap();
    for k in 0..20 {
        assert!(v.neighbors(k).contains(&(300 + k)), "pair {k}");
    }
    agree_with_oracle_on(
        &q,
        &g,
        &v,
        (0..20).chain(300..320).chain((20..300).step_by(7)),
    );
    // Closer than the tolerance: the typed error, naming the pair in order.
    let mut g = seeded_points(&q, 300, 4243);
    g.insert(17, g[250] + Vector::new(3e-13, -2e-13));
    let e = VoronoiPartition::new(&q, &g);
    assert!(
        matches!(
            e,
            Err(GeometryError::CoincidentGenerators {
                first: 17,
                second: 251,
                ..
            })
        ),
        "{e:?}"
    );
    // An exact duplicate among many sites.
    let mut g = seeded_points(&q, 300, 4244);
    g.push(g[123]);
    let e = VoronoiPartition::new(&q, &g);
    assert!(
        matches!(
            e,
            Err(GeometryError::CoincidentGenerators {
                first: 123,
                second: 300,
                ..
            })
        ),
        "{e:?}"
    );
}

#[test]
fn recompute_reuses_state_without_carrying_it_over() {
    // One partition object through changing sizes, regions and inputs (including an
    // error and the collinear fallback) gives the same cells as fresh partitions.
    let square = ConvexPolygon::unit_square();
    let wide = ConvexPolygon::rectangle(-2.0, 0.0, 3.0, 0.5).unwrap();
    let line: Vec<Point> = (0..30)
        .map(|k| Point::new(0.1 + 0.8 * k as f64 / 29.0, 0.25))
        .collect();
    let mut v = VoronoiPartition::default();
    let inputs: Vec<(&ConvexPolygon, Vec<Point>)> = vec![
        (&square, seeded_points(&square, 500, 1)),
        (&square, seeded_points(&square, 37, 2)),
        (&wide, seeded_points(&wide, 400, 3)),
        (&wide, line),
        (
            &square,
            vec![
                Point::new(0.5, 0.5),
                Point::new(0.5, 0.5),
                Point::new(0.1, 0.9),
            ],
        ),
        (&square, seeded_points(&square, 3, 4)),
        (&square, seeded_points(&square, 500, 1)),
    ];
    for (q, g) in &inputs {
        let fresh = VoronoiPartition::new(q, g);
        match v.recompute(q, g) {
            Ok(()) => {
                let fresh = fresh.unwrap();
                check_partition(q, g, &v, AREA_REL, DIST_REL * q.scale()).unwrap();
                for i in 0..g.len() {
                    assert_eq!(v.cell(i).vertices(), fresh.cell(i).vertices());
                    assert_eq!(v.edge_sources(i), fresh.edge_sources(i));
                    assert_eq!(v.neighbors(i), fresh.neighbors(i));
                    assert_eq!(v.touches_boundary(i), fresh.touches_boundary(i));
                }
            }
            Err(e) => {
                assert_eq!(Err(e), fresh.map(|_| ()));
                assert!(v.is_empty());
            }
        }
    }
}

/// The degenerate layouts of issue 15 at sizes where a quadratic route would show (the
/// speed itself is measured by `benches/voronoi.rs`, not here): the invariants on the
/// whole partition where the checker's O(n²) sampling is affordable, and the oracle
/// vertex by vertex on a spread subset of cells.
#[test]
fn large_degenerate_layouts_match_the_oracle() {
    let q = ConvexPolygon::unit_square();
    for layout in Layout::ALL {
        let g = layout.points(4000, 0x15);
        let v = VoronoiPartition::new(&q, &g).unwrap_or_else(|e| panic!("{}: {e}", layout.name()));
        // Exactly collinear layouts take the line route, the rest the triangulation;
        // none the grid (quadratic for them).
        let expected = match layout {
            Layout::Line | Layout::Diagonal => Route::Collinear,
            _ => Route::Delaunay,
        };
        assert_eq!(v.route(), expected, "{}", layout.name());
        let total: f64 = (0..g.len()).map(|i| v.cell(i).area()).sum();
        assert!(
            (total - q.area()).abs() <= AREA_REL * q.area(),
            "{}: areas sum to {total}",
            layout.name()
        );
        agree_with_oracle_on(&q, &g, &v, (0..g.len()).step_by(61));
        let small = layout.points(300, 0x15);
        let v = VoronoiPartition::new(&q, &small).unwrap();
        check_partition(&q, &small, &v, AREA_REL, DIST_REL)
            .unwrap_or_else(|e| panic!("{}: {e}", layout.name()));
    }
}

/// The 101 × 101 lattice including the boundary (robots in Q's corners and along its
/// edges) with two robots 1e-10 apart: every cell a square (or its half or quarter on
/// ∂Q), the close pair split by their bisector and neighbours.
#[test]
fn boundary_lattice_with_a_close_pair() {
    let q = ConvexPolygon::unit_square();
    let k = 101;
    let h = 0.01;
    let mut g: Vec<Point> = (0..k * k)
        .map(|m| Point::new((m / k) as f64 * h, (m % k) as f64 * h))
        .collect();
    // Robot 5100 is the centre (1/2, 1/2); its twin 1e-10 to the right.
    let centre = 50 * k + 50;
    let twin = k * k;
    g.push(g[centre] + Vector::new(1e-10, 0.0));
    let v = VoronoiPartition::new(&q, &g).unwrap();
    let total: f64 = (0..g.len()).map(|i| v.cell(i).area()).sum();
    assert!((total - 1.0).abs() <= AREA_REL);
    for i in 0..k * k {
        // The pair and the cells they cut (their bisectors with the pair tilt by ~1e-8).
        if i == centre || v.neighbors(centre).contains(&i) || v.neighbors(twin).contains(&i) {
            continue;
        }
        let on_edges = [i / k == 0 || i / k == k - 1, i % k == 0 || i % k == k - 1];
        let expected = h * h / f64::from(1 << on_edges.iter().filter(|&&e| e).count());
        // Lattice points i h are rounded: cell corners move by ulps, areas by ~1e-18.
        assert!((v.cell(i).area() - expected).abs() <= 1e-15, "cell {i}");
        assert_eq!(
            v.neighbors(i).len(),
            4 - on_edges.iter().filter(|&&e| e).count(),
            "cell {i}"
        );
    }
    assert!(v.neighbors(centre).contains(&twin));
    assert!(v.neighbors(twin).contains(&centre));
    // The pair shares the centre's square, up to the twin's offset d = 1e-10: each of
    // the four bisectors with the lattice neighbours moves by at most d/2 along its
    // length h, so the union's area changes by at most 4 (d/2) h = 2e-12.
    let pair = v.cell(centre).area() + v.cell(twin).area();
    assert!((pair - h * h).abs() <= 2e-10 * h, "pair area {pair}");
    agree_with_oracle_on(&q, &g, &v, (0..g.len()).step_by(97).chain([centre, twin]));
}

/// Robots closer than the coincidence tolerance keep their typed error naming both, on
/// every route: a line (the collinear route), a lattice and a cluster (the Delaunay
/// route), two robots (the grid route).
#[test]
fn coincident_robots_are_named_on_every_route() {
    let q = ConvexPolygon::unit_square();
    let cases: Vec<(Vec<Point>, usize, usize)> = {
        let mut line = Layout::Line.points(1000, 1);
        line.insert(400, line[700] + Vector::new(4e-13, 0.0));
        let mut lattice = Layout::BoundaryLattice.points(400, 1);
        let dup = lattice[17];
        lattice.push(dup);
        let n = lattice.len();
        let mut cluster = Layout::Cluster.points(500, 2);
        cluster.insert(3, cluster[250] + Vector::new(-3e-13, 5e-13));
        vec![
            (line, 400, 701),
            (lattice, 17, n - 1),
            (cluster, 3, 251),
            (
                vec![Point::new(0.5, 0.5), Point::new(0.5, 0.5 + 9e-13)],
                0,
                1,
            ),
        ]
    };
    for (g, first, second) in cases {
        let e = VoronoiPartition::new(&q, &g);
        assert!(
            matches!(e, Err(GeometryError::CoincidentGenerators { first: a, second: b, .. }) if (a, b) == (first, second)),
            "expected ({first}, {second}): {e:?}"
        );
    }
}

/// A boundary lattice (cocircular quadruples, collinear hull points) carried through
/// shears and slides: every step through the carried route and against the oracle
/// vertex by vertex (the triangulation of cocircular points is not unique, so not bit
/// for bit against a fresh partition).
#[test]
fn carried_lattices_match_the_oracle() {
    let q = ConvexPolygon::unit_square();
    let k = 21;
    let lattice: Vec<Point> = (0..k * k)
        .map(|m| {
            Point::new(
                (m / k) as f64 / (k - 1) as f64,
                (m % k) as f64 / (k - 1) as f64,
            )
        })
        .collect();
    let mut v = VoronoiPartition::new(&q, &lattice).unwrap();
    let mut carried = 0;
    for step in 1..12 {
        let s = step as f64 * 2e-3;
        let p: Vec<Point> = lattice
            .iter()
            .enumerate()
            .map(|(m, x)| {
                let (i, j) = (m / k, m % k);
                let inside = |a: usize| a > 0 && a < k - 1;
                if inside(i) && inside(j) {
                    Point::new(x.x + s * (x.y - 0.5), x.y)
                } else if inside(i) {
                    Point::new(x.x + s * (m % 3) as f64, x.y)
                } else {
                    *x
                }
            })
            .collect();
        v.recompute(&q, &p).unwrap();
        carried += usize::from(v.route() == Route::CarriedDelaunay);
        check_partition(&q, &p, &v, AREA_REL, DIST_REL).unwrap();
        agree_with_oracle(&q, &p, &v).unwrap();
    }
    assert!(carried >= 8, "only {carried} of 11 steps carried");
}

/// The body of `carried_partitions_match_fresh_ones`: `steps` random moves (size, seed)
/// of the generators, each step's carried partition against a fresh one (bit for bit)
/// and the oracle.
fn carried_matches_fresh(
    q: &ConvexPolygon,
    g: &[Point],
    steps: &[(f64, u64)],
) -> Result<(), TestCaseError> {
    let mut carried = check(q, g)?;
    let mut p = g.to_vec();
    let spacing = (q.area() / g.len() as f64).sqrt();
    for &(size, seed) in steps {
        let mut next = xorshift(seed);
        for x in p.iter_mut() {
            let (dx, dy) = (next() - 0.5, next() - 0.5);
            *x = q.closest_point(*x + Vector::new(dx, dy) * (size * size * spacing));
        }
        let fresh = check(q, &p)?;
        carried
            .recompute(q, &p)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        for i in 0..p.len() {
            prop_assert_eq!(carried.cell(i).vertices(), fresh.cell(i).vertices());
            prop_assert_eq!(carried.neighbors(i), fresh.neighbors(i));
            prop_assert_eq!(carried.touches_boundary(i), fresh.touches_boundary(i));
        }
        agree_with_oracle(q, &p, &carried)?;
    }
    Ok(())
}

/// Small moves of many robots are carried, in the unit square and at 1000× its
/// coordinates (metres over a kilometre): the update's safety bound
/// `(D − 4δ²)² > 16 δ² L²` compares squared areas with squared displacements times
/// squared lengths, so a thin triangle whose height is within a few δ of folding is
/// unsafe at any scale, its fastest vertex removed and inserted again; a bound that
/// called it safe would leave a folded triangle, which the update or the cell pass's
/// check then rejects, and the partition falls back to a fresh triangulation (the cells
/// the same, so only the route shows it). 2000 random sites, 20 steps of up to 1.5e-3
/// of the side per robot (a 15th of the spacing): every step carried, every cell the
/// fresh one's, bit for bit.
#[test]
fn small_moves_are_carried_at_any_scale() {
    for side in [1.0, 1000.0] {
        let q = ConvexPolygon::new(&[
            Point::new(0.0, 0.0),
            Point::new(side, 0.0),
            Point::new(side, side),
            Point::new(0.0, side),
        ])
        .unwrap();
        let mut p = seeded_points(&q, 2000, 0x9e37_79b9_7f4a_7c15);
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut carried = VoronoiPartition::new(&q, &p).unwrap();
        for step in 0..20 {
            for x in p.iter_mut() {
                let d = Vector::new(next() - 0.5, next() - 0.5) * (3e-3 * side);
                *x = q.closest_point(*x + d);
            }
            carried.recompute(&q, &p).unwrap();
            assert_eq!(
                carried.route(),
                Route::CarriedDelaunay,
                "side {side}, step {step}"
            );
            let fresh = VoronoiPartition::new(&q, &p).unwrap();
            for i in 0..p.len() {
                assert_eq!(
                    carried.cell(i).vertices(),
                    fresh.cell(i).vertices(),
                    "side {side}, step {step}, cell {i}"
                );
            }
        }
    }
}

/// A cell away from ∂Q is its fan of circumcentres (the Delaunay route's interior
/// case), started at its lexicographically smallest vertex (by x, then y), so that the
/// list, and every sum over the cell's fan, depends on the positions only, not on where
/// the walk around the site began. Checked on random layouts of 50 to 2000 sites: every
/// cell that does not touch the boundary starts at its smallest vertex (the clipping
/// route, which starts wherever the cuts leave it, would not).
#[test]
fn interior_cells_start_at_their_smallest_vertex() {
    let q = ConvexPolygon::unit_square();
    for n in [50, 300, 2000] {
        let g = seeded_points(&q, n, n as u64);
        let v = VoronoiPartition::new(&q, &g).unwrap();
        assert_eq!(v.route(), Route::Delaunay);
        let mut interior = 0;
        for i in 0..n {
            if v.touches_boundary(i) {
                continue;
            }
            interior += 1;
            let vs = v.cell(i).vertices();
            let smallest = vs
                .iter()
                .min_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)))
                .unwrap();
            assert_eq!(vs[0], *smallest, "{n} sites, cell {i}");
        }
        assert!(
            interior >= n / 3,
            "{n} sites: only {interior} interior cells"
        );
    }
}
