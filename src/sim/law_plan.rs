//! The law's plan for the step about to be taken: every live agent's
//! command (eq. 5) and formation error (eq. 3) at the state just reached,
//! in one pass over the team, shared among the pool's threads above
//! [`PARALLEL_MIN_AGENTS`](super::parallel::PARALLEL_MIN_AGENTS).
//!
//! No agent's law reads another's state, so the pass is a map from each
//! agent to its own entry and gives the same bits on any number of
//! threads. The pipeline makes the plan once the leaders are known (the
//! end of its observing stages) and its law stage reads it; the kinematic
//! plant's metrics read the errors from it too, instead of evaluating
//! eq. (3) again. A plan is for one step and one team: a step that finds
//! it made for another, or for fewer agents, makes it afresh.

use super::agent_view::AgentView;
use super::parallel;
use super::ring::LiveRing;
use crate::formation::{Command, Law, LeaderState};
use crate::sim::timing::IDLE;

/// One agent's entry: the law's command before the limits, and its
/// formation error as the metrics keep it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Planned {
    pub wanted: Command,
    /// ‖r̃‖ − dᵢ (m) and e_θ (rad); exactly on VL1 (no error defined) the
    /// slot's whole distance, negated, and half a turn.
    pub error: (f64, f64),
}

impl Planned {
    /// A failed agent's entry: no law, no error.
    const NONE: Self = Self { wanted: IDLE, error: (0.0, 0.0) };
}

/// The plan for one step.
#[derive(Debug, Default)]
pub(crate) struct LawPlan {
    /// The step count the plan was made at (None: none made).
    step: Option<u64>,
    entries: Vec<Planned>,
}

impl LawPlan {
    /// Evaluates the law for every agent at `time` (s), the state after
    /// `step` steps, around `leaders.0`; or, when `leaders.1` holds each
    /// agent's own leaders (per-agent estimates), agent i's command around
    /// its own and its error around `leaders.0` (the true leaders).
    pub fn make<A: AgentView + Sync>(
        &mut self,
        law: &Law,
        ring: &LiveRing,
        leaders: (&LeaderState, &[LeaderState]),
        agents: &A,
        step: u64,
        time: f64,
    ) {
        let (common, own) = leaders;
        self.entries.resize(agents.agent_count(), Planned::NONE);
        parallel::fill(&mut self.entries, |i| {
            if !ring.lives(i) {
                return Planned::NONE;
            }
            let slot = ring.slot_or_built(i, time, agents.fixed_slot(i));
            let at = agents.law_state(i);
            let (wanted, error) = match own.get(i) {
                None => law.evaluate(&slot, &at, common),
                Some(own) => (law.evaluate(&slot, &at, own).0, law.error(&slot, &at, common)),
            };
            let error = error.map_or((-slot.distance, std::f64::consts::PI), |e| (e.distance, e.angle));
            Planned { wanted, error }
        });
        self.step = Some(step);
    }

    /// The plan, if it was made after `step` steps for `n` agents.
    #[must_use]
    pub fn for_step(&self, step: u64, n: usize) -> Option<&[Planned]> {
        (self.step == Some(step) && self.entries.len() == n).then_some(&self.entries[..])
    }
}
