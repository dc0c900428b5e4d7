//! The go-to-goal law (`[navigation] law = "goal"`) as a [`Controller`]:
//! each agent to its slot point, its goal.

use super::{Controller, TeamView};
use crate::formation::Controls;
use crate::navigation::GoalLaw;

/// The go-to-goal law for every agent, as the pipeline evaluates it inline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalSeeking(pub GoalLaw);

impl Controller for GoalSeeking {
    fn commands(&mut self, view: &TeamView<'_>, out: &mut [Controls]) {
        for (i, out) in out.iter_mut().enumerate() {
            let a = &view.agents[i];
            let c = self.0.command(a.position, a.sin_cos, a.speed, view.slot_point(i));
            *out = Controls { turn_rate: c.turn_rate, accel: c.accel };
        }
    }
}
