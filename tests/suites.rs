//! The cross-crate property and invariant suites, one module per crate or capability,
//! in one test binary (run one with `cargo test --release -p ladybug-invariants --test
//! suites quadrature::`). `allocations.rs` is a binary of its own.

mod adaptive;
mod control;
mod geometry;
mod kernels;
mod parallel;
mod quadrature;
mod simd;
mod source_shape;
