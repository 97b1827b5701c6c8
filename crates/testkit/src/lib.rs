//! Slow, independent oracles and proptest strategies for the ladybug test suites.
//!
//! Nothing here is used by the library: it is what the library is checked against.

pub mod gaussian_exact;
