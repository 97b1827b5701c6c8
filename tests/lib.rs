//! The property and invariant suites live in this package's test targets (one file per
//! crate or capability, e.g. `geometry.rs`, one binary each); this library holds no code.
