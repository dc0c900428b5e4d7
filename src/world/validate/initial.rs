//! `[initial]`: the agents' first poses, given one per agent (`poses`) or
//! drawn from the seed, uniformly in a `region` (by default 40 m × 40 m
//! around the leaders' start) with uniform headings.

use std::f64::consts::PI;

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::formation::{AgentState, Leaders};
use crate::geometry::wrap_angle;
use crate::rng::Rng;
use crate::world::scenario::AgentSpec;
use crate::world::schema;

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
