//! The live ring under scripted events (`[[event]]`): which agents are
//! alive and which can see, each agent's slot over time, and the events
//! still to come. Both plants own one and apply its events at the first
//! step at or after their time, before the law reads the state.
//!
//! When the set of agents that can see changes, `on_failure = "respace"`
//! spreads the live, seeing agents evenly over the ring, keeping their
//! cyclic order ([`even_layout`]), each slot angle moving along a quintic
//! ramp at most `respace_rate_deg_s` fast ([`AngleRamp`]); explicit `slots`
//! layouts respace the same way, in α, each at its own d. A blind agent
//! (sensor failed) keeps its slot. A failed agent leaves the formation:
//! its actuators stop and it coasts, braking by rolling resistance
//! ([`coast`](crate::sim::coast)). With `hold` the survivors keep their
//! slots and a newcomer takes the middle of the widest gap.

use crate::formation::respace::{AngleRamp, even_layout, widest_gap_middle};
use crate::formation::{LeaderState, Slot};
use crate::geometry::{Vec2, wrap_angle};
use crate::world::{Event, EventKind, FailurePolicy};

/// The live ring: slots over time, who is alive and who can see.
#[derive(Debug, Clone)]
pub struct LiveRing {
    policy: FailurePolicy,
    /// rad/s
    rate: f64,
    distance: Vec<f64>,
    ramps: Vec<AngleRamp>,
    alive: Vec<bool>,
    sensor: Vec<bool>,
    events: Vec<Event>,
    next: usize,
    /// Nothing ever happened: every slot is fixed as built.
    still: bool,
    /// The agents that can see changed in this step's events.
    dirty: bool,
}

impl LiveRing {
    /// The ring of `slots`, with `events` to come.
    #[must_use]
    pub fn new(slots: &[Slot], events: Vec<Event>, policy: FailurePolicy, rate: f64) -> Self {
        Self {
            policy,
            rate,
            distance: slots.iter().map(|s| s.distance).collect(),
            ramps: slots.iter().map(|s| AngleRamp::fixed(s.alpha)).collect(),
            alive: vec![true; slots.len()],
            sensor: vec![true; slots.len()],
            events,
            next: 0,
            still: true,
            dirty: false,
        }
    }

    /// A ring without events.
    #[must_use]
    pub fn fixed(slots: &[Slot]) -> Self {
        Self::new(slots, Vec::new(), FailurePolicy::Hold, 1.0)
    }

    /// Agent `i`'s slot at `t` (s), moving while it respaces.
    #[must_use]
    pub fn slot(&self, i: usize, t: f64) -> Slot {
        let (alpha, rate, accel) = self.ramps[i].at(t);
        Slot::moving(self.distance[i], alpha, rate, accel)
    }

    /// Agent `i`'s slot at `t` (s): `built` (its slot as built or as it
    /// joined) while nothing has happened, else [`slot`](Self::slot).
    #[must_use]
    #[inline]
    pub fn slot_or_built(&self, i: usize, t: f64, built: Slot) -> Slot {
        if self.still { built } else { self.slot(i, t) }
    }

    /// Whether nothing has happened yet (every slot fixed as built).
    #[must_use]
    pub fn is_still(&self) -> bool {
        self.still
    }

    #[must_use]
    pub fn alive(&self, i: usize) -> bool {
        self.alive[i]
    }

    /// Whether agent `i` is alive, for any agent of the plant: every agent
    /// is until something has happened (a still ring may hold none).
    #[must_use]
    pub fn lives(&self, i: usize) -> bool {
        self.still || self.alive[i]
    }

    /// Alive and its sensor working.
    #[must_use]
    pub fn can_see(&self, i: usize) -> bool {
        self.alive[i] && self.sensor[i]
    }

    /// [`can_see`](Self::can_see) for any agent of the plant: an agent the
    /// ring does not hold (a plant built without one) can.
    #[must_use]
    pub fn sensor_works(&self, i: usize) -> bool {
        i >= self.len() || self.can_see(i)
    }

    /// Who is alive, by agent index.
    #[must_use]
    pub fn alive_mask(&self) -> &[bool] {
        &self.alive
    }

    /// The next event, if it is due at a step at `t` (s) of `dt`: the first
    /// step at or after its time (to half a step).
    #[must_use]
    pub fn due(&self, t: f64, dt: f64) -> Option<Event> {
        self.events.get(self.next).copied().filter(|e| e.at <= t + 0.5 * dt)
    }

    /// Marks the next event applied; the plant has done its part (a failed
    /// agent's actuators, a joiner's body) and this updates the ring at
    /// `t`, the joiner at `joiner` (its position, with the leaders now).
    /// Call [`settle`](Self::settle) once the step's events are all applied.
    pub fn apply(&mut self, event: &Event, t: f64, leaders: &LeaderState, joiner: Option<Vec2>) {
        self.next += 1;
        self.still = false;
        let changed = match event.kind {
            EventKind::AgentFail { agent } => {
                let was = self.can_see(agent);
                self.alive[agent] = false;
                was
            }
            EventKind::SensorFail { agent } => {
                let was = self.can_see(agent);
                self.sensor[agent] = false;
                // A blind agent keeps its slot: a slot moving now comes to rest.
                self.freeze(agent, t);
                was
            }
            EventKind::SensorRestore { agent } => {
                !std::mem::replace(&mut self.sensor[agent], true) && self.alive[agent]
            }
            EventKind::AgentJoin { .. } => {
                let live: Vec<usize> = (0..self.alive.len()).filter(|&i| self.alive[i]).collect();
                // The live agents' mean distance (a ring's d; an explicit layout's average).
                let distance = if live.is_empty() {
                    self.distance.first().copied().unwrap_or(1.0)
                } else {
                    live.iter().map(|&i| self.distance[i]).sum::<f64>() / live.len() as f64
                };
                let alpha = match (self.policy, joiner) {
                    // Its own bearing in frame B: the respacing then moves it least.
                    (FailurePolicy::Respace, Some(p)) => {
                        let r = p - leaders.first.position;
                        wrap_angle(r.y.atan2(r.x) - leaders.frame_angle())
                    }
                    // Held: the middle of the widest gap between the live
                    // agents' slots (blind ones keep theirs too).
                    _ => widest_gap_middle(&live.iter().map(|&i| self.ramps[i].at(t).0).collect::<Vec<_>>()),
                };
                self.distance.push(distance);
                self.ramps.push(AngleRamp::fixed(alpha));
                self.alive.push(true);
                self.sensor.push(true);
                true
            }
        };
        self.dirty |= changed && self.policy == FailurePolicy::Respace;
    }

    /// After a step's events: respaces once if the agents that can see changed.
    pub fn settle(&mut self, t: f64) {
        if std::mem::take(&mut self.dirty) {
            self.respace(t);
        }
    }

    /// Brings agent `i`'s slot to rest near where it is, if it is moving.
    fn freeze(&mut self, i: usize, t: f64) {
        let (alpha, rate, accel) = self.ramps[i].at(t);
        if rate != 0.0 || accel != 0.0 {
            // To rest about as far on as it would go slowing down evenly.
            let stop = (2.0 * rate.abs() / self.rate).max(1.0);
            self.ramps[i] = AngleRamp::to(t, (alpha, rate, accel), 0.5 * rate * stop, self.rate);
        }
    }

    /// Spreads the live, seeing agents evenly, from where their slots are now.
    fn respace(&mut self, t: f64) {
        let who: Vec<usize> = (0..self.alive.len()).filter(|&i| self.can_see(i)).collect();
        let now: Vec<(f64, f64, f64)> = who.iter().map(|&i| self.ramps[i].at(t)).collect();
        let moves = even_layout(&now.iter().map(|s| s.0).collect::<Vec<_>>());
        for ((&i, state), delta) in who.iter().zip(&now).zip(moves) {
            self.ramps[i] = AngleRamp::to(t, *state, delta, self.rate);
        }
    }

    /// Adds a fixed slot for an agent added while building.
    pub fn push_fixed(&mut self, slot: Slot) {
        self.distance.push(slot.distance);
        self.ramps.push(AngleRamp::fixed(slot.alpha));
        self.alive.push(true);
        self.sensor.push(true);
    }

    /// Number of agents (joined ones included).
    #[must_use]
    pub fn len(&self) -> usize {
        self.alive.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.alive.is_empty()
    }
}
