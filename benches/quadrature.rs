//! The moment computation (mass, first moment, centroid, cost) per cell for each rule,
//! on the cells of a real 1000-robot and a real 10-robot partition under the paper's
//! density. `cargo bench -p ladybug-benches --bench quadrature`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ladybug_benches::{lloyd_partition, paper_density};
use ladybug_quadrature::{Rule, coverage_moments};
use std::hint::black_box;

fn moments(c: &mut Criterion) {
    let rules = [
        ("grid7x7", Rule::PaperGrid),
        ("triangle4", Rule::Triangle { degree: 4 }),
        ("triangle8_default", Rule::default()),
        ("triangle12", Rule::Triangle { degree: 12 }),
        ("triangle20", Rule::Triangle { degree: 20 }),
        (
            "adaptive1e-6",
            Rule::Adaptive {
                tolerance: 1e-6,
                max_evaluations: 10_000_000,
            },
        ),
        (
            "adaptive1e-10",
            Rule::Adaptive {
                tolerance: 1e-10,
                max_evaluations: 10_000_000,
            },
        ),
    ];
    for (n, iterations) in [(1000, 30), (10, 60)] {
        let (p, v) = lloyd_partition(n, 2008, iterations);
        let mut group = c.benchmark_group(format!("coverage_moments_per_cell_{n}_robots"));
        group.sample_size(20);
        group.throughput(Throughput::Elements(n as u64));
        for (name, rule) in &rules {
            group.bench_with_input(BenchmarkId::new(*name, n), rule, |b, rule| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for (i, &pi) in p.iter().enumerate() {
                        acc += coverage_moments(v.cell(i), pi, black_box(rule), paper_density)
                            .expect("valid")
                            .mass;
                    }
                    acc
                });
            });
        }
        group.finish();
    }
}

criterion_group!(benches, moments);
criterion_main!(benches);
