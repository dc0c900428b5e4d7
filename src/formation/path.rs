//! Analytic paths of a moving point: the first virtual leader, or the target.
//!
//! Every path gives position, velocity and acceleration in closed form at
//! any time, so the law's feed-forward terms (ẍ_v1, ÿ_v1 in eq. 4) are
//! exact, not differenced.
//!
//! | kind | position at time t |
//! | --- | --- |
//! | [`Path::Line`] | p₀ + v·t |
//! | [`Path::Circle`] | c + R·(cos ψ, sin ψ), ψ = ψ₀ + (V/R)·t |
//! | [`Path::Unicycle`] | eq. (7) for the target: arcs of constant speed and turn rate, switched at timed maneuvers |
//! | [`Path::Recorded`] | a logged path: cubic Hermite segments through its samples ([`super::recorded`]) |
//! | [`Path::Live`] | a unicycle track its owner steers as the run goes: an evading target ([`super::live_track`]) |

use super::live_track::LiveTrack;
use super::recorded::RecordedTrack;
use crate::geometry::{Vec2, perp, unit};

/// Position, velocity and acceleration of a moving point at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// m
    pub position: Vec2,
    /// m/s
    pub velocity: Vec2,
    /// m/s²
    pub acceleration: Vec2,
    /// Direction of travel, rad (for a point at rest, the last one it had).
    pub heading: f64,
}

impl PointState {
    /// The turn rate of the motion, (v × a)/‖v‖² (rad/s; 0 at rest).
    #[must_use]
    pub fn turn_rate(&self) -> f64 {
        let speed = self.velocity.norm();
        if speed > 0.0 { crate::geometry::cross(self.velocity, self.acceleration) / (speed * speed) } else { 0.0 }
    }
}

/// A change of the target's speed and turn rate at a given time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maneuver {
    /// s
    pub at: f64,
    /// m/s
    pub speed: f64,
    /// rad/s
    pub turn_rate: f64,
}

/// One arc of a unicycle track: constant speed and turn rate from `start`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Arc {
    start: f64,
    position: Vec2,
    heading: f64,
    speed: f64,
    turn_rate: f64,
}

impl Arc {
    /// Eq. (7) integrated in closed form over τ = t − start.
    fn at(&self, t: f64) -> PointState {
        let tau = t - self.start;
        let half_turn = 0.5 * self.turn_rate * tau;
        // Chord of an arc: length V·τ·sinc(Δθ/2), along the mean heading θ₀ + Δθ/2.
        let chord = self.speed * tau * sinc(half_turn);
        let position = self.position + chord * unit(self.heading + half_turn);
        let heading = self.heading + 2.0 * half_turn;
        let direction = unit(heading);
        PointState {
            position,
            velocity: self.speed * direction,
            acceleration: self.speed * self.turn_rate * perp(direction),
            heading,
        }
    }
}

/// sin(z)/z, accurate near zero.
fn sinc(z: f64) -> f64 {
    if z.abs() < 1e-4 { 1.0 - z * z / 6.0 } else { z.sin() / z }
}

/// A unicycle moving with piecewise-constant speed and turn rate (eq. 7).
#[derive(Debug, Clone, PartialEq)]
pub struct UnicycleTrack {
    arcs: Vec<Arc>,
}

impl UnicycleTrack {
    /// Starts at `position` with `heading` (rad), `speed` (m/s) and
    /// `turn_rate` (rad/s); each maneuver switches speed and turn rate at its
    /// time. Maneuvers are taken in time order; those before t = 0 are ignored.
    #[must_use]
    pub fn new(position: Vec2, heading: f64, speed: f64, turn_rate: f64, maneuvers: &[Maneuver]) -> Self {
        let mut sorted: Vec<Maneuver> = maneuvers.iter().copied().filter(|m| m.at > 0.0).collect();
        sorted.sort_by(|a, b| a.at.total_cmp(&b.at));
        let mut arcs = vec![Arc { start: 0.0, position, heading, speed, turn_rate }];
        for m in sorted {
            let last = arcs[arcs.len() - 1];
            let end = last.at(m.at);
            arcs.push(Arc {
                start: m.at,
                position: end.position,
                heading: end.heading,
                speed: m.speed,
                turn_rate: m.turn_rate,
            });
        }
        Self { arcs }
    }

    /// State at time `t` (s); before t = 0 the first arc is extended backwards.
    #[must_use]
    pub fn at(&self, t: f64) -> PointState {
        let index = self.arcs.partition_point(|arc| arc.start <= t).max(1) - 1;
        self.arcs[index].at(t)
    }

    /// From time `at` on (s, no earlier than the last arc's start), moves at
    /// `speed` (m/s) turning at `turn_rate` (rad/s): a maneuver decided as
    /// the track goes. At the last arc's own start it replaces that arc.
    pub fn steer(&mut self, at: f64, speed: f64, turn_rate: f64) {
        let last = self.arcs[self.arcs.len() - 1];
        if at <= last.start {
            let index = self.arcs.len() - 1;
            self.arcs[index] = Arc { speed, turn_rate, ..last };
            return;
        }
        if (last.speed, last.turn_rate) == (speed, turn_rate) {
            return;
        }
        let end = last.at(at);
        self.arcs.push(Arc { start: at, position: end.position, heading: end.heading, speed, turn_rate });
    }
}

/// The motion of a point in the plane, analytic in time.
#[derive(Debug, Clone, PartialEq)]
pub enum Path {
    /// p(t) = start + velocity·t.
    Line { start: Vec2, velocity: Vec2 },
    /// Uniform motion on a circle; `speed` > 0 runs counter-clockwise.
    Circle { center: Vec2, radius: f64, speed: f64, phase: f64 },
    /// The target's unicycle track (eq. 7).
    Unicycle(UnicycleTrack),
    /// A recorded path, through its samples.
    Recorded(RecordedTrack),
    /// A unicycle track steered as the run goes (an evading target),
    /// shared by everyone who reads it.
    Live(LiveTrack),
}

impl Path {
    /// Position, velocity and acceleration at time `t` (s).
    #[must_use]
    pub fn at(&self, t: f64) -> PointState {
        match self {
            Path::Line { start, velocity } => PointState {
                position: start + velocity * t,
                velocity: *velocity,
                acceleration: Vec2::zeros(),
                heading: velocity.y.atan2(velocity.x),
            },
            &Path::Circle { center, radius, speed, phase } => {
                let rate = speed / radius;
                let angle = phase + rate * t;
                let radial = unit(angle);
                let tangent = perp(radial);
                PointState {
                    position: center + radius * radial,
                    velocity: speed * tangent,
                    acceleration: -speed * rate * radial,
                    heading: angle + speed.signum() * std::f64::consts::FRAC_PI_2,
                }
            }
            Path::Unicycle(track) => track.at(t),
            Path::Recorded(track) => track.at(t),
            Path::Live(track) => track.at(t),
        }
    }

    /// The largest speed along the path, m/s.
    #[must_use]
    pub fn speed_bound(&self) -> f64 {
        match self {
            Path::Line { velocity, .. } => velocity.norm(),
            Path::Circle { speed, .. } => speed.abs(),
            Path::Unicycle(track) => track.arcs.iter().map(|a| a.speed.abs()).fold(0.0, f64::max),
            Path::Recorded(track) => track.speed_range().1,
            Path::Live(track) => track.speed(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_derivatives(path: &Path, times: &[f64]) {
        let h = 1e-4;
        for &t in times {
            let s = path.at(t);
            let (p, m) = (path.at(t + h), path.at(t - h));
            let dv = (p.position - m.position) / (2.0 * h);
            let da = (p.velocity - m.velocity) / (2.0 * h);
            assert!((dv - s.velocity).norm() < 1e-6 * (1.0 + s.velocity.norm()), "{path:?} velocity at {t}");
            assert!(
                (da - s.acceleration).norm() < 1e-6 * (1.0 + s.acceleration.norm()),
                "{path:?} acceleration at {t}"
            );
        }
    }

    #[test]
    fn velocities_and_accelerations_are_derivatives() {
        let times = [0.0, 0.3, 1.7, 9.9, 25.0];
        assert_derivatives(&Path::Line { start: Vec2::new(1.0, -2.0), velocity: Vec2::new(0.5, 1.5) }, &times);
        assert_derivatives(&Path::Circle { center: Vec2::new(3.0, 1.0), radius: 4.0, speed: -1.2, phase: 0.4 }, &times);
        let maneuvers =
            [Maneuver { at: 5.0, speed: 2.0, turn_rate: -0.3 }, Maneuver { at: 12.0, speed: 1.0, turn_rate: 0.0 }];
        let track = UnicycleTrack::new(Vec2::new(0.0, 0.0), 0.3, 1.5, 0.05, &maneuvers);
        assert_derivatives(&Path::Unicycle(track), &[0.5, 4.0, 6.0, 11.0, 13.0, 20.0]);
    }

    #[test]
    fn unicycle_track_is_continuous_across_maneuvers() {
        let maneuvers = [Maneuver { at: 5.0, speed: 2.0, turn_rate: -0.3 }];
        let track = UnicycleTrack::new(Vec2::new(1.0, 2.0), 0.0, 1.0, 0.2, &maneuvers);
        let before = track.at(5.0 - 1e-9);
        let after = track.at(5.0 + 1e-9);
        assert!((before.position - after.position).norm() < 1e-8);
        assert!((before.heading - after.heading).abs() < 1e-8);
        assert!((after.velocity.norm() - 2.0).abs() < 1e-12);
        // A straight track at constant speed: 10 s at 1 m/s covers 10 m.
        let straight = UnicycleTrack::new(Vec2::zeros(), 0.0, 1.0, 0.0, &[]);
        assert!((straight.at(10.0).position - Vec2::new(10.0, 0.0)).norm() < 1e-12);
        // A full circle at ω = 2π/10 returns to the start.
        let circle = UnicycleTrack::new(Vec2::zeros(), 0.0, 1.0, std::f64::consts::TAU / 10.0, &[]);
        assert!(circle.at(10.0).position.norm() < 1e-12);
    }
}
