//! `[[event]]`: what happens to agents during the run, in time order: an
//! agent fails, its sensor fails or comes back, a new agent joins. Each event
//! is checked against the agents as the events before it left them (alive,
//! sensor on), so an agent cannot fail twice and a joining one takes the
//! next index.

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::formation::AgentState;
use crate::world::limits::{MAX_AGENTS, MAX_MANEUVERS};
use crate::world::scenario::{Event, EventKind};
use crate::world::schema;

pub(super) fn resolve_events(
    c: &Checker<'_>,
    events: &[Spanned<schema::EventSection>],
    duration: f64,
    agents: usize,
) -> Result<Vec<Event>> {
    if let Some(e) = events.get(MAX_MANEUVERS) {
        return Err(c.fail(
            e.span(),
            "event",
            format!("expected at most {MAX_MANEUVERS} events, got {}", events.len()),
        ));
    }
    let mut out = Vec::with_capacity(events.len());
    // What each agent is now, as the events go: alive, and its sensor on.
    let mut alive = vec![true; agents];
    let mut seeing = vec![true; agents];
    let mut last = 0.0;
    for (i, spanned) in events.iter().enumerate() {
        let e = spanned.get_ref();
        let key = |k: &str| format!("event[{i}].{k}");
        let at = c.check(
            &e.at,
            &key("at"),
            |v| v > 0.0 && v >= last && v <= duration,
            &format!("a time > 0, not before the event before it ({last} s), within the run (≤ {duration} s)"),
        )?;
        last = at;
        let agent = |kind: &str| -> Result<usize> {
            let a = e
                .agent
                .as_ref()
                .ok_or_else(|| c.fail(spanned.span(), &key("agent"), format!("`{kind}` needs `agent = index`")))?;
            let index = *a.get_ref();
            if index < 0 || index as usize >= alive.len() {
                return Err(c.fail(
                    a.span(),
                    &key("agent"),
                    format!(
                        "expected an agent index in 0 … {} (agents by ring order, then joined ones), got {index}",
                        alive.len().saturating_sub(1)
                    ),
                ));
            }
            let index = index as usize;
            if !alive[index] {
                return Err(c.fail(a.span(), &key("agent"), format!("agent {index} has already failed")));
            }
            Ok(index)
        };
        let no_pose = |kind: &str| -> Result<()> {
            match &e.pose {
                Some(p) => {
                    Err(c.fail(p.span(), &key("pose"), format!("`{kind}` takes no pose (only agent_join does)")))
                }
                None => Ok(()),
            }
        };
        let kind = match e.kind.get_ref().as_str() {
            "agent_fail" => {
                no_pose("agent_fail")?;
                let a = agent("agent_fail")?;
                alive[a] = false;
                EventKind::AgentFail { agent: a }
            }
            "sensor_fail" => {
                no_pose("sensor_fail")?;
                let a = agent("sensor_fail")?;
                if !seeing[a] {
                    return Err(c.fail(e.kind.span(), &key("kind"), format!("agent {a}'s sensor has already failed")));
                }
                seeing[a] = false;
                EventKind::SensorFail { agent: a }
            }
            "sensor_restore" => {
                no_pose("sensor_restore")?;
                let a = agent("sensor_restore")?;
                if seeing[a] {
                    return Err(c.fail(e.kind.span(), &key("kind"), format!("agent {a}'s sensor has not failed")));
                }
                seeing[a] = true;
                EventKind::SensorRestore { agent: a }
            }
            "agent_join" => {
                if let Some(a) = &e.agent {
                    return Err(c.fail(
                        a.span(),
                        &key("agent"),
                        "a joining agent takes the next index: give no `agent`",
                    ));
                }
                let p = e.pose.as_ref().ok_or_else(|| {
                    c.fail(spanned.span(), &key("pose"), "`agent_join` needs `pose = { x, y, heading_deg, speed }`")
                })?;
                let pose = p.get_ref();
                let x = c.finite(&pose.x, &key("pose.x"))?;
                let y = c.finite(&pose.y, &key("pose.y"))?;
                let heading = deg(c.or(pose.heading_deg.as_ref(), 0.0, |v| c.finite(v, &key("pose.heading_deg")))?);
                let speed = c.or(pose.speed.as_ref(), 0.0, |v| c.finite(v, &key("pose.speed")))?;
                alive.push(true);
                seeing.push(true);
                if alive.len() > MAX_AGENTS {
                    return Err(c.fail(spanned.span(), "event", format!("expected at most {MAX_AGENTS} agents")));
                }
                EventKind::AgentJoin { pose: AgentState::new(x, y, heading, speed) }
            }
            other => {
                return Err(c.fail(
                    e.kind.span(),
                    &key("kind"),
                    format!("expected \"agent_fail\", \"sensor_fail\", \"sensor_restore\" or \"agent_join\", got \"{other}\""),
                ));
            }
        };
        out.push(Event { at, kind });
    }
    Ok(out)
}
