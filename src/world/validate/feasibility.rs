//! Eq. (10), checked on the world: when the agents ring a target, every
//! slot's pair (V_t, φ̇d) must be feasible,
//!
//! (V_t − |φ̇|d)² ≥ V_min², (V_t + |φ̇|d)² ≤ V_max²,
//!
//! at the target's speed and at each maneuver's, and all of them in one
//! region (I or II, Fig. 4): the regions are disconnected, and the paper's
//! scheme stays in one. The regions themselves are
//! [`crate::surveillance::feasible`]'s.

use toml::Spanned;

use super::rules::{Checker, Result};
use crate::formation::{Leaders, Slot};
use crate::surveillance::SpeedLimits;
use crate::world::scenario::{AgentSpec, TargetSpec};
use crate::world::schema::WorldFile;

/// Eq. (10): every agent's ring speed must stay within [V_min, V_max] at
/// the target's speed before and after each maneuver.
pub(super) fn check_feasible(
    c: &Checker<'_>,
    file: &WorldFile,
    target: &TargetSpec,
    leaders: &Leaders,
    slots: &[Slot],
    agent: &AgentSpec,
) -> Result<()> {
    let limits = SpeedLimits::new(agent.limits.speed_min, agent.limits.speed_max).map_err(|e| {
        let span = file.agent.speed_min.as_ref().map_or(0..0, Spanned::span);
        c.fail(span, "agent.speed_min", e.to_string())
    })?;
    let target_section = file.target.as_ref().and_then(|t| t.speed.as_ref());
    // A recorded track: its slowest and fastest speeds, at its `track` key.
    let recorded = match &target.path {
        crate::formation::Path::Recorded(_) => {
            let (lo, hi) = target.speed_range();
            let span = file.target.as_ref().and_then(|t| t.track.as_ref()).map(Spanned::span);
            vec![(lo, "target.track".to_owned(), span.clone()), (hi, "target.track".to_owned(), span)]
        }
        _ => Vec::new(),
    };
    let scripted =
        recorded.is_empty().then(|| (target.speed, "target.speed".to_owned(), target_section.map(Spanned::span)));
    let speeds = scripted.into_iter().chain(recorded).chain(target.maneuvers.iter().enumerate().map(|(i, m)| {
        let span = file.target.as_ref().and_then(|t| t.maneuvers.get(i)).map(Spanned::span);
        (m.speed, format!("target.maneuvers[{i}].speed"), span)
    }));
    let mut case = None;
    for (v_t, key, span) in speeds {
        for slot in slots {
            let spin_d = leaders.spin * slot.distance;
            match limits.classify(v_t, spin_d) {
                Ok(this) if case.is_none_or(|c| c == this) => case = Some(this),
                Ok(this) => {
                    return Err(c.fail(
                        span.unwrap_or(0..0),
                        &key,
                        format!(
                            "(V_t, φ̇d) = ({v_t}, {spin_d}) is in region {this}, the run started in region {}; \
                             eq. (10)'s regions are disconnected and the paper's scheme stays in one",
                            case.map_or(String::new(), |c| c.to_string())
                        ),
                    ));
                }
                Err(why) => {
                    return Err(c.fail(
                        span.unwrap_or(0..0),
                        &key,
                        format!("(V_t, φ̇d) = ({v_t}, {spin_d}) is infeasible by eq. (10): {why}"),
                    ));
                }
            }
        }
    }
    Ok(())
}
