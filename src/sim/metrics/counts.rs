//! How much of a run the recorder has seen: the denominators that the
//! families of metrics share.
//!
//! A share is a count over one of these (`coverage` over steps, `saturation`
//! over agent-steps); a root-mean-square is a sum of squares over one of
//! them (`distance_error_rms` over settled agent-steps). An agent-step is one
//! live agent in one step: a failed agent counts in none.

/// The run's sizes so far.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RunCounts {
    /// Steps recorded.
    pub steps: u64,
    /// Agents in the last view.
    pub agents: usize,
    /// Live agent-steps.
    pub agent_steps: u64,
    /// Live agent-steps at t ≥ settle_time.
    pub settled_agent_steps: u64,
}

/// `part / whole`, or None (null) when `whole` is 0.
pub(super) fn share(part: u64, whole: u64) -> Option<f64> {
    (whole > 0).then(|| part as f64 / whole as f64)
}
