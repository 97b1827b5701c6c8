//! The parts of the cost floor of one robot-step (docs/performance.md), each measured
//! here at the active SIMD level (`LADYBUG_SIMD=baseline|avx2|avx512` forces one):
//!
//! `cargo run --release -p ladybug-benches --example floor_parts`
//!
//! - the cell: the bounded Voronoi partition of n = 1000 uniform sites, per site;
//! - the exponential: one dispatched `exp_in_place` over 4096 arguments, per exp;
//! - arithmetic: a dispatched kernel of independent IEEE multiplications and additions
//!   on 16-lane rows (the kernels' shape, no fused multiply-add), per operation;
//! - the points per cell of the default rule on a real 1000-robot partition.
//!
//! Times are this thread's time on a CPU (medians of 7 runs of at least some 20 ms each:
//! the clock advances by scheduler ticks), not the wall clock.
//!
//! The floor is then `cell + exps × t_exp + flops × t_flop`, with the operation counts
//! of the kernels (per quadrature point and per robot, counted from the code: see the
//! printed table), and the learner's operations counted at the same rate (an
//! optimistic floor: the learner's small m × m products and its Cholesky, a chain of
//! 10 square roots and divisions, do not fill 16 lanes).
use ladybug_benches::{lloyd_partition, simd_level_from_env, uniform_unit_square};
use ladybug_control::{GaussianMixture, cell_coverage, exp_in_place};
use ladybug_geometry::{ConvexPolygon, VoronoiPartition};
use ladybug_quadrature::simd::{self, Simd, WithSimd};
use ladybug_quadrature::{BATCH, Rule};
use std::hint::black_box;
use std::time::Instant;

/// Independent multiply-add chains on 8 rows of 16 lanes: 2 operations per lane and step.
struct Flops<'a>(&'a mut [[f64; BATCH]; 8], usize);

impl WithSimd for Flops<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        // 128 independent chains in one contiguous array (16 vectors of 8 lanes at
        // AVX-512), each step a multiplication and an addition per lane.
        let mut acc = [0.0; 8 * BATCH];
        for (a, r) in acc.chunks_exact_mut(BATCH).zip(self.0.iter()) {
            a.copy_from_slice(r);
        }
        for _ in 0..self.1 {
            for x in acc.iter_mut() {
                *x = *x * 0.999_999_9 + 1e-9;
            }
        }
        for (a, r) in acc.chunks_exact(BATCH).zip(self.0.iter_mut()) {
            r.copy_from_slice(a);
        }
    }
}

/// This thread's time on a CPU (`/proc/thread-self/schedstat`, ns), so that the figures
/// do not count the time a loaded machine gives to other processes; the wall clock where
/// that file does not exist.
struct CpuClock(Option<u64>, Instant);

impl CpuClock {
    fn on_cpu() -> Option<u64> {
        std::fs::read_to_string("/proc/thread-self/schedstat")
            .ok()?
            .split_whitespace()
            .next()?
            .parse()
            .ok()
    }
    fn start() -> Self {
        Self(Self::on_cpu(), Instant::now())
    }
    /// Seconds since `start`.
    fn elapsed(&self) -> f64 {
        match (self.0, Self::on_cpu()) {
            (Some(a), Some(b)) => (b - a) as f64 * 1e-9,
            _ => self.1.elapsed().as_secs_f64(),
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let level = simd_level_from_env();
    let runs = 7;
    // The cell.
    let q = ConvexPolygon::unit_square();
    let sites = uniform_unit_square(1000, 7);
    let mut v = VoronoiPartition::new(&q, &sites).expect("valid sites");
    let cell_ns = median(
        (0..runs)
            .map(|_| {
                let t = CpuClock::start();
                for _ in 0..200 {
                    v.recompute(&q, &sites).expect("valid sites");
                }
                t.elapsed() / 200e3 * 1e9
            })
            .collect(),
    );
    // The exponential.
    let args: Vec<f64> = (0..4096)
        .map(|k| -30.0 * (k as f64 + 0.5) / 4096.0)
        .collect();
    let mut buf = args.clone();
    let exp_ns = median(
        (0..runs)
            .map(|_| {
                let t = CpuClock::start();
                for _ in 0..10_000 {
                    buf.copy_from_slice(&args);
                    exp_in_place(black_box(&mut buf));
                }
                t.elapsed() / (10_000.0 * 4096.0) * 1e9
            })
            .collect(),
    );
    // Arithmetic.
    let mut rows = [[1.0; BATCH]; 8];
    let steps = 2_000_000;
    let flop_ns = median(
        (0..runs)
            .map(|_| {
                let t = CpuClock::start();
                simd::dispatch(Flops(black_box(&mut rows), steps));
                t.elapsed() / (steps * 8 * BATCH * 2) as f64 * 1e9
            })
            .collect(),
    );
    black_box(rows);
    // Points per cell of the default rule on a real partition.
    let (p, cells) = lloyd_partition(1000, 2008, 30);
    let phi = GaussianMixture::paper();
    let points: usize = p
        .iter()
        .enumerate()
        .map(|(i, &pi)| {
            cell_coverage(cells.cell(i), pi, &phi, &Rule::default())
                .expect("valid")
                .evaluations
        })
        .sum();
    let per_cell = points as f64 / p.len() as f64;

    // Operation counts, from the code (per quadrature point unless said otherwise):
    // mapping a rule point (x, y, w) 9; non-adaptive: per Gaussian d = q − μ (2), d² (3),
    // × c (1), × n (1), w × · + (2) = 9, two Gaussians 18; the sums' operands (w f, dx,
    // dy, ½d²: 7) and four dot products (2 each: 8). Adaptive: six axis factors ((t − μ)²
    // c: 3 each, 18), nine rows (2 each, 18), φ̂ (10 × 2), w dx and w dy (4), 23 dot
    // products (46). Learner per robot: F (100 × 3), F â and Λ â (2 × 100 × 2), the Λ and λ
    // steps (65 × 3), the right-hand side (10 × 7), the Cholesky (Σ_j j (m − j) × 2 ≈ 330)
    // and the two solves (2 × 45 × 2): about 1300.
    let (na_flops, ad_flops, learner_flops) = (
        9.0 + 18.0 + 7.0 + 8.0,
        9.0 + 18.0 + 18.0 + 20.0 + 4.0 + 46.0,
        1300.0,
    );
    let (na_exps, ad_exps) = (2.0 * per_cell, 6.0 * per_cell + 12.0);
    let na = cell_ns + na_exps * exp_ns + na_flops * per_cell * flop_ns;
    let ad = cell_ns + ad_exps * exp_ns + (ad_flops * per_cell + learner_flops) * flop_ns;
    println!(
        "simd {level}: cell {cell_ns:.0} ns per site, exp {exp_ns:.2} ns, {flop_ns:.3} ns per operation, {per_cell:.1} points per cell"
    );
    println!(
        "non-adaptive floor: cell {:.2} + exps {:.0} x {exp_ns:.2} ns = {:.2} + arithmetic {:.0} ops = {:.2} -> {:.2} us per robot-step",
        cell_ns / 1e3,
        na_exps,
        na_exps * exp_ns / 1e3,
        na_flops * per_cell,
        na_flops * per_cell * flop_ns / 1e3,
        na / 1e3
    );
    println!(
        "adaptive floor: cell {:.2} + exps {:.0} x {exp_ns:.2} ns = {:.2} + arithmetic {:.0} ops = {:.2} + learner {learner_flops:.0} ops = {:.2} -> {:.2} us per robot-step",
        cell_ns / 1e3,
        ad_exps,
        ad_exps * exp_ns / 1e3,
        ad_flops * per_cell,
        ad_flops * per_cell * flop_ns / 1e3,
        learner_flops * flop_ns / 1e3,
        ad / 1e3
    );
}
