//! A unicycle track steered as the run goes: an evading target's path.
//!
//! Its owner (the plant's evader) appends a maneuver at the start of each
//! step, from the state the step starts in; everyone else (the virtual
//! leaders, the sensing, the metrics, the target's body) reads it at that
//! step's times, so they all see one path. Reads at a time before the
//! last maneuver are the history, exact; reads at or after it extend the
//! last arc. Clones share the track; equality is identity.

use super::{PointState, UnicycleTrack};
use std::sync::{Arc, RwLock};

/// A shared, growing [`UnicycleTrack`] at constant speed (see the module docs).
#[derive(Clone)]
pub struct LiveTrack {
    track: Arc<RwLock<UnicycleTrack>>,
    /// m/s
    speed: f64,
}

impl LiveTrack {
    /// The track from `track`'s start, at `speed` (m/s).
    #[must_use]
    pub fn new(track: UnicycleTrack, speed: f64) -> Self {
        Self { track: Arc::new(RwLock::new(track)), speed }
    }

    /// State at time `t` (s).
    #[must_use]
    pub fn at(&self, t: f64) -> PointState {
        self.track.read().unwrap_or_else(std::sync::PoisonError::into_inner).at(t)
    }

    /// From `at` (s) on, turning at `turn_rate` (rad/s).
    pub fn steer(&self, at: f64, turn_rate: f64) {
        self.track.write().unwrap_or_else(std::sync::PoisonError::into_inner).steer(at, self.speed, turn_rate);
    }

    /// Its constant speed, m/s.
    #[must_use]
    pub fn speed(&self) -> f64 {
        self.speed
    }
}

impl PartialEq for LiveTrack {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.track, &other.track)
    }
}

impl std::fmt::Debug for LiveTrack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveTrack").field("speed", &self.speed).finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    #[test]
    fn steering_keeps_the_history_and_the_path_continuous() {
        let live = LiveTrack::new(UnicycleTrack::new(Vec2::zeros(), 0.0, 2.0, 0.0, &[]), 2.0);
        let reader = live.clone();
        let before = reader.at(1.0);
        live.steer(1.0, 0.5);
        live.steer(1.5, -0.5);
        assert_eq!(reader.at(0.5).position, Vec2::new(1.0, 0.0), "history");
        assert!((reader.at(1.0).position - before.position).norm() < 1e-15);
        for t in [1.5, 1.0] {
            let (a, b) = (reader.at(t - 1e-9).position, reader.at(t + 1e-9).position);
            assert!((a - b).norm() < 1e-8, "continuous at {t}");
        }
        assert!((reader.at(1.2).velocity.norm() - 2.0).abs() < 1e-12);
        assert!(reader.at(1.2).turn_rate() > 0.0 && reader.at(1.7).turn_rate() < 0.0);
        assert_eq!(live, reader);
    }
}
