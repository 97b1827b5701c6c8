//! Axis ranges, tick positions and tick labels (linear and log10 axes).

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// Key points of one axis: labelled (bold) ticks and unlabelled (light) grid lines.
#[derive(Clone)]
pub(super) struct Ticks {
    pub(super) bold: Vec<f64>,
    pub(super) light: Vec<f64>,
}

/// A linear axis with precomputed key points (plotters' own f64 axis picks its ticks itself).
#[derive(Clone)]
pub(super) struct Axis {
    range: std::ops::Range<f64>,
    ticks: Ticks,
}

impl Axis {
    pub(super) fn new(range: std::ops::Range<f64>, ticks: Ticks) -> Self {
        Self { range, ticks }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let fraction = (value - self.range.start) / (self.range.end - self.range.start);
        let length = f64::from(limit.1) - f64::from(limit.0);
        if fraction.is_nan() {
            return limit.0 + (limit.1 - limit.0) / 2;
        }
        // Clamped far outside any canvas, so that the cast cannot saturate into nonsense.
        (f64::from(limit.0) + length * fraction)
            .round()
            .clamp(-1e6, 1e6) as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.ticks.light.clone()
        } else {
            self.ticks.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.clone()
    }
}

/// A "nice" tick step (1, 2 or 5 × 10^k) giving about `target` (at most 1.5 × `target`)
/// intervals over `span`.
pub(super) fn nice_step(span: f64, target: usize) -> f64 {
    let target = target.max(1) as f64;
    let raw = span / target;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let magnitude = 10_f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|step| span / step <= 1.5 * target)
        .unwrap_or(10.0 * magnitude)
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

/// Linear ticks over `[lo, hi]` with the given bold step.
pub(super) fn linear_ticks(lo: f64, hi: f64, step: f64) -> Ticks {
    let light_step = if is_two_times_power_of_ten(step) {
        step / 4.0
    } else {
        step / 5.0
    };
    Ticks {
        bold: multiples(lo, hi, step),
        light: multiples(lo, hi, light_step),
    }
}

/// Whether `step` is 2 × 10^k (for choosing the light-grid subdivision).
pub(super) fn is_two_times_power_of_ten(step: f64) -> bool {
    let mantissa = step / 10_f64.powf(step.log10().floor());
    (mantissa - 2.0).abs() < 1e-6
}

/// Ticks of a log10-transformed axis over `[lo, hi]` (in decades): bold ticks at (a stride of)
/// whole decades, plus 2× and 5× when the range is at most two decades; light lines at the other
/// integer multiples, or at the skipped decades.
pub(super) fn log_ticks(lo: f64, hi: f64) -> Ticks {
    let span = hi - lo;
    let decades = multiples(lo, hi, 1.0);
    if span <= 2.0 + 1e-9 {
        let mut bold = Vec::new();
        let mut light = Vec::new();
        for decade in multiples(lo.floor(), hi.ceil(), 1.0) {
            for k in 1..10 {
                let v = decade + f64::from(k).log10();
                if v < lo - 1e-9 || v > hi + 1e-9 {
                    continue;
                }
                if matches!(k, 1 | 2 | 5) {
                    bold.push(v);
                } else {
                    light.push(v);
                }
            }
        }
        return Ticks { bold, light };
    }
    let stride = (span / 8.0).ceil().max(1.0);
    let bold = multiples(lo, hi, stride);
    let light = if stride > 1.0 {
        decades
    } else {
        multiples(lo.floor(), hi.ceil(), 1.0)
            .into_iter()
            .flat_map(|d| (2..10).map(move |k| d + f64::from(k).log10()))
            .filter(|v| *v >= lo - 1e-9 && *v <= hi + 1e-9)
            .collect()
    };
    Ticks { bold, light }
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

/// The label of a linear tick at `v` on an axis with bold step `step` whose values reach
/// magnitude `max_abs`.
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

/// The label of a tick at log10-value `v` of a log axis: a plain decimal when `plain`
/// (all ticks between 0.001 and 1000), else `10ⁿ` or `m×10ⁿ`.
pub(super) fn log_label(v: f64, plain: bool) -> String {
    let value = 10_f64.powf(v);
    if plain {
        let decimals = (-v.floor()).max(0.0) as usize;
        trim_zeros(&format!("{:.*}", decimals, value))
    } else {
        scientific(value, 0)
    }
}

/// Whether every tick of a log axis (log10 values) can be labelled as a plain decimal.
pub(super) fn plain_log_labels(ticks: &[f64]) -> bool {
    ticks.iter().all(|v| (-3.0 - 1e-9..=3.0 + 1e-9).contains(v))
}

/// `[lo, hi]` padded by `fraction` of its span each side, or ±10 % (±1 at zero) around it when
/// it is (nearly) a single value.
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
