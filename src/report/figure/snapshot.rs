//! One formation snapshot in the plan view: each agent's sensor footprint
//! (an annular sector, filled when the agent sees the target), the
//! formation's outline (Fig. 2's polygon) when there is no target, every
//! agent as an oriented triangle, the target (a star) or the two virtual
//! leaders (rings), the team's estimate with its 2σ ellipse, and the
//! snapshot's time.

use std::fmt::Write;

use super::data::{FigureData, Snapshot};
use super::page::{ESTIMATE_COLOUR, HIDDEN_COLOUR, PALETTE};
use super::svg::View;
use crate::geometry::{Vec2, unit};
use crate::surveillance::Sensor;
use crate::tracking::ellipse;

/// Pixels: a 2σ ellipse with a larger semi-major axis is labelled, not drawn.
const MAX_ELLIPSE_PX: f64 = 120.0;

/// The outline of an annular sector, as world points.
fn sector_outline(sensor: &Sensor, position: Vec2, heading: f64) -> Vec<Vec2> {
    let axis = heading + sensor.axis_rad;
    let half = 0.5 * sensor.fov_rad;
    let steps = ((sensor.fov_rad / 0.08).ceil() as usize).max(4);
    let arc =
        |r: f64| (0..=steps).map(move |k| position + r * unit(axis - half + sensor.fov_rad * k as f64 / steps as f64));
    let mut outline: Vec<Vec2> = arc(sensor.range_max).collect();
    if sensor.range_min > 0.0 {
        let inner: Vec<Vec2> = arc(sensor.range_min).collect();
        outline.extend(inner.into_iter().rev());
    } else {
        outline.push(position);
    }
    outline
}

/// Draws one snapshot; its time label goes beside its anchor, moved down a
/// line at a time past the labels already placed (`labels`: x, y, width px).
pub(super) fn draw(
    svg: &mut String,
    view: &View,
    data: &FigureData,
    snap: &Snapshot,
    labels: &mut Vec<(f64, f64, f64)>,
) {
    let _ = writeln!(svg, r#"<g class="snapshot" data-t="{:.2}">"#, snap.time);
    if let Some(sensor) = &data.sensor {
        for a in &snap.agents {
            let (fill, opacity) = match (a.sees_target, a.blocked) {
                (true, _) => ("#2ca02c", 0.45),
                (false, true) => (HIDDEN_COLOUR, 0.4),
                (false, false) => ("#bbb", 0.25),
            };
            let _ = writeln!(
                svg,
                r#"<polygon points="{}" fill="{fill}" fill-opacity="{opacity}" stroke="{fill}" stroke-width="0.5"/>"#,
                view.polyline(&sector_outline(sensor, a.position, a.heading))
            );
            if let (true, Some(target)) = (a.blocked, snap.target) {
                // The blocked line of sight.
                let _ = writeln!(
                    svg,
                    r#"<line class="blocked" x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{HIDDEN_COLOUR}" stroke-width="1.2" stroke-dasharray="3 2"/>"#,
                    view.x(a.position),
                    view.y(a.position),
                    view.x(target),
                    view.y(target)
                );
            }
        }
    }
    let navigating = !data.goals.is_empty();
    // (Not for a snapshot of a sample of a large team: its outline means nothing.)
    let whole = snap.agents.last().is_none_or(|a| a.index + 1 == snap.agents.len());
    if snap.target.is_none() && snap.agents.len() > 2 && !navigating && whole {
        // The formation's outline: agents in order of bearing from VL1 (Fig. 2's polygon).
        let centre = snap.leaders[0];
        let mut ring: Vec<Vec2> = snap.agents.iter().map(|a| a.position).collect();
        ring.sort_by(|a, b| {
            let (da, db) = (a - centre, b - centre);
            da.y.atan2(da.x).total_cmp(&db.y.atan2(db.x))
        });
        let _ = writeln!(
            svg,
            r##"<polygon points="{}" fill="none" stroke="#444" stroke-width="0.8" stroke-opacity="0.6"/>"##,
            view.polyline(&ring)
        );
    }
    let size = (data.agent_radius * view.scale).max(3.5);
    for a in &snap.agents {
        let nose = a.position + 1.6 * size / view.scale * unit(a.heading);
        let left = a.position + size / view.scale * unit(a.heading + 2.5);
        let right = a.position + size / view.scale * unit(a.heading - 2.5);
        let _ = writeln!(
            svg,
            r#"<polygon points="{}" fill="{}" stroke="black" stroke-width="0.6"/>"#,
            view.polyline(&[nose, left, right]),
            PALETTE[a.index % PALETTE.len()]
        );
    }
    // Each agent's own estimate of the target: a cross in its colour.
    for (a, e) in snap.agents.iter().filter_map(|a| a.estimate.map(|e| (a, e))) {
        let _ = writeln!(
            svg,
            r#"<path d="M{:.1},{:.1}l5,5m0,-5l-5,5" stroke="{}" stroke-width="1.3"/>"#,
            view.x(e) - 2.5,
            view.y(e) - 2.5,
            PALETTE[a.index % PALETTE.len()]
        );
    }
    if let Some(t) = snap.target {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="18" text-anchor="middle" dominant-baseline="central">*</text>"#,
            view.x(t),
            view.y(t) + 3.0
        );
    } else if !navigating {
        for l in snap.leaders {
            let _ = writeln!(
                svg,
                r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="white" stroke="black"/>"#,
                view.x(l),
                view.y(l)
            );
        }
    }
    if let Some((centre, [xx, xy, yy])) = snap.estimate {
        let (major, minor, angle) = ellipse(&nalgebra::Matrix2::new(xx, xy, xy, yy), 2.0);
        let (cx, cy) = (view.x(centre), view.y(centre));
        if major * view.scale <= MAX_ELLIPSE_PX {
            // At least a dot's size, so a tight estimate still shows.
            let (rx, ry) = ((major * view.scale).max(2.0), (minor * view.scale).max(2.0));
            let _ = writeln!(
                svg,
                r##"<ellipse cx="{cx:.1}" cy="{cy:.1}" rx="{rx:.1}" ry="{ry:.1}" transform="rotate({:.1} {cx:.1} {cy:.1})" fill="{ESTIMATE_COLOUR}" fill-opacity="0.15" stroke="{ESTIMATE_COLOUR}" stroke-width="1"/>"##,
                // The view's y axis points down: angles turn the other way.
                -angle.to_degrees(),
            );
        } else {
            // An ellipse wider than the panel says nothing; its size does.
            let _ = writeln!(
                svg,
                r##"<text x="{:.1}" y="{:.1}" fill="{ESTIMATE_COLOUR}" font-size="11">2σ = {major:.0} m</text>"##,
                cx + 6.0,
                cy + 14.0
            );
        }
        let _ = writeln!(
            svg,
            r##"<path d="M{:.1},{:.1}l6,6m0,-6l-6,6" stroke="{ESTIMATE_COLOUR}" stroke-width="1.5"/>"##,
            cx - 3.0,
            cy - 3.0
        );
    }
    let anchor = snap.target.unwrap_or(snap.leaders[0]);
    let text = format!("t = {:.1} s", snap.time);
    let (x, mut y) = (view.x(anchor) + 8.0, view.y(anchor) - 10.0);
    let w = 7.0 * text.chars().count() as f64;
    while labels.iter().any(|&(lx, ly, lw)| x < lx + lw && lx < x + w && (y - ly).abs() < 14.0) {
        y += 14.0;
    }
    labels.push((x, y, w));
    let _ = writeln!(svg, r##"<text x="{x:.1}" y="{y:.1}" fill="#333">{text}</text>"##);
    svg.push_str("</g>\n");
}
