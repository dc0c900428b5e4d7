//! `plot.svg`: what the paper's Figs. 2, 5 and 7 draw, plus coverage over
//! time.
//!
//! The top panel is the plane seen from above: each agent's trajectory, the
//! target's path (or VL1's, for a formation-only run), obstacles, and
//! formation snapshots at chosen instants with every agent drawn as an
//! oriented triangle and its sensor footprint as an annular sector, filled
//! when that agent sees the target. The bottom panel answers "who saw the
//! target when": one row per agent (up to [`MAX_RASTER_ROWS`]) marked where
//! it saw the target, a row for "any agent", and the gaps in red. A run
//! without a target plots the largest distance and angle errors instead.
//!
//! This file lays the page out: the title, the plan view, and below it one
//! of the two timelines, the page as tall as they need. Each panel has its
//! own file:
//!
//! | file | draws |
//! | --- | --- |
//! | `data.rs` | nothing: what the figure draws ([`FigureData`]), filled by the recorder |
//! | `plan.rs` | the top panel: paths, obstacles, filter marks, scale bar |
//! | `snapshot.rs` | one formation snapshot in the plan view: footprints, agents, target or leaders, estimate |
//! | `legend.rs` | the plan view's legend |
//! | `coverage.rs` | the bottom panel with a target: who saw it when |
//! | `formation_errors.rs` | the bottom panel without a target: the largest errors, log scale |
//! | `svg.rs` | the scales the panels share (plane to plan view, time to x), round steps, text escaping |
//! | `page.rs` | the page's width, margin, legend column and shared colours |
//!
//! Every number is written with a fixed precision, so equal runs give equal
//! bytes.

use std::fmt::Write;

mod coverage;
mod data;
mod formation_errors;
mod legend;
mod page;
mod plan;
mod snapshot;
mod svg;

pub use data::{AgentPose, FigureData, MAX_FILTER_MARKS, MAX_RASTER_ROWS, Snapshot};
pub(crate) use svg::escape;

use page::{MARGIN, WIDTH};

/// Renders the figure as an SVG document.
#[must_use]
pub fn render(data: &FigureData) -> String {
    let raster_rows = if data.has_target { data.agent_paths.len().min(MAX_RASTER_ROWS) + 1 } else { 2 };
    let row_h = if raster_rows > 20 { 6.0 } else { 12.0 };
    let timeline_height = if data.has_target { raster_rows as f64 * row_h + 70.0 } else { 230.0 };
    let mut plan = String::with_capacity(1 << 20);
    let plan_height = plan::draw(&mut plan, data);
    let height = plan_height + timeline_height + MARGIN;
    let mut svg = String::with_capacity(plan.len() + (1 << 16));
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height:.0}" viewBox="0 0 {WIDTH} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(svg, r#"<text x="{MARGIN}" y="24" font-size="15">{}</text>"#, escape(&data.title));
    svg.push_str(&plan);
    if data.has_target {
        coverage::draw(&mut svg, data, plan_height + 10.0, row_h);
    } else {
        formation_errors::draw(&mut svg, data, plan_height + 10.0, timeline_height - 40.0);
    }
    svg.push_str("</svg>\n");
    svg
}
