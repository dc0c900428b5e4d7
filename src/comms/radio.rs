//! Broadcasts, drops and messages in flight (see the [module docs](super)).
//!
//! A broadcast is kept once, however many hear it; each message in flight
//! names its receiver and its broadcast. Both queues keep their room from
//! step to step, so a steady run allocates nothing once they have grown.

use std::collections::VecDeque;

use super::links::{Links, Topology};
use crate::geometry::Vec2;

/// The radio of `[communication]`, resolved to whole steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadioSpec {
    pub topology: Topology,
    /// Probability that a message is lost.
    pub drop: f64,
    /// Steps from broadcast to arrival.
    pub latency_steps: u64,
    /// Steps between an agent's broadcasts (≥ 1).
    pub period_steps: u64,
    /// Obstacles between two agents cut their link.
    pub line_of_sight: bool,
}

/// A message that arrives: who sent it, to whom, at which step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Delivery {
    pub sender: usize,
    pub receiver: usize,
    pub sent_at: u64,
}

/// The team's radio carrying payloads of type `T` (see the module docs).
#[derive(Debug, Clone)]
pub struct Radio<T> {
    spec: RadioSpec,
    seed: u64,
    links: Links,
    /// Broadcasts not yet heard by all their receivers: (step, sender, payload),
    /// the first being broadcast number `first_broadcast`.
    broadcasts: VecDeque<(u64, u32, T)>,
    first_broadcast: u64,
    /// Messages in flight: (arrival step, receiver, broadcast number), by arrival.
    in_flight: VecDeque<(u64, u32, u64)>,
    sent: u64,
    delivered: u64,
    /// Σ over broadcast steps of the share of live pairs linked, and how many.
    link_share_sum: f64,
    link_samples: u64,
}

impl<T> Radio<T> {
    /// A radio with `spec`, its drops drawn from the world's `seed`.
    #[must_use]
    pub fn new(spec: RadioSpec, seed: u64) -> Self {
        Self {
            spec,
            seed,
            links: Links::default(),
            broadcasts: VecDeque::new(),
            first_broadcast: 0,
            in_flight: VecDeque::new(),
            sent: 0,
            delivered: 0,
            link_share_sum: 0.0,
            link_samples: 0,
        }
    }

    #[must_use]
    pub fn spec(&self) -> &RadioSpec {
        &self.spec
    }

    /// Whether the agents broadcast at `step`.
    #[must_use]
    pub fn broadcasts_at(&self, step: u64) -> bool {
        step.is_multiple_of(self.spec.period_steps.max(1))
    }

    /// Step `step` for `n` agents at `position(i)`, the live ones
    /// (`alive(i)`): at a broadcast step, the links now and each live
    /// agent's broadcast of `payload(i)` to its links, less the drops.
    /// `blocked(a, b)`: something stands between two positions (used with
    /// line of sight only).
    pub fn broadcast(
        &mut self,
        step: u64,
        n: usize,
        position: impl Fn(usize) -> Vec2,
        alive: impl Fn(usize) -> bool,
        blocked: impl Fn(Vec2, Vec2) -> bool,
        payload: impl Fn(usize) -> T,
    ) {
        if !self.broadcasts_at(step) {
            return;
        }
        let sight = self.spec.line_of_sight;
        self.links.update(n, self.spec.topology, &position, &alive, |a, b| sight && blocked(a, b));
        let live = (0..n).filter(|&i| alive(i)).count();
        if live >= 2 {
            self.link_share_sum += self.links.directed() as f64 / (live * (live - 1)) as f64;
            self.link_samples += 1;
        }
        let arrival = step + self.spec.latency_steps;
        for sender in (0..n).filter(|&i| alive(i)) {
            let heard = self.links.of(sender);
            if heard.is_empty() {
                continue;
            }
            let number = self.first_broadcast + self.broadcasts.len() as u64;
            self.broadcasts.push_back((step, sender as u32, payload(sender)));
            for &receiver in heard {
                self.sent += 1;
                if !dropped(self.seed, sender, receiver as usize, step, self.spec.drop) {
                    self.in_flight.push_back((arrival, receiver, number));
                }
            }
        }
    }

    /// Hands every message arriving at `step` to `arrive(delivery, payload)`,
    /// in the order they were sent (by sender, then receiver).
    pub fn deliver(&mut self, step: u64, mut arrive: impl FnMut(Delivery, &T)) {
        while let Some(&(at, receiver, number)) = self.in_flight.front() {
            if at > step {
                break;
            }
            self.in_flight.pop_front();
            self.delivered += 1;
            let (sent_at, sender, payload) = &self.broadcasts[(number - self.first_broadcast) as usize];
            let delivery = Delivery { sender: *sender as usize, receiver: receiver as usize, sent_at: *sent_at };
            arrive(delivery, payload);
        }
        // Broadcasts no message in flight still names.
        let oldest = self.in_flight.front().map_or(self.first_broadcast + self.broadcasts.len() as u64, |m| m.2);
        while self.first_broadcast < oldest {
            self.broadcasts.pop_front();
            self.first_broadcast += 1;
        }
    }

    /// Messages sent so far (one per link of each broadcast).
    #[must_use]
    pub fn sent(&self) -> u64 {
        self.sent
    }

    /// Messages that have arrived so far.
    #[must_use]
    pub fn delivered(&self) -> u64 {
        self.delivered
    }

    /// The share of live agent pairs linked, averaged over the broadcast
    /// steps so far (None before one with two live agents).
    #[must_use]
    pub fn link_fraction(&self) -> Option<f64> {
        (self.link_samples > 0).then(|| self.link_share_sum / self.link_samples as f64)
    }

    /// The links at the last broadcast step.
    #[must_use]
    pub fn links(&self) -> &Links {
        &self.links
    }
}

/// Whether the message from `sender` to `receiver` at `step` is lost, with
/// probability `drop`: one draw from a counter-based stream keyed by the
/// world's `seed` and the three (SplitMix64's finaliser over each in turn),
/// so the same link at the same step has the same fate however many agents
/// there are and in whatever order they are visited.
#[must_use]
pub fn dropped(seed: u64, sender: usize, receiver: usize, step: u64, drop: f64) -> bool {
    if drop <= 0.0 {
        return false;
    }
    let mut h = mix(seed ^ 0x7261_6469_6F00_0000);
    h = mix(h ^ (sender as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    h = mix(h ^ (receiver as u64).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7));
    h = mix(h ^ step.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let unit = (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    unit < drop
}

/// SplitMix64's finaliser.
fn mix(z: u64) -> u64 {
    let z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    let z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(drop: f64, latency_steps: u64, period_steps: u64) -> RadioSpec {
        RadioSpec { topology: Topology::Complete, drop, latency_steps, period_steps, line_of_sight: false }
    }

    fn never(_: Vec2, _: Vec2) -> bool {
        false
    }

    #[test]
    fn delivered_over_sent_is_one_less_the_drop() {
        let drop = 0.3;
        let mut radio = Radio::new(spec(drop, 0, 1), 11);
        let n = 8;
        for step in 0..2_000 {
            radio.broadcast(step, n, |i| Vec2::new(i as f64, 0.0), |_| true, never, |i| i);
            radio.deliver(step, |d, &payload| assert_eq!(payload, d.sender));
        }
        let (sent, delivered) = (radio.sent() as f64, radio.delivered() as f64);
        assert_eq!(sent, 2_000.0 * 56.0);
        let share = delivered / sent;
        let standard_error = (drop * (1.0 - drop) / sent).sqrt();
        assert!((share - (1.0 - drop)).abs() < 3.0 * standard_error, "{share} against {}", 1.0 - drop);
        assert_eq!(radio.link_fraction(), Some(1.0));
    }

    #[test]
    fn latency_delays_by_exactly_its_steps_and_period_spaces_broadcasts() {
        let mut radio = Radio::new(spec(0.0, 7, 5), 1);
        let mut arrivals = Vec::new();
        for step in 0..40 {
            radio.broadcast(step, 3, |i| Vec2::new(i as f64, 0.0), |i| i != 2, never, |_| step);
            radio.deliver(step, |d, &payload| arrivals.push((step, d, payload)));
        }
        // Agents 0 and 1 hear each other; agent 2 is dead.
        assert!(!arrivals.is_empty());
        for (step, d, payload) in &arrivals {
            assert_eq!(*step, d.sent_at + 7);
            assert_eq!(*payload, d.sent_at);
            assert!(d.sent_at.is_multiple_of(5));
            assert!(d.receiver != 2 && d.sender != 2 && d.sender != d.receiver);
        }
        // Broadcasts at 0, 5, …, 30 arrive by step 39 (35 at 42 does not).
        assert_eq!(arrivals.len(), 7 * 2);
        assert_eq!(radio.sent(), 8 * 2);
    }

    #[test]
    fn a_links_fate_does_not_depend_on_the_team() {
        let fates: Vec<bool> = (0..1000).map(|s| dropped(5, 0, 1, s, 0.5)).collect();
        // The same draws whatever else is sent: they are functions of the link and step.
        assert_eq!(fates, (0..1000).map(|s| dropped(5, 0, 1, s, 0.5)).collect::<Vec<_>>());
        let lost = fates.iter().filter(|&&f| f).count();
        assert!((400..600).contains(&lost), "{lost}");
        assert_ne!(fates, (0..1000).map(|s| dropped(6, 0, 1, s, 0.5)).collect::<Vec<_>>());
        assert_ne!(fates, (0..1000).map(|s| dropped(5, 1, 0, s, 0.5)).collect::<Vec<_>>());
        // In a radio of 3 agents and one of 50, agent 0's messages to 1 share their fates.
        let heard = |n: usize| {
            let mut radio = Radio::new(spec(0.5, 0, 1), 5);
            let mut got = Vec::new();
            for step in 0..200 {
                radio.broadcast(step, n, |i| Vec2::new(i as f64, 0.0), |_| true, never, |_| ());
                radio.deliver(step, |d, _| {
                    if d.sender == 0 && d.receiver == 1 {
                        got.push(step);
                    }
                });
            }
            got
        };
        assert_eq!(heard(3), heard(50));
    }
}
