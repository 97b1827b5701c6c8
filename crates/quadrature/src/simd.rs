//! The instruction set of the batched kernels, chosen at run time.
//!
//! The default build targets the baseline of its architecture (SSE2 on x86-64: two `f64`
//! lanes). The batched kernels of this crate and of the controllers above it (the cell
//! integrals, the densities, the exponential, the adaptive basis moments) are written
//! once, as plain lane loops over `[f64; 16]`, inside functions generic over a
//! [`pulp::Simd`] token and marked `#[inline(always)]`; [`dispatch`] calls them through
//! `pulp`, which compiles one copy per level with that level's target features (the
//! `unsafe` of calling a `#[target_feature]` function stays inside `pulp`), so the same
//! source runs 4 lanes wide with AVX2 and 8 with AVX-512 where the CPU has them.
//!
//! **Same bits at every level.** The kernels use IEEE-754 additions, multiplications,
//! divisions, comparisons and bit operations only: no `mul_add` and no approximate
//! instruction (reciprocal or square-root estimates), and Rust never contracts `a * b + c`
//! into a fused multiply-add, although the AVX2 and AVX-512 levels make FMA available. Each
//! lane then computes the same correctly rounded operations in the same order at every
//! width, and every reduction has a fixed order ([`crate::batch_dot`]), so results are
//! bit-identical whatever level runs (`tests/simd.rs` compares them).
//!
//! **Where it dispatches.** Once per cell integration (a [`crate::integrate_batched`] or
//! [`crate::coverage_moments_batched`] call, a cell's coverage quantities, a robot's
//! adaptive update), never per exponential or per batch of points; a dispatch is a
//! relaxed atomic load and a direct call.
//!
//! ```
//! use ladybug_quadrature::simd::{self, SimdLevel};
//! // The best level this CPU has (at least the baseline), unless one is forced.
//! let level = simd::active_level();
//! assert!(level.is_available());
//! // Force the baseline for this process (e.g. to compare), then go back to the best.
//! simd::force_level(Some(SimdLevel::Baseline)).unwrap();
//! assert_eq!(simd::active_level(), SimdLevel::Baseline);
//! simd::force_level(None).unwrap();
//! assert_eq!(simd::active_level(), SimdLevel::best());
//! ```

use std::sync::atomic::{AtomicU8, Ordering};
use thiserror::Error;

pub use pulp::{Simd, WithSimd};

/// An instruction-set level of the batched kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SimdLevel {
    /// The build's own target, whatever it is (SSE2, two `f64` lanes, for the default
    /// x86-64 target; more if the build enables more with `-C target-feature`).
    Baseline,
    /// x86-64-v3: AVX2 (four `f64` lanes), with FMA available but not used.
    Avx2,
    /// x86-64-v4: AVX-512 F, BW, CD, DQ and VL (eight `f64` lanes).
    Avx512,
}

impl SimdLevel {
    /// Every level, lowest first.
    pub const ALL: [SimdLevel; 3] = [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512];

    /// A short name: `baseline`, `avx2`, `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Baseline => "baseline",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }

    /// Whether this CPU (and this build's architecture) can run the level.
    pub fn is_available(self) -> bool {
        match self {
            SimdLevel::Baseline => true,
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdLevel::Avx2 => pulp::x86::V3::is_available(),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdLevel::Avx512 => pulp::x86::V4::is_available(),
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            SimdLevel::Avx2 | SimdLevel::Avx512 => false,
        }
    }

    /// The highest available level.
    pub fn best() -> SimdLevel {
        *SimdLevel::ALL
            .iter()
            .rev()
            .find(|l| l.is_available())
            .unwrap_or(&SimdLevel::Baseline)
    }

    fn code(self) -> u8 {
        match self {
            SimdLevel::Baseline => 1,
            SimdLevel::Avx2 => 2,
            SimdLevel::Avx512 => 3,
        }
    }
}

impl std::fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A SIMD level that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SimdError {
    /// The name is not one of `baseline`, `avx2`, `avx512`.
    #[error("unknown SIMD level {name:?} (expected baseline, avx2 or avx512)")]
    Unknown {
        /// The name given.
        name: String,
    },
    /// This CPU (or this build's architecture) cannot run the level.
    #[error("this CPU cannot run the {level} SIMD level")]
    Unavailable {
        /// The level's name.
        level: &'static str,
    },
}

impl std::str::FromStr for SimdLevel {
    type Err = SimdError;

    /// `baseline`, `avx2` or `avx512`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SimdLevel::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| SimdError::Unknown { name: s.to_owned() })
    }
}

/// The forced level's code (see [`SimdLevel::code`]), or 0: the best available.
static FORCED: AtomicU8 = AtomicU8::new(0);

/// Make every later dispatch of this process run `level` (`None`: the best available,
/// the default). Results do not depend on the level (see the module documentation), so
/// this is for comparing levels and measuring them.
///
/// # Errors
/// [`SimdError::Unavailable`] if this CPU cannot run the level (the setting is
/// then unchanged).
pub fn force_level(level: Option<SimdLevel>) -> Result<(), SimdError> {
    match level {
        None => FORCED.store(0, Ordering::Relaxed),
        Some(l) if l.is_available() => FORCED.store(l.code(), Ordering::Relaxed),
        Some(l) => {
            return Err(SimdError::Unavailable { level: l.name() });
        }
    }
    Ok(())
}

/// The level the next dispatch runs: the forced one, else the best available.
pub fn active_level() -> SimdLevel {
    match FORCED.load(Ordering::Relaxed) {
        1 => SimdLevel::Baseline,
        2 => SimdLevel::Avx2,
        3 => SimdLevel::Avx512,
        _ => SimdLevel::best(),
    }
}

/// Run `op` at the [`active_level`]: `op.with_simd(token)` compiled with that level's
/// target features. Everything `op` calls must be `#[inline(always)]` (or a plain
/// generic function the compiler inlines) to be compiled at the level; anything that
/// is not inlined runs at the baseline, with the same bits.
#[inline(always)]
pub fn dispatch<Op: WithSimd>(op: Op) -> Op::Output {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        // `try_new` is one relaxed load of pulp's cached detection; a level that was
        // forced has been checked available, so this falls through only for the
        // baseline.
        let level = FORCED.load(Ordering::Relaxed);
        if (level == 0 || level == 3)
            && let Some(s) = pulp::x86::V4::try_new()
        {
            return Simd::vectorize(s, op);
        }
        if (level == 0 || level == 2)
            && let Some(s) = pulp::x86::V3::try_new()
        {
            return Simd::vectorize(s, op);
        }
    }
    op.with_simd(pulp::Scalar)
}
