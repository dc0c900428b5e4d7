//! The bottom panel of a run with a target: who saw it when. One row per
//! agent (up to [`MAX_RASTER_ROWS`]) marked where that agent saw the
//! target, above them a row for "any agent" green where someone saw it and
//! red in the gaps (orange where a footprint held it only behind an
//! obstacle or a robot, and in an agent's row where its line was blocked);
//! the settle time and the `[[event]]`s as vertical lines.

use std::fmt::Write;

use super::data::{FigureData, MAX_RASTER_ROWS};
use super::page::{HIDDEN_COLOUR, MARGIN, PALETTE};
use super::svg::{TimeAxis, escape};

/// Event marks on the timeline.
const EVENT_COLOUR: &str = "#8a2be2";

/// Draws the raster from `top` down, `row_h` px a row.
pub(super) fn draw(svg: &mut String, data: &FigureData, top: f64, row_h: f64) {
    let axis = TimeAxis::new(&data.times);
    let rows = data.agent_paths.len().min(MAX_RASTER_ROWS);
    let _ = writeln!(svg, r#"<text x="{MARGIN}" y="{:.1}" font-size="13">Who saw the target when</text>"#, top + 12.0);
    let first = top + 22.0;
    let bar = |svg: &mut String, y: f64, runs: &[(f64, f64)], fill: &str| {
        for &(a, b) in runs {
            let _ = writeln!(
                svg,
                r#"<rect x="{:.2}" y="{y:.1}" width="{:.2}" height="{:.1}" fill="{fill}"/>"#,
                axis.x(a),
                (axis.x(b) - axis.x(a)).max(0.5),
                row_h - 1.0
            );
        }
    };
    // "Any agent" row: green where covered, red gaps, orange where the
    // target was in a footprint only behind something.
    let covered = axis.runs(&data.times, |i| data.seen_count[i] > 0);
    let hidden = |i: usize| data.occlusion && data.occluded[i];
    let gaps = axis.runs(&data.times, |i| data.seen_count[i] == 0 && !hidden(i));
    let occluded = axis.runs(&data.times, |i| data.seen_count[i] == 0 && hidden(i));
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="end">any agent</text>"#,
        axis.left - 6.0,
        first + row_h - 2.0
    );
    bar(svg, first, &covered, "#2ca02c");
    bar(svg, first, &gaps, "#d62728");
    bar(svg, first, &occluded, HIDDEN_COLOUR);
    for r in 0..rows {
        let y = first + (r + 1) as f64 * row_h;
        if row_h >= 10.0 || r % 4 == 0 {
            let _ = writeln!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end" font-size="{}">agent {r}</text>"#,
                axis.left - 6.0,
                y + row_h - 2.0,
                if row_h >= 10.0 { 11 } else { 8 }
            );
        }
        if data.occlusion {
            let behind = axis.runs(&data.times, |i| data.hidden_rows[i] >> r & 1 == 1);
            bar(svg, y, &behind, HIDDEN_COLOUR);
        }
        let runs = axis.runs(&data.times, |i| data.seen_rows[i] >> r & 1 == 1);
        bar(svg, y, &runs, PALETTE[r % PALETTE.len()]);
    }
    let bottom = first + (rows + 1) as f64 * row_h + 4.0;
    if data.settle_time > axis.t0 {
        let x = axis.x(data.settle_time);
        let _ = writeln!(
            svg,
            r##"<line x1="{x:.1}" y1="{first:.1}" x2="{x:.1}" y2="{bottom:.1}" stroke="#333" stroke-dasharray="3 3"/><text x="{:.1}" y="{:.1}" fill="#333">settle</text>"##,
            x + 3.0,
            first - 2.0
        );
    }
    for (k, (t, label)) in data.events.iter().enumerate() {
        if *t < axis.t0 {
            continue;
        }
        let x = axis.x(*t);
        let _ = writeln!(
            svg,
            r##"<g class="event"><line x1="{x:.1}" y1="{first:.1}" x2="{x:.1}" y2="{bottom:.1}" stroke="{EVENT_COLOUR}" stroke-width="1.5"/><text x="{:.1}" y="{:.1}" fill="{EVENT_COLOUR}" font-size="11">{}</text></g>"##,
            x + 3.0,
            first - 4.0 - 11.0 * (k % 2) as f64,
            escape(label)
        );
    }
    if data.agent_paths.len() > rows {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}">(first {rows} of {} agents shown)</text>"#,
            axis.left,
            bottom + 40.0,
            data.agent_paths.len()
        );
    }
    axis.draw(svg, bottom);
}
