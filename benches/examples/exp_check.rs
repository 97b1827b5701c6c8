//! Speed of `ladybug_control::exp` against libm's `exp` in batches of 16 (the quadrature
//! batch), for the floor in docs/performance.md (accuracy is tested in tests/kernels.rs):
//! `cargo run --release -p ladybug-benches --example exp_check`.
use ladybug_control::exp_in_place;

#[inline(never)]
fn fast16(v: &mut [f64; 16]) {
    exp_in_place(v);
}

#[inline(never)]
fn libm16(v: &mut [f64; 16]) {
    for x in v.iter_mut() {
        *x = x.exp();
    }
}

fn main() {
    let reps = 4_000_000;
    let time = |f: fn(&mut [f64; 16])| {
        let t = std::time::Instant::now();
        let mut s = 0.0;
        for r in 0..reps {
            let mut v = [0.0; 16];
            for (k, x) in v.iter_mut().enumerate() {
                *x = -(k as f64) * 0.7 - r as f64 * 1e-7;
            }
            f(&mut v);
            s += v[3];
        }
        (t.elapsed().as_secs_f64() / (16 * reps) as f64 * 1e9, s)
    };
    for _ in 0..3 {
        let (fast, s1) = time(fast16);
        let (libm, s2) = time(libm16);
        println!(
            "batches of 16: ladybug exp {fast:.2} ns, libm exp {libm:.2} ns (checksums {s1:.3} {s2:.3})"
        );
    }
}
