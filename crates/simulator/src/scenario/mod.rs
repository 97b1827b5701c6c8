//! Scenario files: TOML, unknown keys rejected, every field validated with an error that
//! names it. See `docs/scenarios.md` for the format.
//!
//! - `schema`: the file's serde types, parsing, printing, overrides;
//! - `prepare`: validation into a runnable [`Prepared`] scenario;
//! - `density`: the true density of a prepared scenario.

mod density;
mod prepare;
mod schema;
#[cfg(test)]
mod tests;

pub use density::Density;
pub use prepare::{Prepared, PreparedAdaptation};
pub use schema::{
    AdaptationSpec, ControllerSpec, DataWeightSpec, DensitySpec, GainSpec, GaussianSpec,
    IntegratorKind, IntegratorSpec, Overrides, QuadratureSpec, RobotsSpec, Scenario,
};
