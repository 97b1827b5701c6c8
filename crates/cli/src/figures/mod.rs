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

//!
//! The module's files: `render` (both backends, PNG encoding), `style` (colours, text),
//! `axis` (ranges, ticks, labels), `points` (data cleaning), and one file per scene.

mod axis;
mod configuration;
mod points;
mod render;
mod style;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tick_tests;
mod time_series;

use configuration::ConfigurationScene;
use ladybug_simulator::RunOutput;
use plotters::prelude::*;
use render::render;
use time_series::TimeSeriesScene;

/// One rendered figure: the same drawing as SVG text and as PNG bytes (each empty when
/// its format was not asked for).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    /// The figure as a standalone SVG document.
    pub svg: String,
    /// The figure as a PNG file (8-bit RGB).
    pub png: Vec<u8>,
}

/// Which files a figure is written as (`--figures`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Formats {
    /// SVG and PNG.
    #[default]
    All,
    /// PNG only.
    Png,
    /// SVG only.
    Svg,
    /// No figures at all (sweeps).
    None,
}

impl Formats {
    /// Whether SVG is drawn.
    pub fn svg(self) -> bool {
        matches!(self, Formats::All | Formats::Svg)
    }
    /// Whether PNG is drawn.
    pub fn png(self) -> bool {
        matches!(self, Formats::All | Formats::Png)
    }
    /// Whether anything is drawn.
    pub fn any(self) -> bool {
        self != Formats::None
    }
    /// The file extensions drawn.
    pub fn extensions(self) -> Vec<&'static str> {
        [(self.svg(), "svg"), (self.png(), "png")]
            .into_iter()
            .filter_map(|(on, ext)| on.then_some(ext))
            .collect()
    }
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
const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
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
/// Height of the caption line under a configuration figure's title, in pixels.
const CAPTION_STRIP: u32 = 24;

/// At most this many robots (their cells, trajectories and positions) are drawn in a
/// configuration figure: above it, a subset drawn uniformly without replacement
/// (`ladybug_simulator::tracked_subset` from [`DRAWN_SEED`]), said in a caption under the
/// title. It keeps a 10⁵-robot figure at a few MB (a full one was 70 MB of SVG).
pub const MAX_DRAWN: usize = 2000;
/// The seed of the drawn subset when a run tracks more than [`MAX_DRAWN`] robots.
pub const DRAWN_SEED: u64 = 2008;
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
/// The robots drawn are the run's tracked ones (`RunOutput::tracked`), at most [`MAX_DRAWN`]
/// of them: a larger set is thinned to a seeded subset, and a figure that shows fewer robots
/// than the run has says so in a caption ("2000 of 100000 robots drawn").
///
/// Non-finite coordinates are skipped (a trajectory is broken where one occurs). An empty run
/// gives empty unit-square axes.
pub fn configuration(
    run: &RunOutput,
    title: &str,
    formats: Formats,
) -> Result<Figure, FigureError> {
    render(
        &ConfigurationScene { run, title },
        CONFIGURATION_SIZE,
        formats,
    )
}

/// The y axis of a [`time_series`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YAxis {
    /// Linear.
    Linear,
    /// Logarithmic (non-positive values are skipped).
    Log,
}

/// Fig. 4/5/7/8/9 style: time series of several runs on common axes, with a legend.
/// `series`: (label, points (t, value)). `y_axis`: linear, or logarithmic (skip non-positive
/// values then).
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
    y_axis: YAxis,
    formats: Formats,
) -> Result<Figure, FigureError> {
    let log_y = y_axis == YAxis::Log;
    render(
        &TimeSeriesScene {
            title,
            y_label,
            series,
            log_y,
        },
        TIME_SERIES_SIZE,
        formats,
    )
}
