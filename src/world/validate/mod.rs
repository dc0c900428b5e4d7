//! From the world file as written to a [`Scenario`]: every value checked
//! (finite, positive where physical, ordered where it is a range), units
//! converted (degrees to radians), defaults filled in, the ring laid out and
//! the initial poses drawn from the seed.
//!
//! [`resolve`] is the entry point; each table has a file of its own:
//!
//! | file | checks |
//! | --- | --- |
//! | `rules.rs` | the rules every number obeys ([`Rule`]) and the checker the tables share |
//! | `agent.rs` | `[agent]`: body, limits, drive, grip, noise, sensor |
//! | `controller.rs` | `[controller]`: gains, speed floor, grip, period and latency |
//! | `target.rs` | `[target]`: start, speed, turn rate, maneuvers |
//! | `formation.rs` | `[formation]`: leaders, path, slots or ring, failure policy |
//! | `navigation.rs` | `[navigation]`, `[scenario]`, `[initial] jitter`: a task of goals instead of a formation |
//! | `feasibility.rs` | eq. (10) when the agents ring a target |
//! | `initial.rs` | `[initial]`: poses given or drawn from the seed |
//! | `tracking.rs` | `[tracking]`: detections, model, prior, fusion |
//! | `communication.rs` | `[communication]`: the radio that carries the agents' estimates for `fusion = "ci"` |
//! | `obstacle.rs` | `[[obstacle]]`: boxes and circles |
//! | `safety.rs` | `[safety]`: the collision filter |
//! | `expect.rs` | `[expect]`: bounds on the summary |
//! | `events.rs` | `[[event]]`: failures, restores, joins |
//!
//! The first failing value is the error reported, so the order of the
//! checks is part of the output: `[world]` (duration, dt, seed,
//! settle_time, record_every), `[agent]`, `[controller]` (gains, then period
//! and latency), `[target]`, `[formation]` (leaders, slots or ring), eq. (10),
//! `[initial]`, `[tracking]`, `[communication]` — or, for a navigation task, `[navigation]` and
//! `[scenario]` with their starts — the number of obstacles, `[safety]`, each
//! obstacle, `[expect]`, the formation's `on_failure` and respace rate,
//! `[[event]]`; last the bounds on the whole run: commands in flight under
//! a latency, and agent-steps.
//!
//! The bounds themselves ([`MAX_AGENTS`], [`MAX_MAGNITUDE`], …) live in
//! `world/limits.rs` and are re-exported here.

mod agent;
mod communication;
mod controller;
mod events;
mod expect;
mod feasibility;
mod formation;
mod initial;
mod map;
mod navigation;
mod obstacle;
mod rules;
mod safety;
mod target;
mod tracking;

use toml::Spanned;

use self::agent::resolve_agent;
use self::communication::resolve_communication;
use self::controller::{resolve_controller, resolve_grip, resolve_timing};
use self::events::resolve_events;
use self::expect::resolve_expect;
use self::feasibility::check_feasible;
use self::formation::{resolve_failure_policy, resolve_formation};
use self::initial::resolve_formation_initial;
use self::navigation::resolve_navigation;
use self::obstacle::resolve_obstacle;
use self::rules::{Checker, Result};
use self::safety::resolve_safety;
use self::target::resolve_target;
use self::tracking::resolve_tracking;
use super::error::Source;
use super::scenario::Scenario;
use super::schema::WorldFile;

pub use self::communication::COMMUNICATION_DEFAULTS;
pub use self::formation::RESPACE_RATE_DEG_S;
pub use self::rules::Rule;
pub use self::safety::SAFETY_DEFAULTS;
pub use self::tracking::TRACKING_DEFAULTS;
pub use super::limits::{
    MAX_AGENT_STEPS, MAX_AGENTS, MAX_COMMANDS_IN_FLIGHT, MAX_MAGNITUDE, MAX_MANEUVERS, MAX_OBSTACLES, MAX_STEPS,
    MIN_FOV_DEG, MIN_POSITIVE,
};

/// Resolves a parsed world file into a scenario. With `late_settle`, a
/// `settle_time` beyond the duration is accepted (the duration came from the
/// command line).
pub fn resolve(file: &WorldFile, src: Source<'_>, late_settle: bool) -> Result<Scenario> {
    let c = Checker { src };
    let w = &file.world;
    let duration = c.positive(&w.duration, "world.duration")?;
    let dt = c.positive(&w.dt, "world.dt")?;
    if dt > duration {
        return Err(c.fail(w.dt.span(), "world.dt", format!("expected 0 < dt ≤ duration ({duration} s), got {dt}")));
    }
    if duration / dt > MAX_STEPS {
        return Err(c.fail(w.dt.span(), "world.dt", format!("expected at most 10⁸ steps, got {:.3e}", duration / dt)));
    }
    let seed = match &w.seed {
        Some(s) if *s.get_ref() < 0 => {
            return Err(c.fail(s.span(), "world.seed", format!("expected a whole number ≥ 0, got {}", s.get_ref())));
        }
        Some(s) => *s.get_ref() as u64,
        None => 0,
    };
    let settle_time = c.or(w.settle_time.as_ref(), 0.0, |v| {
        c.check(v, "world.settle_time", |x| x >= 0.0 && (late_settle || x <= duration), "0 ≤ settle_time ≤ duration")
    })?;
    let record_every = match &w.record_every {
        Some(k) if *k.get_ref() < 1 => {
            return Err(c.fail(
                k.span(),
                "world.record_every",
                format!("expected a whole number ≥ 1, got {}", k.get_ref()),
            ));
        }
        Some(k) => *k.get_ref() as usize,
        None => ((0.1 / dt).round() as usize).max(1),
    };

    let navigating = file.navigation.is_some() || file.scenario.is_some();
    // A navigation task drives to its goals and stops: V_min defaults to 0.
    let has_obstacles = !file.obstacle.is_empty() || file.map.is_some();
    let agent = resolve_agent(&c, &file.agent, if navigating { 0.0 } else { 1.0 }, has_obstacles)?;
    let law = resolve_controller(&c, &file.controller, agent.limits.speed_max)?;
    let grip = resolve_grip(&c, &file.controller)?;
    let (control_period_steps, control_latency_steps) = resolve_timing(&c, &file.controller, dt)?;
    let target = file.target.as_ref().map(|t| resolve_target(&c, t)).transpose()?;
    let (leaders, slots, ring, initial, navigation, on_failure, respace_rate, tracking, communication);
    match (&file.formation, navigating) {
        (Some(_), true) => {
            let span = file.navigation.as_ref().map(Spanned::span).or(file.scenario.as_ref().map(Spanned::span));
            return Err(c.fail(
                span.unwrap_or(0..0),
                if file.navigation.is_some() { "navigation" } else { "scenario" },
                "a world has a [formation] or a navigation task ([navigation], [scenario]), not both",
            ));
        }
        (None, false) => {
            return Err(c.fail(
                0..0,
                "formation",
                "expected a [formation] table (or [navigation] goals, or a [scenario])",
            ));
        }
        (Some(formation), false) => {
            (leaders, slots, ring) = resolve_formation(&c, formation, target.as_ref(), &agent)?;
            if let (Some(target), "target") = (&target, formation.get_ref().leader.get_ref().as_str()) {
                check_feasible(&c, file, target, &leaders, &slots, &agent)?;
            }
            initial = resolve_formation_initial(&c, file.initial.as_ref(), &leaders, &agent, &slots, seed)?;
            tracking = file
                .tracking
                .as_ref()
                .map(|t| resolve_tracking(&c, t, target.as_ref(), formation, dt, slots.len()))
                .transpose()?;
            let tracked = tracking.as_ref().zip(file.tracking.as_ref());
            communication = resolve_communication(&c, file.communication.as_ref(), tracked, dt)?;
            (on_failure, respace_rate) = resolve_failure_policy(&c, formation.get_ref())?;
            navigation = None;
        }
        (None, true) => {
            if let Some(t) = &file.tracking {
                return Err(c.fail(t.span(), "tracking", "[tracking] needs a [formation] riding on the target"));
            }
            if let Some(t) = &file.communication {
                return Err(c.fail(
                    t.span(),
                    "communication",
                    "[communication] carries estimates of a target: it needs a [formation] with [tracking]",
                ));
            }
            communication = None;
            let task = resolve_navigation(&c, file, &agent, seed)?;
            (leaders, slots, initial) = (task.leaders, task.slots, task.initial);
            (ring, tracking, navigation) = (None, None, Some(task.navigation));
            (on_failure, respace_rate) = (crate::world::scenario::FailurePolicy::Hold, RESPACE_RATE_DEG_S.to_radians());
        }
    }
    if let Some(o) = file.obstacle.get(MAX_OBSTACLES) {
        return Err(c.fail(
            o.span(),
            "obstacle",
            format!("expected at most {MAX_OBSTACLES} obstacles, got {}", file.obstacle.len()),
        ));
    }
    let safety = file.safety.as_ref().map(|s| resolve_safety(&c, s)).transpose()?.flatten();
    let obstacles: Vec<_> = file
        .obstacle
        .iter()
        .enumerate()
        .map(|(i, o)| resolve_obstacle(&c, o, i))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .chain(file.map.as_ref().map(|m| map::resolve_map(&c, m)).transpose()?.unwrap_or_default())
        .collect();
    let expect = file.expect.as_ref().map(|e| resolve_expect(&c, e)).transpose()?.unwrap_or_default();
    let events = resolve_events(&c, &file.event, duration, slots.len())?;
    // Bound the commands in flight under a latency: one per agent per tick.
    if control_latency_steps > 0 {
        let in_flight = (control_latency_steps / control_period_steps + 2) as f64 * slots.len() as f64;
        if in_flight > MAX_COMMANDS_IN_FLIGHT {
            let span = file.controller.latency.as_ref().map_or(0..0, Spanned::span);
            return Err(c.fail(
                span,
                "controller.latency",
                format!(
                    "a latency of {control_latency_steps} steps keeps {in_flight:.3e} commands in flight \
                     ({} agents), above {MAX_COMMANDS_IN_FLIGHT:e}: lengthen dt or the period, or shorten the latency",
                    slots.len()
                ),
            ));
        }
    }
    // Bound the work: agents × steps.
    let work = slots.len() as f64 * (duration / dt).round().max(1.0);
    if work > MAX_AGENT_STEPS {
        return Err(c.fail(
            w.duration.span(),
            "world.duration",
            format!(
                "expected at most {MAX_AGENT_STEPS:e} agent-steps, got {} agents × {} steps = {work:.3e} \
                 (about {:.0} min at 2 M agent-steps/s): shorten the run, lengthen dt or use fewer agents",
                slots.len(),
                (duration / dt).round(),
                work / 2e6 / 60.0
            ),
        ));
    }
    Ok(Scenario {
        name: w.name.clone().unwrap_or_else(|| {
            let stem = std::path::Path::new(src.file).file_stem().map(|s| s.to_string_lossy().into_owned());
            stem.filter(|s| !s.is_empty()).unwrap_or_else(|| src.file.to_owned())
        }),
        duration,
        dt,
        seed,
        settle_time,
        record_every,
        agent,
        law,
        grip,
        navigation,
        control_period_steps,
        control_latency_steps,
        target,
        tracking,
        communication,
        safety,
        leaders,
        slots,
        ring,
        initial,
        obstacles,
        events,
        on_failure,
        respace_rate,
        expect,
        mcap: file.output.as_ref().and_then(|o| o.get_ref().mcap.as_ref()).is_some_and(|m| *m.get_ref()),
    })
}
