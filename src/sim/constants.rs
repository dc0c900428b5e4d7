//! Physical constants the plants, the drive train and the ring share.

/// Standard gravity, m/s²: the grip bound μ·m·g, a failed agent's rolling
/// resistance.
pub const GRAVITY: f64 = 9.81;
