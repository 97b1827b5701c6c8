//! The true density of a validated scenario, either form, as one `SensoryFunction`.

use ladybug_control::{BasisDensity, GaussianMixture, SensoryFunction};
use ladybug_geometry::{ConvexPolygon, Point};
use ladybug_quadrature::{BATCH, DensityScale, PointBatch};

/// The true density, either form.
#[derive(Debug, Clone, PartialEq)]
pub enum Density {
    /// A Gaussian mixture (eq. 11).
    Mixture(GaussianMixture),
    /// A basis network with true parameters (eq. 12).
    Basis(BasisDensity),
}

impl SensoryFunction for Density {
    fn value(&self, q: Point) -> f64 {
        match self {
            Density::Mixture(d) => d.value(q),
            Density::Basis(d) => d.value(q),
        }
    }
    fn values(&self, batch: &PointBatch, out: &mut [f64; BATCH]) {
        match self {
            Density::Mixture(d) => d.values(batch, out),
            Density::Basis(d) => d.values(batch, out),
        }
    }
    fn values_chunk(&self, batches: &[PointBatch], out: &mut [[f64; BATCH]]) {
        match self {
            Density::Mixture(d) => d.values_chunk(batches, out),
            Density::Basis(d) => d.values_chunk(batches, out),
        }
    }
    fn lower_bound_on(&self, q: &ConvexPolygon) -> (f64, Point) {
        match self {
            Density::Mixture(d) => d.lower_bound_on(q),
            Density::Basis(d) => d.lower_bound_on(q),
        }
    }
    fn length_scales(&self) -> Option<DensityScale<'_>> {
        match self {
            Density::Mixture(d) => d.length_scales(),
            Density::Basis(d) => d.length_scales(),
        }
    }
}
