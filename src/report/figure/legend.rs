//! The plan view's legend, in the panel's right-hand column: a swatch and a
//! label for each kind of mark the view holds (target path and footprints
//! with a target, VL1's path and the virtual leaders without; the estimate
//! with `[tracking]`, the filter's marks with `[safety]`).

use std::fmt::Write;

use super::data::FigureData;
use super::page::{ESTIMATE_COLOUR, FILTER_COLOUR, HIDDEN_COLOUR, LEGEND_WIDTH, MARGIN, WIDTH};

/// Draws the legend beside the plan view.
pub(super) fn draw(svg: &mut String, data: &FigureData) {
    // Legend: (swatch drawn at (x, y), label).
    type Swatch = fn(f64, f64) -> String;
    let mut items: Vec<(Swatch, &str)> = Vec::new();
    if data.has_target {
        items.push((
            |x, y| {
                format!(r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="black" stroke-dasharray="6 3"/>"#, x + 20.0)
            },
            "target path",
        ));
        if !data.estimate_path.is_empty() {
            items.push((
                |x, y| {
                    format!(
                        r##"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{ESTIMATE_COLOUR}" stroke-dasharray="2 2"/>"##,
                        x + 20.0
                    )
                },
                "estimated path",
            ));
            items.push((
                |x, y| {
                    format!(
                        r##"<ellipse cx="{}" cy="{y}" rx="10" ry="5" fill="none" stroke="{ESTIMATE_COLOUR}"/>"##,
                        x + 10.0
                    )
                },
                "estimate, 2σ ellipse",
            ));
        }
        if data.snapshots.iter().any(|s| s.agents.iter().any(|a| a.estimate.is_some())) {
            items.push((
                |x, y| {
                    format!(
                        r##"<path d="M{},{}l6,6m0,-6l-6,6" stroke="{}" stroke-width="1.3"/>"##,
                        x + 7.0,
                        y - 3.0,
                        super::page::PALETTE[1]
                    )
                },
                "an agent's own estimate (its colour)",
            ));
        }
        items.push((
            |x, y| {
                format!(r##"<rect x="{x}" y="{}" width="20" height="8" fill="#2ca02c" fill-opacity="0.45"/>"##, y - 4.0)
            },
            "footprint that sees the target",
        ));
        items.push((
            |x, y| {
                format!(r##"<rect x="{x}" y="{}" width="20" height="8" fill="#bbb" fill-opacity="0.35"/>"##, y - 4.0)
            },
            "footprint that does not",
        ));
        if data.occlusion {
            items.push((
                |x, y| {
                    format!(
                        r##"<rect x="{x}" y="{}" width="20" height="8" fill="{HIDDEN_COLOUR}" fill-opacity="0.4"/>"##,
                        y - 4.0
                    )
                },
                "holds it, line of sight blocked",
            ));
        }
    } else {
        items.push((
            |x, y| {
                format!(
                    r##"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="#999" stroke-dasharray="2 3"/>"##,
                    x + 20.0
                )
            },
            "VL1 path",
        ));
        items.push((
            |x, y| format!(r#"<circle cx="{}" cy="{y}" r="4" fill="white" stroke="black"/>"#, x + 10.0),
            "virtual leaders",
        ));
    }
    if !data.goals.is_empty() {
        // A navigation task: goals instead of leaders.
        items.retain(|(_, label)| *label != "VL1 path" && *label != "virtual leaders");
        items.push((
            |x, y| {
                format!(
                    r##"<path d="M{},{}L{},{}M{},{}L{},{}" stroke="#444" stroke-width="1.6"/>"##,
                    x + 6.0,
                    y - 4.0,
                    x + 14.0,
                    y + 4.0,
                    x + 6.0,
                    y + 4.0,
                    x + 14.0,
                    y - 4.0
                )
            },
            "goals",
        ));
    }
    items.push((
        |x, y| format!(r##"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="#1f77b4"/>"##, x + 20.0),
        "agent trajectories",
    ));
    if data.filter_marks.is_some() {
        items.push((
            |x, y| {
                format!(
                    r##"<circle cx="{}" cy="{y}" r="2.2" fill="none" stroke="{FILTER_COLOUR}" stroke-width="0.8"/>"##,
                    x + 10.0
                )
            },
            "safety filter acted",
        ));
    }
    let lx = WIDTH - MARGIN - LEGEND_WIDTH + 20.0;
    for (k, (swatch, label)) in items.iter().enumerate() {
        let y = 50.0 + 16.0 * k as f64;
        let _ = writeln!(svg, r#"{}<text x="{:.1}" y="{:.1}">{label}</text>"#, swatch(lx, y), lx + 26.0, y + 4.0);
    }
}
