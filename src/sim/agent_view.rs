//! What the law, a controller of the user's own and the safety filter
//! read of a plant's agents: each plant's agents implement [`AgentView`].

use super::noise::Errors;
use crate::formation::{HeadingVectorState, Slot};

/// What the law reads of a plant's agents.
pub(crate) trait AgentView {
    /// Number of agents.
    fn agent_count(&self) -> usize;

    /// Agent `i`'s slot as built (or as it joined).
    fn fixed_slot(&self, i: usize) -> Slot;

    /// Agent `i`'s true state as the law reads it.
    fn law_state(&self, i: usize) -> HeadingVectorState;

    /// Agent `i`'s state as it believes it, off by `errors`.
    fn believed_state(&self, i: usize, errors: &Errors) -> HeadingVectorState;

    /// Agent `i`'s true speed v, m/s.
    fn speed(&self, i: usize) -> f64;

    /// Agent `i`'s turn rate ω now, rad/s.
    fn turn_rate(&self, i: usize) -> f64;
}
