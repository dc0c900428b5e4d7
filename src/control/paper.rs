//! The paper's law (eq. 5) as a [`Controller`]: each agent's (ω, u) from
//! its own reading, its slot and the leaders only.

use super::{Controller, TeamView};
use crate::formation::{Controls, Law};

/// Eq. (5) for every agent, as the pipeline evaluates it inline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperLaw(pub Law);

impl Controller for PaperLaw {
    fn commands(&mut self, view: &TeamView<'_>, out: &mut [Controls]) {
        for (i, out) in out.iter_mut().enumerate() {
            let c = self.0.evaluate(&view.slots[i], &view.agents[i], view.leaders).0;
            *out = Controls { turn_rate: c.turn_rate, accel: c.accel };
        }
    }
}
