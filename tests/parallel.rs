//! Same seed, same configuration: bit-identical results whatever the thread count.
//! The per-robot work runs on rayon; each robot writes only its own slots, so 1 and 2
//! threads must give the same bits. Networks are large enough (600 robots) to be split
//! into many parallel tasks.

use ladybug_adaptation::{AdaptationGains, AdaptiveSimulation};
use ladybug_control::{BasisNetwork, Integrator, NonAdaptiveSimulation};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_testkit::strategies::seeded_points;

fn starts(n: usize) -> Vec<Point> {
    seeded_points(&ConvexPolygon::unit_square(), n, 0x9e37_79b9_7f4a_7c15)
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn non_adaptive_steps_do_not_depend_on_threads() {
    let run = |threads: usize, integrator: Integrator| -> Vec<u64> {
        pool(threads).install(|| {
            let n = 600;
            let mut sim = NonAdaptiveSimulation::builder(&starts(n))
                .ladybug(10.0, 5)
                .integrator(integrator)
                .dt(0.005)
                .build()
                .unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            sim.state().iter().map(|v| v.to_bits()).collect()
        })
    };
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        let one = run(1, integrator);
        assert_eq!(
            one,
            run(2, integrator),
            "{integrator:?}: 1 and 2 threads differ"
        );
        assert_eq!(
            one,
            run(3, integrator),
            "{integrator:?}: 1 and 3 threads differ"
        );
    }
}

#[test]
fn adaptive_steps_do_not_depend_on_threads() {
    let basis = BasisNetwork::paper();
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    let run = |threads: usize, consensus: f64| -> Vec<u64> {
        pool(threads).install(|| {
            let n = 600;
            let gains = AdaptationGains::new(
                5.0,
                vec![1.0; 10],
                0.1,
                ladybug_adaptation::DataWeight::SpeedSquared,
                consensus,
            )
            .unwrap();
            let truth = basis.with_parameters(a.clone(), 0.1).unwrap();
            let mut sim = AdaptiveSimulation::builder(&starts(n))
                .truth(truth)
                .gains(gains)
                .ladybug(10.0, 5)
                .dt(0.005)
                .build()
                .unwrap();
            for _ in 0..5 {
                sim.step().unwrap();
            }
            sim.state().iter().map(|v| v.to_bits()).collect()
        })
    };
    for consensus in [0.0, 1.0] {
        assert_eq!(
            run(1, consensus),
            run(2, consensus),
            "consensus {consensus}: 1 and 2 threads differ"
        );
    }
}

/// Every cell as (vertex bits, edge sources, neighbours, touches the boundary).
type Cells = Vec<(
    Vec<(u64, u64)>,
    Vec<ladybug_geometry::EdgeSource>,
    Vec<usize>,
    bool,
)>;

fn cells(v: &ladybug_geometry::VoronoiPartition) -> Cells {
    (0..v.len())
        .map(|i| {
            (
                v.cell(i)
                    .vertices()
                    .iter()
                    .map(|p| (p.x.to_bits(), p.y.to_bits()))
                    .collect(),
                v.edge_sources(i).to_vec(),
                v.neighbors(i).to_vec(),
                v.touches_boundary(i),
            )
        })
        .collect()
}

fn assert_same(name: &str, one: &[Cells], other: &[Cells], threads: usize) {
    assert_eq!(one.len(), other.len());
    for (step, (a, b)) in one.iter().zip(other).enumerate() {
        assert_eq!(a.len(), b.len());
        for (i, (ca, cb)) in a.iter().zip(b).enumerate() {
            assert_eq!(
                ca, cb,
                "{name}, partition {step}, cell {i}: 1 and {threads} threads differ"
            );
        }
    }
}

/// The partition alone, fresh and recomputed (buffers reused), in 1-, 2- and 3-thread
/// pools: its cells are computed in parallel blocks (and the circumcentres in parallel
/// runs), fixed whatever the thread count, so the bits must not change.
#[test]
fn voronoi_partition_does_not_depend_on_threads() {
    use ladybug_geometry::VoronoiPartition;
    let square = ConvexPolygon::unit_square();
    let polygon = ConvexPolygon::new(&[
        Point::new(0.0, 0.0),
        Point::new(2.0, -0.5),
        Point::new(3.0, 0.7),
        Point::new(2.5, 2.0),
        Point::new(0.4, 2.2),
        Point::new(-0.6, 1.0),
    ])
    .unwrap();
    for (name, q) in [("unit square", &square), ("hexagon", &polygon)] {
        // 20 000 sites: enough for the parallel passes to split them into many runs.
        let sites = seeded_points(q, 20_000, 0x2545_f491_4f6c_dd1d);
        // A fresh partition, then the same one reused for fewer sites and again more
        // (buffers kept and reused).
        let run = |threads: usize| -> Vec<Cells> {
            pool(threads).install(|| {
                let mut v = VoronoiPartition::new(q, &sites).unwrap();
                let mut out = vec![cells(&v)];
                for n in [6000, 20_000] {
                    v.recompute(q, &sites[..n]).unwrap();
                    out.push(cells(&v));
                }
                out
            })
        };
        let one = run(1);
        for threads in [2, 3] {
            assert_same(name, &one, &run(threads), threads);
        }
    }
}

/// The carried route (the triangulation of the last step moved to the new positions:
/// safety tests and edge tests in parallel, removals, flips and insertions in a fixed
/// order) through small steps, steps that make some robots jump, and steps that move
/// robots onto the boundary, in 1-, 2- and 3-thread pools: the same bits, and the same
/// bits as triangulating afresh every step (uniform sites: no four cocircular).
#[test]
fn carried_partitions_do_not_depend_on_threads() {
    use ladybug_geometry::{Route, Triangulation, VoronoiPartition};
    let q = ConvexPolygon::unit_square();
    let n = 20_000;
    let start = seeded_points(&q, n, 0x5851_f42d_4c95_7f2d);
    let noise = seeded_points(&q, n, 0x1405_7b7e_f767_814f);
    let spacing = 1.0 / (n as f64).sqrt();
    let steps: Vec<Vec<Point>> = {
        let mut p = start.clone();
        (0..6)
            .map(|step| {
                for (k, x) in p.iter_mut().enumerate() {
                    let w = noise[(k * 7 + step * 13) % n];
                    let size = [0.02, 0.1, 0.5][step % 3] * spacing;
                    let mut y = *x + (w - Point::new(0.5, 0.5)) * size;
                    if step == 4 && k % 97 == 0 {
                        // A few jump far; a few land on the boundary.
                        y = Point::new(w.y, w.x);
                    }
                    if step == 5 && k % 89 == 0 {
                        y = Point::new(y.x, 0.0);
                    }
                    *x = q.closest_point(y);
                }
                p.clone()
            })
            .collect()
    };
    let run = |threads: usize, triangulation: Triangulation| -> Vec<Cells> {
        pool(threads).install(|| {
            let mut v = VoronoiPartition::new(&q, &start).unwrap();
            v.set_triangulation(triangulation);
            steps
                .iter()
                .map(|p| {
                    v.recompute(&q, p).unwrap();
                    // Every step carried (none needed a rebuild), or fresh as asked.
                    let expected = match triangulation {
                        Triangulation::Carried => Route::CarriedDelaunay,
                        Triangulation::Fresh => Route::Delaunay,
                    };
                    assert_eq!(v.route(), expected);
                    cells(&v)
                })
                .collect()
        })
    };
    let one = run(1, Triangulation::Carried);
    for threads in [2, 3] {
        assert_same(
            "carried",
            &one,
            &run(threads, Triangulation::Carried),
            threads,
        );
    }
    assert_same(
        "carried against fresh",
        &one,
        &run(2, Triangulation::Fresh),
        2,
    );
}

/// `network_coverage` (the cost H and every cell's quantities, eq. 1–4) integrates the
/// cells in parallel and sums H in robot order: the same bits as the plain cell-by-cell
/// loop over `cell_coverage` (the oracle, here), in 1-, 2- and 3-thread pools, with the
/// accuracy-driven rule the built-in scenarios use.
#[test]
fn network_coverage_is_the_cell_by_cell_loop_on_any_threads() {
    use ladybug_control::{CellCoverage, GaussianMixture, cell_coverage, network_coverage};
    use ladybug_geometry::VoronoiPartition;
    use ladybug_quadrature::{DEFAULT_TOLERANCE, Rule};
    let q = ConvexPolygon::unit_square();
    let sites = starts(600);
    let v = VoronoiPartition::new(&q, &sites).unwrap();
    let phi = GaussianMixture::paper();
    let rule = Rule::auto(DEFAULT_TOLERANCE).unwrap();
    let bits = |c: &CellCoverage| {
        [
            c.mass,
            c.moment.x,
            c.moment.y,
            c.centroid.x,
            c.centroid.y,
            c.cost,
        ]
        .map(f64::to_bits)
        .to_vec()
    };
    let mut want_cost = 0.0;
    let mut want = Vec::new();
    for (i, &p) in sites.iter().enumerate() {
        let c = cell_coverage(v.cell(i), p, &phi, &rule).unwrap();
        want_cost += c.cost;
        want.push(bits(&c));
    }
    for threads in [1, 2, 3] {
        let mut out = vec![];
        let cost = pool(threads)
            .install(|| network_coverage(&v, &phi, &rule, &mut out))
            .unwrap();
        assert_eq!(cost.to_bits(), want_cost.to_bits(), "{threads} threads: H");
        assert_eq!(out.len(), want.len());
        for (i, (c, w)) in out.iter().zip(&want).enumerate() {
            assert_eq!(&bits(c), w, "{threads} threads, cell {i}");
        }
    }
}

/// A density that is zero on the half of the unit square away from robot 0: every cell
/// there has zero mass, so several robots fail, robot 0 not; the error names the first of
/// them in index order (as the cell-by-cell loop finds it), whatever the thread count.
#[test]
fn network_coverage_names_the_first_failing_robot() {
    use ladybug_control::{
        ControlError, SensoryFunction, cell_coverage, network_coverage, values_chunk_per_point,
    };
    use ladybug_geometry::VoronoiPartition;
    use ladybug_quadrature::{BATCH, DensityScale, PointBatch, Rule};
    /// φ = 1 on the side of x = 1/2 where robot 0 is (`self.0`: that side is x < 1/2), 0 on the other.
    struct Half(bool);
    impl SensoryFunction for Half {
        fn value(&self, q: Point) -> f64 {
            if (q.x < 0.5) == self.0 { 1.0 } else { 0.0 }
        }
        fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]) {
            values_chunk_per_point(self, batches, out);
        }
        fn lower_bound_on(&self, _: &ConvexPolygon) -> (f64, Point) {
            (0.0, Point::new(0.5, 0.5))
        }
        fn length_scales(&self) -> Option<DensityScale<'_>> {
            None
        }
    }
    let q = ConvexPolygon::unit_square();
    let sites = starts(600);
    let v = VoronoiPartition::new(&q, &sites).unwrap();
    let rule = Rule::default();
    let phi = Half(sites[0].x < 0.5);
    let failing: Vec<usize> = (0..sites.len())
        .filter(|&i| cell_coverage(v.cell(i), sites[i], &phi, &rule).is_err())
        .collect();
    // Many failures, not starting at robot 0: picking any other than the first would show.
    assert!(failing.len() > 100 && failing[0] > 0, "{failing:?}");
    for threads in [1, 2, 3] {
        let mut out = vec![];
        match pool(threads).install(|| network_coverage(&v, &phi, &rule, &mut out)) {
            Err(ControlError::Quadrature { robot, .. }) => {
                assert_eq!(robot, failing[0], "{threads} threads")
            }
            other => panic!("{threads} threads: {other:?}"),
        }
    }
}

/// The adaptive run's metrics (V, eq. 27; H; the errors; `mineig Λ_i`, eq. 34) are
/// computed per robot in parallel and summed in robot order: the same bits in 1-, 2- and
/// 3-thread pools, and `mineig Λ_i` is nalgebra's full `SymmetricEigen` (the oracle; the
/// library asks for the eigenvalues alone).
#[test]
fn adaptive_metrics_do_not_depend_on_threads() {
    let basis = BasisNetwork::paper();
    let mut a = vec![0.1; 10];
    a[1] = 100.0;
    a[9] = 100.0;
    let run = |threads: usize| {
        pool(threads).install(|| {
            let truth = basis.with_parameters(a.clone(), 0.1).unwrap();
            let mut sim = AdaptiveSimulation::builder(&starts(600))
                .truth(truth)
                .ladybug(10.0, 5)
                .dt(0.005)
                .build()
                .unwrap();
            for _ in 0..20 {
                sim.step().unwrap();
            }
            let m = sim.metrics().unwrap();
            let oracle: Vec<u64> = (0..600)
                .map(|i| {
                    let l = sim.learner(i).lambda_matrix();
                    nalgebra::SymmetricEigen::new(l).eigenvalues.min().to_bits()
                })
                .collect();
            let got: Vec<u64> = m.pe_eigenvalues.iter().map(|e| e.to_bits()).collect();
            assert_eq!(got, oracle, "{threads} threads: mineig Λ_i");
            // Λ_i has grown from 0 along the path: the bits compared are not all zeros.
            assert!(m.pe_eigenvalues.iter().any(|&e| e > 0.0));
            let scalars = [
                m.lyapunov,
                m.cost,
                m.mean_true_error,
                m.mean_estimated_error,
                m.mean_parameter_error,
            ];
            (scalars.map(f64::to_bits), got)
        })
    };
    let one = run(1);
    for threads in [2, 3] {
        assert_eq!(one, run(threads), "1 and {threads} threads differ");
    }
}

/// A partition computed from a thread outside every rayon pool (as `ladybug cells`, the
/// Python package and the swarm's observer compute theirs): a recompute that splits enters
/// the global pool once, or, on a one-thread pool, runs every pass on the calling thread
/// (`VoronoiPartition::recompute`). The same bits as inside a 1-thread and a 2-thread pool,
/// built afresh and carried.
#[test]
fn partitions_from_outside_the_pool_do_not_depend_on_where_they_run() {
    use ladybug_geometry::VoronoiPartition;
    let q = ConvexPolygon::unit_square();
    let start = seeded_points(&q, 20_000, 0x9e37_79b9_7f4a_7c15);
    let moved: Vec<Point> = start
        .iter()
        .map(|p| q.closest_point(Point::new(p.x + 1e-4 * p.y, p.y - 1e-4 * p.x)))
        .collect();
    let run = || -> Vec<Cells> {
        let mut v = VoronoiPartition::new(&q, &start).unwrap();
        let first = cells(&v);
        v.recompute(&q, &moved).unwrap();
        vec![first, cells(&v)]
    };
    // On a thread of its own, outside every pool.
    let outside = std::thread::scope(|s| {
        s.spawn(|| {
            assert!(rayon::current_thread_index().is_none());
            run()
        })
        .join()
        .unwrap()
    });
    for threads in [1, 2] {
        assert_same(
            "outside the pool",
            &pool(threads).install(run),
            &outside,
            threads,
        );
    }
}

/// Robots moved onto their neighbours (two pairs closer than the coincidence tolerance)
/// make a carried recompute fail with the same pair named on 1, 2 and 3 threads and from
/// outside the pool, one of the two: the circumcentre pass that finds them splits among
/// the threads from 1024 triangles (here about 6000) and reports its smallest failing
/// triangle's pair (`Mesh::finish`, a minimum through an atomic, so the split cannot
/// change which).
#[test]
fn coincident_generators_are_named_alike_on_any_threads() {
    use ladybug_geometry::{GeometryError, Vector, VoronoiPartition};
    let q = ConvexPolygon::unit_square();
    let start = seeded_points(&q, 3000, 0x5851_f42d_4c95_7f2d);
    let nearest = |i: usize| {
        (0..start.len())
            .filter(|&j| j != i)
            .min_by(|&a, &b| {
                let (da, db) = ((start[a] - start[i]).norm(), (start[b] - start[i]).norm());
                da.total_cmp(&db)
            })
            .unwrap()
    };
    let mut moved = start.clone();
    let mut pairs = Vec::new();
    for i in [123, 2500] {
        let j = nearest(i);
        moved[i] = start[j] + Vector::new(3e-13, -2e-13);
        pairs.push((i.min(j), i.max(j)));
    }
    let name = || {
        let mut v = VoronoiPartition::new(&q, &start).unwrap();
        match v.recompute(&q, &moved) {
            Err(GeometryError::CoincidentGenerators { first, second, .. }) => (first, second),
            other => panic!("expected coincident generators: {other:?}"),
        }
    };
    let outside = std::thread::scope(|s| s.spawn(name).join().unwrap());
    assert!(
        pairs.contains(&outside),
        "{outside:?} is not one of {pairs:?}"
    );
    for threads in [1, 2, 3] {
        assert_eq!(pool(threads).install(name), outside, "{threads} threads");
    }
}
