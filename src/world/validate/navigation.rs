//! `[navigation]`, `[scenario]` and `[initial] jitter`: a task of goals
//! instead of a formation. The goals become fixed slots around a fixed
//! pair of leaders placed clear of every goal (see `navigation`), so the
//! rest of the world resolves as for a formation.

use toml::Spanned;

use super::initial::resolve_initial;
use super::rules::{Checker, Result, deg};
use crate::formation::{AgentState, Leaders, Path, Slot};
use crate::geometry::Vec2;
use crate::navigation::{Start, antipodal, closest_pair, crossing, jitter};
use crate::world::limits::MAX_AGENTS;
use crate::world::scenario::{AgentSpec, Navigation};
use crate::world::schema;

/// Default arrival tolerance, m.
pub const TOLERANCE: f64 = 0.3;

/// The task's leaders, slots (one per goal), starts and navigation.
pub(super) struct Task {
    pub leaders: Leaders,
    pub slots: Vec<Slot>,
    pub initial: Vec<AgentState>,
    pub navigation: Navigation,
}

pub(super) fn resolve_navigation(
    c: &Checker<'_>,
    file: &schema::WorldFile,
    agent: &AgentSpec,
    seed: u64,
) -> Result<Task> {
    let default = schema::NavigationSection::default();
    let nav = file.navigation.as_ref().map_or(&default, Spanned::get_ref);
    let tolerance = c.or(nav.tolerance.as_ref(), TOLERANCE, |v| c.positive(v, "navigation.tolerance"))?;
    if let Some(law) = &nav.law
        && law.get_ref() != "goal"
    {
        return Err(c.fail(law.span(), "navigation.law", format!("expected \"goal\", got \"{}\"", law.get_ref())));
    }
    let initial = file.initial.as_ref();
    let starts: Vec<Start> = match (&file.scenario, &nav.goals) {
        (Some(_), Some(goals)) => {
            return Err(c.fail(goals.span(), "navigation.goals", "give `goals` or a [scenario], not both"));
        }
        (Some(s), None) => {
            if let Some(i) = initial
                && let Some(span) = i.poses.as_ref().map(Spanned::span).or_else(|| i.region.as_ref().map(Spanned::span))
            {
                return Err(c.fail(span, "initial", "the [scenario] places the starts: give only `jitter` or `speed`"));
            }
            generated(c, s, agent.radius)?
        }
        (None, Some(goals)) => {
            if goals.get_ref().is_empty() || goals.get_ref().len() > MAX_AGENTS {
                return Err(c.fail(
                    goals.span(),
                    "navigation.goals",
                    format!("expected 1 to {MAX_AGENTS} goals, one per agent, got {}", goals.get_ref().len()),
                ));
            }
            let goals: Vec<Vec2> = goals
                .get_ref()
                .iter()
                .enumerate()
                .map(|(i, g)| c.pair(g, &format!("navigation.goals[{i}]")))
                .collect::<Result<_>>()?;
            if initial.is_none_or(|i| i.poses.is_none() && i.region.is_none()) {
                let span = file.navigation.as_ref().map_or(0..0, Spanned::span);
                return Err(c.fail(
                    span,
                    "initial",
                    "goals need starts: [initial] poses (one per goal) or region, or a [scenario] instead",
                ));
            }
            // Starts as for a formation: a placeholder path at the goals' centre.
            let centre = goals.iter().sum::<Vec2>() / goals.len() as f64;
            let leaders = still_leaders(centre);
            let placed = resolve_initial(c, initial, &leaders, agent, goals.len(), seed)?;
            placed
                .iter()
                .zip(&goals)
                .map(|(z, g)| Start { position: Vec2::new(z.x, z.y), heading: z.heading, goal: *g })
                .collect()
        }
        (None, None) => {
            let span = file.navigation.as_ref().map_or(0..0, Spanned::span);
            return Err(c.fail(
                span,
                "navigation.goals",
                "missing key `navigation.goals` (or a [scenario] to make them)",
            ));
        }
    };
    let speed = match initial.and_then(|i| i.speed.as_ref()) {
        Some(v) => c.check(v, "initial.speed", |s| s >= 0.0, "a speed ≥ 0")?,
        None => 0.0,
    };
    if let Some(at) = initial.and_then(|i| i.at_slots.as_ref()) {
        return Err(c.fail(
            at.span(),
            "initial.at_slots",
            "a navigation task has goals, not slots: give poses or region",
        ));
    }
    let starts = match initial.and_then(|i| i.jitter.as_ref()) {
        Some(j) => {
            let g = j.get_ref();
            let position = c.or(g.position.as_ref(), 0.0, |v| c.non_negative(v, "initial.jitter.position"))?;
            let heading = deg(c.or(g.heading_deg.as_ref(), 0.0, |v| c.non_negative(v, "initial.jitter.heading_deg"))?);
            jitter(&starts, position, heading, seed)
        }
        None => starts,
    };
    // The leaders clear of every goal, so that each goal is a slot (d > 0).
    let centre = starts.iter().map(|s| s.goal).sum::<Vec2>() / starts.len() as f64;
    let reach = starts.iter().map(|s| (s.goal - centre).norm()).fold(0.0, f64::max);
    let leaders = still_leaders(centre - Vec2::new(reach + 1.0, 0.0));
    let origin = leaders.path.at(0.0).position;
    let slots = starts
        .iter()
        .map(|s| {
            let way = s.goal - origin;
            Slot::new(way.norm(), way.y.atan2(way.x))
        })
        .collect();
    let initial = starts.iter().map(|s| AgentState::new(s.position.x, s.position.y, s.heading, speed)).collect();
    let goals = starts.iter().map(|s| s.goal).collect();
    Ok(Task { leaders, slots, initial, navigation: Navigation { goals, tolerance } })
}

/// Leaders that stay at `at`, their frame along +x.
fn still_leaders(at: Vec2) -> Leaders {
    Leaders { path: Path::Line { start: at, velocity: Vec2::zeros() }, b1: 1.0, phase: 0.0, spin: 0.0 }
}

/// `[scenario]`'s starts and goals.
fn generated(c: &Checker<'_>, s: &Spanned<schema::ScenarioSection>, radius: f64) -> Result<Vec<Start>> {
    let g = s.get_ref();
    let agents = *g.agents.get_ref();
    if !(1..=MAX_AGENTS as i64).contains(&agents) {
        return Err(c.fail(
            g.agents.span(),
            "scenario.agents",
            format!("expected 1 to {MAX_AGENTS} agents, got {agents}"),
        ));
    }
    let agents = agents as usize;
    let (starts, key, size) = match g.kind.get_ref().as_str() {
        "antipodal" => {
            let r = c.required(g.radius.as_ref(), s.span(), "scenario.radius", "the circle the agents start on, m")?;
            let radius = c.positive(r, "scenario.radius")?;
            (antipodal(agents, radius), "scenario.radius", r.span())
        }
        "crossing" => {
            let w = c.required(g.width.as_ref(), s.span(), "scenario.width", "the side of the square they cross, m")?;
            let width = c.positive(w, "scenario.width")?;
            (crossing(agents, width), "scenario.width", w.span())
        }
        other => {
            return Err(c.fail(
                g.kind.span(),
                "scenario.kind",
                format!("expected \"antipodal\" or \"crossing\", got \"{other}\""),
            ));
        }
    };
    let closest = closest_pair(starts.iter().map(|s| s.position));
    if closest <= 2.0 * radius {
        return Err(c.fail(
            size,
            key,
            format!(
                "the starts overlap: centres {closest:.3} m apart, agents {} m across; make it larger",
                2.0 * radius
            ),
        ));
    }
    Ok(starts)
}
