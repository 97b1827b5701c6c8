//! Cleaning data for plotting: non-finite points dropped, lines broken at gaps, sub-pixel
//! steps thinned.

use super::HUGE;

/// Drops points closer than half a pixel to the previously kept one (always keeping the last),
/// given the pixels per unit along each axis. Visually lossless; keeps SVGs small.
pub(super) fn thin(points: &[(f64, f64)], px_per_x: f64, px_per_y: f64) -> Vec<(f64, f64)> {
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
pub(super) fn segments(points: impl Iterator<Item = Option<(f64, f64)>>) -> Vec<Vec<(f64, f64)>> {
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

pub(super) fn finite_point(p: [f64; 2]) -> Option<(f64, f64)> {
    (p[0].is_finite() && p[1].is_finite() && p[0].abs() <= HUGE && p[1].abs() <= HUGE)
        .then_some((p[0], p[1]))
}
