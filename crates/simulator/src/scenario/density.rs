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

impl Density {
    /// The Gaussian centres `μ_j` that carry weight, as the figures mark them (a red ×):
    /// every component of a mixture with a positive weight; of a basis network, the
    /// Gaussians whose parameter `a_j` is at least a tenth of the largest (eq. 12, 35).
    pub fn weighted_centres(&self) -> Vec<[f64; 2]> {
        match self {
            Density::Mixture(m) => m
                .gaussians()
                .iter()
                .filter(|g| g.weight > 0.0)
                .map(|g| [g.mean.x, g.mean.y])
                .collect(),
            Density::Basis(b) => {
                let off = usize::from(b.network().has_constant());
                let a = b.parameters();
                let big = a[off..].iter().copied().fold(0.0, f64::max);
                b.network()
                    .gaussians()
                    .iter()
                    .zip(&a[off..])
                    .filter(|(_, w)| **w >= 0.1 * big)
                    .map(|(g, _)| [g.mean.x, g.mean.y])
                    .collect()
            }
        }
    }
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
