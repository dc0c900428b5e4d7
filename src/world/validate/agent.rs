//! `[agent]`: body (radius, mass), speed and turn limits, the drive
//! (`unicycle` or `differential`), the wheels' grip (`no_slip`), bumpers,
//! sensing noise and the sensor. Defaults fill what the file leaves out;
//! degrees become radians.

use toml::Spanned;

use super::rules::{Checker, Result, Rule, deg};
use crate::formation::Limits;
use crate::geometry::wrap_angle;
use crate::surveillance::Sensor;
use crate::world::limits::MIN_POSITIVE;
use crate::world::scenario::{AgentSpec, DriveKind, NoSlip, Occlusion};
use crate::world::schema::{self, Number};

/// `[agent]`, V_min defaulting to `default_speed_min` (m/s: 1 for a
/// formation, as the paper's agents; 0 for a navigation task, whose agents
/// stop at their goals).
///
/// A sensor's lines of sight are blocked by obstacles when `has_obstacles`,
/// unless its `occlusion` says otherwise.
pub(super) fn resolve_agent(
    c: &Checker<'_>,
    a: &schema::AgentSection,
    default_speed_min: f64,
    has_obstacles: bool,
) -> Result<AgentSpec> {
    let radius = c.or(a.radius.as_ref(), 0.25, |v| c.positive(v, "agent.radius"))?;
    let mass = c.or(a.mass.as_ref(), 1.0, |v| c.positive(v, "agent.mass"))?;
    let speed_min = c.or(a.speed_min.as_ref(), default_speed_min, |v| c.non_negative(v, "agent.speed_min"))?;
    let speed_max = c.or(a.speed_max.as_ref(), 2.0, |v| c.positive(v, "agent.speed_max"))?;
    if speed_min >= speed_max {
        let span = a.speed_min.as_ref().or(a.speed_max.as_ref()).map_or(0..0, Spanned::span);
        return Err(c.fail(
            span,
            "agent.speed_min",
            format!("expected speed_min < speed_max ({speed_max}), got {speed_min}"),
        ));
    }
    let accel_max = c.or(a.accel_max.as_ref(), 3.0, |v| c.positive(v, "agent.accel_max"))?;
    let turn_rate_max =
        deg(c.or(a.turn_rate_max_deg_s.as_ref(), 180.0, |v| c.positive(v, "agent.turn_rate_max_deg_s"))?);
    let turn_accel_max =
        deg(c.or(a.turn_accel_max_deg_s2.as_ref(), 3600.0, |v| c.positive(v, "agent.turn_accel_max_deg_s2"))?);
    let safety_distance = c.or(a.safety_distance.as_ref(), 0.3, |v| c.non_negative(v, "agent.safety_distance"))?;
    let no_slip = match &a.no_slip {
        None => NoSlip::Ideal,
        Some(v) => resolve_no_slip(c, v)?,
    };
    let contact_friction = c.or(a.contact_friction.as_ref(), AgentSpec::BUMPER_FRICTION, |v| {
        c.check(v, "agent.contact_friction", |x| (0.0..=10.0).contains(&x), "0 ≤ contact_friction ≤ 10")
    })?;
    let restitution = c.or(a.restitution.as_ref(), AgentSpec::BUMPER_RESTITUTION, |v| {
        c.check(v, "agent.restitution", |x| (0.0..=1.0).contains(&x), "0 ≤ restitution ≤ 1")
    })?;
    let drive = match &a.drive {
        None => DriveKind::Unicycle,
        Some(v) => resolve_drive(c, v)?,
    };
    let noise = match &a.noise {
        None => [0.0; 3],
        Some(n) => {
            let n = n.get_ref();
            let sigma = |v: Option<&Number>, key: &str| c.or(v, 0.0, |v| c.non_negative(v, key));
            [
                sigma(n.position.as_ref(), "agent.noise.position")?,
                deg(sigma(n.heading_deg.as_ref(), "agent.noise.heading_deg")?),
                sigma(n.speed.as_ref(), "agent.noise.speed")?,
            ]
        }
    };
    let sensor = a.sensor.as_ref().map(|s| resolve_sensor(c, s)).transpose()?;
    let occlusion = a.sensor.as_ref().map_or(Occlusion::default(), |s| {
        let flag = |v: &Option<Spanned<bool>>, default: bool| v.as_ref().map_or(default, |b| *b.get_ref());
        Occlusion {
            by_obstacles: flag(&s.get_ref().occlusion, has_obstacles),
            by_agents: flag(&s.get_ref().occluded_by_agents, false),
        }
    });
    Ok(AgentSpec {
        radius,
        mass,
        limits: Limits { turn_rate_max, accel_max, speed_min, speed_max },
        turn_accel_max,
        safety_distance,
        no_slip,
        contact_friction,
        restitution,
        drive,
        noise,
        sensor,
        occlusion,
    })
}

fn resolve_drive(c: &Checker<'_>, value: &Spanned<toml::Value>) -> Result<DriveKind> {
    let expected = "expected \"unicycle\" or { differential = { track = w } } with w > 0 (m)";
    let track = match value.get_ref() {
        toml::Value::String(s) if s == "unicycle" => return Ok(DriveKind::Unicycle),
        toml::Value::Table(t) if t.len() == 1 => match t.get("differential") {
            Some(toml::Value::Table(d)) if d.len() == 1 => d.get("track"),
            _ => None,
        },
        _ => None,
    };
    let track = match track {
        Some(toml::Value::Float(w)) => *w,
        Some(toml::Value::Integer(w)) => *w as f64,
        Some(other) => {
            return Err(c.fail(value.span(), "agent.drive.differential.track", format!("{expected}, got {other}")));
        }
        None => return Err(c.fail(value.span(), "agent.drive", format!("{expected}, got {}", value.get_ref()))),
    };
    if track.is_finite() && (MIN_POSITIVE..=1e3).contains(&track) {
        Ok(DriveKind::Differential { track })
    } else {
        Err(c.fail(value.span(), "agent.drive.differential.track", format!("{expected} (at most 1000), got {track}")))
    }
}

fn resolve_no_slip(c: &Checker<'_>, value: &Spanned<toml::Value>) -> Result<NoSlip> {
    let expected = "expected \"ideal\" or { friction = μ } with μ > 0";
    match value.get_ref() {
        toml::Value::String(s) if s == "ideal" => Ok(NoSlip::Ideal),
        toml::Value::Table(t) if t.len() == 1 => match t.get("friction") {
            Some(toml::Value::Float(mu)) => Rule::Positive
                .check(*mu)
                .map(|mu| NoSlip::Friction { mu })
                .map_err(|m| c.fail(value.span(), "agent.no_slip.friction", m)),
            Some(toml::Value::Integer(mu)) => Rule::Positive
                .check(*mu as f64)
                .map(|mu| NoSlip::Friction { mu })
                .map_err(|m| c.fail(value.span(), "agent.no_slip.friction", m)),
            Some(other) => Err(c.fail(value.span(), "agent.no_slip.friction", format!("{expected}, got {other}"))),
            None => Err(c.fail(value.span(), "agent.no_slip", format!("{expected}, got {}", value.get_ref()))),
        },
        other => Err(c.fail(value.span(), "agent.no_slip", format!("{expected}, got {other}"))),
    }
}

fn resolve_sensor(c: &Checker<'_>, s: &Spanned<schema::SensorSection>) -> Result<Sensor> {
    let s = s.get_ref();
    let fov = c.rule(&s.fov_deg, "agent.sensor.fov_deg", Rule::FovDeg)?;
    let range_min = c.or(s.range_min.as_ref(), 0.0, |v| c.non_negative(v, "agent.sensor.range_min"))?;
    let range_max = c.check(
        &s.range_max,
        "agent.sensor.range_max",
        |v| v > range_min && v >= MIN_POSITIVE,
        "range_max > range_min (and at least 1e-9)",
    )?;
    let axis = c.or(s.axis_deg.as_ref(), 90.0, |v| c.finite(v, "agent.sensor.axis_deg"))?;
    Sensor::new(deg(fov), range_min, range_max, wrap_angle(deg(axis)))
        .map_err(|e| c.fail(s.fov_deg.span(), "agent.sensor", e.to_string()))
}
