//! Quadrature over convex cells (work in progress).

pub mod triangle_tables;
