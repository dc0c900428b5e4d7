//! `[formation]`: who leads (the target, or a path given in
//! `[formation.path]`), the virtual leaders' b₁, phase and spin φ̇, and the
//! slots: listed one by one, a ring of `radius` d whose `agents` are laid
//! out by [`crate::world::ring`], or `rings` of evenly spaced slots for a
//! large team. Also what the formation does when an agent
//! fails (`on_failure`, `respace_rate_deg_s`).

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::formation::{Leaders, Path, Slot};
use crate::geometry::{Vec2, wrap_angle};
use crate::world::limits::MAX_AGENTS;
use crate::world::ring;
use crate::world::scenario::{AgentSpec, FailurePolicy, RingChoice, TargetSpec};
use crate::world::schema;

type FormationParts = (Leaders, Vec<Slot>, Option<RingChoice>);

pub(super) fn resolve_formation(
    c: &Checker<'_>,
    spanned: &Spanned<schema::FormationSection>,
    target: Option<&TargetSpec>,
    agent: &AgentSpec,
) -> Result<FormationParts> {
    let f = spanned.get_ref();
    let b1 = c.or(f.b1.as_ref(), 1.0, |v| c.positive(v, "formation.b1"))?;
    let phase = deg(c.or(f.phase_deg.as_ref(), 0.0, |v| c.finite(v, "formation.phase_deg"))?);
    let spin = deg(c.or(f.spin_deg_s.as_ref(), 0.0, |v| c.finite(v, "formation.spin_deg_s"))?);
    let path = match f.leader.get_ref().as_str() {
        "target" => {
            let t = c.required(target, f.leader.span(), "target", "leader = \"target\" needs a [target] table")?;
            if f.path.is_some() {
                return Err(c.fail(f.leader.span(), "formation.path", "leader = \"target\" takes no [formation.path]"));
            }
            t.path.clone()
        }
        "path" => {
            let p = c.required(
                f.path.as_ref(),
                f.leader.span(),
                "formation.path",
                "leader = \"path\" needs [formation.path]",
            )?;
            resolve_path(c, p)?
        }
        other => {
            return Err(c.fail(
                f.leader.span(),
                "formation.leader",
                format!("expected \"target\" or \"path\", got \"{other}\""),
            ));
        }
    };
    let leaders = Leaders { path, b1, phase, spin };
    if let Some(rings) = &f.rings {
        if f.slots.is_some() || f.radius.is_some() || f.agents.is_some() || f.first_alpha_deg.is_some() {
            return Err(c.fail(
                rings.span(),
                "formation.rings",
                "give `rings`, `slots` or a ring (`radius`, `agents`): one of them",
            ));
        }
        return Ok((leaders, ring_slots(c, rings.get_ref())?, None));
    }
    let (slots, ring) = match (&f.slots, &f.radius) {
        (Some(_), Some(r)) => {
            return Err(c.fail(
                r.span(),
                "formation.radius",
                "give either `slots` or a ring (`radius`, `agents`), not both",
            ));
        }
        (Some(slots), None) => {
            if f.agents.is_some() || f.first_alpha_deg.is_some() {
                return Err(c.fail(
                    slots.span(),
                    "formation.slots",
                    "explicit slots take no `agents` or `first_alpha_deg`",
                ));
            }
            if slots.get_ref().is_empty() {
                return Err(c.fail(slots.span(), "formation.slots", "expected at least one slot"));
            }
            if slots.get_ref().len() > MAX_AGENTS {
                let n = slots.get_ref().len();
                return Err(c.fail(
                    slots.span(),
                    "formation.slots",
                    format!("expected at most {MAX_AGENTS} slots, got {n}"),
                ));
            }
            let slots = slots
                .get_ref()
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let s = s.get_ref();
                    let d = c.positive(&s.d, &format!("formation.slots[{i}].d"))?;
                    let alpha = deg(c.finite(&s.alpha_deg, &format!("formation.slots[{i}].alpha_deg"))?);
                    Ok(Slot::new(d, wrap_angle(alpha)))
                })
                .collect::<Result<Vec<_>>>()?;
            (slots, None)
        }
        (None, Some(radius)) => {
            let d = c.positive(radius, "formation.radius")?;
            if let (Some(sensor), Some(_)) = (&agent.sensor, target)
                && !(sensor.range_min..=sensor.range_max).contains(&d)
            {
                return Err(c.fail(
                    radius.span(),
                    "formation.radius",
                    format!(
                        "expected a ring radius within the sensor's range [{}, {}] m so the target can be seen, got {d}",
                        sensor.range_min, sensor.range_max
                    ),
                ));
            }
            let first_alpha = deg(c.or(f.first_alpha_deg.as_ref(), 0.0, |v| c.finite(v, "formation.first_alpha_deg"))?);
            let rule = f.agents.as_ref();
            let (alphas, choice) = ring::layout(
                c.src,
                spanned.span(),
                rule,
                agent,
                target,
                ring::RingGeometry { radius: d, spin, first_alpha },
            )?;
            (alphas.into_iter().map(|a| Slot::new(d, wrap_angle(a))).collect(), Some(choice))
        }
        (None, None) => {
            return Err(c.fail(
                spanned.span(),
                "formation",
                "expected `slots = [...]`, a ring (`radius` with `agents`) or `rings = { … }`",
            ));
        }
    };
    Ok((leaders, slots, ring))
}

/// `rings = { count, per_ring, radius, spacing }`: ring k (from 0) at
/// d = radius + k·spacing, its `per_ring` slots 360°/per_ring apart, every
/// other ring turned by half a step so neighbours across rings do not line
/// up.
fn ring_slots(c: &Checker<'_>, r: &schema::RingsSection) -> Result<Vec<Slot>> {
    let whole = |v: &crate::world::schema::Number, key: &str| {
        c.check(v, key, |n| n >= 1.0 && n.fract() == 0.0 && n <= MAX_AGENTS as f64, "a whole number ≥ 1")
    };
    let count = whole(&r.count, "formation.rings.count")? as usize;
    let per_ring = whole(&r.per_ring, "formation.rings.per_ring")? as usize;
    let radius = c.positive(&r.radius, "formation.rings.radius")?;
    let spacing = c.positive(&r.spacing, "formation.rings.spacing")?;
    if count * per_ring > MAX_AGENTS {
        return Err(c.fail(
            r.count.span(),
            "formation.rings",
            format!("expected at most {MAX_AGENTS} slots in all, got {count} × {per_ring} = {}", count * per_ring),
        ));
    }
    let step = std::f64::consts::TAU / per_ring as f64;
    Ok((0..count)
        .flat_map(|k| {
            let d = radius + k as f64 * spacing;
            let offset = if k % 2 == 1 { 0.5 * step } else { 0.0 };
            (0..per_ring).map(move |j| Slot::new(d, wrap_angle(offset + j as f64 * step)))
        })
        .collect())
}

fn resolve_path(c: &Checker<'_>, spanned: &Spanned<schema::PathSection>) -> Result<Path> {
    let p = spanned.get_ref();
    let need = |v: Option<&Spanned<[f64; 2]>>, key: &str| -> Result<Vec2> {
        let v = c.required(v, p.kind.span(), key, "this path kind needs it")?;
        c.pair(v, key)
    };
    let extra = |present: bool, key: &str| -> Result<()> {
        if present {
            Err(c.fail(p.kind.span(), key, format!("`{key}` does not apply to kind = \"{}\"", p.kind.get_ref())))
        } else {
            Ok(())
        }
    };
    match p.kind.get_ref().as_str() {
        "line" => {
            extra(p.center.is_some(), "formation.path.center")?;
            extra(p.radius.is_some(), "formation.path.radius")?;
            extra(p.speed.is_some(), "formation.path.speed")?;
            extra(p.phase_deg.is_some(), "formation.path.phase_deg")?;
            Ok(Path::Line {
                start: need(p.start.as_ref(), "formation.path.start")?,
                velocity: need(p.velocity.as_ref(), "formation.path.velocity")?,
            })
        }
        "circle" => {
            extra(p.start.is_some(), "formation.path.start")?;
            extra(p.velocity.is_some(), "formation.path.velocity")?;
            let radius = c.required(p.radius.as_ref(), p.kind.span(), "formation.path.radius", "a circle needs it")?;
            let speed = c.required(p.speed.as_ref(), p.kind.span(), "formation.path.speed", "a circle needs it")?;
            Ok(Path::Circle {
                center: need(p.center.as_ref(), "formation.path.center")?,
                radius: c.positive(radius, "formation.path.radius")?,
                speed: c.finite(speed, "formation.path.speed")?,
                phase: deg(c.or(p.phase_deg.as_ref(), 0.0, |v| c.finite(v, "formation.path.phase_deg"))?),
            })
        }
        other => Err(c.fail(
            p.kind.span(),
            "formation.path.kind",
            format!("expected \"line\" or \"circle\", got \"{other}\""),
        )),
    }
}

/// Default bound on a respacing slot's α̇: 3°/s. A slot moving at α̇ has
/// ring speed |V_t ± d·(φ̇ + α̇)|, so any α̇ spends part of the speed window.
/// At the Fig. 5 point (d = 5 m, ring speeds 1.01–1.79 m/s in a window of
/// [1, 2]) nothing is left: every useful rate holds an agent at its speed
/// limit for part of the ramp. At 3°/s (0.26 m/s along the ring) one agent
/// of `ring-fault-respace.toml` rides at speed_min for 13 s of the 16 s
/// respacing, its slot error reaching 0.33 m and 10.5° before it converges
/// again (75 s), while coverage never breaks. Halving the rate doubles the
/// time the ring is uneven; a world with room in its window can go faster.
pub const RESPACE_RATE_DEG_S: f64 = 3.0;

pub(super) fn resolve_failure_policy(c: &Checker<'_>, f: &schema::FormationSection) -> Result<(FailurePolicy, f64)> {
    let policy = match f.on_failure.as_ref().map(|p| (p.get_ref().as_str(), p.span())) {
        None | Some(("hold", _)) => FailurePolicy::Hold,
        Some(("respace", _)) => FailurePolicy::Respace,
        Some((other, span)) => {
            return Err(c.fail(
                span,
                "formation.on_failure",
                format!("expected \"hold\" or \"respace\", got \"{other}\""),
            ));
        }
    };
    let rate =
        c.or(f.respace_rate_deg_s.as_ref(), RESPACE_RATE_DEG_S, |v| c.positive(v, "formation.respace_rate_deg_s"))?;
    Ok((policy, deg(rate)))
}
