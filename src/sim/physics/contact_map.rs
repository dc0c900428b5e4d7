//! What each agent touches after a step, from one pass over the engine's
//! contact pairs (asking the engine agent by agent costs a graph look-up
//! each time, for every agent, every step):
//!
//! - which agents the engine lists near an obstacle or the target (their
//!   ideal grip is held clear of it, `read_back`);
//! - which are in active contact with another agent (the engine's
//!   resolution of that contact stands);
//! - the agent pairs it lists, which the read-back holds apart;
//! - the direction out of every agent an agent touches (contacts within
//!   [`TOUCHING_DISTANCE`]), along which its drive must not push it in
//!   (`actuation`): two drives pressing on into a contact the solver
//!   resolves only softly at a long step overlap by centimetres. (Against
//!   an obstacle or the target the read-back holds the agent clear, and the
//!   tyre's push into them is the wall's to resist, as it is.)
//!
//! Built after every engine step, before the read-back; nothing moves the
//! bodies' contacts until the next step.

use super::bodies::agent_index;
use crate::geometry::Vec2;
use rapier2d_f64::prelude::*;

/// m: a contact point this close (or overlapping) is touching.
const TOUCHING_DISTANCE: f64 = 1e-3;

/// What each agent touches now, by agent index (reused step to step).
#[derive(Default)]
pub(super) struct ContactMap {
    near_fixed: Vec<bool>,
    touches_agent: Vec<bool>,
    /// (i, j), i < j: agent pairs the engine lists (within its margin).
    agent_pairs: Vec<(u32, u32)>,
    /// (agent, direction out of the agent it touches), by agent.
    touching: Vec<(u32, Vec2)>,
}

impl ContactMap {
    /// The map of `agents` agents from the engine's pairs now.
    pub fn update(&mut self, narrow_phase: &NarrowPhase, colliders: &ColliderSet, agents: usize) {
        self.near_fixed.clear();
        self.near_fixed.resize(agents, false);
        self.touches_agent.clear();
        self.touches_agent.resize(agents, false);
        self.agent_pairs.clear();
        self.touching.clear();
        let agent = |h: ColliderHandle| colliders.get(h).and_then(|c| agent_index(c.user_data)).filter(|&i| i < agents);
        for pair in narrow_phase.contact_pairs() {
            let (a, b) = (agent(pair.collider1), agent(pair.collider2));
            match (a, b) {
                (Some(i), Some(j)) => {
                    self.agent_pairs.push((i.min(j) as u32, i.max(j) as u32));
                    if pair.has_any_active_contact() {
                        self.touches_agent[i] = true;
                        self.touches_agent[j] = true;
                    }
                    for m in pair.manifolds() {
                        if m.data.solver_contacts.iter().any(|c| c.dist <= TOUCHING_DISTANCE) {
                            // The normal points from the pair's first collider to its second.
                            let n = Vec2::new(m.data.normal.x, m.data.normal.y);
                            let (first, second) = if a == Some(i) { (i, j) } else { (j, i) };
                            self.touching.push((first as u32, -n));
                            self.touching.push((second as u32, n));
                        }
                    }
                }
                (Some(i), None) | (None, Some(i)) => self.near_fixed[i] = true,
                (None, None) => {}
            }
        }
        self.touching.sort_by_key(|&(i, _)| i);
    }

    /// Whether the engine lists agent `i` near an obstacle or the target.
    #[inline]
    pub fn near_fixed(&self, i: usize) -> bool {
        self.near_fixed.get(i).copied().unwrap_or(false)
    }

    /// Whether agent `i` is in active contact with another agent.
    #[inline]
    pub fn touches_agent(&self, i: usize) -> bool {
        self.touches_agent.get(i).copied().unwrap_or(false)
    }

    /// The agent pairs the engine lists, (i, j) with i < j.
    pub fn agent_pairs(&self) -> &[(u32, u32)] {
        &self.agent_pairs
    }

    /// The directions out of every agent agent `i` touches.
    pub fn touching(&self, i: usize) -> impl Iterator<Item = Vec2> + '_ {
        let i = i as u32;
        let start = self.touching.partition_point(|&(k, _)| k < i);
        self.touching[start..].iter().take_while(move |&&(k, _)| k == i).map(|&(_, n)| n)
    }
}
