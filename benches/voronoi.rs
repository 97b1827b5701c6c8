//! The bounded Voronoi partition of the unit square, per site, against voronoice
//! (Delaunator triangulation + Voronoi cells clipped to a rectangle) in the same run.
//!
//! `cargo bench -p ladybug-benches --bench voronoi`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ladybug_benches::{SIZES, uniform_unit_square};
use ladybug_geometry::{ConvexPolygon, VoronoiPartition};
use std::hint::black_box;
use voronoice::{BoundingBox, VoronoiBuilder};

fn partition(c: &mut Criterion) {
    let q = ConvexPolygon::unit_square();
    let mut group = c.benchmark_group("bounded_voronoi_unit_square");
    group.sample_size(20);
    for &n in &SIZES {
        let sites = uniform_unit_square(n, 0x5eed + n as u64);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("ladybug_reused", n), &sites, |b, s| {
            let mut v = VoronoiPartition::new(&q, s).unwrap();
            b.iter(|| v.recompute(&q, black_box(s)).unwrap());
        });
        group.bench_with_input(BenchmarkId::new("ladybug_fresh", n), &sites, |b, s| {
            b.iter(|| VoronoiPartition::new(&q, black_box(s)).unwrap());
        });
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

criterion_group!(benches, partition);
criterion_main!(benches);
