//! Tests of the accuracy-driven rule's series bound ([`super::Sums`]) against terms
//! computed independently of its recurrence, and of the closed-form decay bound's table.

use super::{DECAY_TABLE, REFINE_T, SERIES, Sums, decay_bound, decay_bound_with};

/// The terms `c_n = Ĥₙ(D) tⁿ/n!` from `Ĥₙ(D) = E[(D + Z)ⁿ] = Σ_k C(n, 2k) D^{n−2k}
/// (2k − 1)!!` (spec/quadrature.md), i.e. `c_n = Σ_k (tD)^{n−2k}/(n−2k)! · (t²/2)^k/k!`:
/// the Cauchy product of the series of `e^{tD}` and `e^{t²/2}`, independent of the
/// library's three-term recurrence. The first `count` terms.
pub(super) fn terms(t: f64, dist: f64, count: usize) -> Vec<f64> {
    let series = |x: f64| {
        let mut a = vec![1.0f64; count];
        for j in 1..count {
            a[j] = a[j - 1] * x / j as f64;
        }
        a
    };
    let (a, b) = (series(t * dist), series(0.5 * t * t));
    (0..count)
        .map(|n| (0..=n / 2).map(|k| a[n - 2 * k] * b[k]).sum())
        .collect()
}

/// One term's bound `Σ_j w_j S_j(d)` (`S(d) = Σ_{n≥d} c_n`), for d = 0..=30, against
/// the tails of the independent terms (300 of them: beyond, each `c_n` is below 1e-40
/// of `S(0)` for these t and D): never below `w S(d)` (for a wide term, t > 0.2,
/// `w min(S(d), decay_bound)`, the Cauchy closed form of auto.rs), and above it by at most what the documented cuts allow: `1e-3
/// target` for stopping at a negligible rest (twice for a wide term: also for keeping
/// the series where `w S(d)` is negligible), the ratio bound `4 max(c_40, c_39)` at
/// the series' end, or the `1e-13 S(0)` margin of its closed-form rest; plus rounding
/// (1e-12 relative: about 40 additions and products of positive numbers).
#[test]
fn series_bound_is_the_tail_of_the_series() {
    let mut cauchy_active = 0;
    for &t in &[0.02, 0.1, 0.2, 0.35, 0.9, 2.0, 3.0, 6.0] {
        for &dist in &[0.0, 0.5, 2.0, 6.0, 20.0, 50.0] {
            if t * (dist + t) > 300.0 {
                continue; // S(0) = e^{tD + t²/2} would overflow the oracle's sums
            }
            let c = terms(t, dist, 300);
            let whole: f64 = c.iter().sum();
            for &w in &[1.0, 1e-5] {
                for &target in &[1e-12, 1e-3] {
                    let mut sums = Sums::new();
                    if t > REFINE_T {
                        sums.add_refined(t, dist, w, target);
                    } else {
                        sums.add(t, dist, w, target);
                    }
                    let bound = sums.bound();
                    let ratio_end = 4.0 * c[SERIES].max(c[SERIES - 1]);
                    let slack = 2e-3 * target + w * (ratio_end + 1e-13 * whole);
                    for (d, &got) in bound.iter().enumerate() {
                        let tail: f64 = c[d..].iter().sum();
                        let mut exact = w * tail;
                        if t > REFINE_T {
                            let k = w * decay_bound(d as u32, t, dist);
                            if k < exact {
                                cauchy_active += 1;
                                exact = k;
                            }
                        }
                        let case = format!("t {t}, D {dist}, w {w}, target {target}, d {d}");
                        assert!(got >= exact * (1.0 - 1e-12), "{case}: {got:e} < {exact:e}");
                        assert!(
                            got <= exact * (1.0 + 1e-12) + slack,
                            "{case}: {got:e} > {exact:e} + {slack:e}"
                        );
                    }
                }
            }
        }
    }
    // What makes the wide terms' check discriminating: the closed form is the
    // smaller bound somewhere.
    assert!(cauchy_active > 0, "the Cauchy estimate never applies");
}

/// [`super::decay_bound`] from its table row is the same bits.
#[test]
fn decay_bound_from_the_table_is_the_same() {
    // Bit for bit over degrees, widths and distances on both sides of each early exit.
    for d in 0..=30u32 {
        for &t in &[1e-3, 0.05, 0.21, 0.3, 0.5, 0.9, 1.7, 3.0, 5.9] {
            for &dist in &[0.0, 0.3, 1.0, 2.5, 4.0, 7.5, 11.0] {
                let a = decay_bound(d, t, dist);
                let b = decay_bound_with(&DECAY_TABLE[d as usize], t, t.ln(), dist);
                assert_eq!(a.to_bits(), b.to_bits(), "d {d}, t {t}, dist {dist}");
            }
        }
    }
}
