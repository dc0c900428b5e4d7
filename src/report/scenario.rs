//! The resolved scenario as JSON, at the edges' units (degrees, °/s): what
//! `vigil check` prints and `summary.json` embeds.

use serde_json::{Value, json};

use crate::formation::Path;
use crate::world::{DriveKind, NoSlip, Obstacle, Scenario};

fn pair(v: crate::geometry::Vec2) -> Value {
    json!([v.x, v.y])
}

/// The scenario as a JSON value.
#[must_use]
pub fn scenario_json(s: &Scenario) -> Value {
    let a = &s.agent;
    let sensor = a.sensor.map(|s| {
        json!({
            "fov_deg": s.fov_rad.to_degrees(),
            "range_min": s.range_min,
            "range_max": s.range_max,
            "axis_deg": s.axis_rad.to_degrees(),
        })
    });
    let no_slip = match a.no_slip {
        NoSlip::Ideal => json!("ideal"),
        NoSlip::Friction { mu } => json!({ "friction": mu }),
    };
    let path = match &s.leaders.path {
        Path::Line { start, velocity } => json!({ "kind": "line", "start": pair(*start), "velocity": pair(*velocity) }),
        Path::Circle { center, radius, speed, phase } => json!({
            "kind": "circle", "center": pair(*center), "radius": radius, "speed": speed, "phase_deg": phase.to_degrees()
        }),
        Path::Unicycle(_) | Path::Recorded(_) | Path::Live(_) => json!({ "kind": "target" }),
    };
    let target = s.target.as_ref().map(|t| {
        json!({
            "x": t.position.x,
            "y": t.position.y,
            "heading_deg": t.heading.to_degrees(),
            "speed": t.speed,
            "turn_rate_deg_s": t.turn_rate.to_degrees(),
            "radius": t.radius,
            "behaviour": if matches!(t.path, Path::Recorded(_)) { "track" } else { "script" },
            "maneuvers": t.maneuvers.iter().map(|m| json!({
                "at": m.at, "speed": m.speed, "turn_rate_deg_s": m.turn_rate.to_degrees()
            })).collect::<Vec<_>>(),
        })
    });
    let obstacles: Vec<Value> = s
        .obstacles
        .iter()
        .map(|o| match *o {
            Obstacle::Box { center, half_extents, angle } => json!({
                "shape": "box", "center": pair(center), "size": pair(2.0 * half_extents), "angle_deg": angle.to_degrees()
            }),
            Obstacle::Circle { center, radius } => json!({ "shape": "circle", "center": pair(center), "radius": radius }),
            Obstacle::Polygon(ref polygon) => json!({
                "shape": "polygon", "points": polygon.outline().iter().map(|&p| pair(p)).collect::<Vec<_>>()
            }),
        })
        .collect();
    let g = &s.law.gains;
    json!({
        "name": s.name,
        "duration": s.duration,
        "dt": s.dt,
        "seed": s.seed,
        "settle_time": s.settle_time,
        "record_every": s.record_every,
        "agent": {
            "radius": a.radius,
            "mass": a.mass,
            "speed_min": a.limits.speed_min,
            "speed_max": a.limits.speed_max,
            "accel_max": a.limits.accel_max,
            "turn_rate_max_deg_s": a.limits.turn_rate_max.to_degrees(),
            "turn_accel_max_deg_s2": a.turn_accel_max.to_degrees(),
            "safety_distance": a.safety_distance,
            "no_slip": no_slip,
            "drive": match a.drive {
                DriveKind::Unicycle => json!("unicycle"),
                DriveKind::Differential { track } => json!({ "differential": { "track": track } }),
            },
            "noise": { "position": a.noise[0], "heading_deg": a.noise[1].to_degrees(), "speed": a.noise[2] },
            "contact_friction": a.contact_friction,
            "restitution": a.restitution,
            "sensor": sensor,
        },
        "controller": {
            "lambda": [g.lambda_distance, g.lambda_angle],
            "gamma": [g.gamma_distance, g.gamma_angle],
            "speed_floor": s.law.speed_floor,
            "period": s.control_period_steps as f64 * s.dt,
            "period_steps": s.control_period_steps,
            "latency": s.control_latency_steps as f64 * s.dt,
            "latency_steps": s.control_latency_steps,
            "leader_clearance": s.law.leader_clearance,
            "grip": match s.grip {
                crate::world::GripMode::Aware => "aware",
                crate::world::GripMode::Unaware => "unaware",
            },
        },
        "target": target,
        "tracking": s.tracking.map(|t| json!({
            "range_sigma": t.detection.range_sigma,
            "bearing_sigma_deg": t.detection.bearing_sigma.to_degrees(),
            "latency": t.latency_steps as f64 * s.dt,
            "latency_steps": t.latency_steps,
            "drop": t.detection.drop,
            "model": t.model.name(),
            "process_noise": t.process_noise,
            "turn_noise_deg_s2": t.turn_noise.to_degrees(),
            "initial_sigma": {
                "position": t.initial_sigma.position,
                "heading_deg": t.initial_sigma.heading.to_degrees(),
                "speed": t.initial_sigma.speed,
                "turn_rate_deg_s": t.initial_sigma.turn_rate.to_degrees(),
            },
            "fusion": t.fusion.name(),
            "clock_sigma": t.clock_sigma,
            "criterion": match t.fusion {
                crate::tracking::Fusion::Intersection(c) => Some(format!("{c:?}").to_lowercase()),
                _ => None,
            },
        })),
        "communication": s.communication.map(|r| json!({
            "topology": match r.topology {
                crate::comms::Topology::Range(_) => "range",
                crate::comms::Topology::Complete => "complete",
            },
            "range": match r.topology {
                crate::comms::Topology::Range(range) => Some(range),
                crate::comms::Topology::Complete => None,
            },
            "drop": r.drop,
            "latency": r.latency_steps as f64 * s.dt,
            "latency_steps": r.latency_steps,
            "period": r.period_steps as f64 * s.dt,
            "period_steps": r.period_steps,
            "line_of_sight": r.line_of_sight,
        })),
        "formation": {
            "path": path,
            "b1": s.leaders.b1,
            "phase_deg": s.leaders.phase.to_degrees(),
            "spin_deg_s": s.leaders.spin.to_degrees(),
            "ring": s.ring.as_ref().map(|r| json!({
                "rule": r.rule, "agents": r.agents, "spacing_deg": r.spacing.to_degrees(), "case": r.case
            })),
            "slots": s.slots.iter().map(|sl| json!({ "d": sl.distance, "alpha_deg": sl.alpha.to_degrees() })).collect::<Vec<_>>(),
        },
        "navigation": s.navigation.as_ref().map(|n| json!({
            "goals": n.goals.iter().map(|g| [g.x, g.y]).collect::<Vec<_>>(),
            "tolerance": n.tolerance,
        })),
        "initial": s.initial.iter().map(|p| json!({
            "x": p.x, "y": p.y, "heading_deg": p.heading.to_degrees(), "speed": p.speed
        })).collect::<Vec<_>>(),
        "obstacles": obstacles,
        "on_failure": s.on_failure.name(),
        "respace_rate_deg_s": s.respace_rate.to_degrees(),
        "events": s.events.iter().map(|e| json!({
            "at": e.at,
            "kind": e.kind.name(),
            "agent": e.kind.agent(),
            "pose": match e.kind {
                crate::world::EventKind::AgentJoin { pose } => json!({
                    "x": pose.x, "y": pose.y, "heading_deg": pose.heading.to_degrees(), "speed": pose.speed
                }),
                _ => Value::Null,
            },
        })).collect::<Vec<_>>(),
        "expect": s.expect.iter().map(|e| json!({
            "key": e.key, "bound": match e.bound { crate::world::Bound::Min => "min", crate::world::Bound::Max => "max" }, "value": e.value
        })).collect::<Vec<_>>(),
    })
}
