//! Physical constants the plants, the drive train and the ring share.

/// Standard gravity, m/s² (the law's grip, `formation::grip`, owns it).
pub use crate::formation::grip::GRAVITY;
