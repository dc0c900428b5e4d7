//! The evading target's decisions, once per step: at the state the step
//! starts in, [`Evasion::turn_rate`] from the robots' true positions, the
//! wander angle an Ornstein–Uhlenbeck walk drawn from the world's seed
//! (σ from `[target]`, relaxing over 5 s), steered into the shared
//! [`LiveTrack`] that everyone reads the target from.

use crate::formation::LiveTrack;
use crate::geometry::Vec2;
use crate::rng::Rng;
use crate::surveillance::evasion::Evasion;

/// s: how fast the wander angle forgets itself.
const WANDER_RELAX: f64 = 5.0;
/// rad: the wander angle's bound.
const WANDER_MAX: f64 = std::f64::consts::FRAC_PI_2;

/// The evader of one run (see the module docs).
#[derive(Debug, Clone)]
pub struct Evader {
    rule: Evasion,
    track: LiveTrack,
    rng: Rng,
    wander: f64,
    /// s, the step.
    dt: f64,
}

impl Evader {
    /// The evader steering `track` by `rule`, for steps of `dt` s, its
    /// wander drawn from `seed`.
    #[must_use]
    pub fn new(rule: Evasion, track: LiveTrack, seed: u64, dt: f64) -> Self {
        Self { rule, track, rng: crate::rng::agent_stream(seed, EVADER_SALT, 0), wander: 0.0, dt }
    }

    /// Decides the step from `time` (s) among robots at `robots`.
    pub fn decide(&mut self, time: f64, robots: impl Iterator<Item = Vec2>) {
        let kick = self.rule.wander * self.dt.sqrt() * self.rng.normal();
        self.wander = (self.wander * (1.0 - self.dt / WANDER_RELAX) + kick).clamp(-WANDER_MAX, WANDER_MAX);
        let now = self.track.at(time);
        let turn_rate = self.rule.turn_rate(now.position, now.heading, robots, self.wander);
        self.track.steer(time, turn_rate);
    }
}

/// Salt of the evader's random stream (apart from every agent's).
const EVADER_SALT: u64 = 0x65_7661_6465;
