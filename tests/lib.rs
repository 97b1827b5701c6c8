//! The property and invariant suites live in this package's test targets: `suites.rs`
//! (one module per crate or capability, e.g. `geometry.rs`, in one binary, so that the
//! whole workspace is linked into it once) and `allocations.rs` (its own binary: it
//! installs a counting global allocator). This library holds no code.
