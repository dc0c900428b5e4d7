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
    let _ = writeln!(
        svg,
        r#"<text x="{MARGIN}" y="{:.1}" font-size="13">Formation errors: largest |distance error| / dᵢ (blue, %) and |angle error| (orange, °), log scale</text>"#,
        top + 12.0
    );
    let (y0, h) = (top + 22.0, height - 30.0);
    // Log scale from 1e-4 to 1e2 (% and degrees alike).
    let y = |v: f64| y0 + h - ((v.max(1e-4).log10() + 4.0) / 6.0).clamp(0.0, 1.0) * h;
    for decade in -4..=2 {
        let v = 10f64.powi(decade);
        let _ = writeln!(
            svg,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">1e{decade}</text>"##,
            axis.left,
            y(v),
            axis.left + axis.width,
            y(v),
            axis.left - 4.0,
            y(v) + 3.0
        );
    }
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
    let _ = writeln!(
        svg,
        r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#1f77b4" stroke-dasharray="4 3"/>"##,
        axis.left,
        y(1.0),
        axis.left + axis.width,
        y(1.0)
    );
    let _ = writeln!(
        svg,
        r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#ff7f0e" stroke-dasharray="4 3"/>"##,
        axis.left,
        y(0.5),
        axis.left + axis.width,
        y(0.5)
    );
    axis.draw(svg, y0 + h + 4.0);
}

/// A navigation task's panel: the largest distance to a goal over time (m,
/// log scale), the arrival tolerance dashed.
fn draw_goal_distance(svg: &mut String, data: &FigureData, top: f64, height: f64) {
    let axis = TimeAxis::new(&data.times);
    let _ = writeln!(
        svg,
        r#"<text x="{MARGIN}" y="{:.1}" font-size="13">Distance to goal: largest over the agents (m, log scale), the arrival tolerance dashed</text>"#,
        top + 12.0
    );
    let (y0, h) = (top + 22.0, height - 30.0);
    // Log scale from 1e-3 to 1e2 m.
    let y = |v: f64| y0 + h - ((v.max(1e-3).log10() + 3.0) / 5.0).clamp(0.0, 1.0) * h;
    for decade in -3..=2 {
        let v = 10f64.powi(decade);
        let _ = writeln!(
            svg,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end" font-size="10">1e{decade}</text>"##,
            axis.left,
            y(v),
            axis.left + axis.width,
            y(v),
            axis.left - 4.0,
            y(v) + 3.0
        );
    }
    let pts: String =
        data.times.iter().zip(&data.errors).map(|(&t, e)| format!("{:.1},{:.1} ", axis.x(t), y(e.0))).collect();
    let _ = writeln!(svg, r##"<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-width="1.2"/>"##);
    let _ = writeln!(
        svg,
        r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#1f77b4" stroke-dasharray="4 3"/>"##,
        axis.left,
        y(data.goal_tolerance),
        axis.left + axis.width,
        y(data.goal_tolerance)
    );
    axis.draw(svg, y0 + h + 4.0);
}
