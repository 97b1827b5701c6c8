//! Figures in the style of the paper's Fig. 3–9, drawn with plotters.
//!
//! Every figure is rendered twice from the same drawing code: once as SVG text and once as an
//! RGB bitmap that is encoded to PNG. Text is laid out and rasterised with the bundled DejaVu Sans
//! font through plotters' `ab_glyph` backend, so no system font configuration is needed.
//!
//! * [`configuration`] draws a run's region, trajectories, initial and final positions, final
//!   Voronoi cells and Gaussian centres (Fig. 3 and Fig. 6).
//! * [`time_series`] draws several runs' metrics on common axes with a legend
//!   (Fig. 4, 5, 7, 8 and 9), optionally with a logarithmic y axis.
//!
//! Rendering is deterministic (same input, byte-identical SVG and PNG), never panics on odd input
//! (empty data, NaN or infinite values, single points, constant values) and never prints.

use std::sync::OnceLock;

use ladybug_simulator::RunOutput;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};

/// One rendered figure: the same drawing as SVG text and as PNG bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    /// The figure as a standalone SVG document.
    pub svg: String,
    /// The figure as a PNG file (8-bit RGB).
    pub png: Vec<u8>,
}

/// Why a figure could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The bundled font could not be parsed or registered with plotters.
    #[error("the bundled font could not be registered with plotters")]
    Font,
    /// plotters reported an error while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The bitmap could not be encoded as PNG.
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
}

/// Width and height of a configuration figure, in pixels.
const CONFIGURATION_SIZE: (u32, u32) = (800, 800);
/// Width and height of a time-series figure, in pixels.
const TIME_SERIES_SIZE: (u32, u32) = (900, 500);

/// The bundled font (DejaVu Sans, see `assets/DejaVuSans-LICENSE.txt`).
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// The family name the bundled font is registered under (also plotters' default family).
const FONT_FAMILY: &str = "sans-serif";

const TITLE_SIZE: f64 = 26.0;
const TICK_SIZE: f64 = 16.0;
const DESC_SIZE: f64 = 18.0;
const LEGEND_SIZE: f64 = 17.0;
const NOTE_SIZE: f64 = 17.0;
/// Outer margin of a chart inside its drawing area, in pixels.
const MARGIN: u32 = 14;
/// Height of the x-axis label area (tick labels and axis description), in pixels.
const X_LABEL_AREA: u32 = 48;
/// Height of the key strip under a configuration plot, in pixels.
const KEY_STRIP: u32 = 34;
/// Values whose magnitude exceeds this are treated like infinities (they cannot be given a
/// finite, non-degenerate axis range).
const HUGE: f64 = 1e300;

/// Colours of the robots in configuration figures: Tableau 10 with its red replaced by teal,
/// so that no robot can be confused with the red × of the Gaussian centres.
const ROBOT_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(0, 128, 128),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colours of the series in time-series figures (Tableau 10).
const SERIES_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The red of the Gaussian-centre crosses.
const CENTRE_RED: RGBColor = RGBColor(230, 0, 0);
/// Voronoi cell outlines.
const CELL_GREY: RGBColor = RGBColor(110, 110, 110);

/// Fig. 3/6 style: the region outline, every robot's trajectory (thin lines, one colour per robot),
/// initial positions (hollow circles), final positions (filled dots), the final Voronoi cells
/// (outlined, faintly tinted in the robot's colour), and the Gaussian centres (red ×), with a key
/// strip under the plot. Title = `title`. Equal aspect ratio: one unit is as long on both axes.
///
/// Non-finite coordinates are skipped (a trajectory is broken where one occurs). An empty run
/// gives empty unit-square axes.
pub fn configuration(run: &RunOutput, title: &str) -> Result<Figure, FigureError> {
    render(&ConfigurationScene { run, title }, CONFIGURATION_SIZE)
}

/// Fig. 4/5/7/8/9 style: time series of several runs on common axes, with a legend.
/// `series`: (label, points (t, value)). `log_y`: logarithmic y axis (skip non-positive values then).
///
/// Points with a non-finite time or value (and, on a log axis, non-positive values) are skipped and
/// break the line. A lone point is drawn as a dot. Constant values get a padded y range. If a log
/// axis is asked for but no value is positive, the axis falls back to linear with a note; with no
/// drawable point at all the axes are empty with a "no data" note. The legend is placed in the
/// plot corner that the curves cover least; series with an empty label get no legend entry.
pub fn time_series(
    title: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    log_y: bool,
) -> Result<Figure, FigureError> {
    render(
        &TimeSeriesScene {
            title,
            y_label,
            series,
            log_y,
        },
        TIME_SERIES_SIZE,
    )
}

// ---------------------------------------------------------------------------------------------
// Rendering to both backends
// ---------------------------------------------------------------------------------------------

/// A drawing that can be put on any plotters backend.
trait Scene {
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError>;
}

/// Registers the bundled font with plotters, once per process.
fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

/// Renders `scene` as SVG and as PNG.
fn render(scene: &impl Scene, (width, height): (u32, u32)) -> Result<Figure, FigureError> {
    ensure_font()?;

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        scene.draw(&root)?;
        root.present().map_err(draw_error)?;
    }

    let mut rgb = vec![0_u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        scene.draw(&root)?;
        root.present().map_err(draw_error)?;
    }

    Ok(Figure {
        svg,
        png: encode_png(&rgb, width, height)?,
    })
}

/// Encodes an 8-bit RGB buffer as PNG.
fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// Converts a plotters error into a [`FigureError`].
fn draw_error<E: std::error::Error + Send + Sync>(error: DrawingAreaErrorKind<E>) -> FigureError {
    FigureError::Draw(error.to_string())
}

// ---------------------------------------------------------------------------------------------
// Styles and text helpers
// ---------------------------------------------------------------------------------------------

fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, size).into_font()).color(&BLACK)
}

fn line_style(colour: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: colour.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

fn robot_colour(robot: usize) -> RGBColor {
    ROBOT_COLOURS[robot % ROBOT_COLOURS.len()]
}

fn series_colour(index: usize) -> RGBColor {
    SERIES_COLOURS[index % SERIES_COLOURS.len()]
}

/// Width of the widest of `labels` at `size`, in pixels (0 if there are none).
fn widest_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: &[String],
    size: f64,
) -> Result<u32, FigureError> {
    let style = text_style(size);
    let mut widest = 0;
    for label in labels {
        let (w, _) = area.estimate_text_size(label, &style).map_err(draw_error)?;
        widest = widest.max(w);
    }
    Ok(widest)
}

/// Draws the title at the top of `root` and returns the area below it.
fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, FigureError> {
    let shown = if title.trim().is_empty() { " " } else { title };
    root.titled(shown, text_style(TITLE_SIZE))
        .map_err(draw_error)
}

// ---------------------------------------------------------------------------------------------
// Axis ranges, ticks and tick labels
// ---------------------------------------------------------------------------------------------

/// Key points of one axis: labelled (bold) ticks and unlabelled (light) grid lines.
#[derive(Clone)]
struct Ticks {
    bold: Vec<f64>,
    light: Vec<f64>,
}

/// A linear axis with precomputed key points (plotters' own f64 axis picks its ticks itself).
#[derive(Clone)]
struct Axis {
    range: std::ops::Range<f64>,
    ticks: Ticks,
}

impl Axis {
    fn new(range: std::ops::Range<f64>, ticks: Ticks) -> Self {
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
fn nice_step(span: f64, target: usize) -> f64 {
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
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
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
fn linear_ticks(lo: f64, hi: f64, step: f64) -> Ticks {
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
fn is_two_times_power_of_ten(step: f64) -> bool {
    let mantissa = step / 10_f64.powf(step.log10().floor());
    (mantissa - 2.0).abs() < 1e-6
}

/// Ticks of a log10-transformed axis over `[lo, hi]` (in decades): bold ticks at (a stride of)
/// whole decades, plus 2× and 5× when the range is at most two decades; light lines at the other
/// integer multiples, or at the skipped decades.
fn log_ticks(lo: f64, hi: f64) -> Ticks {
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
fn power_of_ten(exponent: i64) -> String {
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
fn scientific(v: f64, decimals: usize) -> String {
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
fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// The label of a linear tick at `v` on an axis with bold step `step` whose values reach
/// magnitude `max_abs`.
fn linear_label(v: f64, step: f64, max_abs: f64) -> String {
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
fn log_label(v: f64, plain: bool) -> String {
    let value = 10_f64.powf(v);
    if plain {
        let decimals = (-v.floor()).max(0.0) as usize;
        trim_zeros(&format!("{:.*}", decimals, value))
    } else {
        scientific(value, 0)
    }
}

/// Whether every tick of a log axis (log10 values) can be labelled as a plain decimal.
fn plain_log_labels(ticks: &[f64]) -> bool {
    ticks.iter().all(|v| (-3.0 - 1e-9..=3.0 + 1e-9).contains(v))
}

/// `[lo, hi]` padded by `fraction` of its span each side, or ±10 % (±1 at zero) around it when
/// it is (nearly) a single value.
fn padded_range(lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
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

/// Drops points closer than half a pixel to the previously kept one (always keeping the last),
/// given the pixels per unit along each axis. Visually lossless; keeps SVGs small.
fn thin(points: &[(f64, f64)], px_per_x: f64, px_per_y: f64) -> Vec<(f64, f64)> {
    let mut kept: Vec<(f64, f64)> = Vec::with_capacity(points.len().min(4096));
    for (i, &p) in points.iter().enumerate() {
        let keep = match kept.last() {
            None => true,
            Some(&q) => {
                let dx = (p.0 - q.0) * px_per_x;
                let dy = (p.1 - q.1) * px_per_y;
                i + 1 == points.len() || dx * dx + dy * dy >= 0.25
            }
        };
        if keep {
            kept.push(p);
        }
    }
    kept
}

/// Splits a sequence of optional points into runs of consecutive present points.
fn segments(points: impl Iterator<Item = Option<(f64, f64)>>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current = Vec::new();
    for p in points {
        match p {
            Some(p) => current.push(p),
            None => {
                if !current.is_empty() {
                    out.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

fn finite_point(p: [f64; 2]) -> Option<(f64, f64)> {
    (p[0].is_finite() && p[1].is_finite() && p[0].abs() <= HUGE && p[1].abs() <= HUGE)
        .then_some((p[0], p[1]))
}

// ---------------------------------------------------------------------------------------------
// Configuration figure (Fig. 3 / Fig. 6)
// ---------------------------------------------------------------------------------------------

struct ConfigurationScene<'a> {
    run: &'a RunOutput,
    title: &'a str,
}

impl ConfigurationScene<'_> {
    /// Number of robots to draw: the most positions any recorded step has, or the cell count.
    fn robots(&self) -> usize {
        let in_trajectory = self.run.trajectory.iter().map(Vec::len).max().unwrap_or(0);
        in_trajectory.max(self.run.final_cells.len())
    }

    /// Bounding box `(x0, x1, y0, y1)` of everything drawn, if anything is.
    fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let run = self.run;
        let all = run
            .region
            .iter()
            .chain(run.gaussian_centres.iter())
            .chain(run.final_cells.iter().flatten())
            .chain(run.trajectory.iter().flatten())
            .filter_map(|p| finite_point(*p));
        let mut bounds: Option<(f64, f64, f64, f64)> = None;
        for (x, y) in all {
            bounds = Some(match bounds {
                None => (x, x, y, y),
                Some((x0, x1, y0, y1)) => (x0.min(x), x1.max(x), y0.min(y), y1.max(y)),
            });
        }
        bounds
    }
}

impl Scene for ConfigurationScene<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        root.fill(&WHITE).map_err(draw_error)?;
        let area = titled(root, self.title)?;
        let (_, area_h) = area.dim_in_pixel();
        let (main, key) = area.split_vertically(area_h.saturating_sub(KEY_STRIP).max(1));

        // Data range with the same units per pixel on both axes.
        let (x0, x1, y0, y1) = self.bounds().unwrap_or((0.0, 1.0, 0.0, 1.0));
        let span = (x1 - x0).max(y1 - y0);
        let span = if span > 1e-12 * x0.abs().max(y0.abs()).max(1.0) {
            span
        } else {
            1.0
        };
        let pad = 0.04 * span;
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (mut half_w, mut half_h) = (0.5 * (x1 - x0) + pad, 0.5 * (y1 - y0) + pad);

        // Tick labels decide the y label area width, which decides the plot's aspect: label with
        // a step from the padded span, measure, then fit the ranges to the plot's pixel size.
        let step = nice_step(2.0 * half_w.max(half_h), 6);
        let max_abs = (cx.abs() + half_w).max(cy.abs() + half_h);
        let probe: Vec<String> = multiples(cy - half_h - step, cy + half_h + step, step)
            .into_iter()
            .map(|v| linear_label(v, step, max_abs))
            .collect();
        let y_label_area = widest_text(&main, &probe, TICK_SIZE)? + 12 + 28;
        let (main_w, main_h) = main.dim_in_pixel();
        let plot_w = f64::from(main_w.saturating_sub(2 * MARGIN + y_label_area).max(1));
        let plot_h = f64::from(main_h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(1));
        if half_w / half_h < plot_w / plot_h {
            half_w = half_h * plot_w / plot_h;
        } else {
            half_h = half_w * plot_h / plot_w;
        }
        let (xr, yr) = ((cx - half_w)..(cx + half_w), (cy - half_h)..(cy + half_h));
        let px_per_unit = plot_w / (2.0 * half_w);

        let x_ticks = linear_ticks(xr.start, xr.end, step);
        let y_ticks = linear_ticks(yr.start, yr.end, step);
        let mut chart = ChartBuilder::on(&main)
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(y_label_area)
            .build_cartesian_2d(Axis::new(xr, x_ticks), Axis::new(yr, y_ticks))
            .map_err(draw_error)?;
        let label = |v: &f64| linear_label(*v, step, max_abs);
        chart
            .configure_mesh()
            .x_desc("x")
            .y_desc("y")
            .x_label_formatter(&label)
            .y_label_formatter(&label)
            .label_style(text_style(TICK_SIZE))
            .axis_desc_style(text_style(DESC_SIZE))
            .bold_line_style(RGBColor(200, 200, 200).mix(0.6))
            .light_line_style(RGBColor(230, 230, 230).mix(0.4))
            .draw()
            .map_err(draw_error)?;

        let run = self.run;
        let robots = self.robots();

        // Final Voronoi cells: faint tint in the robot's colour, grey outline.
        for (i, cell) in run.final_cells.iter().enumerate() {
            let vertices: Vec<(f64, f64)> = cell.iter().filter_map(|p| finite_point(*p)).collect();
            if vertices.len() >= 3 {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        vertices.clone(),
                        robot_colour(i).mix(0.10).filled(),
                    )))
                    .map_err(draw_error)?;
            }
            if vertices.len() >= 2 {
                let mut closed = vertices.clone();
                closed.push(vertices[0]);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        closed,
                        line_style(CELL_GREY, 1),
                    )))
                    .map_err(draw_error)?;
            }
        }

        // Region outline.
        let region: Vec<(f64, f64)> = run.region.iter().filter_map(|p| finite_point(*p)).collect();
        if region.len() >= 2 {
            let mut closed = region.clone();
            closed.push(region[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    line_style(BLACK, 2),
                )))
                .map_err(draw_error)?;
        }

        // Trajectories, broken at missing or non-finite positions.
        for i in 0..robots {
            let pieces = segments(
                run.trajectory
                    .iter()
                    .map(|step| step.get(i).and_then(|p| finite_point(*p))),
            );
            for piece in pieces {
                let piece = thin(&piece, px_per_unit, px_per_unit);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        piece,
                        line_style(robot_colour(i), 1),
                    )))
                    .map_err(draw_error)?;
            }
        }

        // Initial positions (hollow circles) and final positions (filled dots, dark rim).
        if let Some(first) = run.trajectory.first() {
            for (i, p) in first.iter().enumerate() {
                if let Some(p) = finite_point(*p) {
                    // A ring as two discs: plotters' thick circle outlines are dotted in bitmaps.
                    chart
                        .draw_series([
                            Circle::new(p, 6, robot_colour(i).filled()),
                            Circle::new(p, 4, WHITE.filled()),
                        ])
                        .map_err(draw_error)?;
                }
            }
        }
        if let Some(last) = run.trajectory.last() {
            for (i, p) in last.iter().enumerate() {
                if let Some(p) = finite_point(*p) {
                    chart
                        .draw_series([
                            Circle::new(p, 6, robot_colour(i).filled()),
                            Circle::new(p, 6, line_style(BLACK, 1)),
                        ])
                        .map_err(draw_error)?;
                }
            }
        }

        // Gaussian centres: red × on a white halo.
        for p in run.gaussian_centres.iter().filter_map(|p| finite_point(*p)) {
            chart
                .draw_series([
                    Cross::new(p, 9, line_style(WHITE, 6)),
                    Cross::new(p, 9, line_style(CENTRE_RED, 3)),
                ])
                .map_err(draw_error)?;
        }

        draw_key(&key)
    }
}

/// The key strip under a configuration plot: one symbol and word per kind of mark.
fn draw_key<DB: DrawingBackend>(key: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    const ITEMS: [&str; 5] = [
        "initial position",
        "final position",
        "trajectory",
        "final Voronoi cell",
        "Gaussian centre",
    ];
    const SYMBOL_W: i32 = 24;
    const GAP: i32 = 26;
    let style = text_style(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center));
    let mut widths = Vec::with_capacity(ITEMS.len());
    for item in ITEMS {
        let (w, _) = key.estimate_text_size(item, &style).map_err(draw_error)?;
        widths.push(i32::try_from(w).unwrap_or(i32::MAX / 16));
    }
    let total: i32 =
        widths.iter().map(|w| w + SYMBOL_W + 6).sum::<i32>() + GAP * (ITEMS.len() as i32 - 1);
    let (key_w, key_h) = key.dim_in_pixel();
    let key_w = i32::try_from(key_w).unwrap_or(i32::MAX / 4);
    let y = i32::try_from(key_h / 2).unwrap_or(0);
    let mut x = ((key_w - total) / 2).max(4);
    let ink = RGBColor(60, 60, 60);
    for (k, (item, w)) in ITEMS.iter().zip(&widths).enumerate() {
        let cx = x + SYMBOL_W / 2;
        match k {
            0 => {
                key.draw(&Circle::new((cx, y), 6, ink.filled()))
                    .map_err(draw_error)?;
                key.draw(&Circle::new((cx, y), 4, WHITE.filled()))
                    .map_err(draw_error)?;
            }
            1 => {
                key.draw(&Circle::new((cx, y), 6, ink.filled()))
                    .map_err(draw_error)?;
            }
            2 => key
                .draw(&PathElement::new(
                    vec![
                        (x, y + 4),
                        (x + 8, y - 4),
                        (x + 16, y + 3),
                        (x + SYMBOL_W, y - 3),
                    ],
                    line_style(ink, 1),
                ))
                .map_err(draw_error)?,
            3 => key
                .draw(&Rectangle::new(
                    [(x + 2, y - 8), (x + SYMBOL_W - 2, y + 8)],
                    line_style(CELL_GREY, 1),
                ))
                .map_err(draw_error)?,
            _ => key
                .draw(&Cross::new((cx, y), 7, line_style(CENTRE_RED, 3)))
                .map_err(draw_error)?,
        }
        key.draw(&Text::new(*item, (x + SYMBOL_W + 6, y), style.clone()))
            .map_err(draw_error)?;
        x += SYMBOL_W + 6 + w + GAP;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Time-series figure (Fig. 4, 5, 7, 8, 9)
// ---------------------------------------------------------------------------------------------

struct TimeSeriesScene<'a> {
    title: &'a str,
    y_label: &'a str,
    series: &'a [(String, Vec<(f64, f64)>)],
    log_y: bool,
}

/// A series ready to plot: its drawable pieces, with y already log10-transformed on a log axis.
struct Prepared<'a> {
    label: &'a str,
    pieces: Vec<Vec<(f64, f64)>>,
}

/// How the y axis ended up.
#[derive(Clone, Copy, PartialEq, Eq)]
enum YAxis {
    Linear,
    Log,
    /// Log was asked for, but no value is positive.
    LinearFallback,
}

impl TimeSeriesScene<'_> {
    fn prepare(&self, log: bool) -> Vec<Prepared<'_>> {
        self.series
            .iter()
            .map(|(label, points)| Prepared {
                label: label.as_str(),
                pieces: segments(points.iter().map(|&(t, v)| {
                    let t_ok = t.is_finite() && t.abs() <= HUGE;
                    if log {
                        (t_ok && (1.0 / HUGE..=HUGE).contains(&v)).then(|| (t, v.log10()))
                    } else {
                        (t_ok && v.is_finite() && v.abs() <= HUGE).then_some((t, v))
                    }
                })),
            })
            .collect()
    }
}

/// `(min, max)` of the x and y coordinates of all pieces, if there is any point.
fn extent(prepared: &[Prepared<'_>]) -> Option<((f64, f64), (f64, f64))> {
    let mut out: Option<((f64, f64), (f64, f64))> = None;
    for &(t, v) in prepared.iter().flat_map(|s| s.pieces.iter().flatten()) {
        out = Some(match out {
            None => ((t, t), (v, v)),
            Some(((t0, t1), (v0, v1))) => ((t0.min(t), t1.max(t)), (v0.min(v), v1.max(v))),
        });
    }
    out
}

/// The legend entry of a series without any drawable point.
fn no_data_label(label: &str, axis: YAxis) -> String {
    if axis == YAxis::Log {
        format!("{label} (no positive values)")
    } else {
        format!("{label} (no data)")
    }
}

/// Picks the plot corner whose legend-sized box covers the fewest curve samples.
/// `legend` is the legend's size as fractions of the plot's width and height; the extents
/// map data to the unit square.
fn legend_corner(
    prepared: &[Prepared<'_>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    legend: (f64, f64),
) -> SeriesLabelPosition {
    let (lw, lh) = (legend.0.min(1.0), legend.1.min(1.0));
    // (position, x range, y range) in unit-square coordinates, y up; in order of preference.
    let corners = [
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - lw, 1.0),
            (1.0 - lh, 1.0),
        ),
        (SeriesLabelPosition::UpperLeft, (0.0, lw), (1.0 - lh, 1.0)),
        (SeriesLabelPosition::LowerRight, (1.0 - lw, 1.0), (0.0, lh)),
        (SeriesLabelPosition::LowerLeft, (0.0, lw), (0.0, lh)),
    ];
    let mut counts = [0_usize; 4];
    let mut count = |u: f64, v: f64| {
        for (c, (_, (a0, a1), (b0, b1))) in corners.iter().enumerate() {
            if u >= *a0 && u <= *a1 && v >= *b0 && v <= *b1 {
                counts[c] += 1;
            }
        }
    };
    let (sx, sy) = (1.0 / (x1 - x0), 1.0 / (y1 - y0));
    for piece in prepared.iter().flat_map(|s| s.pieces.iter()) {
        let unit: Vec<(f64, f64)> = piece
            .iter()
            .map(|&(t, v)| ((t - x0) * sx, (v - y0) * sy))
            .collect();
        if let Some(&(u, v)) = unit.first() {
            count(u, v);
        }
        for pair in unit.windows(2) {
            let ((u0, v0), (u1, v1)) = (pair[0], pair[1]);
            let length = ((u1 - u0).powi(2) + (v1 - v0).powi(2)).sqrt();
            let samples = (length / 0.01).ceil().clamp(1.0, 200.0) as usize;
            for s in 1..=samples {
                let f = s as f64 / samples as f64;
                count(u0 + f * (u1 - u0), v0 + f * (v1 - v0));
            }
        }
    }
    let mut best = 0;
    for c in 1..corners.len() {
        if counts[c] < counts[best] {
            best = c;
        }
    }
    corners[best].0.clone()
}

impl Scene for TimeSeriesScene<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        root.fill(&WHITE).map_err(draw_error)?;
        let area = titled(root, self.title)?;

        let mut axis = if self.log_y {
            YAxis::Log
        } else {
            YAxis::Linear
        };
        let mut prepared = self.prepare(axis == YAxis::Log);
        if axis == YAxis::Log && extent(&prepared).is_none() {
            let linear = self.prepare(false);
            if extent(&linear).is_some() {
                axis = YAxis::LinearFallback;
                prepared = linear;
            }
        }
        let data_extent = extent(&prepared);
        let ((t0, t1), (v0, v1)) = data_extent.unwrap_or(((0.0, 1.0), (0.0, 1.0)));

        let x_range = if t1 - t0 > 1e-12 * t0.abs().max(t1.abs()) {
            (t0, t1)
        } else {
            padded_range(t0, t1, 0.0)
        };
        let (y_range, y_ticks, y_text): (_, _, Box<dyn Fn(f64) -> String>) = if axis == YAxis::Log {
            // Whole decades, padded a little so that curves stay off the frame.
            let (mut lo, mut hi) = (v0.floor(), v1.ceil());
            if hi - lo < 0.5 {
                lo -= 0.5;
                hi += 0.5;
            }
            let pad = 0.02 * (hi - lo);
            let ticks = log_ticks(lo, hi);
            let plain = plain_log_labels(&ticks.bold);
            (
                (lo - pad, hi + pad),
                ticks,
                Box::new(move |v| log_label(v, plain)),
            )
        } else {
            let (lo, hi) = if data_extent.is_some() {
                padded_range(v0, v1, 0.05)
            } else {
                (0.0, 1.0)
            };
            let step = nice_step(hi - lo, 6);
            let max_abs = lo.abs().max(hi.abs());
            (
                (lo, hi),
                linear_ticks(lo, hi, step),
                Box::new(move |v| linear_label(v, step, max_abs)),
            )
        };
        let x_step = nice_step(x_range.1 - x_range.0, 8);
        let x_max_abs = x_range.0.abs().max(x_range.1.abs());
        let x_ticks = linear_ticks(x_range.0, x_range.1, x_step);

        let y_tick_labels: Vec<String> = y_ticks.bold.iter().map(|v| y_text(*v)).collect();
        let y_label_area = widest_text(&area, &y_tick_labels, TICK_SIZE)? + 12 + 30;
        let (area_w, area_h) = area.dim_in_pixel();
        let plot_w = f64::from(area_w.saturating_sub(MARGIN + 28 + y_label_area).max(1));
        let plot_h = f64::from(area_h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(1));
        let px_per_x = plot_w / (x_range.1 - x_range.0);
        let px_per_y = plot_h / (y_range.1 - y_range.0);

        let mut chart = ChartBuilder::on(&area)
            .margin(MARGIN)
            .margin_right(28)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(y_label_area)
            .build_cartesian_2d(
                Axis::new(x_range.0..x_range.1, x_ticks),
                Axis::new(y_range.0..y_range.1, y_ticks),
            )
            .map_err(draw_error)?;
        let x_text = |v: &f64| linear_label(*v, x_step, x_max_abs);
        let y_text_ref = |v: &f64| y_text(*v);
        chart
            .configure_mesh()
            .x_desc("t")
            .y_desc(self.y_label)
            .x_label_formatter(&x_text)
            .y_label_formatter(&y_text_ref)
            .label_style(text_style(TICK_SIZE))
            .axis_desc_style(text_style(DESC_SIZE))
            .bold_line_style(RGBColor(200, 200, 200).mix(0.6))
            .light_line_style(RGBColor(230, 230, 230).mix(0.5))
            .draw()
            .map_err(draw_error)?;

        for (index, series) in prepared.iter().enumerate() {
            let colour = series_colour(index);
            let style = line_style(colour, 2);
            let mut labelled = false;
            for piece in &series.pieces {
                if piece.len() == 1 {
                    chart
                        .draw_series(std::iter::once(Circle::new(piece[0], 3, colour.filled())))
                        .map_err(draw_error)?;
                }
                let annotation = chart
                    .draw_series(LineSeries::new(thin(piece, px_per_x, px_per_y), style))
                    .map_err(draw_error)?;
                if !labelled && !series.label.is_empty() {
                    annotation
                        .label(series.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
                    labelled = true;
                }
            }
            if !labelled && !series.label.is_empty() {
                // No drawable point: still list the series, so that its absence is visible.
                chart
                    .draw_series(LineSeries::new(Vec::<(f64, f64)>::new(), style))
                    .map_err(draw_error)?
                    .label(no_data_label(series.label, axis))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
            }
        }

        let labels: Vec<String> = prepared
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| {
                if s.pieces.is_empty() {
                    no_data_label(s.label, axis)
                } else {
                    s.label.to_string()
                }
            })
            .collect();
        if !labels.is_empty() {
            let legend_w = f64::from(widest_text(&area, &labels, LEGEND_SIZE)? + 30 + 20 + 10);
            let legend_h = labels.len() as f64 * LEGEND_SIZE * 1.35 + 30.0;
            let corner = legend_corner(
                &prepared,
                x_range,
                y_range,
                (legend_w / plot_w, legend_h / plot_h),
            );
            chart
                .configure_series_labels()
                .position(corner)
                .margin(10)
                .legend_area_size(30)
                .label_font(text_style(LEGEND_SIZE))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(150, 150, 150))
                .draw()
                .map_err(draw_error)?;
        }

        let note = match (data_extent.is_some(), axis) {
            (false, _) => Some("no data"),
            (true, YAxis::LinearFallback) => Some("no positive values: linear y axis"),
            _ => None,
        };
        if let Some(note) = note {
            let plot = chart.plotting_area().strip_coord_spec();
            let (w, h) = plot.dim_in_pixel();
            let (x, y) = if data_extent.is_some() {
                (10, 12)
            } else {
                (
                    i32::try_from(w / 2).unwrap_or(0),
                    i32::try_from(h / 2).unwrap_or(0),
                )
            };
            let anchor = if data_extent.is_some() {
                Pos::new(HPos::Left, VPos::Center)
            } else {
                Pos::new(HPos::Center, VPos::Center)
            };
            let style = text_style(NOTE_SIZE)
                .color(&RGBColor(120, 120, 120))
                .pos(anchor);
            plot.draw(&Text::new(note, (x, y), style))
                .map_err(draw_error)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ladybug_simulator::Record;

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
    fn sample_run(width: f64) -> RunOutput {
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
            trajectory: Vec::new(),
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
        let figure =
            time_series("Mean position error", "mean ‖e_i‖", &series, false).expect("renders");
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
        assert_eq!(log_label(-3.0, true), "0.001");
        assert_eq!(log_label(0.0, true), "1");
        assert_eq!(log_label(2.0_f64.log10(), true), "2");
        assert_eq!(log_label(-1.0 + 5.0_f64.log10(), true), "0.5");
        assert_eq!(log_label(-6.0, false), "10⁻⁶");
        assert_eq!(log_label(0.0, false), "10⁰");
        assert_eq!(log_label(5.0, false), "10⁵");
        assert_eq!(log_label(-8.0 + 5.0_f64.log10(), false), "5×10⁻⁸");
        assert!(plain_log_labels(&[-3.0, -2.0, 0.0, 3.0]));
        assert!(!plain_log_labels(&[-4.0, 0.0]));
        assert_eq!(linear_label(0.25, 0.05, 1.0), "0.25");
        assert_eq!(linear_label(10.0, 5.0, 40.0), "10");
        assert_eq!(linear_label(1e-17, 0.1, 1.0), "0");
        assert_eq!(linear_label(2e-4, 1e-4, 5e-4), "2×10⁻⁴");
        assert_eq!(linear_label(1e6, 5e5, 2e6), "10⁶");
        assert_eq!(linear_label(1.5e6, 5e5, 2e6), "1.5×10⁶");
        assert!((nice_step(1.0, 5) - 0.2).abs() < 1e-12);
        assert!((nice_step(37.0, 8) - 5.0).abs() < 1e-12);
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
}
