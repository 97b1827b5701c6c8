//! The exponential every density of this crate uses: branch-free, so that a loop over a
//! batch of arguments compiles to SIMD code (two lanes with the baseline x86-64 SSE2
//! target; 4 with AVX2 and 8 with AVX-512 in the kernels dispatched at run time,
//! [`ladybug_quadrature::simd`]), and built from IEEE-754 additions and multiplications
//! only, so that its results are the same bits on every machine, every build and every
//! SIMD level (libm's `exp` is neither: glibc picks an FMA or a non-FMA variant at run
//! time, and the call cannot be vectorised).
//!
//! `exp(x) = 2ⁿ exp(r)` with `n = round(x / ln 2)` and `r = x − n ln 2` (Cody–Waite: `ln 2`
//! split in a high part with 21 trailing zero bits and a low part, so that `n ln2_hi` is
//! exact), `|r| ≤ ½ ln 2 (1 + 2⁻⁵²)`; `exp(r)` by its Taylor polynomial of degree 13 (Estrin's
//! scheme), whose truncation error is below `r¹⁴/14! < 5·10⁻¹⁸` relative; `2ⁿ` as
//! `2^⌊n/2⌉ · 2^(n − ⌊n/2⌉)`, each factor built from the bits of a rounded float, so that
//! results that overflow, or underflow into the subnormals or to 0, come out of the
//! multiplications themselves (no branch, no select: a final select stops LLVM from
//! vectorising the loop). Measured against libm over [−745, 710]: at most 2 ulp
//! apart (`tests/kernels.rs`, `fast_exp_matches_libm`).
//!
//! Arguments are clamped to `[−1000, 1000]` first, where the result is already 0, resp.
//! `+∞`; NaN gives NaN.
//!
//! Explicit `mul_add` is deliberately not used: the baseline target has no FMA
//! instruction, so `f64::mul_add` would be a call into libm's software `fma` (tens of
//! nanoseconds) there, and a polynomial fused at one level only would round differently
//! from the others; Rust never fuses `a * b + c` by itself, even where the dispatched
//! level has FMA.

use ladybug_quadrature::simd::{self, Simd, WithSimd};

/// `1.5 · 2⁵²`: adding it rounds a value below `2⁵¹` in magnitude to an integer, which
/// then sits in the low mantissa bits.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
/// `ln 2`, high part (fdlibm's `ln2_hi`, 0x3fe62e42fee00000).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// `ln 2 − LN2_HI` (fdlibm's `ln2_lo`, 0x3dea39ef35793c76).
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// Arguments are clamped to `[−EXP_CLAMP, EXP_CLAMP]` (the results there are 0 and `+∞`).
const EXP_CLAMP: f64 = 1000.0;

/// `1/k!` for k = 0..=13 (correctly rounded by constant folding).
const C: [f64; 14] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `2ⁿ` for an integer-valued `n` with `n + 1023` in `[1, 2046]`.
#[inline(always)]
fn pow2(n: f64) -> f64 {
    // The low mantissa bits of `n + 1.5·2⁵²` hold `2⁵¹ + n`; adding the bias 1023 and
    // shifting by 52 leaves `n + 1023` in the exponent field.
    f64::from_bits((n + SHIFTER).to_bits().wrapping_add(1023) << 52)
}

/// `eˣ` (see the module documentation for the method and its accuracy).
///
/// ```
/// use ladybug_control::exp;
/// assert_eq!(exp(0.0), 1.0);
/// assert!((exp(1.0) - std::f64::consts::E).abs() <= 2.0 * f64::EPSILON * std::f64::consts::E);
/// assert_eq!(exp(-1000.0), 0.0);
/// assert_eq!(exp(710.0), f64::INFINITY);
/// assert!(exp(f64::NAN).is_nan());
/// ```
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    // (`clamp` returns NaN for NaN, which then propagates.)
    let (n, p) = reduced(x.clamp(-EXP_CLAMP, EXP_CLAMP));
    // 2ⁿ in two halves of at most 722 in magnitude: (p 2^n1) is exact, and the second
    // product rounds once, into the subnormals or to 0/∞ where the result does.
    let n1 = (n * 0.5 + SHIFTER) - SHIFTER;
    let n2 = n - n1;
    p * pow2(n1) * pow2(n2)
}

/// `eˣ = 2ⁿ p` for a clamped `x`: `n = round(x / ln 2)` as a float (`|n| ≤ 1443`) and
/// `p = Σ_{k ≤ 13} r^k / k!` at `r = x − n ln 2`, by Estrin's scheme (pairs, then powers
/// r², r⁴, r⁸): 8 dependent operations instead of Horner's 26, so that batches pipeline.
#[inline(always)]
fn reduced(x: f64) -> (f64, f64) {
    let n = (x * std::f64::consts::LOG2_E + SHIFTER) - SHIFTER;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let (r2, q0) = (r * r, C[0] + C[1] * r);
    let (r4, q1, q2, q3) = (r2 * r2, C[2] + C[3] * r, C[4] + C[5] * r, C[6] + C[7] * r);
    let (q4, q5, q6) = (C[8] + C[9] * r, C[10] + C[11] * r, C[12] + C[13] * r);
    let (s0, s1, s2) = (q0 + q1 * r2, q2 + q3 * r2, q4 + q5 * r2);
    let (t0, t1) = (s0 + s1 * r4, s2 + q6 * r4);
    (n, t0 + t1 * (r4 * r4))
}

/// `v[k] ← exp(v[k])` for every element (see [`exp`]), at the active SIMD level
/// ([`ladybug_quadrature::simd::dispatch`], once per call): the loop runs 2 lanes wide
/// with the baseline SSE2, 4 with AVX2, 8 with AVX-512, the same bits at every level.
pub fn exp_in_place(v: &mut [f64]) {
    struct Op<'a>(&'a mut [f64]);
    impl WithSimd for Op<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            exp_lanes(self.0);
        }
    }
    simd::dispatch(Op(v));
}

/// Arguments of at most this magnitude give a normal result whose `2ⁿ` is a normal
/// double (`|n| ≤ 1010`), where [`exp_normal`] computes what [`exp`] does.
const NORMAL_RANGE: f64 = 700.0;

/// [`exp`] for `|x| ≤ NORMAL_RANGE`, with the same bits: there the clamp leaves `x`
/// as it is, and with `p ∈ [0.7, 1.42]` and `|n| ≤ 1010`, both `p 2^n1 · 2^n2` and
/// `p 2ⁿ` are exact scalings of `p` into the normal range, so one `pow2` does (ten
/// operations of some 45 fewer). Checked against [`exp`] bit for bit in
/// `tests/kernels.rs` (`exp_in_place_is_exp`, `exp_in_place_in_range_is_exp`).
#[inline(always)]
fn exp_normal(x: f64) -> f64 {
    let (n, p) = reduced(x);
    p * pow2(n)
}

/// `v[k] ← exp(v[k])` at the caller's SIMD level: inlined into a kernel that
/// [`ladybug_quadrature::simd::dispatch`] runs, the loop is vectorised at that level.
/// Where every argument is within `NORMAL_RANGE` (a NaN is not: its comparison is
/// false), the whole slice takes [`exp_normal`] (the densities' exponents, `−‖q −
/// μ‖²/(2σ²)` on a cell, nearly always are); the test is one vectorised pass and a
/// branch per slice, not per lane. The same bits either way.
#[inline(always)]
pub(crate) fn exp_lanes(v: &mut [f64]) {
    if v.iter().fold(true, |ok, x| ok & (x.abs() <= NORMAL_RANGE)) {
        for x in v {
            *x = exp_normal(*x);
        }
    } else {
        for x in v {
            *x = exp(*x);
        }
    }
}
