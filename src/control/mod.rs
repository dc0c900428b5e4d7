//! Controllers of your own in place of the paper's law: what a controller
//! may know of the team at one of its ticks ([`TeamView`]) and the trait it
//! implements ([`Controller`]): (ω, u) per agent out.
//!
//! A controller sits at stage 4 of the pipeline (`sim::pipeline`): it is
//! called once per controller tick (`[controller] period`) with the team's
//! view, and its commands then go through everything the law's do — the
//! limits over the hold, the period and latency, the safety filter, the
//! grip and the actuators — on both plants.
//!
//! | file | holds |
//! | --- | --- |
//! | `mod.rs` | [`Controller`], [`TeamView`] |
//! | [`paper`] | [`PaperLaw`]: the paper's law (eq. 5) as a controller |
//! | [`goal`] | [`GoalSeeking`]: the go-to-goal law as a controller |
//! | [`observation`] | a fixed-shape observation per agent and the team's reward, for learning code |
//! | [`nearest`] | each agent's k nearest live neighbours, by a grid |
//!
//! The pipeline runs the two built-in laws inline, fused with the error
//! the metrics keep (one evaluation serves both); [`PaperLaw`] and
//! [`GoalSeeking`] give the same commands bit for bit through this trait
//! (`tests/own_controller.rs` runs whole worlds both ways and compares
//! the files).

pub mod goal;
pub mod nearest;
pub mod observation;
pub mod paper;

pub use goal::GoalSeeking;
pub use paper::PaperLaw;

use crate::formation::{Controls, HeadingVectorState, LeaderState, PointState, Slot};
use crate::geometry::Vec2;

/// What a controller may know at one of its ticks. Agent i may use its own
/// reading `agents[i]`, the target as the team knows it, the leaders, its
/// slot, the clock, and the agents within `sensing_range` of it
/// ([`neighbours`](Self::neighbours)).
#[derive(Debug, Clone, Copy)]
pub struct TeamView<'a> {
    /// s
    pub time: f64,
    /// How long the commands will be held, s: the controller's period.
    pub hold: f64,
    /// What each agent reads of itself: the truth plus its own noise
    /// (`[agent] noise`).
    pub agents: &'a [HeadingVectorState],
    /// Each agent's turn rate ω now (rad/s), from its gyro.
    pub turn_rates: &'a [f64],
    /// Which agents are alive; a failed agent's command is not used.
    pub alive: &'a [bool],
    /// Each agent's slot in the leaders' frame (a navigation task's goal
    /// is its slot point: [`slot_point`](Self::slot_point)).
    pub slots: &'a [Slot],
    /// The virtual leaders now, from the target as the team knows it.
    pub leaders: &'a LeaderState,
    /// The target as the team knows it: the team's estimate with
    /// `[tracking]`, otherwise the truth; None without a target.
    pub target: Option<PointState>,
    /// m: how far an agent sees its neighbours (the sensor's far range,
    /// +∞ without a sensor).
    pub sensing_range: f64,
}

impl TeamView<'_> {
    /// Number of agents.
    #[must_use]
    pub fn len(&self) -> usize {
        self.agents.len()
    }

    /// Whether the team is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.agents.is_empty()
    }

    /// Agent `i`'s slot point now (its goal, in a navigation task), m.
    #[must_use]
    pub fn slot_point(&self, i: usize) -> Vec2 {
        self.slots[i].point(self.leaders).position
    }

    /// The live agents other than `i` within `sensing_range` of agent `i`
    /// (by what each reads of itself), in index order.
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let (p, r2) = (self.agents[i].position, self.sensing_range * self.sensing_range);
        (0..self.agents.len())
            .filter(move |&j| j != i && self.alive[j] && (self.agents[j].position - p).norm_squared() <= r2)
    }
}

/// A controller of the whole team: called at each controller tick with the
/// team's view, it writes one (ω rad/s, u m/s²) per agent into `out`
/// (`out.len() == view.len()`; a failed agent's entry is ignored). A
/// command that is not finite makes the state so: the run stops with
/// `RunError::Diverged`. The physics plant plans each step as soon as the
/// last has ended, so it calls the controller once at its start and once
/// after its final step too.
pub trait Controller: Send {
    fn commands(&mut self, view: &TeamView<'_>, out: &mut [Controls]);

    /// What summary.json's `controller` says drove the run.
    fn name(&self) -> &str {
        "rust"
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn commands(&mut self, view: &TeamView<'_>, out: &mut [Controls]) {
        (**self).commands(view, out);
    }

    fn name(&self) -> &str {
        (**self).name()
    }
}
