//! The configuration figure (Fig. 3 / Fig. 6): region, trajectories, positions, cells.

use super::axis::{
    Axis, CONFIGURATION_LIGHT_PER_LABEL, Y_LABELS, linear_label, multiples, step_of,
};
use super::points::{finite_point, segments, thin};
use super::render::{Scene, draw_error};
use super::style::{line_style, robot_colour, text_style, titled, widest_text};
use super::*;
use ladybug_simulator::tracked_subset;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{BoldPoints, LightPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub(super) struct ConfigurationScene<'a> {
    pub(super) run: &'a RunOutput,
    pub(super) title: &'a str,
}

/// The robots a configuration figure draws, and where their positions are.
struct Drawn {
    /// `(robot, column)`: the robot's index (its colour and its cell) and its column in
    /// the run's trajectory, in increasing robot order.
    robots: Vec<(usize, usize)>,
    /// The robots the run has (drawn or not).
    of: usize,
}

impl Drawn {
    /// The run's tracked robots (or, if it names none, one per trajectory column or cell),
    /// thinned to at most [`MAX_DRAWN`] by [`tracked_subset`] from [`DRAWN_SEED`].
    fn of(run: &RunOutput) -> Self {
        let width = run.trajectory.iter().map(Vec::len).max().unwrap_or(0);
        let candidates: Vec<(usize, usize)> = if run.tracked.is_empty() {
            (0..width.max(run.final_cells.len()))
                .map(|i| (i, i))
                .collect()
        } else {
            run.tracked
                .iter()
                .enumerate()
                .map(|(j, &i)| (i, j))
                .collect()
        };
        let of = run.robots.max(candidates.len());
        let robots = tracked_subset(candidates.len(), MAX_DRAWN, DRAWN_SEED)
            .into_iter()
            .map(|k| candidates[k])
            .collect();
        Self { robots, of }
    }

    /// The caption of a figure that shows some of the robots only.
    fn caption(&self) -> Option<String> {
        (self.robots.len() < self.of).then(|| {
            format!(
                "{} of {} robots drawn (a seeded random subset)",
                self.robots.len(),
                self.of
            )
        })
    }
}

impl ConfigurationScene<'_> {
    /// Bounding box `(x0, x1, y0, y1)` of everything drawn, if anything is.
    fn bounds(&self, drawn: &Drawn) -> Option<(f64, f64, f64, f64)> {
        let run = self.run;
        let cells = drawn
            .robots
            .iter()
            .filter_map(|&(i, _)| run.final_cells.get(i))
            .flatten();
        let positions = run
            .trajectory
            .iter()
            .flat_map(|step| drawn.robots.iter().filter_map(|&(_, j)| step.get(j)));
        let all = run
            .region
            .iter()
            .chain(run.gaussian_centres.iter())
            .chain(cells)
            .chain(positions)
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
        let drawn = Drawn::of(self.run);
        let mut area = titled(root, self.title)?;
        if let Some(caption) = drawn.caption() {
            let (w, _) = area.dim_in_pixel();
            let (strip, rest) = area.split_vertically(CAPTION_STRIP);
            let style = text_style(NOTE_SIZE)
                .color(&RGBColor(90, 90, 90))
                .pos(Pos::new(HPos::Center, VPos::Center));
            let at = (
                i32::try_from(w / 2).unwrap_or(0),
                (CAPTION_STRIP / 2) as i32,
            );
            strip
                .draw(&Text::new(caption, at, style))
                .map_err(draw_error)?;
            area = rest;
        }
        let (_, area_h) = area.dim_in_pixel();
        let (main, key) = area.split_vertically(area_h.saturating_sub(KEY_STRIP).max(1));

        // Data range with the same units per pixel on both axes.
        let (x0, x1, y0, y1) = self.bounds(&drawn).unwrap_or((0.0, 1.0, 0.0, 1.0));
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
        // plotters' step over the padded span, measure, then fit the ranges to the plot's size.
        // The step (and light-line step) of the longer side is shared by both axes (see `Axis`
        // for why plotters' own per-axis choice is not used).
        let longest = 2.0 * half_w.max(half_h);
        let side = RangedCoordf64::from(0.0..longest);
        let step = step_of(&side.key_points(BoldPoints(Y_LABELS)), longest);
        let light_step = step_of(
            &side.key_points(LightPoints::new(
                Y_LABELS,
                Y_LABELS * CONFIGURATION_LIGHT_PER_LABEL,
            )),
            step,
        );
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
        // Position markers: 6 px, smaller when many robots share the plot (about a sixth of
        // the mean spacing, at least 2 px), so that 2000 robots do not cover it.
        let spacing = plot_w / (drawn.robots.len().max(1) as f64).sqrt();
        let radius = (0.15 * spacing).clamp(2.0, 6.0).round() as i32;

        let mut chart = ChartBuilder::on(&main)
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(y_label_area)
            .build_cartesian_2d(
                Axis::new(xr, step, light_step),
                Axis::new(yr, step, light_step),
            )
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

        // Final Voronoi cells: faint tint in the robot's colour, grey outline.
        for (i, cell) in drawn
            .robots
            .iter()
            .filter_map(|&(i, _)| run.final_cells.get(i).map(|c| (i, c)))
        {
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
        for &(i, j) in &drawn.robots {
            let pieces = segments(
                run.trajectory
                    .iter()
                    .map(|step| step.get(j).and_then(|p| finite_point(*p))),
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
            for &(i, j) in &drawn.robots {
                if let Some(p) = first.get(j).and_then(|p| finite_point(*p)) {
                    // A ring as two discs: plotters' thick circle outlines are dotted in bitmaps.
                    chart
                        .draw_series([
                            Circle::new(p, radius, robot_colour(i).filled()),
                            Circle::new(p, (radius - 2).max(1), WHITE.filled()),
                        ])
                        .map_err(draw_error)?;
                }
            }
        }
        if let Some(last) = run.trajectory.last() {
            for &(i, j) in &drawn.robots {
                if let Some(p) = last.get(j).and_then(|p| finite_point(*p)) {
                    chart
                        .draw_series([
                            Circle::new(p, radius, robot_colour(i).filled()),
                            Circle::new(p, radius, line_style(BLACK, 1)),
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
pub(super) fn draw_key<DB: DrawingBackend>(
    key: &DrawingArea<DB, Shift>,
) -> Result<(), FigureError> {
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
