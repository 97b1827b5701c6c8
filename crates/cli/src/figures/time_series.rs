//! The time-series figure (Fig. 4, 5, 7, 8, 9): several runs' metrics on common axes.

use super::axis::{
    LIGHT_PER_LABEL, X_LABELS, Y_LABELS, linear_key_points, linear_label, log_axis, log_label,
    padded_range, plain_log_labels, step_of,
};
use super::points::{segments, thin};
use super::render::{Scene, draw_error};
use super::style::{line_style, series_colour, text_style, titled, widest_text};
use super::*;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub(super) struct TimeSeriesScene<'a> {
    pub(super) title: &'a str,
    pub(super) y_label: &'a str,
    pub(super) series: &'a [(String, Vec<(f64, f64)>)],
    pub(super) log_y: bool,
}

/// A series ready to plot: its drawable pieces in axis units (y as log10 y on a log axis, the
/// units in which plotters' `LogCoord` is linear: extents, legend placement and thinning are
/// computed in them; the values drawn are `10^y`).
pub(super) struct Prepared<'a> {
    label: &'a str,
    pieces: Vec<Vec<(f64, f64)>>,
}

/// How the y axis ended up.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum YAxis {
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
pub(super) fn extent(prepared: &[Prepared<'_>]) -> Option<((f64, f64), (f64, f64))> {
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
pub(super) fn no_data_label(label: &str, axis: YAxis) -> String {
    if axis == YAxis::Log {
        format!("{label} (no positive values)")
    } else {
        format!("{label} (no data)")
    }
}

/// Picks where the legend goes: of the four corners, then the four edge midpoints and the
/// centre (in that order of preference), the first position whose legend-sized box covers
/// the fewest curve samples, so that a legend sits where no data is whenever such a place
/// exists (the corners alone were all covered in Fig. 9b: curves rise from the lower left
/// and run flat to the right at both ends of the range). `legend` is the legend's size as
/// fractions of the plot's width and height; the extents map data to the unit square.
pub(super) fn legend_position(
    prepared: &[Prepared<'_>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    legend: (f64, f64),
) -> SeriesLabelPosition {
    let (lw, lh) = (legend.0.min(1.0), legend.1.min(1.0));
    let (low_x, mid_x, high_x) = ((0.0, lw), (0.5 - lw / 2.0, 0.5 + lw / 2.0), (1.0 - lw, 1.0));
    let (low_y, mid_y, high_y) = ((0.0, lh), (0.5 - lh / 2.0, 0.5 + lh / 2.0), (1.0 - lh, 1.0));
    // (position, x range, y range) in unit-square coordinates, y up; in order of preference.
    let places = [
        (SeriesLabelPosition::UpperRight, high_x, high_y),
        (SeriesLabelPosition::UpperLeft, low_x, high_y),
        (SeriesLabelPosition::LowerRight, high_x, low_y),
        (SeriesLabelPosition::LowerLeft, low_x, low_y),
        (SeriesLabelPosition::MiddleRight, high_x, mid_y),
        (SeriesLabelPosition::UpperMiddle, mid_x, high_y),
        (SeriesLabelPosition::MiddleLeft, low_x, mid_y),
        (SeriesLabelPosition::LowerMiddle, mid_x, low_y),
        (SeriesLabelPosition::MiddleMiddle, mid_x, mid_y),
    ];
    let mut counts = [0_usize; 9];
    let mut count = |u: f64, v: f64| {
        for (c, (_, (a0, a1), (b0, b1))) in places.iter().enumerate() {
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
    for c in 1..places.len() {
        if counts[c] < counts[best] {
            best = c;
        }
    }
    places[best].0.clone()
}

/// The series and the axis ranges of a time series to draw, in axis units (see [`Prepared`]).
struct Frame<'p, 'a> {
    prepared: &'p [Prepared<'a>],
    axis: YAxis,
    data: bool,
    x_range: (f64, f64),
    y_range: (f64, f64),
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
        let frame = |y_range| Frame {
            prepared: &prepared,
            axis,
            data: data_extent.is_some(),
            x_range,
            y_range,
        };
        if axis == YAxis::Log {
            // Whole decades, padded a little so that curves stay off the frame.
            let (mut lo, mut hi) = (v0.floor(), v1.ceil());
            if hi - lo < 0.5 {
                lo -= 0.5;
                hi += 0.5;
            }
            let pad = 0.02 * (hi - lo);
            let y = log_axis(lo, hi, pad);
            let ticks = y.bold_points().to_vec();
            let plain = plain_log_labels(&ticks);
            let y_range = (y.range().start.log10(), y.range().end.log10());
            self.plot(
                &area,
                &frame(y_range),
                y,
                &ticks,
                |v| log_label(v, plain),
                |v| 10_f64.powf(v),
            )
        } else {
            let (lo, hi) = if data_extent.is_some() {
                padded_range(v0, v1, 0.05)
            } else {
                (0.0, 1.0)
            };
            let ticks = linear_key_points(lo..hi, Y_LABELS);
            let step = step_of(&ticks, hi - lo);
            let max_abs = lo.abs().max(hi.abs());
            let y = RangedCoordf64::from(lo..hi);
            self.plot(
                &area,
                &frame((lo, hi)),
                y,
                &ticks,
                |v| linear_label(v, step, max_abs),
                |v| v,
            )
        }
    }
}

impl TimeSeriesScene<'_> {
    /// Draws the axes, the curves, the legend and any note, on plotters' f64 t axis and the
    /// given y axis (`y_ticks` its labelled ticks, `y_text` their labels, `from_axis` maps axis
    /// units to the values drawn).
    fn plot<DB: DrawingBackend, Y: Ranged<ValueType = f64> + ValueFormatter<f64>>(
        &self,
        area: &DrawingArea<DB, Shift>,
        frame: &Frame<'_, '_>,
        y: Y,
        y_ticks: &[f64],
        y_text: impl Fn(f64) -> String,
        from_axis: impl Fn(f64) -> f64,
    ) -> Result<(), FigureError> {
        let Frame {
            prepared,
            axis,
            x_range,
            y_range,
            ..
        } = *frame;
        let x_ticks = linear_key_points(x_range.0..x_range.1, X_LABELS);
        let x_step = step_of(&x_ticks, x_range.1 - x_range.0);
        let x_max_abs = x_range.0.abs().max(x_range.1.abs());

        let y_tick_labels: Vec<String> = y_ticks.iter().map(|v| y_text(*v)).collect();
        let y_label_area = widest_text(area, &y_tick_labels, TICK_SIZE)? + 12 + 30;
        let (area_w, area_h) = area.dim_in_pixel();
        let plot_w = f64::from(area_w.saturating_sub(MARGIN + 28 + y_label_area).max(1));
        let plot_h = f64::from(area_h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(1));
        let px_per_x = plot_w / (x_range.1 - x_range.0);
        let px_per_y = plot_h / (y_range.1 - y_range.0);

        let mut chart = ChartBuilder::on(area)
            .margin(MARGIN)
            .margin_right(28)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(y_label_area)
            .build_cartesian_2d(RangedCoordf64::from(x_range.0..x_range.1), y)
            .map_err(draw_error)?;
        let x_text = |v: &f64| linear_label(*v, x_step, x_max_abs);
        let y_text_ref = |v: &f64| y_text(*v);
        chart
            .configure_mesh()
            .x_labels(X_LABELS)
            .y_labels(Y_LABELS)
            .max_light_lines(LIGHT_PER_LABEL)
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

        let drawn = |points: Vec<(f64, f64)>| {
            points
                .into_iter()
                .map(|(t, v)| (t, from_axis(v)))
                .collect::<Vec<_>>()
        };
        for (index, series) in prepared.iter().enumerate() {
            let colour = series_colour(index);
            let style = line_style(colour, 2);
            let mut labelled = false;
            for piece in &series.pieces {
                if piece.len() == 1 {
                    let (t, v) = piece[0];
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            (t, from_axis(v)),
                            3,
                            colour.filled(),
                        )))
                        .map_err(draw_error)?;
                }
                let annotation = chart
                    .draw_series(LineSeries::new(
                        drawn(thin(piece, px_per_x, px_per_y)),
                        style,
                    ))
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
            let legend_w = f64::from(widest_text(area, &labels, LEGEND_SIZE)? + 30 + 20 + 10);
            let legend_h = labels.len() as f64 * LEGEND_SIZE * 1.35 + 30.0;
            let corner = legend_position(
                prepared,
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

        let note = match (frame.data, axis) {
            (false, _) => Some("no data"),
            (true, YAxis::LinearFallback) => Some("no positive values: linear y axis"),
            _ => None,
        };
        if let Some(note) = note {
            let plot = chart.plotting_area().strip_coord_spec();
            let (w, h) = plot.dim_in_pixel();
            let (x, y) = if frame.data {
                (10, 12)
            } else {
                (
                    i32::try_from(w / 2).unwrap_or(0),
                    i32::try_from(h / 2).unwrap_or(0),
                )
            };
            let anchor = if frame.data {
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
mod legend_tests {
    use super::{Prepared, legend_position};
    use plotters::prelude::SeriesLabelPosition;

    fn at(series: &[Vec<(f64, f64)>], legend: (f64, f64)) -> SeriesLabelPosition {
        let prepared: Vec<Prepared<'_>> = series
            .iter()
            .map(|p| Prepared {
                label: "s",
                pieces: vec![p.clone()],
            })
            .collect();
        legend_position(&prepared, (0.0, 1.0), (0.0, 1.0), legend)
    }

    #[test]
    fn the_legend_goes_where_no_curve_is() {
        let legend = (0.3, 0.2);
        // Nothing in the upper right: the first choice.
        let low = vec![(0.0, 0.0), (1.0, 0.1)];
        assert!(matches!(
            at(&[low], legend),
            SeriesLabelPosition::UpperRight
        ));
        // Fig. 9b's shape: a curve rising steeply from the lower left, then flat along the
        // top, and another flat along the bottom: every corner is covered, the middle of
        // the right edge is free.
        let rise_then_top = vec![(0.0, 0.0), (0.05, 0.95), (1.0, 0.95)];
        let bottom = vec![(0.0, 0.0), (1.0, 0.05)];
        assert!(matches!(
            at(&[rise_then_top, bottom], legend),
            SeriesLabelPosition::MiddleRight
        ));
    }
}
