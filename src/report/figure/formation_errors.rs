//! The bottom panel of a run without a target: the formation's largest
//! errors over time, |distance error| / dᵢ (%) and |angle error| (°), on
//! one log scale, with the tolerances 1 % and 0.5° dashed.

use std::fmt::Write;

use super::data::FigureData;
use super::page::MARGIN;
use super::svg::TimeAxis;

/// Draws the panel from `top` down, `height` px tall.
pub(super) fn draw(svg: &mut String, data: &FigureData, top: f64, height: f64) {
    if !data.goals.is_empty() {
        return draw_goal_distance(svg, data, top, height);
    }
    let axis = TimeAxis::new(&data.times);
    let title = "Formation errors: largest |distance error| / dᵢ (blue, %) and |angle error| (orange, °), log scale";
    // Log scale from 1e-4 to 1e2 (% and degrees alike).
    let (y, bottom) = log_panel(svg, &axis, title, top, height, -4, 2);
    for (k, color) in [(0, "#1f77b4"), (1, "#ff7f0e")] {
        let pts: String = data
            .times
            .iter()
            .zip(&data.errors)
            .map(|(&t, e)| format!("{:.1},{:.1} ", axis.x(t), y(if k == 0 { e.0 * 100.0 } else { e.1 })))
            .collect();
        let _ = writeln!(svg, r#"<polyline points="{pts}" fill="none" stroke="{color}" stroke-width="1.2"/>"#);
    }
    // Tolerances: 1 % and 0.5°.
    dashed(svg, &axis, y(1.0), "#1f77b4");
    dashed(svg, &axis, y(0.5), "#ff7f0e");
    axis.draw(svg, bottom);
}

/// A navigation task's panel: the largest distance to a goal over time (m,
/// log scale), the arrival tolerance dashed.
fn draw_goal_distance(svg: &mut String, data: &FigureData, top: f64, height: f64) {
    let axis = TimeAxis::new(&data.times);
    let title = "Distance to goal: largest over the agents (m, log scale), the arrival tolerance dashed";
    // Log scale from 1e-3 to 1e2 m.
    let (y, bottom) = log_panel(svg, &axis, title, top, height, -3, 2);
    let pts: String =
        data.times.iter().zip(&data.errors).map(|(&t, e)| format!("{:.1},{:.1} ", axis.x(t), y(e.0))).collect();
    let _ = writeln!(svg, r##"<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-width="1.2"/>"##);
    dashed(svg, &axis, y(data.goal_tolerance), "#1f77b4");
    axis.draw(svg, bottom);
}

/// A log-scale panel's `title` and its grid, one line a decade from
/// 10^`lo` to 10^`hi`, from `top` down, `height` px tall: the y (px) of a
/// value (those below 10^`lo` on the floor), and where the time axis goes.
fn log_panel(
    svg: &mut String,
    axis: &TimeAxis,
    title: &str,
    top: f64,
    height: f64,
    lo: i32,
    hi: i32,
) -> (impl Fn(f64) -> f64 + use<>, f64) {
    let _ = writeln!(svg, r#"<text x="{MARGIN}" y="{:.1}" font-size="13">{title}</text>"#, top + 12.0);
    let (y0, h) = (top + 22.0, height - 30.0);
    let (floor, decades) = (10f64.powi(lo), f64::from(hi - lo));
    let y = move |v: f64| y0 + h - ((v.max(floor).log10() - f64::from(lo)) / decades).clamp(0.0, 1.0) * h;
    for decade in lo..=hi {
        let at = y(10f64.powi(decade));
        let _ = writeln!(
            svg,
            r##"<line x1="{:.1}" y1="{at:.1}" x2="{:.1}" y2="{at:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">1e{decade}</text>"##,
            axis.left,
            axis.left + axis.width,
            axis.left - 4.0,
            at + 3.0
        );
    }
    (y, y0 + h + 4.0)
}

/// A dashed line across the panel at `y` (px) in `color`.
fn dashed(svg: &mut String, axis: &TimeAxis, y: f64, color: &str) {
    let _ = writeln!(
        svg,
        r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{color}" stroke-dasharray="4 3"/>"##,
        axis.left,
        axis.left + axis.width
    );
}
