//! The messages of run.mcap, as JSON following Foxglove's well-known
//! schemas (`foxglove.FrameTransforms`, `foxglove.SceneUpdate`,
//! `foxglove.Log`) and Vigil's own `vigil.Metrics`, built from one step's
//! [`StepView`].
//!
//! Frames: `world` (the plane, z up), and per step `agent_{i}`, `target`
//! and `estimate` as children of it. Numbers in `/tf` are the step's own
//! f64s (JSON keeps them to the bit); the scene's shapes are drawn with them.

use serde_json::{Value, json};

use crate::geometry::{Vec2, unit};
use crate::sim::StepView;
use crate::surveillance::Sensor;
use crate::world::Obstacle;

/// A timestamp as the schemas write it, from simulation time `t` (s).
pub fn stamp(t: f64) -> Value {
    let ns = nanoseconds(t);
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

/// Simulation time (s) as MCAP's log time, ns.
#[must_use]
pub fn nanoseconds(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn rotation(heading: f64) -> Value {
    let (s, c) = (0.5 * heading).sin_cos();
    json!({ "x": 0.0, "y": 0.0, "z": s, "w": c })
}

fn pose(p: Vec2, heading: f64) -> Value {
    json!({ "position": { "x": p.x, "y": p.y, "z": 0.0 }, "orientation": rotation(heading) })
}

fn colour(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

/// A finite number as JSON (shortest round-trip digits), null otherwise.
struct JsonNum(f64);

impl std::fmt::Display for JsonNum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.is_finite() { write!(f, "{:?}", self.0) } else { f.write_str("null") }
    }
}

/// `/tf`: every agent's pose, the target's, the estimate's and the
/// leaders', into `out` as JSON (written directly: it is most of the
/// recording, one transform per agent per recorded step).
pub fn frame_transforms(v: &StepView<'_>, out: &mut Vec<u8>) {
    use std::io::Write as _;
    let ns = nanoseconds(v.time);
    let stamp = format!("{{\"sec\":{},\"nsec\":{}}}", ns / 1_000_000_000, ns % 1_000_000_000);
    let mut first = true;
    let mut one = |out: &mut Vec<u8>, child: std::fmt::Arguments<'_>, p: Vec2, heading: f64| {
        let (s, c) = (0.5 * heading).sin_cos();
        let _ = write!(
            out,
            "{}{{\"timestamp\":{stamp},\"parent_frame_id\":\"world\",\"child_frame_id\":\"{child}\",\
             \"translation\":{{\"x\":{},\"y\":{},\"z\":0.0}},\"rotation\":{{\"x\":0.0,\"y\":0.0,\"z\":{},\"w\":{}}}}}",
            if first { "" } else { "," },
            JsonNum(p.x),
            JsonNum(p.y),
            JsonNum(s),
            JsonNum(c)
        );
        first = false;
    };
    out.extend_from_slice(b"{\"transforms\":[");
    for i in 0..v.x.len() {
        one(out, format_args!("agent_{i}"), Vec2::new(v.x[i], v.y[i]), v.heading.angle(i));
    }
    if let Some(target) = &v.target {
        one(out, format_args!("target"), target.position, target.heading);
    }
    if let Some(e) = &v.estimate {
        one(out, format_args!("estimate"), e.point.position, e.point.heading);
    }
    let leaders = v.leaders_used();
    one(out, format_args!("vl1"), leaders.first.position, 0.0);
    one(out, format_args!("vl2"), leaders.second.position, 0.0);
    out.extend_from_slice(b"]}");
}

/// The outline of `sensor`'s footprint in its agent's frame.
fn footprint(sensor: &Sensor) -> Vec<Value> {
    let (p, axis) = (Vec2::zeros(), sensor.axis_rad);
    let half = 0.5 * sensor.fov_rad;
    let arc = |r: f64, reverse: bool| {
        (0..=16).map(move |k| {
            let k = if reverse { 16 - k } else { k };
            p + r * unit(axis - half + sensor.fov_rad * f64::from(k) / 16.0)
        })
    };
    let mut points: Vec<Vec2> = arc(sensor.range_max, false).collect();
    if sensor.range_min > 0.0 {
        points.extend(arc(sensor.range_min, true));
    } else if sensor.fov_rad < std::f64::consts::TAU {
        points.push(p);
    }
    points.iter().map(|q| json!({ "x": q.x, "y": q.y, "z": 0.0 })).collect()
}

/// One entity of the scene, drawn in `frame` (locked to it: it moves
/// with the frame's transforms in `/tf`).
fn entity(t: &Value, frame: &str, id: &str, parts: Value) -> Value {
    let locked = frame != "world";
    let mut e = json!({ "timestamp": t, "frame_id": frame, "id": id, "lifetime": { "sec": 0, "nsec": 0 }, "frame_locked": locked, "metadata": [] });
    if let (Value::Object(e), Value::Object(parts)) = (&mut e, parts) {
        for kind in ["arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"] {
            e.insert(kind.to_owned(), parts.get(kind).cloned().unwrap_or(json!([])));
        }
    }
    e
}

/// The world's obstacles: boxes and circles as cubes and cylinders,
/// polygons as their outlines.
pub fn obstacle_entity(t: &Value, obstacles: &[Obstacle]) -> Value {
    let grey = colour(0.45, 0.45, 0.45, 0.8);
    let (mut cubes, mut cylinders, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    for o in obstacles {
        match o {
            Obstacle::Box { center, half_extents, angle } => cubes.push(json!({
                "pose": pose(*center, *angle), "size": { "x": 2.0 * half_extents.x, "y": 2.0 * half_extents.y, "z": 1.0 }, "color": grey
            })),
            Obstacle::Circle { center, radius } => cylinders.push(json!({
                "pose": pose(*center, 0.0), "size": { "x": 2.0 * radius, "y": 2.0 * radius, "z": 1.0 },
                "bottom_scale": 1.0, "top_scale": 1.0, "color": grey
            })),
            Obstacle::Polygon(polygon) => lines.push(json!({
                "type": 1, "pose": pose(Vec2::zeros(), 0.0), "thickness": 0.05, "scale_invariant": false,
                "points": polygon.outline().iter().map(|p| json!({ "x": p.x, "y": p.y, "z": 0.0 })).collect::<Vec<_>>(),
                "color": grey, "colors": [], "indices": []
            })),
        }
    }
    entity(t, "world", "obstacles", json!({ "cubes": cubes, "cylinders": cylinders, "lines": lines }))
}

/// What an agent's scene entity shows: alive or failed, and its
/// footprint seeing the target, holding it behind something, or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AgentLook {
    pub live: bool,
    /// 0 not holding the target, 1 seeing it, 2 holding it behind something.
    pub footprint: u8,
}

impl AgentLook {
    /// Agent `i`'s look at step `v`.
    #[must_use]
    pub fn of(v: &StepView<'_>, i: usize) -> Self {
        let footprint = if v.sees_target.is_some_and(|s| s[i]) {
            1
        } else if v.blocked.is_some_and(|b| b[i]) {
            2
        } else {
            0
        };
        Self { live: v.live(i), footprint }
    }
}

/// Agent `i`'s entity, in its own frame: a disc with a heading arrow, and
/// its footprint (green seeing the target, amber holding it behind
/// something, grey not).
pub fn agent_entity(t: &Value, frame: &str, look: AgentLook, radius: f64, sensor: Option<&Sensor>) -> Value {
    let body = if look.live { colour(0.12, 0.47, 0.71, 1.0) } else { colour(0.7, 0.7, 0.7, 1.0) };
    let origin = pose(Vec2::zeros(), 0.0);
    let mut parts = json!({
        "cylinders": [{ "pose": origin, "size": { "x": 2.0 * radius, "y": 2.0 * radius, "z": 0.2 }, "bottom_scale": 1.0, "top_scale": 1.0, "color": body }],
        "arrows": [{ "pose": origin, "shaft_length": 1.5 * radius, "shaft_diameter": 0.2 * radius, "head_length": 0.6 * radius, "head_diameter": 0.5 * radius, "color": colour(0.1, 0.1, 0.1, 1.0) }],
    });
    if let Some(sensor) = sensor {
        let c = match look.footprint {
            1 => colour(0.17, 0.63, 0.17, 0.8),
            2 => colour(0.94, 0.64, 0.04, 0.8),
            _ => colour(0.6, 0.6, 0.6, 0.5),
        };
        parts["lines"] = json!([{ "type": 1, "pose": origin, "thickness": 0.04, "scale_invariant": false,
            "points": footprint(sensor), "color": c, "colors": [], "indices": [] }]);
    }
    entity(t, frame, frame, parts)
}

/// Placeholders in an agent entity's template ([`AgentTemplates`]).
const FRAME_MARK: &str = "@frame@";
const STAMP_MARK: &str = "\"@stamp@\"";

/// Each agent look's entity as JSON text, made once, with its frame and
/// timestamp left as marks: a thousand agents' first scene is then a
/// thousand string substitutions, not a thousand JSON trees.
#[derive(Debug, Default)]
pub struct AgentTemplates {
    made: Vec<(AgentLook, String)>,
}

impl AgentTemplates {
    /// Agent `i`'s entity for `look` at `stamp` (its JSON text), in `out`.
    pub fn write(
        &mut self,
        out: &mut String,
        (i, look): (usize, AgentLook),
        stamp: &str,
        (radius, sensor): (f64, Option<&Sensor>),
    ) {
        let index = match self.made.iter().position(|(l, _)| *l == look) {
            Some(k) => k,
            None => {
                let template = agent_entity(&json!("@stamp@"), FRAME_MARK, look, radius, sensor).to_string();
                self.made.push((look, template));
                self.made.len() - 1
            }
        };
        let frame = format!("agent_{i}");
        out.push_str(&self.made[index].1.replace(STAMP_MARK, stamp).replace(FRAME_MARK, &frame));
    }
}

/// A timestamp's JSON text.
#[must_use]
pub fn stamp_text(t: f64) -> String {
    let ns = nanoseconds(t);
    format!("{{\"sec\":{},\"nsec\":{}}}", ns / 1_000_000_000, ns % 1_000_000_000)
}

/// The entities that ride on their frames: the target's ball and the
/// leaders' (sent once).
pub fn frame_entities(t: &Value, target: bool) -> Vec<Value> {
    let ball =
        |d: f64, c: Value| json!({ "pose": pose(Vec2::zeros(), 0.0), "size": { "x": d, "y": d, "z": d }, "color": c });
    let mut out = vec![
        entity(t, "vl1", "vl1", json!({ "spheres": [ball(0.3, colour(0.12, 0.47, 0.71, 0.9))] })),
        entity(t, "vl2", "vl2", json!({ "spheres": [ball(0.3, colour(1.0, 0.5, 0.05, 0.9))] })),
    ];
    if target {
        out.push(entity(t, "target", "target", json!({ "spheres": [ball(0.6, colour(0.07, 0.07, 0.07, 1.0))] })));
    }
    out
}

/// The estimate's 2σ ellipse, in the world frame (its shape changes).
pub fn estimate_entity(v: &StepView<'_>) -> Option<Value> {
    let e = v.estimate.as_ref()?;
    let [xx, xy, yy] = e.position_covariance;
    let (major, minor, angle) = crate::tracking::ellipse(&nalgebra::Matrix2::new(xx, xy, xy, yy), 2.0);
    let (s, c) = angle.sin_cos();
    let points: Vec<Value> = (0..32)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 32.0;
            let (u, w) = (major * a.cos(), minor * a.sin());
            let q = e.point.position + Vec2::new(u * c - w * s, u * s + w * c);
            json!({ "x": q.x, "y": q.y, "z": 0.0 })
        })
        .collect();
    let ring = json!({ "type": 1, "pose": pose(Vec2::zeros(), 0.0), "thickness": 0.04, "scale_invariant": false, "points": points,
        "color": colour(0.84, 0.19, 0.48, 0.9), "colors": [], "indices": [] });
    Some(entity(&stamp(v.time), "world", "estimate", json!({ "lines": [ring] })))
}

/// A `/scene` message of `entities` (each its JSON text).
#[must_use]
pub fn scene_update(entities: &[String]) -> String {
    format!("{{\"deletions\":[],\"entities\":[{}]}}", entities.join(","))
}

/// `/metrics`: the step's coverage, errors and filter activity (`vigil.Metrics`).
pub fn metrics(v: &StepView<'_>) -> Value {
    let live = |i: &usize| v.live(*i);
    let n = v.x.len();
    let count = |s: Option<&[bool]>| s.map_or(0, |s| s.iter().filter(|&&b| b).count());
    let distance = (0..n).filter(live).map(|i| v.distance_error[i].abs()).fold(0.0, f64::max);
    let angle = (0..n).filter(live).map(|i| v.angle_error[i].abs().to_degrees()).fold(0.0, f64::max);
    let filtered = |code: u8| v.filtered.map(|f| f.iter().filter(|&&c| c == code).count());
    json!({
        "timestamp": stamp(v.time),
        "covered": v.covered(),
        "seeing": count(v.sees_target),
        "blocked": count(v.blocked),
        "distance_error_max": distance,
        "angle_error_max_deg": angle,
        "min_separation": v.min_separation.is_finite().then_some(v.min_separation),
        "filter_changed": filtered(1),
        "filter_infeasible": filtered(2),
    })
}

/// `/events`: one `foxglove.Log` line at time `t` (s), level INFO (2) or
/// WARNING (3).
pub fn log(t: f64, warning: bool, message: &str) -> Value {
    json!({ "timestamp": stamp(t), "level": if warning { 3 } else { 2 }, "message": message, "name": "vigil", "file": "", "line": 0 })
}
