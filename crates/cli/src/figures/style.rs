//! Colours, line and text styles, and text measurement.

use super::render::draw_error;
use super::{FONT_FAMILY, FigureError, ROBOT_COLOURS, SERIES_COLOURS, TITLE_SIZE};
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, size).into_font()).color(&BLACK)
}

pub(super) fn line_style(colour: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: colour.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

pub(super) fn robot_colour(robot: usize) -> RGBColor {
    ROBOT_COLOURS[robot % ROBOT_COLOURS.len()]
}

pub(super) fn series_colour(index: usize) -> RGBColor {
    SERIES_COLOURS[index % SERIES_COLOURS.len()]
}

/// Width of the widest of `labels` at `size`, in pixels (0 if there are none).
pub(super) fn widest_text<DB: DrawingBackend>(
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
pub(super) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, FigureError> {
    let shown = if title.trim().is_empty() { " " } else { title };
    root.titled(shown, text_style(TITLE_SIZE))
        .map_err(draw_error)
}
