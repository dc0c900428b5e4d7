//! What the world's events (agents failing, joining) did to coverage.
//!
//! With events, the recorder keeps one bit per step, whether anyone saw the
//! target (bit k of word k/64), and measures each event from them when the
//! summary is asked for:
//!
//! | metric | kept as |
//! | --- | --- |
//! | `coverage_before`, `coverage_after` | share of steps with the target seen over the [`EVENT_WINDOW_S`] s before and after the event, clipped to the run |
//! | `recovered_after_s` | s from the event until coverage is unbroken for a whole ring revolution |
//!
//! Sample k (0-based) is the state at (k + 1)·dt; an event at time t acts
//! from sample k = t/dt − 1. `events` is null without events.

use serde::Serialize;

/// Seconds either side of an event over which its coverage is measured.
pub const EVENT_WINDOW_S: f64 = 30.0;

/// What an event did to coverage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventMetric {
    /// s
    pub time: f64,
    pub kind: &'static str,
    pub agent: Option<usize>,
    /// Share of steps with the target seen over the 30 s before and after
    /// the event (clipped to the run; null if the window is empty).
    pub coverage_before: Option<f64>,
    pub coverage_after: Option<f64>,
    /// s from the event until coverage is unbroken for a whole ring
    /// revolution (null if never, or if the run ends less than a
    /// revolution after coverage became whole again: it cannot be judged).
    pub recovered_after_s: Option<f64>,
}

/// The events and the per-step coverage bits they are measured from.
#[derive(Debug, Clone)]
pub(super) struct EventCoverage {
    /// Per step, whether anyone saw the target (bit k of word k/64), kept
    /// only when there are events to measure.
    covered_bits: Option<Vec<u64>>,
    /// The events (time s, kind, agent).
    events: Vec<(f64, &'static str, Option<usize>)>,
    /// One ring revolution, s.
    revolution: f64,
}

impl Default for EventCoverage {
    fn default() -> Self {
        Self { covered_bits: None, events: Vec::new(), revolution: 30.0 }
    }
}

impl EventCoverage {
    /// Measures `events` (time s, kind, agent); coverage counts as recovered
    /// once unbroken for `revolution` s.
    pub fn set(&mut self, events: Vec<(f64, &'static str, Option<usize>)>, revolution: f64) {
        if !events.is_empty() {
            self.covered_bits = Some(Vec::new());
        }
        self.events = events;
        self.revolution = revolution;
    }

    /// Takes whether anyone saw the target at the run's step number `step` (1-based).
    pub fn record(&mut self, covered: bool, step: u64) {
        if let Some(bits) = self.covered_bits.as_mut() {
            let k = (step - 1) as usize;
            if k / 64 >= bits.len() {
                bits.push(0);
            }
            bits[k / 64] |= u64::from(covered) << (k % 64);
        }
    }

    /// `events`, after `steps` steps of `dt` s: null without events; each
    /// event's metrics are null in a run without a target.
    pub fn metrics(&self, has_target: bool, steps: u64, dt: f64) -> Option<Vec<EventMetric>> {
        let bits = self.covered_bits.as_ref()?;
        let steps = steps as usize;
        let covered = |k: usize| bits[k / 64] >> (k % 64) & 1 == 1;
        let share = |from: usize, to: usize| {
            (to > from).then(|| (from..to).filter(|&k| covered(k)).count() as f64 / (to - from) as f64)
        };
        let window = (EVENT_WINDOW_S / dt).round() as usize;
        let revolution = ((self.revolution / dt).round() as usize).max(1);
        let metrics = self
            .events
            .iter()
            .map(|&(time, kind, agent)| {
                // Sample k (0-based) is the state at (k + 1)·dt; the event acts
                // from the sample at its time, k = t/dt − 1.
                let at = ((time / dt).round() as usize).saturating_sub(1).min(steps);
                let mut run = 0;
                let mut recovered = None;
                for k in at..steps {
                    run = if covered(k) { run + 1 } else { 0 };
                    if run >= revolution {
                        recovered = Some((k + 1 - revolution - at) as f64 * dt);
                        break;
                    }
                }
                EventMetric {
                    time,
                    kind,
                    agent,
                    coverage_before: share(at.saturating_sub(window), at).filter(|_| has_target),
                    coverage_after: share(at, (at + window).min(steps)).filter(|_| has_target),
                    recovered_after_s: recovered.filter(|_| has_target),
                }
            })
            .collect();
        Some(metrics)
    }
}
