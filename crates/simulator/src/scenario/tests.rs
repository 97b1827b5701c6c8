//! Tests of the scenario module: the built-ins, TOML round trips, the density wrapper,
//! named errors.

use super::{Density, Scenario};
use crate::{BUILTIN_NAMES, ScenarioError, builtin};
use ladybug_control::{BasisNetwork, ConstantTerm, Gaussian, GaussianMixture, SensoryFunction};
use ladybug_geometry::Point;
use ladybug_quadrature::{BATCH, PointBatch};

#[test]
fn builtins_validate_and_round_trip_through_toml() {
    for name in BUILTIN_NAMES {
        let s = builtin(name).unwrap();
        let p = s.prepare().unwrap();
        assert_eq!(p.positions.len(), 10);
        assert!(p.positions.iter().all(|q| q.x <= 0.1 && q.y <= 0.1));
        assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s, "{name}");
    }
    // One shared initial configuration for all four.
    let a = builtin("nonadaptive-basic")
        .unwrap()
        .prepare()
        .unwrap()
        .positions;
    let b = builtin("adaptive-ladybug")
        .unwrap()
        .prepare()
        .unwrap()
        .positions;
    assert_eq!(a, b);
}

/// A batch of 16 points in the box `[lo, lo + side]²` (a fixed pattern), with that box
/// as the batch's bounds, as the quadrature hands it to `values`.
fn batch_in(lo: f64, side: f64) -> PointBatch {
    let mut b = PointBatch {
        len: BATCH,
        x: [0.0; BATCH],
        y: [0.0; BATCH],
        w: [0.0; BATCH],
        bounds: (Point::new(lo, lo), Point::new(lo + side, lo + side)),
    };
    for k in 0..BATCH {
        b.x[k] = lo + side * ((k % 4) as f64 + 0.5) / 4.0;
        b.y[k] = lo + side * ((k / 4) as f64 + 0.5) / 4.0;
        b.w[k] = 1.0 / BATCH as f64;
    }
    b
}

fn per_point(phi: &dyn SensoryFunction, b: &PointBatch) -> [f64; BATCH] {
    let mut out = [0.0; BATCH];
    ladybug_control::values_per_point(phi, b, &mut out);
    out
}

fn batched(phi: &dyn SensoryFunction, b: &PointBatch) -> [f64; BATCH] {
    let mut out = [0.0; BATCH];
    phi.values(b, &mut out);
    out
}

/// Every sensory function of the workspace, the scenario's `Density` included, gives
/// from `values` the same bits as from `value` where no term is cut off, and the
/// scenario's type takes its inner density's batched route (issue 11: the enum once
/// forwarded `value` only, so every run took a per-point default).
#[test]
fn every_density_is_batched_and_agrees_with_value() {
    let mixture = GaussianMixture::paper();
    let basis = BasisNetwork::paper()
        .with_parameters(
            vec![0.1, 100.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 100.0],
            0.1,
        )
        .unwrap();
    let all: [&dyn SensoryFunction; 4] = [
        &mixture,
        &basis,
        &Density::Mixture(mixture.clone()),
        &Density::Basis(basis.clone()),
    ];
    // Within 8σ of every centre (σ = 0.18, the box is central): nothing is cut, and
    // the batched evaluation is documented to be the same arithmetic lane by lane.
    let near = batch_in(0.4, 0.2);
    for phi in all {
        let (a, b) = (batched(phi, &near), per_point(phi, &near));
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }

    // A term just beyond the 8σ cut-off of the box [0, 0.1]² with a huge weight: the
    // batched route skips it (a visible relative change ~1e-7), the per-point one does
    // not. So equal bits to the inner type's `values` *and* a difference from
    // `values_per_point` show that the wrapper takes the batched route.
    let far = batch_in(0.0, 0.1);
    let g = |x: f64, y: f64, sigma: f64, weight: f64| Gaussian {
        mean: Point::new(x, y),
        sigma,
        weight,
    };
    // Centre (0.5, 0.5), σ = 0.065: the box is 0.4√2 ≈ 0.566 > 8σ = 0.52 away.
    let mixture =
        GaussianMixture::new(0.0, vec![g(0.05, 0.05, 0.1, 1.0), g(0.5, 0.5, 0.065, 1e12)]).unwrap();
    // Far in x only (0.8 > 8σ = 0.72 from the box), near in y.
    let basis = BasisNetwork::new(
        ConstantTerm::Included,
        &[(Point::new(0.05, 0.05), 0.1), (Point::new(0.9, 0.05), 0.09)],
    )
    .unwrap()
    .with_parameters(vec![0.1, 1.0, 1e12], 0.1)
    .unwrap();
    let pairs: [(&dyn SensoryFunction, Density); 2] = [
        (&mixture, Density::Mixture(mixture.clone())),
        (&basis, Density::Basis(basis.clone())),
    ];
    for (inner, wrapped) in pairs {
        let (w, i, p) = (
            batched(&wrapped, &far),
            batched(inner, &far),
            per_point(&wrapped, &far),
        );
        assert!(w.iter().zip(&i).all(|(x, y)| x.to_bits() == y.to_bits()));
        for (b, p) in w.iter().zip(&p) {
            // The skipped term is 6.6e-13 .. 5.7e-6 of φ at these points (mixture;
            // 8.7e-10 .. 2.3e-6 for the basis; computed in double precision from the
            // formula): above the few ulps (1e-15) by which the two routes could
            // otherwise differ, and small against φ.
            let rel = (p - b) / p;
            assert!(rel > 1e-14 && rel < 1e-5, "cut-off not taken: {b} vs {p}");
        }
    }
}

#[test]
fn unknown_keys_and_bad_values_are_named() {
    let text = builtin("nonadaptive-basic").unwrap().to_toml();
    let e =
        Scenario::from_toml(&text.replace("[controller]", "[controller]\nspeed = 3")).unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
    assert!(!e.to_string().contains('\n'));
    let e = Scenario::from_toml(&text.replace("dt = 0.01", "dt = 0.0"))
        .unwrap()
        .prepare()
        .unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { field, .. } if field == "integrator.dt"),
        "{e}"
    );
    let e =
        Scenario::from_toml(&text.replace("kind = \"euler\"", "kind = \"semi-implicit-euler\""))
            .unwrap()
            .prepare()
            .unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { field, .. } if field == "integrator.kind"),
        "{e}"
    );
}
