//! Tests of the ticks and tick labels the figures draw: round, distinct, inside the plot,
//! covering the axis, one step on both axes of a configuration plot.

use super::axis::{Y_LABELS, log_axis, log_label, plain_log_labels};
use super::tests::sample_run;
use super::*;
use plotters::coord::ranged1d::Ranged;

/// A tick label of an SVG figure: its text and its anchor's pixel position.
struct Label {
    text: String,
    x: i32,
    y: i32,
}

/// The (x axis, y axis) tick labels of an SVG figure: plotters anchors y tick labels at their
/// end and x tick labels at their middle, in the same font size (the y labels' one).
fn tick_labels(svg: &str) -> (Vec<Label>, Vec<Label>) {
    let mut all = Vec::new();
    for element in svg.split("<text ").skip(1) {
        let element = &element[..element.find("</text>").expect("closed <text>")];
        let attr = |name: &str| -> String {
            let key = format!("{name}=\"");
            let start = element.find(&key).map(|i| i + key.len()).unwrap_or(0);
            element[start..].split('"').next().unwrap_or("").to_string()
        };
        let text = element[element.find('>').expect("tag") + 1..].trim();
        all.push((
            attr("text-anchor"),
            attr("font-size"),
            Label {
                text: text.to_string(),
                x: attr("x").parse().unwrap_or(i32::MIN),
                y: attr("y").parse().unwrap_or(i32::MIN),
            },
        ));
    }
    let size = all
        .iter()
        .find(|(anchor, ..)| anchor == "end")
        .map(|(_, size, _)| size.clone())
        .expect("y tick labels");
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for (anchor, s, label) in all {
        if s == size && anchor == "end" {
            y.push(label);
        } else if s == size && anchor == "middle" {
            x.push(label);
        }
    }
    (x, y)
}

/// Labels distinct, at least `min` of them, at strictly monotone positions inside `0..extent`.
fn check_axis(labels: &[Label], position: fn(&Label) -> i32, extent: u32, min: usize) {
    let texts: Vec<&str> = labels.iter().map(|l| l.text.as_str()).collect();
    assert!(labels.len() >= min, "at least {min} labels: {texts:?}");
    let mut sorted = texts.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), texts.len(), "distinct labels: {texts:?}");
    let at: Vec<i32> = labels.iter().map(position).collect();
    assert!(
        at.windows(2).all(|w| w[0] != w[1]) && at.iter().all(|p| (0..extent as i32).contains(p)),
        "positions {at:?} of {texts:?}"
    );
    let increasing = at.windows(2).all(|w| w[0] < w[1]);
    let decreasing = at.windows(2).all(|w| w[0] > w[1]);
    assert!(increasing || decreasing, "monotone positions {at:?}");
}

/// `(m, k)` if `v` is m × 10ᵏ with m one of 1, 2, 5, 10 (to 1e-9 relative: plotters' key
/// points are products such as 9.999999999999999e-5).
fn one_two_five(v: f64) -> Option<(u8, f64)> {
    let k = v.log10().floor();
    let m = v / 10_f64.powf(k);
    [1_u8, 2, 5, 10]
        .into_iter()
        .find(|&c| (m - f64::from(c)).abs() < 1e-9 * f64::from(c))
        .map(|c| (c, k))
}

/// Log axes from one decade (the paper run's V(t), 10⁴..10⁵) to 28 (its min eigenvalue of Λ,
/// 10⁻³⁵..10⁻⁷) and 14 (10⁻¹²..10²): labelled ticks are 1, 2, 5 × 10ᵏ over at most two
/// decades and powers of ten over more, distinct, inside the axis, and cover it (the first and
/// last are at most one tick step from its ends: plotters' own `LogCoord` key points, unshifted,
/// leave 10⁻³⁵..10⁻¹⁴ unlabelled).
#[test]
fn log_ticks_are_round_distinct_and_cover_the_axis() {
    for (lo, hi) in [
        (4.0, 5.0),
        (-1.0, 1.0),
        (-0.5, 0.5),
        (-3.0, 0.0),
        (-12.0, 2.0),
        (-35.0, -7.0),
        (250.0, 300.0),
    ] {
        let pad = 0.02 * (hi - lo);
        let axis = log_axis(lo, hi, pad);
        let ticks = axis.bold_points().to_vec();
        let range = axis.range();
        assert!(
            ticks.len() >= 2 && ticks.len() <= 2 * Y_LABELS,
            "{lo}..{hi}: {ticks:?}"
        );
        let decades: Vec<f64> = ticks
            .iter()
            .map(|&v| {
                let (m, k) =
                    one_two_five(v).unwrap_or_else(|| panic!("{lo}..{hi}: {v} is not round"));
                assert!(
                    hi - lo <= 2.0 || m == 1 || m == 10,
                    "{lo}..{hi}: {v} not a power"
                );
                assert!(range.contains(&v), "{lo}..{hi}: {v} outside {range:?}");
                k + f64::from(m).log10()
            })
            .collect();
        let stride = decades.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(
            decades[0] - lo <= stride + 1e-9,
            "{lo}..{hi}: starts at {decades:?}"
        );
        assert!(
            hi - decades[decades.len() - 1] <= stride + 1e-9,
            "{lo}..{hi}: ends {decades:?}"
        );
        if hi - lo <= 2.0 {
            // More than one label per decade: 2 and 5 × 10ᵏ are labelled.
            assert!(
                ticks.len() > (hi - lo + 1.0) as usize,
                "{lo}..{hi}: {ticks:?}"
            );
        }
        let plain = plain_log_labels(&ticks);
        let mut labels: Vec<String> = ticks.iter().map(|&v| log_label(v, plain)).collect();
        labels.dedup();
        assert_eq!(labels.len(), ticks.len(), "{lo}..{hi}: labels {labels:?}");
    }
}

/// Rendered time series of the shapes of the paper runs' figures: every axis has distinct tick
/// labels, at least three, at monotone positions inside the figure.
#[test]
fn time_series_tick_labels_are_distinct_and_inside() {
    let curve = |f: &dyn Fn(f64) -> f64, t1: f64| -> Vec<(String, Vec<(f64, f64)>)> {
        vec![(
            "s".to_string(),
            (0..=200)
                .map(|k| k as f64 * t1 / 200.0)
                .map(|t| (t, f(t)))
                .collect(),
        )]
    };
    let cases = [
        (
            "V(t)",
            curve(&|t| 1e5 / (1.0 + 0.05 * t), 100.0),
            YAxis::Log,
        ),
        (
            "eigenvalue",
            curve(&|t| 10_f64.powf(-35.0 + 0.28 * t), 100.0),
            YAxis::Log,
        ),
        ("decay", curve(&|t| 10_f64.powf(2.0 - t), 14.0), YAxis::Log),
        (
            "H(t)",
            curve(&|t| 16.5 * (-0.2 * t).exp() + 0.3, 30.0),
            YAxis::Linear,
        ),
        ("explored", curve(&|t| t / 100.0, 100.0), YAxis::Linear),
        ("tiny", curve(&|t| 3e-12 * t, 100.0), YAxis::Linear),
        ("huge", curve(&|t| 2e4 * t, 1e7), YAxis::Linear),
    ];
    for (name, series, y_axis) in cases {
        let figure = super::time_series(name, "y", &series, y_axis, Formats::Svg).expect("renders");
        let (x, y) = tick_labels(&figure.svg);
        let (w, h) = TIME_SERIES_SIZE;
        check_axis(&x, |l| l.x, w, 3);
        check_axis(&y, |l| l.y, h, 3);
    }
}

/// A configuration plot steps both axes alike (one unit as long on both, so the grid is
/// square): the value step and the pixel spacing of the labels are the same on x and y.
/// (plotters' own per-axis key points, 9 labels each, step a 1.74 × 1 region's x by 0.5 and
/// its y by 0.2; found by sweeping widths 0.30..6.00 by 0.02.)
#[test]
fn configuration_axes_share_one_step() {
    for width in [1.0, 2.0, 0.5, 1.74, 3.7] {
        let figure =
            super::configuration(&sample_run(width), "grid", Formats::Svg).expect("renders");
        let (x, y) = tick_labels(&figure.svg);
        let (w, h) = CONFIGURATION_SIZE;
        check_axis(&x, |l| l.x, w, 3);
        check_axis(&y, |l| l.y, h, 3);
        let value = |l: &Label| l.text.parse::<f64>().expect("plain decimal label");
        let step = |ls: &[Label]| value(&ls[1]) - value(&ls[0]);
        assert!(
            (step(&x) - step(&y)).abs() < 1e-12,
            "width {width}: steps differ"
        );
        let px = |ls: &[Label], p: fn(&Label) -> i32| (p(&ls[1]) - p(&ls[0])).abs();
        assert!(
            (px(&x, |l| l.x) - px(&y, |l| l.y)).abs() <= 1,
            "width {width}: spacing {} px on x, {} px on y",
            px(&x, |l| l.x),
            px(&y, |l| l.y)
        );
    }
}
