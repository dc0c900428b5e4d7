//! Noise on what each agent's law reads of its own state (`[agent] noise`):
//! Gaussian errors on position, heading and speed, drawn per agent per
//! control tick. The metrics always measure the truth.
//!
//! Agent i draws from its own stream, seeded from the world's seed and i
//! alone, four normals per tick (x, y, heading, speed) whether or not a σ is
//! zero: its sequence is the same in a world of 6 agents or of 1,000, and
//! on either plant.

use crate::rng::Rng;

/// σ of each error: position (m, per axis), heading (rad), speed (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SelfNoise {
    pub position: f64,
    pub heading: f64,
    pub speed: f64,
}

impl SelfNoise {
    /// No noise.
    pub const NONE: Self = Self { position: 0.0, heading: 0.0, speed: 0.0 };

    #[must_use]
    pub fn is_none(&self) -> bool {
        *self == Self::NONE
    }
}

/// One tick's errors for one agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub speed: f64,
}

/// Every agent's noise stream.
#[derive(Debug, Clone)]
pub struct NoiseStreams {
    sigma: SelfNoise,
    seed: u64,
    streams: Vec<Rng>,
}

/// The stream of agent `i` for world seed `seed`.
fn stream(seed: u64, i: usize) -> Rng {
    crate::rng::agent_stream(seed, 0x6E6F_6973_6500_0000, i)
}

impl NoiseStreams {
    /// Streams for `agents` agents of a world with `seed`.
    #[must_use]
    pub fn new(sigma: SelfNoise, seed: u64, agents: usize) -> Self {
        Self { sigma, seed, streams: (0..agents).map(|i| stream(seed, i)).collect() }
    }

    #[must_use]
    pub fn is_none(&self) -> bool {
        self.sigma.is_none()
    }

    /// Adds the next agent's stream.
    pub fn add_agent(&mut self) {
        let i = self.streams.len();
        self.streams.push(stream(self.seed, i));
    }

    /// Agent `i`'s errors for this tick.
    pub fn draw(&mut self, i: usize) -> Errors {
        let rng = &mut self.streams[i];
        let s = self.sigma;
        Errors {
            x: s.position * rng.normal(),
            y: s.position * rng.normal(),
            heading: s.heading * rng.normal(),
            speed: s.speed * rng.normal(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_normal_and_independent_of_the_number_of_agents() {
        let sigma = SelfNoise { position: 0.02, heading: 0.01, speed: 0.03 };
        let mut six = NoiseStreams::new(sigma, 5, 6);
        let mut sixty = NoiseStreams::new(sigma, 5, 60);
        let mut grown = NoiseStreams::new(sigma, 5, 0);
        for _ in 0..6 {
            grown.add_agent();
        }
        let mut xs = Vec::new();
        for _ in 0..20_000 {
            let a = six.draw(0);
            assert_eq!(a, sixty.draw(0));
            assert_eq!(a, grown.draw(0));
            let _ = (six.draw(3), sixty.draw(3), sixty.draw(40));
            xs.push(a.x / 0.02);
        }
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.05, "mean {mean}, variance {var}");
        assert_ne!(NoiseStreams::new(sigma, 5, 1).draw(0), NoiseStreams::new(sigma, 6, 1).draw(0));
        assert_ne!(NoiseStreams::new(sigma, 5, 2).draw(1), NoiseStreams::new(sigma, 5, 2).draw(0));
    }
}
