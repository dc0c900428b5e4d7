//! `[initial]`: the agents' first poses, given one per agent (`poses`),
//! drawn from the seed, uniformly in a `region` (by default 40 m × 40 m
//! around the leaders' start) with uniform headings, or each agent on its
//! slot point moving with it (`at_slots = true`, perturbed by `jitter`).

use std::f64::consts::PI;

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::formation::{AgentState, Leaders, Slot};
use crate::geometry::wrap_angle;
use crate::navigation::{Start, jitter as jitter_starts};
use crate::rng::Rng;
use crate::world::scenario::AgentSpec;
use crate::world::schema;

/// A formation's starts: on the slots (`at_slots`, with `jitter`), or as
/// [`resolve_initial`] places them.
pub(super) fn resolve_formation_initial(
    c: &Checker<'_>,
    initial: Option<&schema::InitialSection>,
    leaders: &Leaders,
    agent: &AgentSpec,
    slots: &[Slot],
    seed: u64,
) -> Result<Vec<AgentState>> {
    if let Some(i) = initial
        && let Some(at) = i.at_slots.as_ref().filter(|a| *a.get_ref())
    {
        if i.poses.is_some() || i.region.is_some() || i.speed.is_some() {
            return Err(c.fail(at.span(), "initial.at_slots", "the slots place the starts: give only `jitter`"));
        }
        return at_slots(c, i.jitter.as_ref().map(Spanned::get_ref), leaders, slots, seed);
    }
    if let Some(j) = initial.and_then(|i| i.jitter.as_ref()) {
        return Err(c.fail(
            j.span(),
            "initial.jitter",
            "jitter is for a navigation task's starts or `at_slots = true`",
        ));
    }
    resolve_initial(c, initial, leaders, agent, slots.len(), seed)
}

pub(super) fn resolve_initial(
    c: &Checker<'_>,
    initial: Option<&schema::InitialSection>,
    leaders: &Leaders,
    agent: &AgentSpec,
    count: usize,
    seed: u64,
) -> Result<Vec<AgentState>> {
    let default_speed = agent.limits.speed_min.max(0.0);
    let speed = match initial.and_then(|i| i.speed.as_ref()) {
        Some(v) => c.check(v, "initial.speed", |s| s >= 0.0, "a speed ≥ 0")?,
        None => default_speed,
    };
    if let Some(poses) = initial.and_then(|i| i.poses.as_ref()) {
        if initial.is_some_and(|i| i.region.is_some()) {
            return Err(c.fail(poses.span(), "initial.poses", "give either `poses` or `region`, not both"));
        }
        if poses.get_ref().len() != count {
            return Err(c.fail(
                poses.span(),
                "initial.poses",
                format!("expected one pose per agent ({count}), got {}", poses.get_ref().len()),
            ));
        }
        return poses
            .get_ref()
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p.get_ref();
                let key = |k: &str| format!("initial.poses[{i}].{k}");
                Ok(AgentState::new(
                    c.finite(&p.x, &key("x"))?,
                    c.finite(&p.y, &key("y"))?,
                    wrap_angle(deg(c.or(p.heading_deg.as_ref(), 0.0, |v| c.finite(v, &key("heading_deg")))?)),
                    c.or(p.speed.as_ref(), speed, |v| c.check(v, &key("speed"), |s| s >= 0.0, "a speed ≥ 0"))?,
                ))
            })
            .collect();
    }
    let start = leaders.path.at(0.0).position;
    let (xs, ys) = match initial.and_then(|i| i.region.as_ref()) {
        Some(r) => {
            let r = r.get_ref();
            let ordered = |v: &Spanned<[f64; 2]>, key: &str| -> Result<(f64, f64)> {
                let p = c.pair(v, key)?;
                if p.x < p.y {
                    Ok((p.x, p.y))
                } else {
                    Err(c.fail(v.span(), key, format!("expected [low, high] with low < high, got [{}, {}]", p.x, p.y)))
                }
            };
            (ordered(&r.x, "initial.region.x")?, ordered(&r.y, "initial.region.y")?)
        }
        None => ((start.x - 20.0, start.x + 20.0), (start.y - 20.0, start.y + 20.0)),
    };
    let mut rng = Rng::new(seed);
    Ok((0..count)
        .map(|_| {
            let x = rng.uniform(xs.0, xs.1);
            let y = rng.uniform(ys.0, ys.1);
            let heading = wrap_angle(rng.uniform(-PI, PI));
            AgentState::new(x, y, heading, speed)
        })
        .collect())
}

/// Every agent on its slot point at t = 0, heading along the point's
/// velocity at its speed (along the frame's axis, still, for a point at
/// rest), then perturbed by `jitter`'s seeded σ (position, heading).
fn at_slots(
    c: &Checker<'_>,
    jitter: Option<&schema::JitterSection>,
    leaders: &Leaders,
    slots: &[Slot],
    seed: u64,
) -> Result<Vec<AgentState>> {
    let now = leaders.at(0.0);
    let starts: Vec<Start> = slots
        .iter()
        .map(|slot| {
            let p = slot.point(&now);
            let heading = if p.velocity.norm() > 0.0 { p.velocity.y.atan2(p.velocity.x) } else { now.frame_angle() };
            Start { position: p.position, heading, goal: p.position }
        })
        .collect();
    let starts = match jitter {
        Some(g) => {
            let position = c.or(g.position.as_ref(), 0.0, |v| c.non_negative(v, "initial.jitter.position"))?;
            let heading = deg(c.or(g.heading_deg.as_ref(), 0.0, |v| c.non_negative(v, "initial.jitter.heading_deg"))?);
            jitter_starts(&starts, position, heading, seed)
        }
        None => starts,
    };
    Ok(slots
        .iter()
        .zip(&starts)
        .map(|(slot, s)| {
            let speed = slot.point(&now).velocity.norm();
            AgentState::new(s.position.x, s.position.y, wrap_angle(s.heading), speed)
        })
        .collect())
}
