//! The figures' tests: both encodings, determinism, aspect ratio, odd input, labels.

use super::axis::{linear_label, log_label, multiples, plain_log_labels, step_of};
use super::points::thin;
use super::style::{robot_colour, series_colour};
use super::*;
use ladybug_simulator::Record;

/// Both formats (what every test here checks).
fn configuration(run: &RunOutput, title: &str) -> Result<Figure, FigureError> {
    super::configuration(run, title, Formats::All)
}

/// Both formats.
fn time_series(
    title: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> Result<Figure, FigureError> {
    let y_axis = if log_y { YAxis::Log } else { YAxis::Linear };
    super::time_series(title, y_label, series, y_axis, Formats::All)
}

/// A labelled time series, as `time_series` takes it.
type Series = (String, Vec<(f64, f64)>);

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

fn record(time: f64) -> Record {
    Record {
        time,
        cost: 1.0 / (1.0 + time),
        lyapunov: Some(2.0 / (1.0 + time)),
        mean_true_error: 0.1 / (1.0 + time),
        mean_estimated_error: Some(0.05 / (1.0 + time)),
        min_pe_eigenvalue: Some(time * 1e-3),
        pe_robots: Some(3),
        mean_parameter_error: Some(1.0),
        min_explored_fraction: 0.01 * time,
    }
}

/// Ten robots spiralling out of the lower-left corner of a `width × 1` rectangle.
pub(super) fn sample_run(width: f64) -> RunOutput {
    let robots = 10;
    let steps = 200;
    let trajectory: Vec<Vec<[f64; 2]>> = (0..steps)
        .map(|k| {
            let s = k as f64 / (steps - 1) as f64;
            (0..robots)
                .map(|i| {
                    let phase = i as f64 * 0.6 + 12.0 * s;
                    let r = 0.08 * (1.0 - s);
                    let target = [
                        width * (0.1 + 0.8 * (i as f64 + 0.5) / robots as f64),
                        0.2 + 0.6 * ((i % 3) as f64 / 2.0),
                    ];
                    let start = [0.02 + 0.008 * i as f64, 0.02 + 0.006 * i as f64];
                    [
                        start[0] + s * (target[0] - start[0]) + r * phase.cos(),
                        start[1] + s * (target[1] - start[1]) + r * phase.sin(),
                    ]
                })
                .collect()
        })
        .collect();
    let final_cells = (0..robots)
        .map(|i| {
            let x0 = width * i as f64 / robots as f64;
            let x1 = width * (i + 1) as f64 / robots as f64;
            vec![[x0, 0.0], [x1, 0.0], [x1, 1.0], [x0, 1.0]]
        })
        .collect();
    RunOutput {
        scenario: "sample".into(),
        adaptive: true,
        robots,
        steps,
        dt: 0.01,
        duration: 2.0,
        exploration_gains: vec![10.0; robots],
        region: vec![[0.0, 0.0], [width, 0.0], [width, 1.0], [0.0, 1.0]],
        gaussian_centres: vec![[width / 6.0, 1.0 / 6.0], [width * 5.0 / 6.0, 5.0 / 6.0]],
        records: (0..steps).map(|k| record(k as f64 * 0.01)).collect(),
        tracked: (0..robots).collect(),
        final_positions: trajectory.last().cloned().unwrap_or_default(),
        trajectory,
        final_cells,
    }
}

fn empty_run() -> RunOutput {
    RunOutput {
        scenario: String::new(),
        adaptive: false,
        robots: 0,
        steps: 0,
        dt: 0.0,
        duration: 0.0,
        exploration_gains: Vec::new(),
        region: Vec::new(),
        gaussian_centres: Vec::new(),
        records: Vec::new(),
        tracked: Vec::new(),
        trajectory: Vec::new(),
        final_positions: Vec::new(),
        final_cells: Vec::new(),
    }
}

/// Decodes a PNG into (width, height, RGB bytes), asserting it is 8-bit RGB.
fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    assert_eq!(&png_bytes[..8], &PNG_SIGNATURE, "PNG signature");
    let decoder = png::Decoder::new(png_bytes);
    let mut reader = decoder.read_info().expect("PNG header decodes");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG frame decodes");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn non_white_pixels(rgb: &[u8]) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| p != &[255, 255, 255])
        .count()
}

/// Checks the common properties of a rendered figure and returns its decoded pixels.
fn check(figure: &Figure, size: (u32, u32), title: &str) -> Vec<u8> {
    assert!(figure.svg.starts_with("<svg"), "SVG starts with <svg");
    assert!(figure.svg.trim_end().ends_with("</svg>"), "SVG is closed");
    assert!(
        figure.svg.contains(title),
        "SVG contains the title {title:?}"
    );
    let (w, h, rgb) = decode(&figure.png);
    assert_eq!((w, h), size);
    assert!(non_white_pixels(&rgb) > 1000, "the PNG has been drawn on");
    rgb
}

/// Centroids of the pure-ish red pixels (the Gaussian crosses) left and right of `split_x`,
/// above the key strip (which has a red × of its own).
fn red_centroids(rgb: &[u8], width: u32, split_x: f64) -> [(f64, f64); 2] {
    let mut sums = [(0.0, 0.0, 0.0); 2];
    let above_key = (CONFIGURATION_SIZE.1 - KEY_STRIP) as usize * width as usize;
    for (i, p) in rgb.chunks_exact(3).enumerate().take(above_key) {
        if p[0] > 200 && p[1] < 40 && p[2] < 40 {
            let (x, y) = ((i as u32 % width) as f64, (i as u32 / width) as f64);
            let side = usize::from(x >= split_x);
            sums[side].0 += x;
            sums[side].1 += y;
            sums[side].2 += 1.0;
        }
    }
    assert!(
        sums[0].2 > 20.0 && sums[1].2 > 20.0,
        "both red crosses are drawn"
    );
    sums.map(|(x, y, n)| (x / n, y / n))
}

#[test]
fn configuration_renders_svg_and_png() {
    let run = sample_run(1.0);
    let figure = configuration(&run, "Adaptive ladybug controller").expect("renders");
    let rgb = check(&figure, CONFIGURATION_SIZE, "Adaptive ladybug controller");
    assert!(figure.svg.contains("Gaussian centre"), "the key is drawn");
    // The first robot's colour appears (its trajectory, markers and cell tint).
    let c = robot_colour(0);
    assert!(rgb.chunks_exact(3).any(|p| p == [c.0, c.1, c.2]));
}

#[test]
fn configuration_has_equal_aspect_ratio() {
    // Centres at (w/6, 1/6) and (5w/6, 5/6): their pixel offsets must be in ratio w : 1.
    for width in [1.0, 2.0, 0.5] {
        let run = sample_run(width);
        let figure = configuration(&run, "aspect").expect("renders");
        let (w, _, rgb) = decode(&figure.png);
        let [a, b] = red_centroids(&rgb, w, f64::from(w) / 2.0);
        let (dx, dy) = (b.0 - a.0, a.1 - b.1);
        assert!(dx > 50.0 && dy > 50.0, "centres apart: {dx} {dy}");
        let ratio = dx / dy;
        assert!(
            (ratio - width).abs() < 0.03 * width,
            "width {width}: ratio {ratio}"
        );
    }
}

#[test]
fn renders_are_deterministic() {
    let run = sample_run(1.0);
    let a = configuration(&run, "same").expect("renders");
    let b = configuration(&run, "same").expect("renders");
    assert_eq!(a, b);
    let series = vec![
        (
            "ladybug".to_string(),
            vec![(0.0, 1.0), (1.0, 0.5), (2.0, 0.1)],
        ),
        (
            "basic".to_string(),
            vec![(0.0, 1.0), (1.0, 0.8), (2.0, 0.6)],
        ),
    ];
    for log in [false, true] {
        let a = time_series("same", "V", &series, log).expect("renders");
        let b = time_series("same", "V", &series, log).expect("renders");
        assert_eq!(a, b);
    }
}

#[test]
fn text_is_escaped_in_svg() {
    let figure = configuration(&empty_run(), "a < b & c").expect("renders");
    assert!(figure.svg.contains("a &lt; b &amp; c"));
    let figure = time_series("x", "‖ê‖ < 1", &[], false).expect("renders");
    assert!(figure.svg.contains("‖ê‖ &lt; 1"));
}

#[test]
fn time_series_renders_with_legend_and_labels() {
    let decay: Vec<(f64, f64)> = (0..500)
        .map(|k| (k as f64 * 0.1, (-(k as f64) * 0.02).exp()))
        .collect();
    let slower: Vec<(f64, f64)> = decay.iter().map(|&(t, v)| (t, v.sqrt())).collect();
    let series = vec![
        ("ladybug controller".to_string(), decay),
        ("basic controller".to_string(), slower),
    ];
    let figure = time_series("Mean position error", "mean ‖e_i‖", &series, false).expect("renders");
    let rgb = check(&figure, TIME_SERIES_SIZE, "Mean position error");
    for text in ["ladybug controller", "basic controller", "mean ‖e_i‖"] {
        assert!(figure.svg.contains(text), "SVG contains {text:?}");
    }
    // Both series colours are drawn in the PNG.
    for c in [series_colour(0), series_colour(1)] {
        assert!(rgb.chunks_exact(3).any(|p| p == [c.0, c.1, c.2]));
    }
}

#[test]
fn log_axis_labels_decades() {
    let series = vec![(
        "V".to_string(),
        (0..100)
            .map(|k| (k as f64, 10_f64.powf(-(k as f64) / 12.0)))
            .collect(),
    )];
    let figure = time_series("Lyapunov", "V", &series, true).expect("renders");
    check(&figure, TIME_SERIES_SIZE, "Lyapunov");
    for label in ["10⁻⁸", "10⁻²", "10⁰"] {
        assert!(
            figure.svg.contains(&format!("\n{label}\n</text>")),
            "tick label {label}"
        );
    }
}

#[test]
fn degenerate_time_series_do_not_fail() {
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let cases: Vec<Vec<Series>> = vec![
        vec![],
        vec![("empty".into(), vec![])],
        vec![(
            "nan".into(),
            vec![(nan, nan), (0.0, nan), (inf, 1.0), (1.0, -inf)],
        )],
        vec![("single".into(), vec![(3.0, 2.0)])],
        vec![("constant".into(), vec![(0.0, 5.0), (1.0, 5.0), (2.0, 5.0)])],
        vec![("zero".into(), vec![(0.0, 0.0), (1.0, 0.0)])],
        vec![("same time".into(), vec![(1.0, 0.0), (1.0, 3.0)])],
        vec![(
            "negative".into(),
            vec![(0.0, -1.0), (1.0, -2.0), (2.0, 0.0)],
        )],
        vec![(
            "huge".into(),
            vec![(0.0, 1e308), (1.0, -1e308), (1e308, 1.0)],
        )],
        vec![("tiny".into(), vec![(0.0, 1e-320), (1.0, 2e-320)])],
        vec![(
            "gaps".into(),
            vec![(0.0, 1.0), (1.0, nan), (2.0, 2.0), (3.0, 3.0)],
        )],
        vec![(String::new(), vec![(0.0, 1.0), (1.0, 2.0)])],
        vec![
            ("ok".into(), vec![(0.0, 1.0), (1.0, 0.5)]),
            ("bad".into(), vec![(0.0, nan)]),
        ],
    ];
    for series in &cases {
        for log in [false, true] {
            let figure = time_series("degenerate", "value", series, log)
                .unwrap_or_else(|e| panic!("{series:?} (log {log}): {e}"));
            check(&figure, TIME_SERIES_SIZE, "degenerate");
        }
    }
    let figure = time_series("", "", &[], true).expect("renders without any text");
    decode(&figure.png);
}

#[test]
fn notes_explain_missing_data() {
    let figure = time_series("n", "v", &[], false).expect("renders");
    assert!(figure.svg.contains("no data"));
    let negative = vec![("neg".to_string(), vec![(0.0, -1.0), (1.0, -2.0)])];
    let figure = time_series("n", "v", &negative, true).expect("renders");
    assert!(figure.svg.contains("no positive values"));
    let figure = time_series("n", "v", &negative, false).expect("renders");
    assert!(!figure.svg.contains("no positive values"));
}

#[test]
fn degenerate_configurations_do_not_fail() {
    let nan = f64::NAN;
    let mut runs = vec![empty_run()];
    let mut one = empty_run();
    one.trajectory = vec![vec![[0.5, 0.5]]];
    runs.push(one);
    let mut odd = sample_run(1.0);
    odd.trajectory[3][2] = [nan, 0.3];
    odd.trajectory[5].truncate(4);
    odd.final_cells[0] = vec![[nan, nan], [0.0, 0.0]];
    odd.final_cells.push(vec![]);
    odd.gaussian_centres.push([f64::INFINITY, 0.0]);
    odd.region.push([1e308, -1e308]);
    runs.push(odd);
    let mut point = empty_run();
    point.region = vec![[2.0, 2.0]; 3];
    runs.push(point);
    for run in &runs {
        let figure = configuration(run, "degenerate").expect("renders");
        check(&figure, CONFIGURATION_SIZE, "degenerate");
    }
    configuration(&empty_run(), "").expect("renders with an empty title");
}

#[test]
fn tick_labels_are_readable() {
    assert_eq!(log_label(1e-3, true), "0.001");
    assert_eq!(log_label(1.0, true), "1");
    assert_eq!(log_label(2.0, true), "2");
    assert_eq!(log_label(0.5, true), "0.5");
    // plotters' `LogCoord` key points are products, not powers (measured on 10⁻¹²..10²).
    assert_eq!(log_label(9.999999999999999e-5, false), "10⁻⁴");
    assert_eq!(log_label(0.009999999999999998, true), "0.01");
    assert_eq!(log_label(99.99999999999999, true), "100");
    assert_eq!(log_label(1e-6, false), "10⁻⁶");
    assert_eq!(log_label(1.0, false), "10⁰");
    assert_eq!(log_label(1e5, false), "10⁵");
    assert_eq!(log_label(5e-8, false), "5×10⁻⁸");
    assert!(plain_log_labels(&[1e-3, 1e-2, 1.0, 1e3]));
    assert!(plain_log_labels(&[0.0009999999999999998]));
    assert!(!plain_log_labels(&[1e-4, 1.0]));
    assert_eq!(linear_label(0.25, 0.05, 1.0), "0.25");
    assert_eq!(linear_label(10.0, 5.0, 40.0), "10");
    assert_eq!(linear_label(1e-17, 0.1, 1.0), "0");
    // plotters' zero tick on [-7.5e-5, 1.575e-3] is 2.7e-20.
    assert_eq!(linear_label(2.710505431213761e-20, 2e-4, 1.6e-3), "0");
    assert_eq!(linear_label(2e-4, 1e-4, 5e-4), "2×10⁻⁴");
    assert_eq!(linear_label(1e6, 5e5, 2e6), "10⁶");
    assert_eq!(linear_label(1.5e6, 5e5, 2e6), "1.5×10⁶");
    // Exactly (bit for bit) the round step: its log10 decides the labels' decimals.
    let exact = |step: f64, expected: f64| assert_eq!(step.to_bits(), expected.to_bits());
    exact(step_of(&[0.0, 0.09999999999999998], 1.0), 0.1);
    exact(step_of(&[0.4, 0.6000000000000001], 1.0), 0.2);
    exact(step_of(&[3.0], 7.0), 7.0);
    assert_eq!(
        multiples(-0.05, 1.05, 0.25),
        vec![0.0, 0.25, 0.5, 0.75, 1.0]
    );
}

#[test]
fn thinning_keeps_ends_and_drops_subpixel_steps() {
    let points: Vec<(f64, f64)> = (0..1001).map(|k| (k as f64 * 1e-3, 0.0)).collect();
    let kept = thin(&points, 100.0, 100.0);
    assert_eq!(kept.first(), points.first());
    assert_eq!(kept.last(), points.last());
    assert!(kept.len() < 250 && kept.len() > 150, "{}", kept.len());
}

/// A run of `robots` robots on a jittered lattice with short straight trajectories and
/// square cells, every robot tracked.
fn lattice_run(robots: usize) -> RunOutput {
    let side = (robots as f64).sqrt().ceil() as usize;
    let h = 1.0 / side as f64;
    let at = |i: usize, s: f64| {
        let (a, b) = ((i % side) as f64, (i / side) as f64);
        [(a + 0.5) * h + 0.2 * h * s, (b + 0.5) * h]
    };
    let mut run = sample_run(1.0);
    run.robots = robots;
    run.tracked = (0..robots).collect();
    run.trajectory = (0..3)
        .map(|k| (0..robots).map(|i| at(i, k as f64 / 2.0)).collect())
        .collect();
    run.records.truncate(3);
    run.final_positions = run.trajectory[2].clone();
    run.final_cells = (0..robots)
        .map(|i| {
            let (a, b) = ((i % side) as f64 * h, (i / side) as f64 * h);
            vec![[a, b], [a + h, b], [a + h, b + h], [a, b + h]]
        })
        .collect();
    run
}

/// Above MAX_DRAWN robots the figure draws a seeded subset, says so in a caption, and
/// stays small; below it, no caption. Only the formats asked for are drawn.
#[test]
fn large_runs_draw_a_captioned_subset() {
    let small = configuration(&lattice_run(400), "small").expect("renders");
    assert!(!small.svg.contains("robots drawn"));
    let run = lattice_run(20_000);
    let big = configuration(&run, "big").expect("renders");
    check(&big, CONFIGURATION_SIZE, "big");
    assert!(
        big.svg.contains("2000 of 20000 robots drawn"),
        "the caption says what is drawn"
    );
    // 2000 cells, trajectories and markers: well under the 3 MB a full 20000 would take
    // at ~150 bytes per element (the 10⁵-robot figure was 70 MB).
    assert!(big.svg.len() < 3_000_000, "SVG of {} bytes", big.svg.len());
    // Exactly MAX_DRAWN cells are drawn: count the tinted cell polygons of the SVG.
    let polygons = big.svg.matches("<polygon").count();
    assert!(
        (MAX_DRAWN..MAX_DRAWN + 10).contains(&polygons),
        "{polygons} polygons"
    );
    assert_eq!(big, configuration(&run, "big").expect("renders"));
    let png_only = super::configuration(&run, "big", Formats::Png).expect("renders");
    assert!(png_only.svg.is_empty() && png_only.png == big.png);
    let none = super::configuration(&run, "big", Formats::None).expect("renders");
    assert!(none.svg.is_empty() && none.png.is_empty());
}
