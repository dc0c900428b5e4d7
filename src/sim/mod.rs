//! The plants (exact kinematic RK4 and Rapier physics), the step loop and metrics.

pub mod kinematic;

pub use kinematic::KinematicPlant;
