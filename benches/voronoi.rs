//! The bounded Voronoi partition of the unit square, per site, against voronoice
//! (Delaunator triangulation + Voronoi cells clipped to a rectangle) in the same run; the
//! carried route (a control step's small motion); and the degenerate layouts of issue 15
//! against uniform sites at the same n.
//!
//! `cargo bench -p ladybug-benches --bench voronoi`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ladybug_benches::{SIZES, uniform_unit_square};
use ladybug_geometry::{ConvexPolygon, Point, Triangulation, VoronoiPartition};
use ladybug_testkit::strategies::Layout;
use std::hint::black_box;
use voronoice::{BoundingBox, VoronoiBuilder};

fn partition(c: &mut Criterion) {
    let q = ConvexPolygon::unit_square();
    let mut group = c.benchmark_group("bounded_voronoi_unit_square");
    group.sample_size(20);
    for &n in &SIZES {
        let sites = uniform_unit_square(n, 0x5eed + n as u64);
        group.throughput(Throughput::Elements(n as u64));
        // Buffers reused, triangulated afresh each time (the same sites: a carried
        // triangulation would have nothing to do).
        group.bench_with_input(BenchmarkId::new("ladybug_reused", n), &sites, |b, s| {
            let mut v = VoronoiPartition::new(&q, s).unwrap();
            v.set_triangulation(Triangulation::Fresh);
            b.iter(|| v.recompute(&q, black_box(s)).unwrap());
        });
        group.bench_with_input(BenchmarkId::new("ladybug_fresh", n), &sites, |b, s| {
            b.iter(|| VoronoiPartition::new(&q, black_box(s)).unwrap());
        });
        // A control step: every site moved by up to 0.05 of the spacing (back and forth
        // between two sets, so that every recompute carries the triangulation).
        let moved = nudged(&sites, 0.05);
        group.bench_with_input(
            BenchmarkId::new("ladybug_carried", n),
            &(sites.clone(), moved),
            |b, (s, m)| {
                let mut v = VoronoiPartition::new(&q, s).unwrap();
                let mut flip = false;
                b.iter(|| {
                    flip = !flip;
                    v.recompute(&q, black_box(if flip { m } else { s }))
                        .unwrap()
                });
            },
        );
        let vsites: Vec<voronoice::Point> = sites
            .iter()
            .map(|p| voronoice::Point { x: p.x, y: p.y })
            .collect();
        group.bench_with_input(BenchmarkId::new("voronoice", n), &vsites, |b, s| {
            b.iter(|| {
                let v = VoronoiBuilder::default()
                    .set_sites(black_box(s.clone()))
                    .set_bounding_box(BoundingBox::new(
                        voronoice::Point { x: 0.5, y: 0.5 },
                        1.0,
                        1.0,
                    ))
                    .build()
                    .unwrap();
                // Touch every cell so the cells are really built.
                let mut acc = 0usize;
                for cell in v.iter_cells() {
                    acc += cell.iter_vertices().count();
                }
                acc
            });
        });
    }
    group.finish();
}

/// `sites` each moved by a seeded displacement of up to `fraction` of the mean spacing
/// in each coordinate, reflected at the square's edges.
fn nudged(sites: &[Point], fraction: f64) -> Vec<Point> {
    let noise = uniform_unit_square(sites.len(), 0xd1ce);
    let size = fraction / (sites.len() as f64).sqrt();
    let reflect = |x: f64| {
        if x < 0.0 {
            -x
        } else if x > 1.0 {
            2.0 - x
        } else {
            x
        }
    };
    sites
        .iter()
        .zip(&noise)
        .map(|(p, w)| {
            Point::new(
                reflect(p.x + size * (w.x - 0.5)),
                reflect(p.y + size * (w.y - 0.5)),
            )
        })
        .collect()
}

/// Issue 15's configurations, triangulated afresh (what `ladybug cells` and a first step
/// cost), against uniform sites (`uniform`) at the same n.
fn degenerate(c: &mut Criterion) {
    let q = ConvexPolygon::unit_square();
    let mut group = c.benchmark_group("degenerate_layouts");
    group.sample_size(10);
    for n in [1_000, 10_000] {
        for layout in Layout::ALL {
            let sites = layout.points(n, 7);
            group.throughput(Throughput::Elements(sites.len() as u64));
            group.bench_with_input(BenchmarkId::new(layout.name(), n), &sites, |b, s| {
                let mut v = VoronoiPartition::new(&q, s).unwrap();
                v.set_triangulation(Triangulation::Fresh);
                b.iter(|| v.recompute(&q, black_box(s)).unwrap());
            });
        }
    }
    group.finish();
}

criterion_group!(benches, partition, degenerate);
criterion_main!(benches);
