//! `[target]`: where the target starts, how fast it goes and turns, and its
//! maneuvers (each a new speed or turn rate from a time on, in time order),
//! resolved into the track it follows.

use super::rules::{Checker, Result, deg};
use crate::formation::{Maneuver, UnicycleTrack};
use crate::geometry::Vec2;
use crate::world::limits::MAX_MANEUVERS;
use crate::world::scenario::TargetSpec;
use crate::world::schema;

pub(super) fn resolve_target(c: &Checker<'_>, t: &schema::TargetSection) -> Result<TargetSpec> {
    let x = c.or(t.x.as_ref(), 0.0, |v| c.finite(v, "target.x"))?;
    let y = c.or(t.y.as_ref(), 0.0, |v| c.finite(v, "target.y"))?;
    let heading = deg(c.or(t.heading_deg.as_ref(), 0.0, |v| c.finite(v, "target.heading_deg"))?);
    let speed = c.positive(&t.speed, "target.speed")?;
    let turn_rate = deg(c.or(t.turn_rate_deg_s.as_ref(), 0.0, |v| c.finite(v, "target.turn_rate_deg_s"))?);
    let radius = c.or(t.radius.as_ref(), 0.3, |v| c.positive(v, "target.radius"))?;
    if let Some(m) = t.maneuvers.get(MAX_MANEUVERS) {
        return Err(c.fail(
            m.span(),
            "target.maneuvers",
            format!("expected at most {MAX_MANEUVERS} maneuvers, got {}", t.maneuvers.len()),
        ));
    }
    let mut maneuvers = Vec::with_capacity(t.maneuvers.len());
    let (mut last_at, mut last_speed, mut last_turn) = (0.0, speed, turn_rate);
    for (i, m) in t.maneuvers.iter().enumerate() {
        let key = |k: &str| format!("target.maneuvers[{i}].{k}");
        let m = m.get_ref();
        let at =
            c.check(&m.at, &key("at"), |v| v > last_at, &format!("a time > {last_at} s (maneuvers in time order)"))?;
        last_speed = c.or(m.speed.as_ref(), last_speed, |v| c.positive(v, &key("speed")))?;
        if let Some(v) = &m.turn_rate_deg_s {
            last_turn = deg(c.finite(v, &key("turn_rate_deg_s"))?);
        }
        maneuvers.push(Maneuver { at, speed: last_speed, turn_rate: last_turn });
        last_at = at;
    }
    let position = Vec2::new(x, y);
    let track = UnicycleTrack::new(position, heading, speed, turn_rate, &maneuvers);
    Ok(TargetSpec { position, heading, speed, turn_rate, maneuvers, radius, track })
}
