//! The property and invariant suites live in this package's test targets (one file per
//! crate or capability, e.g. `geometry.rs`); this library holds no code.

/// The library section of `docs/guide.md`, whose Rust examples run here as doctests
/// (`cargo test -p ladybug-invariants --doc`).
#[doc = include_str!("../docs/guide.md")]
pub mod guide {}
