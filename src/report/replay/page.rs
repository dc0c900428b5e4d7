//! `replay.html`: the viewer (`page.html`, `app.css` and the script parts
//! in `app/`, all in this folder) with the run's [`ReplayData`] embedded as one JSON document
//! whose streams are base64 text. Nothing is fetched: the page opens from
//! disk with no network.

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;
use serde_json::{Map, Value, json};

use super::recorder::{
    ANGLE_QUANTUM_DEG, CONTACT_TOLERANCE, MAX_AGENT_FRAMES, POSITION_QUANTUM, ReplayData, SPEED_QUANTUM, TIME_QUANTUM,
    TURN_QUANTUM_DEG, Touching,
};
use crate::report::summary::TIMING_KEYS;
use crate::world::Obstacle;

const PAGE: &str = include_str!("page.html");
const STYLE: &str = include_str!("app.css");
/// The viewer's script: the parts in `app/`, in this order, inside one
/// function scope (each reads what the ones before it define).
const APP: &str = concat!(
    "// Vigil replay: plays one run back from the JSON document of the page's\n",
    "// \"vigil-data\" script element (no network). window.vigil exposes the state.\n",
    "\"use strict\";\n(function () {\n",
    include_str!("app/data.js"),
    include_str!("app/view.js"),
    include_str!("app/draw.js"),
    include_str!("app/readouts.js"),
    include_str!("app/strip.js"),
    include_str!("app/controls.js"),
    include_str!("app/setup.js"),
    "})();\n",
);

fn b64(bytes: &[u8]) -> Value {
    Value::String(STANDARD.encode(bytes))
}

/// Text safe inside `<script>` and HTML: `<`, `>` and `&` as JSON escapes.
fn script_safe(json: &str) -> String {
    json.replace('<', "\\u003c").replace('>', "\\u003e").replace('&', "\\u0026")
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The embedded document: the run's constants, its summary metrics (but
/// the timing ones, so equal runs give equal pages), and the streams.
#[must_use]
pub fn document(d: &ReplayData, plant: &str, controller: &str, metrics: &Map<String, Value>) -> Value {
    let obstacles: Vec<Value> = d
        .obstacles
        .iter()
        .map(|o| match *o {
            Obstacle::Circle { center, radius } => json!({"circle": {"x": center.x, "y": center.y, "radius": radius}}),
            Obstacle::Box { center, half_extents, angle } => json!({"box": {
                "x": center.x, "y": center.y, "half_x": half_extents.x, "half_y": half_extents.y,
                "angle_deg": angle.to_degrees()}}),
            Obstacle::Polygon(ref polygon) => json!({"polygon": {
                "points": polygon.outline().iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()}}),
        })
        .collect();
    let contacts: Vec<Value> = d
        .contacts
        .iter()
        .map(|c| {
            let (kind, a, b) = match c.between {
                Touching::Agents(i, j) => ("agent", i, Some(j)),
                Touching::Obstacle(i, k) => ("obstacle", i, Some(k)),
                Touching::Target(i) => ("target", i, None),
            };
            json!([c.frame, c.time, c.point.x, c.point.y, kind, a, b])
        })
        .collect();
    let a = &d.agents;
    let mut streams = Map::new();
    for (key, bytes) in [
        ("time", &d.time.bytes),
        ("agent_count", &d.agent_count.bytes),
        ("x", &a.x.bytes),
        ("y", &a.y.bytes),
        ("heading", &a.heading.bytes),
        ("speed", &a.speed.bytes),
        ("turn_rate", &a.turn_rate.bytes),
        ("distance_error", &a.distance_error.bytes),
        ("angle_error", &a.angle_error.bytes),
        ("status", &a.status),
        ("vl1_x", &d.leaders[0].x.bytes),
        ("vl1_y", &d.leaders[0].y.bytes),
        ("vl2_x", &d.leaders[1].x.bytes),
        ("vl2_y", &d.leaders[1].y.bytes),
    ] {
        streams.insert(key.to_owned(), b64(bytes));
    }
    if let Some(t) = &d.target {
        streams.insert("target_x".into(), b64(&t.x.bytes));
        streams.insert("target_y".into(), b64(&t.y.bytes));
        streams.insert("target_heading".into(), b64(&t.heading.bytes));
    }
    if let Some((x, y)) = &d.agent_estimates {
        streams.insert("agent_estimate_x".into(), b64(&x.bytes));
        streams.insert("agent_estimate_y".into(), b64(&y.bytes));
    }
    if let Some((p, e)) = &d.estimate {
        streams.insert("estimate_x".into(), b64(&p.x.bytes));
        streams.insert("estimate_y".into(), b64(&p.y.bytes));
        streams.insert("ellipse_major".into(), b64(&e.major.bytes));
        streams.insert("ellipse_minor".into(), b64(&e.minor.bytes));
        streams.insert("ellipse_angle".into(), b64(&e.angle.bytes));
    }
    let mut doc = json!({
        "format": 1,
        "name": d.name,
        "plant": plant,
        "dt": d.dt,
        "duration": d.duration,
        "settle_time": d.settle_time,
        "record_every": d.record_every,
        "frame_every": d.frame_every,
        "max_agent_frames": MAX_AGENT_FRAMES,
        "frames": d.frames,
        "agent_radius": d.agent_radius,
        "sensor": d.sensor.map(|s| json!({
            "fov_deg": s.fov_rad.to_degrees(), "range_min": s.range_min,
            "range_max": s.range_max, "axis_deg": s.axis_rad.to_degrees()})),
        "target_radius": d.target_radius,
        "obstacles": obstacles,
        "events": d.events.iter().map(|(t, kind, agent)| json!({"t": t, "kind": kind, "agent": agent})).collect::<Vec<_>>(),
        "filter": d.has_filter,
        "navigation": d.goals.is_some(),
        "goals": d.goals.as_ref().map(|g| g.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>()),
        "tracking": d.estimate.is_some(),
        "quanta": {
            "position_m": POSITION_QUANTUM, "angle_deg": ANGLE_QUANTUM_DEG, "speed_m_s": SPEED_QUANTUM,
            "turn_rate_deg_s": TURN_QUANTUM_DEG, "time_s": TIME_QUANTUM,
        },
        "contact_tolerance_m": CONTACT_TOLERANCE,
        "contacts": contacts,
        "contacts_dropped": d.contacts_dropped,
        "contacts_unplaced": d.contacts_unplaced,
        "summary": metrics.iter().filter(|(k, _)| !TIMING_KEYS.contains(&k.as_str())).map(|(k, v)| (k.clone(), v.clone())).collect::<Map<_, _>>(),
        "streams": streams,
    });
    // The radio, with `[communication]` (other pages stay as they were).
    if let Some(range) = d.radio {
        doc["radio"] = json!({ "range": range });
    }
    // Who drove the run, when not the world's own law (whose pages stay as they were).
    if controller != crate::report::summary::BUILT_IN {
        doc["controller"] = json!(controller);
    }
    doc
}

/// The whole page.
#[must_use]
pub fn render(d: &ReplayData, plant: &str, controller: &str, metrics: &Map<String, Value>) -> String {
    let data = script_safe(&document(d, plant, controller, metrics).to_string());
    let title = html_escape(&format!("{} — Vigil replay", d.name));
    let mut page = String::with_capacity(PAGE.len() + STYLE.len() + APP.len() + data.len() + title.len());
    let mut rest = PAGE;
    // Split at each marker in turn, so no inserted text is searched again.
    for (marker, value) in
        [("{{title}}", title.as_str()), ("/*{{style}}*/", STYLE), ("{{data}}", &data), ("/*{{app}}*/", APP)]
    {
        let (head, tail) = rest.split_once(marker).unwrap_or((rest, ""));
        page.push_str(head);
        page.push_str(value);
        rest = tail;
    }
    page.push_str(rest);
    page
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_holds_each_marker_once_in_order() {
        let mut at = 0;
        for marker in ["{{title}}", "/*{{style}}*/", "{{data}}", "/*{{app}}*/"] {
            assert_eq!(PAGE.matches(marker).count(), 1, "{marker}");
            let found = PAGE.find(marker).unwrap();
            assert!(found >= at, "{marker} out of order");
            at = found;
            assert!(!STYLE.contains(marker) && !APP.contains(marker), "{marker} in the style or the app");
        }
    }

    /// Inside `<script>` and `<style>`, these would end the element early or
    /// (`<!--` with `<script`) keep it from ending at all.
    #[test]
    fn the_viewer_holds_nothing_that_changes_how_its_elements_end() {
        for banned in ["</script", "<!--", "<script", "</style"] {
            assert!(!APP.to_lowercase().contains(banned), "the script holds {banned}");
            assert!(!STYLE.to_lowercase().contains(banned), "app.css holds {banned}");
        }
    }

    #[test]
    fn embedded_text_cannot_close_its_script() {
        let safe = script_safe(r#"{"name":"</script><b>&"}"#);
        assert!(!safe.contains('<') && !safe.contains('>') && !safe.contains('&'));
        let back: Value = serde_json::from_str(&safe).unwrap();
        assert_eq!(back["name"], "</script><b>&");
    }
}
