//! `[target]`: where the target starts, how fast it goes and turns, and its
//! maneuvers (each a new speed or turn rate from a time on, in time order),
//! resolved into the track it follows; or, with `behaviour = "track"`, the
//! recorded path of a CSV beside the world file ([`crate::world::track_file`]).

use super::rules::{Checker, Result, deg};
use crate::formation::{Maneuver, Path, RecordedTrack, UnicycleTrack};
use crate::geometry::Vec2;
use crate::surveillance::evasion::Evasion;
use crate::world::limits::MAX_MANEUVERS;
use crate::world::scenario::TargetSpec;
use crate::world::schema;

pub(super) fn resolve_target(c: &Checker<'_>, t: &schema::TargetSection) -> Result<TargetSpec> {
    match t.behaviour.as_ref().map(|b| b.get_ref().as_str()) {
        None | Some("script") => {}
        Some("track") => return recorded(c, t),
        Some("evade") => return evader(c, t),
        Some(other) => {
            let span = t.behaviour.as_ref().map_or(0..0, toml::Spanned::span);
            return Err(c.fail(
                span,
                "target.behaviour",
                format!("expected \"script\", \"track\" or \"evade\", got \"{other}\""),
            ));
        }
    }
    evade_keys_refused(c, t, "script")?;
    if let Some(track) = &t.track {
        return Err(c.fail(track.span(), "target.track", "a track needs behaviour = \"track\""));
    }
    let speed =
        c.positive(c.required(t.speed.as_ref(), 0..0, "target.speed", "the target's speed, m/s")?, "target.speed")?;
    let x = c.or(t.x.as_ref(), 0.0, |v| c.finite(v, "target.x"))?;
    let y = c.or(t.y.as_ref(), 0.0, |v| c.finite(v, "target.y"))?;
    let heading = deg(c.or(t.heading_deg.as_ref(), 0.0, |v| c.finite(v, "target.heading_deg"))?);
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
    let path = Path::Unicycle(UnicycleTrack::new(position, heading, speed, turn_rate, &maneuvers));
    Ok(TargetSpec { position, heading, speed, turn_rate, maneuvers, radius, path, evasion: None })
}

/// The evader's keys, refused for `behaviour` (script or track).
fn evade_keys_refused(c: &Checker<'_>, t: &schema::TargetSection, behaviour: &str) -> Result<()> {
    let keys = [
        ("evade_range", t.evade_range.as_ref().map(toml::Spanned::span)),
        ("turn_rate_max_deg_s", t.turn_rate_max_deg_s.as_ref().map(toml::Spanned::span)),
        ("arena", t.arena.as_ref().map(toml::Spanned::span)),
        ("wander_deg", t.wander_deg.as_ref().map(toml::Spanned::span)),
    ];
    c.refuse_given("target.", &keys, |key| {
        format!("`{key}` is an evader's (behaviour = \"evade\"), not a {behaviour} target's")
    })
}

/// `behaviour = "evade"`: a unicycle at `speed` from its start, turning
/// at most `turn_rate_max_deg_s` to run from robots within `evade_range`
/// and stay inside `arena` ([`Evasion`]).
fn evader(c: &Checker<'_>, t: &schema::TargetSection) -> Result<TargetSpec> {
    let script = [
        ("turn_rate_deg_s", t.turn_rate_deg_s.as_ref().map(toml::Spanned::span)),
        ("maneuvers", t.maneuvers.first().map(toml::Spanned::span)),
        ("track", t.track.as_ref().map(toml::Spanned::span)),
    ];
    c.refuse_given("target.", &script, |_| "an evader steers itself; drop this key".to_owned())?;
    let span = t.behaviour.as_ref().map_or(0..0, toml::Spanned::span);
    let x = c.or(t.x.as_ref(), 0.0, |v| c.finite(v, "target.x"))?;
    let y = c.or(t.y.as_ref(), 0.0, |v| c.finite(v, "target.y"))?;
    let heading = deg(c.or(t.heading_deg.as_ref(), 0.0, |v| c.finite(v, "target.heading_deg"))?);
    let speed = c.positive(
        c.required(t.speed.as_ref(), span.clone(), "target.speed", "an evader's speed, m/s")?,
        "target.speed",
    )?;
    let turn_rate_max =
        deg(c.or(t.turn_rate_max_deg_s.as_ref(), 45.0, |v| c.positive(v, "target.turn_rate_max_deg_s"))?);
    let range = c.or(t.evade_range.as_ref(), 6.0, |v| c.positive(v, "target.evade_range"))?;
    let wander = deg(c.or(t.wander_deg.as_ref(), 20.0, |v| c.non_negative(v, "target.wander_deg"))?);
    let radius = c.or(t.radius.as_ref(), 0.3, |v| c.positive(v, "target.radius"))?;
    let arena_spanned =
        c.required(t.arena.as_ref(), span, "target.arena", "an evader's box, { x = [a, b], y = [c, d] }")?;
    let a = arena_spanned.get_ref();
    let (xs, ys) = (c.pair(&a.x, "target.arena.x")?, c.pair(&a.y, "target.arena.y")?);
    let rule = Evasion { speed, turn_rate_max, range, arena: (Vec2::new(xs.x, ys.x), Vec2::new(xs.y, ys.y)), wander };
    let margin = 2.0 * rule.turning_radius();
    if xs.y - xs.x <= 2.0 * margin || ys.y - ys.x <= 2.0 * margin {
        return Err(c.fail(
            arena_spanned.span(),
            "target.arena",
            format!(
                "expected each side longer than 4 turning radii ({:.3} m at {speed} m/s and {:.1}°/s), so the evader can turn round inside",
                2.0 * margin,
                turn_rate_max.to_degrees()
            ),
        ));
    }
    let inside = |v: f64, lo: f64, hi: f64| v - lo >= margin && hi - v >= margin;
    if !inside(x, xs.x, xs.y) || !inside(y, ys.x, ys.y) {
        return Err(c.fail(
            arena_spanned.span(),
            "target.arena",
            format!("the evader starts at ({x}, {y}), closer than 2 turning radii ({margin:.3} m) to the arena's edge or outside it"),
        ));
    }
    let position = Vec2::new(x, y);
    Ok(TargetSpec {
        position,
        heading,
        speed,
        turn_rate: 0.0,
        maneuvers: Vec::new(),
        radius,
        path: Path::Unicycle(UnicycleTrack::new(position, heading, speed, 0.0, &[])),
        evasion: Some(rule),
    })
}

/// `behaviour = "track"`: the path of the CSV `track` names, relative to
/// the world file; the start, speed and turn are the track's own.
fn recorded(c: &Checker<'_>, t: &schema::TargetSection) -> Result<TargetSpec> {
    let script = [
        ("x", t.x.as_ref().map(toml::Spanned::span)),
        ("y", t.y.as_ref().map(toml::Spanned::span)),
        ("heading_deg", t.heading_deg.as_ref().map(toml::Spanned::span)),
        ("speed", t.speed.as_ref().map(toml::Spanned::span)),
        ("turn_rate_deg_s", t.turn_rate_deg_s.as_ref().map(toml::Spanned::span)),
        ("maneuvers", t.maneuvers.first().map(toml::Spanned::span)),
    ];
    c.refuse_given("target.", &script, |_| {
        "a recorded track gives the target's motion; drop this key or use behaviour = \"script\"".to_owned()
    })?;
    evade_keys_refused(c, t, "recorded")?;
    let span = t.behaviour.as_ref().map_or(0..0, toml::Spanned::span);
    let name = c.required(t.track.as_ref(), span, "target.track", "the CSV of t, x, y[, heading_deg, speed]")?;
    let (path, bytes) = c.read_beside(name.get_ref(), (name.span(), "target.track"), "target track")?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|_| c.fail(name.span(), "target.track", format!("{}: expected UTF-8 text (a CSV)", path.display())))?;
    let samples = crate::world::track_file::samples(text, &path.display().to_string())?;
    let track = RecordedTrack::new(&samples)
        .ok_or_else(|| c.fail(name.span(), "target.track", "expected times in increasing order"))?;
    let radius = c.or(t.radius.as_ref(), 0.3, |v| c.positive(v, "target.radius"))?;
    let start = track.at(track.times()[0]);
    let speed = start.velocity.norm();
    Ok(TargetSpec {
        position: start.position,
        heading: start.heading,
        speed,
        turn_rate: start.turn_rate(),
        maneuvers: Vec::new(),
        radius,
        path: Path::Recorded(track),
        evasion: None,
    })
}
