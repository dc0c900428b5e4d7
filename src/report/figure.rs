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

use std::fmt::Write;

use crate::geometry::{Vec2, unit};
use crate::surveillance::Sensor;
use crate::tracking::ellipse;
use crate::world::Obstacle;

/// Agents drawn as rows of the coverage raster at most; beyond it only the
/// "any agent" row and the count are drawn.
pub const MAX_RASTER_ROWS: usize = 48;

/// One agent at a snapshot instant.
#[derive(Debug, Clone, Copy)]
pub struct AgentPose {
    pub position: Vec2,
    pub heading: f64,
    pub sees_target: bool,
}

/// The formation at one instant.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub time: f64,
    pub agents: Vec<AgentPose>,
    pub target: Option<Vec2>,
    pub leaders: [Vec2; 2],
    /// The team's estimate of the target and its position covariance
    /// (xx, xy, yy, m²), with `[tracking]`.
    pub estimate: Option<(Vec2, [f64; 3])>,
}

/// Everything the figure draws.
#[derive(Debug, Clone, Default)]
pub struct FigureData {
    pub title: String,
    /// One polyline per agent (already thinned).
    pub agent_paths: Vec<Vec<Vec2>>,
    pub target_path: Vec<Vec2>,
    pub leader_path: Vec<Vec2>,
    /// The estimated target's path, with `[tracking]`.
    pub estimate_path: Vec<Vec2>,
    pub snapshots: Vec<Snapshot>,
    pub sensor: Option<Sensor>,
    pub agent_radius: f64,
    pub obstacles: Vec<Obstacle>,
    /// Recorded times, s.
    pub times: Vec<f64>,
    /// Per recorded time, which of the first [`MAX_RASTER_ROWS`] agents saw the target (bit i).
    pub seen_rows: Vec<u64>,
    /// Per recorded time, how many agents saw the target.
    pub seen_count: Vec<u32>,
    /// Per recorded time, the largest |distance error| / dᵢ and |angle error| (deg).
    pub errors: Vec<(f64, f64)>,
    pub has_target: bool,
    pub settle_time: f64,
    /// `[[event]]`s: time (s) and a label, marked on the timeline.
    pub events: Vec<(f64, String)>,
    /// With `[safety]`: where an agent's command was changed by the safety
    /// filter (at recorded steps, at most [`MAX_FILTER_MARKS`]).
    pub filter_marks: Option<Vec<Vec2>>,
}

/// Safety-filter marks drawn at most.
pub const MAX_FILTER_MARKS: usize = 4000;

const PALETTE: [&str; 10] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
/// Event marks on the timeline.
const EVENT_COLOUR: &str = "#8a2be2";
/// Where the safety filter acted.
const FILTER_COLOUR: &str = "#e6550d";
/// The estimate's path and ellipses.
const ESTIMATE_COLOUR: &str = "#d6307a";
/// Pixels: a 2σ ellipse with a larger semi-major axis is labelled, not drawn.
const MAX_ELLIPSE_PX: f64 = 120.0;
const WIDTH: f64 = 900.0;
const PLAN_HEIGHT: f64 = 620.0;
const MARGIN: f64 = 48.0;
const LEGEND_WIDTH: f64 = 200.0;

/// World-to-screen mapping of the plan view (equal scale on both axes, y up).
struct View {
    min: Vec2,
    scale: f64,
    left: f64,
    top: f64,
    height: f64,
}

impl View {
    fn fit(points: impl Iterator<Item = Vec2>, left: f64, top: f64, width: f64, height: f64) -> Self {
        let (mut min, mut max) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        for p in points.filter(|p| p.x.is_finite() && p.y.is_finite()) {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        if !min.x.is_finite() {
            (min, max) = (Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
        }
        let span = (max - min).sup(&Vec2::repeat(1e-6));
        let scale = (width / span.x).min(height / span.y);
        // Centre the drawing in the panel.
        let used = span * scale;
        let left = left + 0.5 * (width - used.x);
        let top = top + 0.5 * (height - used.y);
        Self { min, scale, left, top, height: used.y }
    }

    fn x(&self, p: Vec2) -> f64 {
        self.left + (p.x - self.min.x) * self.scale
    }

    fn y(&self, p: Vec2) -> f64 {
        self.top + self.height - (p.y - self.min.y) * self.scale
    }

    fn point(&self, p: Vec2) -> String {
        format!("{:.1},{:.1}", self.x(p), self.y(p))
    }

    fn polyline(&self, points: &[Vec2]) -> String {
        let mut s = String::with_capacity(points.len() * 12);
        for p in points {
            s.push_str(&self.point(*p));
            s.push(' ');
        }
        s
    }
}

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

/// Renders the figure as an SVG document.
#[must_use]
pub fn render(data: &FigureData) -> String {
    let raster_rows = if data.has_target { data.agent_paths.len().min(MAX_RASTER_ROWS) + 1 } else { 2 };
    let row_h = if raster_rows > 20 { 6.0 } else { 12.0 };
    let timeline_height = if data.has_target { raster_rows as f64 * row_h + 70.0 } else { 230.0 };
    let mut plan = String::with_capacity(1 << 20);
    let plan_height = plan_view(&mut plan, data);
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
        coverage_raster(&mut svg, data, plan_height + 10.0, row_h);
    } else {
        error_plot(&mut svg, data, plan_height + 10.0, timeline_height - 40.0);
    }
    svg.push_str("</svg>\n");
    svg
}

/// Draws the plan view; returns its height (px): the drawing area takes the
/// content's aspect, between the legend's height and [`PLAN_HEIGHT`].
fn plan_view(svg: &mut String, data: &FigureData) -> f64 {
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
    });
    let all = data
        .agent_paths
        .iter()
        .flatten()
        .copied()
        .chain(data.target_path.iter().copied())
        .chain(data.leader_path.iter().copied())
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
        snapshot(svg, &view, data, snap, &mut labels);
    }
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
    plan_height
}

/// Draws one snapshot; its time label goes beside its anchor, moved down a
/// line at a time past the labels already placed (`labels`: x, y, width px).
fn snapshot(svg: &mut String, view: &View, data: &FigureData, snap: &Snapshot, labels: &mut Vec<(f64, f64, f64)>) {
    let _ = writeln!(svg, r#"<g class="snapshot" data-t="{:.2}">"#, snap.time);
    if let Some(sensor) = &data.sensor {
        for a in &snap.agents {
            let (fill, opacity) = if a.sees_target { ("#2ca02c", 0.45) } else { ("#bbb", 0.25) };
            let _ = writeln!(
                svg,
                r#"<polygon points="{}" fill="{fill}" fill-opacity="{opacity}" stroke="{fill}" stroke-width="0.5"/>"#,
                view.polyline(&sector_outline(sensor, a.position, a.heading))
            );
        }
    }
    if snap.target.is_none() && snap.agents.len() > 2 {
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
    for (i, a) in snap.agents.iter().enumerate() {
        let nose = a.position + 1.6 * size / view.scale * unit(a.heading);
        let left = a.position + size / view.scale * unit(a.heading + 2.5);
        let right = a.position + size / view.scale * unit(a.heading - 2.5);
        let _ = writeln!(
            svg,
            r#"<polygon points="{}" fill="{}" stroke="black" stroke-width="0.6"/>"#,
            view.polyline(&[nose, left, right]),
            PALETTE[i % PALETTE.len()]
        );
    }
    if let Some(t) = snap.target {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="18" text-anchor="middle" dominant-baseline="central">*</text>"#,
            view.x(t),
            view.y(t) + 3.0
        );
    } else {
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

/// Time axis of the bottom panel.
struct TimeAxis {
    left: f64,
    width: f64,
    t0: f64,
    t1: f64,
}

impl TimeAxis {
    fn new(times: &[f64]) -> Self {
        let t0 = times.first().copied().unwrap_or(0.0);
        let t1 = times.last().copied().unwrap_or(1.0).max(t0 + 1e-9);
        Self { left: MARGIN + 70.0, width: WIDTH - 2.0 * MARGIN - 70.0, t0, t1 }
    }

    fn x(&self, t: f64) -> f64 {
        self.left + (t - self.t0) / (self.t1 - self.t0) * self.width
    }

    fn draw(&self, svg: &mut String, y: f64) {
        let _ = writeln!(
            svg,
            r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="black"/>"#,
            self.left,
            self.left + self.width
        );
        let step = nice_length((self.t1 - self.t0) / 8.0);
        let mut t = (self.t0 / step).ceil() * step;
        while t <= self.t1 + 1e-9 {
            let x = self.x(t);
            let _ = writeln!(
                svg,
                r#"<line x1="{x:.1}" y1="{y:.1}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{t}</text>"#,
                y + 4.0,
                y + 16.0
            );
            t += step;
        }
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">t (s)</text>"#,
            self.left + self.width,
            y + 30.0
        );
    }

    /// Runs of consecutive indices where `on(i)` holds, as (start, end) times.
    fn runs(&self, times: &[f64], on: impl Fn(usize) -> bool) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut start = None;
        for i in 0..times.len() {
            let next = times.get(i + 1).copied().unwrap_or(times[i]);
            match (on(i), start) {
                (true, None) => start = Some(times[i]),
                (false, Some(s)) => {
                    out.push((s, times[i]));
                    start = None;
                }
                _ => {}
            }
            if i + 1 == times.len()
                && let Some(s) = start
            {
                out.push((s, next));
            }
        }
        out
    }
}

fn coverage_raster(svg: &mut String, data: &FigureData, top: f64, row_h: f64) {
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
    // "Any agent" row: green where covered, red gaps.
    let covered = axis.runs(&data.times, |i| data.seen_count[i] > 0);
    let gaps = axis.runs(&data.times, |i| data.seen_count[i] == 0);
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="end">any agent</text>"#,
        axis.left - 6.0,
        first + row_h - 2.0
    );
    bar(svg, first, &covered, "#2ca02c");
    bar(svg, first, &gaps, "#d62728");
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

fn error_plot(svg: &mut String, data: &FigureData, top: f64, height: f64) {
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

/// 1, 2 or 5 times a power of ten, near `x`.
fn nice_length(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Text for an SVG element: XML's special characters as entities, and
/// characters XML 1.0 does not allow (controls other than tab, newline and
/// carriage return) as U+FFFD.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}
