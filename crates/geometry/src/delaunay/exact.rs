//! Exact predicates in integer arithmetic, for the inputs the floating-point filter
//! cannot decide.
//!
//! Every finite double is `m · 2^e` with an integer m of at most 53 bits. When the
//! coordinates of a predicate's points span at most 62 bits together (from the lowest set
//! bit of any of them to the highest), they are exact integers `X = x / 2^e₀` below
//! 2^62 for the smallest exponent e₀, and the predicate's determinant is a polynomial in
//! their differences that fits a fixed-width integer: for the in-circle test, differences
//! below 2^63, 2 × 2 minors below 2^127, lifts below 2^127 and the determinant below
//! 2^256. Its sign is the exact answer, computed in a few dozen integer operations.
//!
//! That covers the degenerate inputs that matter here (lattices, points on a circle or a
//! line, points on the boundary of Q: coordinates of one magnitude, and zeros), where
//! Shewchuk's adaptive test (`robust::incircle`) reaches its last, exact stage and costs
//! a hundred times the filter. Inputs whose magnitudes differ more (a coordinate of
//! 1e-30 beside one of 0.5) return `None`, and the caller uses `robust`.

/// `x = m · 2^low` with m odd (or `x = 0`): the signed odd mantissa, the exponent of its
/// lowest bit and the exponent just above its highest bit. `None` for NaN and infinities.
#[inline]
fn decompose(x: f64) -> Option<(i64, i32, i32)> {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0x7ff {
        return None;
    }
    let fraction = bits & ((1u64 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    if m == 0 {
        return Some((0, i32::MAX, i32::MIN));
    }
    let tz = m.trailing_zeros();
    let m = m >> tz;
    let low = e + tz as i32;
    let high = low + (64 - m.leading_zeros()) as i32;
    let signed = if x < 0.0 { -(m as i64) } else { m as i64 };
    Some((signed, low, high))
}

/// The coordinates as integers `x / 2^e₀` (all below 2^62 in magnitude), or `None` if
/// they span more than 62 bits (or one is not finite).
#[inline]
fn to_integers<const N: usize>(xs: [f64; N]) -> Option<[i64; N]> {
    let mut parts = [(0i64, 0i32, 0i32); N];
    let (mut low, mut high) = (i32::MAX, i32::MIN);
    for (part, &x) in parts.iter_mut().zip(&xs) {
        *part = decompose(x)?;
        low = low.min(part.1);
        high = high.max(part.2);
    }
    if high == i32::MIN {
        // All zero.
        return Some([0; N]);
    }
    if high - low > 62 {
        return None;
    }
    let mut out = [0i64; N];
    for (o, &(m, l, _)) in out.iter_mut().zip(&parts) {
        if m != 0 {
            *o = m << (l - low);
        }
    }
    Some(out)
}

/// The sign (−1, 0 or 1) of the orientation determinant
/// `(a − c) × (b − c)` (positive: `c` left of `a → b`), exactly, or `None` when the
/// coordinates span more than 62 bits.
#[inline]
pub(super) fn orient_sign(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<i8> {
    let [ax, ay, bx, by, cx, cy] = to_integers([a[0], a[1], b[0], b[1], c[0], c[1]])?;
    // Differences below 2^63, products below 2^126, their difference below 2^127.
    let (acx, acy) = (i128::from(ax - cx), i128::from(ay - cy));
    let (bcx, bcy) = (i128::from(bx - cx), i128::from(by - cy));
    let det = acx * bcy - acy * bcx;
    Some(det.signum() as i8)
}

/// A signed 320-bit accumulator in two's complement (five 64-bit limbs, least
/// significant first).
#[derive(Default)]
struct Wide([u64; 5]);

impl Wide {
    /// Add `lift × minor` (`lift < 2^127`, `|minor| < 2^127`, so the product is below
    /// 2^254 in magnitude).
    #[inline]
    fn add_product(&mut self, lift: u128, minor: i128) {
        let negative = minor < 0;
        let m = minor.unsigned_abs();
        let (a1, a0) = ((lift >> 64) as u64, lift as u64);
        let (b1, b0) = ((m >> 64) as u64, m as u64);
        let mul = |x: u64, y: u64| u128::from(x) * u128::from(y);
        // The 256-bit magnitude a · b from four partial products.
        let p00 = mul(a0, b0);
        let p01 = mul(a0, b1);
        let p10 = mul(a1, b0);
        let p11 = mul(a1, b1);
        let mut limbs = [0u64; 5];
        limbs[0] = p00 as u64;
        let mid = u128::from((p00 >> 64) as u64) + u128::from(p01 as u64) + u128::from(p10 as u64);
        limbs[1] = mid as u64;
        let high = (mid >> 64)
            + u128::from((p01 >> 64) as u64)
            + u128::from((p10 >> 64) as u64)
            + u128::from(p11 as u64);
        limbs[2] = high as u64;
        limbs[3] = ((high >> 64) as u64).wrapping_add((p11 >> 64) as u64);
        if negative {
            // Two's complement over the five limbs.
            let mut carry = 1u64;
            for limb in &mut limbs {
                let (v, c) = (!*limb).overflowing_add(carry);
                *limb = v;
                carry = u64::from(c);
            }
        }
        let mut carry = 0u64;
        for (acc, limb) in self.0.iter_mut().zip(limbs) {
            let (s1, c1) = acc.overflowing_add(limb);
            let (s2, c2) = s1.overflowing_add(carry);
            *acc = s2;
            carry = u64::from(c1) + u64::from(c2);
        }
    }

    fn signum(&self) -> i8 {
        if (self.0[4] as i64) < 0 {
            -1
        } else if self.0.iter().all(|&l| l == 0) {
            0
        } else {
            1
        }
    }
}

/// The sign (−1, 0 or 1) of the in-circle determinant of `a, b, c, d` (positive: `d`
/// strictly inside the circle through the counter-clockwise `a, b, c`), exactly, or
/// `None` when the coordinates span more than 62 bits.
#[inline]
pub(super) fn incircle_sign(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Option<i8> {
    let [ax, ay, bx, by, cx, cy, dx, dy] =
        to_integers([a[0], a[1], b[0], b[1], c[0], c[1], d[0], d[1]])?;
    let (adx, ady) = (i128::from(ax - dx), i128::from(ay - dy));
    let (bdx, bdy) = (i128::from(bx - dx), i128::from(by - dy));
    let (cdx, cdy) = (i128::from(cx - dx), i128::from(cy - dy));
    // Lifts: sums of two squares below 2^126 each, so below 2^127.
    let lift = |x: i128, y: i128| (x * x) as u128 + (y * y) as u128;
    let mut det = Wide::default();
    det.add_product(lift(adx, ady), bdx * cdy - cdx * bdy);
    det.add_product(lift(bdx, bdy), cdx * ady - adx * cdy);
    det.add_product(lift(cdx, cdy), adx * bdy - bdx * ady);
    Some(det.signum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use robust::{Coord, incircle, orient2d};

    fn sign_of(r: f64) -> i8 {
        if r > 0.0 {
            1
        } else if r < 0.0 {
            -1
        } else {
            0
        }
    }

    fn xorshift(mut s: u64) -> impl FnMut() -> u64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        }
    }

    /// Against Shewchuk's exact predicates (the `robust` crate) on inputs where the
    /// floating-point filter fails: lattices (exact cocircular quadruples, collinear
    /// triples), points on a circle and on slanted lines (collinear or cocircular up to
    /// rounding), with coordinates of mixed sign and magnitude, zeros among them.
    #[test]
    fn integer_predicates_agree_with_robust() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut unit = || (next() >> 11) as f64 / (1u64 << 53) as f64;
        let mut decided = 0;
        for round in 0..20_000 {
            let scale = [1.0, 1e-3, 3.7e5, 1.0 / 3.0][round % 4];
            let pts: Vec<[f64; 2]> = match round % 5 {
                0 => {
                    // A lattice of spacing 1/k (rounded), possibly on the axes.
                    let k = 2.0 + (unit() * 200.0).floor();
                    (0..4)
                        .map(|_| {
                            let (i, j) = ((unit() * 4.0).floor(), (unit() * 4.0).floor());
                            [scale * i / k, scale * j / k]
                        })
                        .collect()
                }
                1 => {
                    // On a circle.
                    let (cx, cy, r) = (unit() - 0.5, unit() - 0.5, 0.1 + unit());
                    (0..4)
                        .map(|_| {
                            let t = unit() * std::f64::consts::TAU;
                            [scale * (cx + r * t.cos()), scale * (cy + r * t.sin())]
                        })
                        .collect()
                }
                2 => {
                    // On a slanted line.
                    let (ox, oy, dx, dy) = (unit(), unit(), unit() - 0.5, unit() - 0.5);
                    (0..4)
                        .map(|_| {
                            let t = unit();
                            [scale * (ox + t * dx), scale * (oy + t * dy)]
                        })
                        .collect()
                }
                3 => {
                    // An exact square's corners, shifted, one of them nudged by an ulp.
                    let (x, y, h) = (unit(), unit(), unit());
                    let mut p = vec![[x, y], [x + h, y], [x + h, y + h], [x, y + h]];
                    p[(round / 5) % 4][round % 2] =
                        f64::from_bits(p[(round / 5) % 4][round % 2].to_bits() + 1);
                    p
                }
                _ => (0..4)
                    .map(|_| [scale * (unit() - 0.5), scale * unit()])
                    .collect(),
            };
            let c = |p: [f64; 2]| Coord { x: p[0], y: p[1] };
            let (a, b, cc, d) = (pts[0], pts[1], pts[2], pts[3]);
            if let Some(s) = incircle_sign(a, b, cc, d) {
                decided += 1;
                let r = incircle(c(a), c(b), c(cc), c(d));
                assert_eq!(s, sign_of(r), "incircle {pts:?}");
            }
            if let Some(s) = orient_sign(a, b, cc) {
                let r = orient2d(c(a), c(b), c(cc));
                assert_eq!(s, sign_of(r), "orient {pts:?}");
            }
        }
        // Most of these inputs have coordinates within 62 bits of each other.
        assert!(decided > 15_000, "only {decided} decided");
    }

    #[test]
    fn spans_beyond_62_bits_are_left_to_robust() {
        assert!(incircle_sign([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1e-30, 0.5]).is_none());
        assert!(orient_sign([0.0, 0.0], [1.0, 0.0], [f64::NAN, 1.0]).is_none());
        // Zeros are free: they add no bits.
        assert_eq!(
            incircle_sign([0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]),
            Some(0)
        );
        assert_eq!(
            incircle_sign([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.5]),
            Some(1)
        );
        assert_eq!(
            incircle_sign([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 2.0]),
            Some(-1)
        );
    }
}
