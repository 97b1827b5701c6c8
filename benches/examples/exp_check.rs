//! Speed of `ladybug_control::exp` at every SIMD level this CPU has, against libm's `exp`,
//! for the floor in docs/performance.md (accuracy: `tests/kernels.rs`; same bits at every
//! level: `tests/simd.rs`): `cargo run --release -p ladybug-benches --example exp_check`.
//!
//! Each timing is one dispatched call (`exp_in_place`) over 4096 arguments in [−30, 0]
//! (the Gaussians' exponents), repeated; libm's is the same loop calling `f64::exp`.
use ladybug_control::exp_in_place;
use ladybug_quadrature::simd::{self, SimdLevel};
use std::hint::black_box;

const N: usize = 4096;

fn inputs(r: usize) -> Vec<f64> {
    (0..N)
        .map(|k| -30.0 * (k as f64 + 0.5) / N as f64 - r as f64 * 1e-9)
        .collect()
}

fn time(reps: usize, mut f: impl FnMut(&mut [f64])) -> (f64, f64) {
    let sets: Vec<Vec<f64>> = (0..7).map(inputs).collect();
    let mut v = inputs(0);
    let t = std::time::Instant::now();
    let mut s = 0.0;
    for r in 0..reps {
        v.copy_from_slice(&sets[r % 7]);
        f(black_box(&mut v));
        s += v[N / 3];
    }
    // (The copy of the inputs is included; it is a small part.)
    (t.elapsed().as_secs_f64() / (N * reps) as f64 * 1e9, s)
}

fn main() {
    let reps = 2_000;
    for round in 0..3 {
        let mut line = format!("round {round}:");
        for level in SimdLevel::ALL {
            if !level.is_available() {
                line += &format!(" {level} n/a,");
                continue;
            }
            simd::force_level(Some(level)).expect("available");
            let (ns, s) = time(reps, exp_in_place);
            line += &format!(" ladybug exp {level} {ns:.2} ns (checksum {s:.3}),");
        }
        simd::force_level(None).expect("best");
        let (ns, s) = time(reps, |v| {
            for x in v.iter_mut() {
                *x = x.exp();
            }
        });
        line += &format!(" libm exp {ns:.2} ns (checksum {s:.3})");
        println!("{line}");
    }
}
