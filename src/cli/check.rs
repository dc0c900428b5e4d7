//! `vigil check WORLD`: validate and print the resolved scenario (a study
//! file is checked as one, `check_study`).

use std::path::Path;
use std::process::ExitCode;

use super::{CliError, say};
use crate::report::csv::time_text;
use crate::report::scenario::scenario_json;
use crate::world;

pub fn check(path: &Path, json: bool) -> Result<ExitCode, CliError> {
    let bytes = world::read_bounded(path, "world")?;
    if std::str::from_utf8(&bytes).is_ok_and(super::check_study::is_study) {
        return super::check_study::check_study(path, json);
    }
    let s = world::parse_bytes(&bytes, &path.display().to_string(), world::Overrides::default())?;
    if json {
        let text = serde_json::to_string_pretty(&scenario_json(&s)).map_err(|e| CliError::Failed(e.to_string()))?;
        super::emit_json(&format!("{text}\n"))?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut out = String::new();
    say!(out, "{}: ok — {}", path.display(), s.name);
    say!(
        out,
        "  {} s at dt = {} s ({} steps), seed {}, settled from {} s",
        s.duration,
        s.dt,
        (s.duration / s.dt).round(),
        s.seed,
        s.settle_time
    );
    let l = &s.agent.limits;
    say!(
        out,
        "  agents: {} × (r = {} m, m = {} kg, v ∈ [{}, {}] m/s, |u| ≤ {} m/s², |ω| ≤ {:.1}°/s, |dω/dt| ≤ {:.0}°/s², no-slip {}, drive {})",
        s.slots.len(),
        s.agent.radius,
        s.agent.mass,
        l.speed_min,
        l.speed_max,
        l.accel_max,
        l.turn_rate_max.to_degrees(),
        s.agent.turn_accel_max.to_degrees(),
        match s.agent.no_slip {
            world::NoSlip::Ideal => "ideal".to_owned(),
            world::NoSlip::Friction { mu } => format!("friction μ = {mu}"),
        },
        match s.agent.drive {
            world::DriveKind::Unicycle => "unicycle".to_owned(),
            world::DriveKind::Differential { track } => format!("differential, track {track} m"),
        }
    );
    say!(out, "  bumpers: contact friction {}, restitution {}", s.agent.contact_friction, s.agent.restitution);
    say!(
        out,
        "  controller: every {} step(s) ({} s), acting {} step(s) ({} s) late; {}",
        s.control_period_steps,
        time_text(s.control_period_steps as f64 * s.dt),
        s.control_latency_steps,
        time_text(s.control_latency_steps as f64 * s.dt),
        match (s.grip, s.agent.no_slip) {
            (_, world::NoSlip::Ideal) => "ideal grip, nothing to saturate onto",
            (world::GripMode::Aware, _) => "grip-aware: commands saturated onto what the tyres give",
            (world::GripMode::Unaware, _) => "grip-unaware: the paper's law as is, whatever the tyres give",
        }
    );
    let [position, heading, speed] = s.agent.noise;
    if s.agent.noise == [0.0; 3] {
        say!(out, "  self-knowledge: exact");
    } else {
        say!(out, "  self-knowledge: σ position {position} m, heading {}°, speed {speed} m/s", angle_deg(heading));
    }
    if let Some(sensor) = &s.agent.sensor {
        say!(
            out,
            "  sensor: fov {}°, range [{}, {}] m, axis {}°",
            angle_deg(sensor.fov_rad),
            sensor.range_min,
            sensor.range_max,
            angle_deg(sensor.axis_rad)
        );
    }
    if let Some(t) = &s.target {
        say!(
            out,
            "  target: from ({}, {}) heading {:.1}° at {} m/s, turning {:.2}°/s, {} maneuvers",
            t.position.x,
            t.position.y,
            t.heading.to_degrees(),
            t.speed,
            t.turn_rate.to_degrees(),
            t.maneuvers.len()
        );
    }
    match &s.tracking {
        None => say!(out, "  target knowledge: exact"),
        Some(t) => {
            let d = t.detection;
            say!(
                out,
                "  target knowledge: detections σ {} m, {}°, {} s late ({} steps), {} % lost; {} filter, q {} m/s², σ_ω {}°/s²",
                d.range_sigma,
                angle_deg(d.bearing_sigma),
                time_text(t.latency_steps as f64 * s.dt),
                t.latency_steps,
                d.drop * 100.0,
                t.model.name(),
                t.process_noise,
                angle_deg(t.turn_noise)
            );
            let p = t.initial_sigma;
            say!(
                out,
                "  target start known to σ {} m, {}°, {} m/s, {}°/s",
                p.position,
                angle_deg(p.heading),
                p.speed,
                angle_deg(p.turn_rate)
            );
            match t.fusion {
                crate::tracking::Fusion::Shared => say!(out, "  fusion: one shared filter for the team"),
                crate::tracking::Fusion::Local => {
                    say!(out, "  fusion: each agent its own filter, on its own detections")
                }
                crate::tracking::Fusion::Intersection(c) => {
                    say!(
                        out,
                        "  fusion: each agent its own filter, fusing its neighbours' by covariance intersection ({c:?})"
                    )
                }
            }
        }
    }
    if let Some(r) = &s.communication {
        let topology = match r.topology {
            crate::comms::Topology::Range(range) => format!("within {range} m"),
            crate::comms::Topology::Complete => "every pair".to_owned(),
        };
        say!(
            out,
            "  radio: {topology}{}, {} % lost, {} s late ({} steps), a broadcast every {} s ({} steps)",
            if r.line_of_sight { ", line of sight" } else { "" },
            r.drop * 100.0,
            time_text(r.latency_steps as f64 * s.dt),
            r.latency_steps,
            time_text(r.period_steps as f64 * s.dt),
            r.period_steps
        );
    }
    match &s.safety {
        None => say!(out, "  safety filter: none (the law's commands act as they are)"),
        Some(f) => say!(
            out,
            "  safety filter: control barrier functions, margin {} m between surfaces, gain {} /s, neighbours within {} m",
            f.margin,
            f.gain,
            f.horizon
        ),
    }
    if let Some(r) = &s.ring {
        say!(
            out,
            "  ring: {} agents by rule `{}`, spacing {:.2}°{}",
            r.agents,
            r.rule,
            r.spacing.to_degrees(),
            r.case.as_ref().map_or(String::new(), |c| format!(", case {c}"))
        );
    }
    if let Some(n) = &s.navigation {
        say!(
            out,
            "  navigation: {} agents to their goals (the go-to-goal law), arrived within {} m: {}",
            n.goals.len(),
            n.tolerance,
            n.goals.iter().take(12).map(|g| format!("({:.3}, {:.3})", g.x, g.y)).collect::<Vec<_>>().join(" ")
        );
    } else {
        say!(
            out,
            "  slots (d m, α°): {}",
            s.slots
                .iter()
                .take(12)
                .map(|sl| format!("({}, {})", sl.distance, angle_deg(sl.alpha)))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    if s.slots.len() > 12 {
        say!(out, "  … and {} more", s.slots.len() - 12);
    }
    say!(out, "  obstacles: {}, expectations: {}", s.obstacles.len(), s.expect.len());
    if !s.events.is_empty() {
        say!(out, "  events ({} on failure, respacing at most {}°/s):", s.on_failure.name(), angle_deg(s.respace_rate));
        for e in &s.events {
            let what = match e.kind {
                crate::world::EventKind::AgentJoin { pose } => format!(
                    "a new agent at ({}, {}) heading {}° at {} m/s",
                    pose.x,
                    pose.y,
                    angle_deg(pose.heading),
                    pose.speed
                ),
                k => format!("agent {}", k.agent().unwrap_or(0)),
            };
            say!(out, "    {} s: {} {what}", time_text(e.at), e.kind.name());
        }
    }
    for warning in s.warnings() {
        say!(out, "  warning: {warning}");
    }
    super::emit(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// An angle in degrees with as many decimals as it takes (at most 10), so
/// that distinct slots never print alike.
fn angle_deg(rad: f64) -> String {
    let deg = rad.to_degrees();
    let rounded = format!("{deg:.10}");
    let trimmed = rounded.trim_end_matches('0').trim_end_matches('.');
    if trimmed == "-0" { "0".to_owned() } else { trimmed.to_owned() }
}
