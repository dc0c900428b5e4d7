//! The top panel of `plot.svg`: the plane seen from above, as the paper's
//! Figs. 2, 5 and 7 draw it. Each agent's trajectory, the target's path
//! (or VL1's, for a formation-only run), the estimate's path with
//! `[tracking]`, obstacles, where the safety filter acted with `[safety]`,
//! a scale bar, and the formation snapshots (`snapshot.rs`) at chosen
//! instants; the legend (`legend.rs`) in the right-hand column.

use std::fmt::Write;

use super::data::FigureData;
use super::page::{ESTIMATE_COLOUR, FILTER_COLOUR, LEGEND_WIDTH, MARGIN, PALETTE, WIDTH};
use super::svg::{View, nice_length};
use super::{legend, snapshot};
use crate::geometry::{Vec2, unit};
use crate::world::Obstacle;

/// The plan view's height at most (px).
const PLAN_HEIGHT: f64 = 620.0;

/// Draws the plan view; returns its height (px): the drawing area takes the
/// content's aspect, between the legend's height and [`PLAN_HEIGHT`].
pub(super) fn draw(svg: &mut String, data: &FigureData) -> f64 {
    let reach = data.sensor.map_or(0.0, |s| s.range_max);
    let snapshot_points = data.snapshots.iter().flat_map(|s| {
        s.agents.iter().flat_map(move |a| [a.position - Vec2::repeat(reach), a.position + Vec2::repeat(reach)])
    });
    let obstacle_points = data.obstacles.iter().flat_map(|o| match *o {
        Obstacle::Box { center, half_extents, .. } => {
            let r = half_extents.norm();
            [center - Vec2::repeat(r), center + Vec2::repeat(r)]
        }
        Obstacle::Circle { center, radius } => [center - Vec2::repeat(radius), center + Vec2::repeat(radius)],
        Obstacle::Polygon(ref polygon) => {
            let (lo, hi) = polygon.bounds();
            [lo, hi]
        }
    });
    let all = data
        .agent_paths
        .iter()
        .flatten()
        .copied()
        .chain(data.target_path.iter().copied())
        .chain(data.leader_path.iter().copied())
        .chain(data.goals.iter().copied())
        .chain(data.estimate_path.iter().copied())
        .chain(snapshot_points)
        .chain(obstacle_points)
        .filter(|p| p.x.is_finite() && p.y.is_finite());
    let points: Vec<Vec2> = all.collect();
    // The legend keeps the right-hand column of the panel; the panel is as
    // tall as the content's aspect needs, at least the legend's height.
    let width = WIDTH - 2.0 * MARGIN - LEGEND_WIDTH;
    let (lo, hi) = points
        .iter()
        .fold((Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let span = if lo.x.is_finite() { (hi - lo).sup(&Vec2::repeat(1e-6)) } else { Vec2::new(1.0, 1.0) };
    let legend_height = if data.has_target { 200.0 } else { 140.0 };
    let drawing_height = (width * span.y / span.x).clamp(legend_height, PLAN_HEIGHT - 60.0);
    let plan_height = drawing_height + 60.0;
    let view = View::fit(points.into_iter(), MARGIN, 36.0, width, drawing_height);
    // Scale bar.
    let bar = nice_length(120.0 / view.scale);
    let (bx, by) = (MARGIN, plan_height - 14.0);
    let _ = writeln!(
        svg,
        r#"<g stroke="black"><line x1="{bx}" y1="{by}" x2="{:.1}" y2="{by}"/></g><text x="{:.1}" y="{:.1}">{bar} m</text>"#,
        bx + bar * view.scale,
        bx + bar * view.scale + 6.0,
        by + 4.0
    );
    for o in &data.obstacles {
        let outline: Vec<Vec2> = match *o {
            Obstacle::Box { center, half_extents, angle } => [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(sx, sy)| {
                    let local = Vec2::new(sx * half_extents.x, sy * half_extents.y);
                    let (s, c) = angle.sin_cos();
                    center + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y)
                })
                .collect(),
            Obstacle::Circle { center, radius } => {
                (0..48).map(|k| center + radius * unit(f64::from(k) * 0.1309)).collect()
            }
            Obstacle::Polygon(ref polygon) => polygon.outline().to_vec(),
        };
        let _ = writeln!(svg, r##"<polygon points="{}" fill="#555" fill-opacity="0.6"/>"##, view.polyline(&outline));
    }
    for (i, path) in data.agent_paths.iter().enumerate() {
        let _ = writeln!(
            svg,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="0.8" stroke-opacity="0.7"/>"#,
            view.polyline(path),
            PALETTE[i % PALETTE.len()]
        );
    }
    // A navigation task's goals: a cross in each agent's colour.
    let arm = 4.0;
    for (i, g) in data.goals.iter().enumerate() {
        let (x, y) = (view.x(*g), view.y(*g));
        let _ = writeln!(
            svg,
            r#"<path d="M{:.1},{:.1}L{:.1},{:.1}M{:.1},{:.1}L{:.1},{:.1}" stroke="{}" stroke-width="1.6"/>"#,
            x - arm,
            y - arm,
            x + arm,
            y + arm,
            x - arm,
            y + arm,
            x + arm,
            y - arm,
            PALETTE[i % PALETTE.len()]
        );
    }
    if !data.leader_path.is_empty() {
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="#999" stroke-width="1.2" stroke-dasharray="2 3"/>"##,
            view.polyline(&data.leader_path)
        );
    }
    if !data.target_path.is_empty() {
        let _ = writeln!(
            svg,
            r#"<polyline points="{}" fill="none" stroke="black" stroke-width="1.5" stroke-dasharray="6 3"/>"#,
            view.polyline(&data.target_path)
        );
    }
    if !data.estimate_path.is_empty() {
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="{ESTIMATE_COLOUR}" stroke-width="1.2" stroke-dasharray="2 2"/>"##,
            view.polyline(&data.estimate_path)
        );
    }
    if let Some(marks) = data.filter_marks.as_ref().filter(|m| !m.is_empty()) {
        let _ = write!(svg, r##"<g fill="none" stroke="{FILTER_COLOUR}" stroke-width="0.8">"##);
        for p in marks {
            let _ = write!(svg, r#"<circle cx="{:.1}" cy="{:.1}" r="2.2"/>"#, view.x(*p), view.y(*p));
        }
        let _ = writeln!(svg, "</g>");
    }
    let mut labels: Vec<(f64, f64, f64)> = Vec::new();
    for snap in &data.snapshots {
        snapshot::draw(svg, &view, data, snap, &mut labels);
    }
    legend::draw(svg, data);
    plan_height
}
