//! Contacts and clearance between bodies.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `min_separation` | smallest distance between agent surfaces over the run, m (negative: overlap; null with one agent) |
//! | `contacts` | sum of the contact pairs that started each step (agent–agent, agent–obstacle, agent–target) |
//! | `near_pairs` | distinct agent pairs that came closer than the safety distance |
//!
//! The plant measures each step's separation, contacts and near pairs; this
//! keeps their extremum, sum and set. The set is the one part of the
//! metrics whose memory grows, and only with the pairs, not with the steps.

use std::collections::BTreeSet;

/// Running clearance and contact counts.
#[derive(Debug, Clone)]
pub(super) struct ClearanceMetrics {
    /// m; +∞ until two agents are seen.
    min_separation: f64,
    contacts: u64,
    near_pairs: BTreeSet<(u32, u32)>,
}

impl Default for ClearanceMetrics {
    fn default() -> Self {
        Self { min_separation: f64::INFINITY, contacts: 0, near_pairs: BTreeSet::new() }
    }
}

impl ClearanceMetrics {
    /// Takes one step's smallest separation (m), contacts started and near pairs.
    pub fn record(&mut self, min_separation: f64, contacts_started: u64, near_pairs: &[(u32, u32)]) {
        self.min_separation = self.min_separation.min(min_separation);
        self.contacts += contacts_started;
        self.near_pairs.extend(near_pairs.iter().copied());
    }

    /// `min_separation`.
    pub fn min_separation(&self) -> Option<f64> {
        self.min_separation.is_finite().then_some(self.min_separation)
    }

    /// `contacts`.
    pub fn contacts(&self) -> u64 {
        self.contacts
    }

    /// `near_pairs`.
    pub fn near_pairs(&self) -> u64 {
        self.near_pairs.len() as u64
    }
}
