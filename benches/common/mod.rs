//! Shared set-up of the benches.

use vigil::formation::{Leaders, Path};
use vigil::geometry::Vec2;

/// Leaders on a 40 m circle at 1.5 m/s, the frame spinning at 0.05 rad/s.
pub fn leaders() -> Leaders {
    Leaders {
        path: Path::Circle { center: Vec2::zeros(), radius: 40.0, speed: 1.5, phase: 0.0 },
        b1: 1.0,
        phase: 0.0,
        spin: 0.05,
    }
}
