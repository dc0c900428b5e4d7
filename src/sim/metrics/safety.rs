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

use super::counts::share;

/// Verdict counts over live agent-steps.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SafetyFilterCounts {
    /// Agent-steps whose command the filter changed, all and settled.
    changed: u64,
    changed_settled: u64,
    /// Agent-steps with no feasible command.
    infeasible: u64,
    deadlocks: u64,
}

impl SafetyFilterCounts {
    /// Takes one live agent's verdict this step.
    pub fn agent(&mut self, verdict: u8, settled: bool) {
        self.changed += u64::from(verdict != 0);
        self.changed_settled += u64::from(verdict != 0 && settled);
        self.infeasible += u64::from(verdict == 2);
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

    /// `filter_deadlocks`.
    pub fn filter_deadlocks(&self) -> u64 {
        self.deadlocks
    }
}
