//! Axis ranges, ticks and tick labels.
//!
//! Tick positions are plotters' own wherever they do what the figures need: the 1-2-5 key
//! points of its f64 coordinate (`RangedCoordf64`, asked for at most [`X_LABELS`] or
//! [`Y_LABELS`] of them), and its log coordinate (`(a..b).log_scale()`, a `LogCoord`) with
//! its key points and light lines. Hand-written, each with what plotters 0.3.7 measurably
//! does there instead: the tick labels ([`linear_label`], [`log_label`]), a log axis' labelled
//! ticks over at most two decades ([`log_axis`]), the one step shared by both axes of an
//! equal-aspect plot ([`Axis`], [`multiples`]) and range padding ([`padded_range`]: plotters
//! has none).

use plotters::coord::combinators::{BindKeyPoints, IntoLogRange, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{BoldPoints, DefaultFormatting, KeyPointHint, LightPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use std::ops::Range;

/// Labelled ticks asked of plotters on a time axis (plotters' default, 11): 0..100 gets a
/// step of 10, 0..30 a step of 5, 0..14 a step of 2.
pub(super) const X_LABELS: usize = 11;
/// Labelled ticks asked of plotters on a value axis and on a configuration's axes: 0..1 gets a
/// step of 0.2, 0..16.5 (the paper's H) a step of 2, and a log axis of more than two decades
/// a tick every decade up to 9 decades, every k-th above (`LogCoord` thins by whole decades:
/// 14 decades get every 2nd, 28 every 3rd).
pub(super) const Y_LABELS: usize = 9;
/// Light grid lines asked of plotters per labelled tick (`max_light_lines`): a step of 0.2
/// gets light lines every 0.05, a step of 10 every 2.
pub(super) const LIGHT_PER_LABEL: usize = 5;
/// Light grid lines asked of plotters per labelled tick on a configuration's longer side: the
/// unit square's (0..1.08) every 0.05, a 2 × 1 region's (0..2.18) every 0.1, a fifth of its
/// step of 0.5 (at 5 per label plotters would draw them every 0.05, twice as many).
pub(super) const CONFIGURATION_LIGHT_PER_LABEL: usize = 4;

/// plotters' labelled ticks (1, 2 or 5 × 10ᵏ apart) on the f64 axis `range`, at most `labels`.
pub(super) fn linear_key_points(range: Range<f64>, labels: usize) -> Vec<f64> {
    RangedCoordf64::from(range).key_points(BoldPoints(labels))
}

/// The step between consecutive `points` (plotters does not return its step; its points carry
/// rounding residue, e.g. 0.30000000000000004 and 0.7999999999999999 on 0..1), rounded to one
/// significant digit; `fallback` when there are fewer than two points.
pub(super) fn step_of(points: &[f64], fallback: f64) -> f64 {
    let raw = match points {
        [a, b, ..] => b - a,
        _ => fallback,
    };
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let magnitude = 10_f64.powf(raw.log10().floor());
    (raw / magnitude).round() * magnitude
}

/// An f64 axis with given key points: plotters' own mapping (`RangedCoordf64`), with labelled
/// ticks and light lines supplied by the caller.
///
/// Hand-written because an equal-aspect plot needs one step on both axes, and plotters picks
/// each axis' step from that axis' own span (measured on a 1.74 × 1 region, plotted over
/// x ∈ [-0.09, 1.81], y ∈ [-0.39, 1.38]: at 9 labels plotters steps x by 0.5 and y by 0.2, so
/// the grid is not square); and plotters' own way to bind key points,
/// `WithKeyPoints<RangedCoordf64>`, inherits `NoDefaultFormatting` and so cannot draw a mesh
/// (no `ValueFormatter`) in 0.3.7. The step itself is plotters' (see `configuration`).
#[derive(Clone)]
pub(super) struct Axis {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Axis {
    /// The axis over `range` with labelled ticks at the multiples of `step` and light lines at
    /// the multiples of `light_step`.
    pub(super) fn new(range: Range<f64>, step: f64, light_step: f64) -> Self {
        Self {
            bold: multiples(range.start, range.end, step),
            light: multiples(range.start, range.end, light_step),
            inner: range.into(),
        }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// The multiples of `step` inside `[lo, hi]` (at most a few thousand; none if degenerate).
pub(super) fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step.is_finite() && step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    if !(first.is_finite() && last.is_finite()) || last - first > 5000.0 {
        return Vec::new();
    }
    let (first, last) = (first as i64, last as i64);
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

/// A log10 y axis over `[10^(lo - pad), 10^(hi + pad)]` (`lo`, `hi` whole decades): plotters'
/// `LogCoord` maps values and gives the light lines (every integer multiple of a decade, or
/// every decade over many); the labelled ticks are plotters' key points over more than two
/// decades (every decade, or every k-th), and 1, 2 and 5 × 10ᵏ over at most two.
///
/// Hand-written over at most two decades, because `LogCoord`'s key points there are either the
/// decades alone or all nine multiples with the top decade twice (measured on one decade padded
/// 2 %, 0.955..10.47: `BoldPoints(9)` gives 1 and 10 only, `BoldPoints(11)` gives 1, 2, …, 9,
/// 10, 10; so the paper run's V(t) of Fig. 8, data 1.7×10⁴ to 10⁵, would get no label inside
/// its data; on two decades, 0.091..10.97, it gives 0.1, 1, 10 at 9 or 11 labels).
pub(super) fn log_axis(lo: f64, hi: f64, pad: f64) -> WithKeyPoints<LogCoord<f64>> {
    // plotters' `LogCoord` drops every key point below f64::EPSILON (its `is_inf` takes them
    // for the zero point): measured on the paper run's min eigenvalue of Λ (Fig. 9a, data
    // 2.4×10⁻³⁵ to 7.3×10⁻⁸) it labels 10⁻¹⁴, 10⁻¹¹, 10⁻⁸ only, nothing on the lower two
    // thirds of the axis. So its key points are taken on the axis shifted by whole decades to
    // start at 10^-pad (above EPSILON), and shifted back. (An axis over more than 300 decades,
    // data from below 10⁻¹⁵⁰ to above 10¹⁵⁰, is labelled up to 10^(lo + 300) only.)
    let shifted: LogCoord<f64> = (10_f64.powf(-pad)..10_f64.powf((hi - lo + pad).min(300.0)))
        .log_scale()
        .into();
    let shift = |points: Vec<f64>| -> Vec<f64> {
        let mut points: Vec<f64> = points.into_iter().map(|v| v * 10_f64.powf(lo)).collect();
        // `LogCoord` lists every decade that has multiples twice (1.0, 1.0, 2.0, ...).
        points.dedup();
        points
    };
    let light = shift(shifted.key_points(LightPoints::new(Y_LABELS, Y_LABELS * 10)));
    let bold = if hi - lo <= 2.0 {
        one_two_five(lo, hi)
    } else {
        shift(shifted.key_points(BoldPoints(Y_LABELS)))
    };
    (10_f64.powf((lo - pad).max(-307.0))..10_f64.powf((hi + pad).min(307.0)))
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}

/// 1, 2 and 5 × 10ᵏ inside `[10^lo, 10^hi]`.
fn one_two_five(lo: f64, hi: f64) -> Vec<f64> {
    let (min, max) = (
        10_f64.powf(lo) * (1.0 - 1e-9),
        10_f64.powf(hi) * (1.0 + 1e-9),
    );
    (lo.floor() as i32..=hi.ceil() as i32)
        .flat_map(|d| [1.0, 2.0, 5.0].map(|k| k * 10_f64.powi(d)))
        .filter(|v| (min..=max).contains(v))
        .collect()
}

/// `10` followed by `exponent` in Unicode superscript digits, e.g. `10⁻³`.
pub(super) fn power_of_ten(exponent: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if exponent < 0 {
        s.push('⁻');
    }
    for c in exponent.unsigned_abs().to_string().chars() {
        let digit = c.to_digit(10).unwrap_or(0) as usize;
        s.push(DIGITS[digit]);
    }
    s
}

/// `mantissa×10ⁿ` with a trimmed mantissa (`10ⁿ` alone when the mantissa is 1).
pub(super) fn scientific(v: f64, decimals: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let formatted = format!("{:.*e}", decimals, v);
    let (mantissa, exponent) = formatted.split_once('e').unwrap_or((&formatted, "0"));
    let exponent: i64 = exponent.parse().unwrap_or(0);
    let mantissa = trim_zeros(mantissa);
    match mantissa.as_str() {
        "1" => power_of_ten(exponent),
        "-1" => format!("-{}", power_of_ten(exponent)),
        m => format!("{m}×{}", power_of_ten(exponent)),
    }
}

/// Removes trailing zeros (and a trailing point) after a decimal point.
pub(super) fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// The label of a linear tick at `v` on an axis with tick step `step` whose values reach
/// magnitude `max_abs`: decimals to the step's digit, or `m×10ⁿ` on every tick of an axis
/// outside 0.01..10⁵.
///
/// Hand-written: plotters' default f64 label (`FloatPrettyPrinter`, no exponent, 1 to 5
/// decimals) prints every tick of 0..3×10⁻¹⁰ as `0.0` and 10⁷ as `10000000.0`; with exponents
/// (`pretty_print_float(v, true)`) it mixes notations on one axis (`5e-4 0.001 0.0015`) and
/// prints the residue of plotters' own zero tick on [-7.5×10⁻⁵, 1.575×10⁻³] as `2.7105e-20`.
pub(super) fn linear_label(v: f64, step: f64, max_abs: f64) -> String {
    if v.abs() < step * 1e-6 {
        return "0".to_string();
    }
    let step_exponent = step.log10().floor();
    if !(1e-2..1e5).contains(&max_abs) {
        let decimals = (v.abs().log10().floor() - step_exponent).clamp(0.0, 6.0) as usize;
        scientific(v, decimals)
    } else {
        let decimals = (-step_exponent).clamp(0.0, 8.0) as usize;
        format!("{:.*}", decimals, v)
    }
}

/// The label of a tick at `value` (> 0) of a log axis: a plain decimal when `plain` (all ticks
/// between 0.001 and 1000), else `10ⁿ` or `m×10ⁿ`.
///
/// Hand-written: plotters' `LogCoord` labels its key points with `{:?}`, and its key points
/// are products, not powers: `9.999999999999999e-5`, `0.9999999999999999`, `99.99999999999999`
/// on 10⁻¹²..10²; `pretty_print_float` rounds them but mixes `1e-4` with `0.001` on one axis.
pub(super) fn log_label(value: f64, plain: bool) -> String {
    if plain {
        let decimals = (-value.log10().round()).max(0.0) as usize;
        trim_zeros(&format!("{:.*}", decimals + 1, value))
    } else {
        scientific(value, 0)
    }
}

/// Whether every tick of a log axis can be labelled as a plain decimal (0.001 to 1000).
pub(super) fn plain_log_labels(ticks: &[f64]) -> bool {
    ticks
        .iter()
        .all(|v| (1e-3 * (1.0 - 1e-9)..=1e3 * (1.0 + 1e-9)).contains(v))
}

/// `[lo, hi]` padded by `fraction` of its span each side, or ±10 % (±1 at zero) around it when
/// it is (nearly) a single value. (plotters builds an axis over exactly the range it is given.)
pub(super) fn padded_range(lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span > scale * 1e-9 && span.is_finite() {
        (lo - fraction * span, hi + fraction * span)
    } else {
        let mid = 0.5 * (lo + hi);
        let pad = if mid.abs() > 1e-12 {
            0.1 * mid.abs()
        } else {
            1.0
        };
        (mid - pad, mid + pad)
    }
}
