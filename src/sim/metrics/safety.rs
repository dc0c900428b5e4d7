//! What the safety filter did to the commands, from its verdict per agent
//! and step (0 left alone, 1 changed, 2 no feasible command).
//!
//! | metric | kept as |
//! | --- | --- |
//! | `filter_active`, `filter_active_settled` | agent-steps whose command the filter changed / agent-steps, over the run and over settled steps |
//! | `filter_infeasible` | agent-steps with no command meeting every barrier: the braking fallback |
//! | `filter_deadlocks` | deadlocks detected and broken by a detour |
//!
//! All four are null without `[safety]`: the recorder keeps these counts
//! from the first view that carries verdicts.

use serde::Serialize;

use super::counts::share;

/// Where the filter first found an agent with no feasible command: the
/// time (s), the agent, and where it was (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InfeasibleAt {
    pub time: f64,
    pub agent: usize,
    pub x: f64,
    pub y: f64,
}

/// Verdict counts over live agent-steps.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SafetyFilterCounts {
    /// Agent-steps whose command the filter changed, all and settled.
    changed: u64,
    changed_settled: u64,
    /// Agent-steps with no feasible command.
    infeasible: u64,
    first_infeasible: Option<InfeasibleAt>,
    deadlocks: u64,
}

impl SafetyFilterCounts {
    /// Takes one live agent's verdict this step; `at` says where it is.
    pub fn agent(&mut self, verdict: u8, settled: bool, at: impl FnOnce() -> InfeasibleAt) {
        self.changed += u64::from(verdict != 0);
        self.changed_settled += u64::from(verdict != 0 && settled);
        if verdict == 2 {
            self.infeasible += 1;
            self.first_infeasible.get_or_insert_with(at);
        }
    }

    /// Takes the deadlocks detected this step.
    pub fn step(&mut self, deadlocks_started: u64) {
        self.deadlocks += deadlocks_started;
    }

    /// `filter_active`, over `agent_steps` live agent-steps.
    pub fn filter_active(&self, agent_steps: u64) -> Option<f64> {
        share(self.changed, agent_steps)
    }

    /// `filter_active_settled`, over `settled_agent_steps` live agent-steps.
    pub fn filter_active_settled(&self, settled_agent_steps: u64) -> Option<f64> {
        share(self.changed_settled, settled_agent_steps)
    }

    /// `filter_infeasible`.
    pub fn filter_infeasible(&self) -> u64 {
        self.infeasible
    }

    /// Where the first agent-step of `filter_infeasible` was.
    pub fn first_infeasible(&self) -> Option<InfeasibleAt> {
        self.first_infeasible
    }

    /// `filter_deadlocks`.
    pub fn filter_deadlocks(&self) -> u64 {
        self.deadlocks
    }
}
