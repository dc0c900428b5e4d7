//! Deadlocks: two agents (or an agent and an obstacle) whose barriers hold
//! each other still while the law drives them on.
//!
//! With V_min > 0 an agent cannot stand still, and the barrier's braking
//! fallback turns it away, so the pair slides past. With V_min = 0 they can
//! stop face to face at the margin: there u = 0 meets every constraint
//! (nothing closes), ω changes nothing (a stopped agent's r̈ does not
//! depend on it), and the law, pointing each at a slot behind the other,
//! asks for neither. That is a deadlock, and the filter detects it: an agent
//! is *blocked* when the filter cut its command, it moves slower than
//! [`BLOCKED_SPEED`], and the law asks for more acceleration than it got.
//! Blocked for [`BLOCKED_TIME`], it takes a detour for [`DETOUR_TIME`]: its
//! nominal turn rate becomes half its limit to the right, the law's u kept
//! (the filter still applies, so the detour is as safe as anything else).
//! Both agents of a head-on pair turn right and pass each other on the
//! left, as road traffic does.
//!
//! A deadlock can also move: an agent held by the filter behind another,
//! both rolling on with the formation, never slows below
//! [`BLOCKED_SPEED`]. So the watch also judges progress on the law's own
//! task (the distance to its slot point, or to its goal): an agent the
//! filter keeps changing that has not come [`PROGRESS`] closer over
//! [`PROGRESS_WINDOW`], and is not there yet, is deadlocked too.

use super::filter::{Decision, Verdict};

/// m/s: slower than this, an agent held by the filter is blocked.
pub const BLOCKED_SPEED: f64 = 0.05;
/// s blocked before it counts as a deadlock.
pub const BLOCKED_TIME: f64 = 1.0;
/// s of detour once detected.
pub const DETOUR_TIME: f64 = 2.0;
/// m/s²: the law must ask for this much more u than it got.
const HELD_BACK: f64 = 1e-3;
/// s of filtering without progress before it counts as a deadlock.
pub const PROGRESS_WINDOW: f64 = 4.0;
/// m the agent must come closer to its slot or goal within the window.
pub const PROGRESS: f64 = 0.1;
/// m from its slot or goal within which an agent is not held back.
pub const THERE: f64 = 0.3;

/// One agent's deadlock watch.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Watch {
    blocked_since: Option<f64>,
    detour_until: f64,
    /// Since when the filter has held it without progress, and how far it
    /// was from its slot or goal then (s, m).
    stalled_since: Option<(f64, f64)>,
}

impl Watch {
    /// Whether the agent is on a detour at `time` (s).
    #[must_use]
    pub fn detouring(&self, time: f64) -> bool {
        time < self.detour_until
    }

    /// Takes the filter's `decision` at `time` (s) for an agent at `speed`
    /// whose law asked for `law_accel` (m/s², clamped to its limits); true
    /// when a deadlock is detected now (a detour starts).
    /// `to_go` is its distance to its slot point or goal (m).
    pub fn observe(&mut self, time: f64, speed: f64, law_accel: f64, decision: &Decision, to_go: f64) -> bool {
        if self.detouring(time) {
            (self.blocked_since, self.stalled_since) = (None, None);
            return false;
        }
        let filtered = decision.verdict != Verdict::Unchanged;
        // Held still.
        let held = filtered && speed.abs() < BLOCKED_SPEED && law_accel > decision.command[1] + HELD_BACK;
        let mut detected = false;
        if held {
            let since = *self.blocked_since.get_or_insert(time);
            detected = time - since >= BLOCKED_TIME - 1e-9;
        } else {
            self.blocked_since = None;
        }
        // Held from its task, moving or not.
        match self.stalled_since {
            _ if !filtered || to_go <= THERE || !to_go.is_finite() => self.stalled_since = None,
            None => self.stalled_since = Some((time, to_go)),
            Some((_, from)) if to_go < from - PROGRESS => self.stalled_since = Some((time, to_go)),
            Some((since, _)) => detected |= time - since >= PROGRESS_WINDOW - 1e-9,
        }
        if detected {
            (self.blocked_since, self.stalled_since) = (None, None);
            self.detour_until = time + DETOUR_TIME;
        }
        detected
    }
}

/// The nominal command on a detour: half the turn-rate limit to the right
/// (1 rad/s without a limit), the law's u.
#[must_use]
pub fn detour(law: [f64; 2], turn_rate_max: f64) -> [f64; 2] {
    let turn = if turn_rate_max.is_finite() { 0.5 * turn_rate_max } else { 1.0 };
    [-turn, law[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_held_still_starts_a_detour_and_moving_resets_it() {
        let held = Decision { command: [0.0, 0.0], verdict: Verdict::Filtered };
        let mut w = Watch::default();
        let dt = 0.01;
        let mut detected = None;
        for k in 0..200 {
            let t = f64::from(k) * dt;
            if w.observe(t, 0.0, 1.0, &held, 0.0) {
                detected = Some(t);
                break;
            }
        }
        assert!((detected.unwrap() - BLOCKED_TIME).abs() < 1e-9);
        assert!(w.detouring(1.5) && !w.detouring(1.0 + DETOUR_TIME));
        // Moving, or given what the law asked: never blocked.
        let mut w = Watch::default();
        assert!((0..300).all(|k| !w.observe(f64::from(k) * dt, 0.5, 1.0, &held, 0.0)));
        assert!((0..300).all(|k| !w.observe(f64::from(k) * dt, 0.0, 0.0, &held, 0.0)));
        let free = Decision { command: [0.0, 0.0], verdict: Verdict::Unchanged };
        assert!((0..300).all(|k| !w.observe(f64::from(k) * dt, 0.0, 1.0, &free, 5.0)));
        assert_eq!(detour([0.3, 2.0], 3.0), [-1.5, 2.0]);
    }

    #[test]
    fn a_moving_agent_held_from_its_slot_is_a_deadlock_too() {
        let held = Decision { command: [0.0, 0.2], verdict: Verdict::Filtered };
        let dt = 0.01;
        // Rolling at 0.3 m/s, 0.655 m from its slot, getting no closer.
        let mut w = Watch::default();
        let at = (0..1000).map(|k| f64::from(k) * dt).find(|&t| w.observe(t, 0.3, 0.5, &held, 0.655));
        assert!((at.unwrap() - PROGRESS_WINDOW).abs() < 1e-9, "{at:?}");
        // Closing on it by 5 cm/s: progress, never a deadlock.
        let mut w = Watch::default();
        assert!((0..1000).all(|k| {
            let t = f64::from(k) * dt;
            !w.observe(t, 0.3, 0.5, &held, 3.0 - 0.05 * t)
        }));
        // There already: not held back.
        let mut w = Watch::default();
        assert!((0..1000).all(|k| !w.observe(f64::from(k) * dt, 0.3, 0.5, &held, 0.2)));
    }
}
