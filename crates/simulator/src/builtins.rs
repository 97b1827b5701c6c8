//! The paper's experiments as built-in scenarios (sec. III-B and IV-B), from one shared
//! initial configuration. The choices where the paper is silent are documented in
//! `spec/simulator.md`.

use crate::scenario::{
    AdaptationSpec, ControllerSpec, DataWeightSpec, DensitySpec, GainSpec, GaussianSpec,
    IntegratorKind, IntegratorSpec, QuadratureSpec, RobotsSpec, Scenario,
};

/// The built-in scenario names, in report order.
pub const BUILTIN_NAMES: [&str; 4] = [
    "nonadaptive-basic",
    "nonadaptive-ladybug",
    "adaptive-basic",
    "adaptive-ladybug",
];

/// The seed of the shared initial configuration (10 robots in the lower-left 1/10 square).
pub const INITIAL_SEED: u64 = 2008;

fn shared_robots() -> RobotsSpec {
    RobotsSpec {
        count: Some(10),
        positions: None,
        draw_box: Some([[0.0, 0.0], [0.1, 0.1]]),
        seed: INITIAL_SEED,
    }
}

fn unit_square() -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
}

/// The built-in scenario of this name.
pub fn builtin(name: &str) -> Option<Scenario> {
    let (adaptive, f) = match name {
        "nonadaptive-basic" => (false, 0.0),
        "nonadaptive-ladybug" => (false, 10.0),
        "adaptive-basic" => (true, 0.0),
        "adaptive-ladybug" => (true, 10.0),
        _ => return None,
    };
    let density = if adaptive {
        // Sec. IV-B: 9 Gaussians on a 3×3 grid (σ = 0.18) plus a constant;
        // a = [a_min, 100, a_min, ..., a_min, 100]: lower-left and upper-right weigh.
        let mut parameters = vec![0.1; 10];
        parameters[1] = 100.0;
        parameters[9] = 100.0;
        DensitySpec::BasisNetwork {
            constant: true,
            grid: Some([3, 3]),
            centres: None,
            sigma: 0.18,
            parameters,
            a_min: None,
        }
    } else {
        // Eq. 11: two Gaussians, weight 100, σ = 0.18, at (1/6, 1/6) and (5/6, 5/6).
        let g = |x: f64| GaussianSpec {
            mean: [x, x],
            sigma: 0.18,
            weight: 100.0,
        };
        DensitySpec::GaussianMixture {
            offset: 0.0,
            gaussians: vec![g(1.0 / 6.0), g(5.0 / 6.0)],
        }
    };
    let description = format!(
        "Schwager et al. ICRA 2008, sec. {}-B: {} controller ({}), 10 robots from the lower-left 1/10 square",
        if adaptive { "IV" } else { "III" },
        if f > 0.0 { "ladybug" } else { "basic" },
        if adaptive {
            "learned density"
        } else {
            "known density"
        },
    );
    Some(Scenario {
        name: name.to_string(),
        description,
        region: unit_square(),
        robots: shared_robots(),
        density,
        controller: ControllerSpec {
            k: 1.0,
            f,
            sign_seed: 1,
        },
        adaptation: adaptive.then_some(AdaptationSpec {
            gamma: 5.0,
            gain: GainSpec::Scalar(1.0),
            a_min: 0.1,
            data_weight: DataWeightSpec::SpeedSquared,
            consensus: 0.0,
        }),
        integrator: IntegratorSpec {
            kind: if adaptive {
                IntegratorKind::SemiImplicitEuler
            } else {
                IntegratorKind::Euler
            },
            dt: 0.01,
            duration: if adaptive { 100.0 } else { 30.0 },
            record_every: 10,
            allow_unstable: false,
        },
        // Accuracy-driven at the default tolerance: the paper's 10 robots get high degrees
        // (cells comparable to σ), `--robots 1000` cheap ones (`docs/quadrature.md`).
        quadrature: QuadratureSpec::Auto { tolerance: None },
    })
}
