//! The plants (exact kinematic RK4 and Rapier physics), the step loop and metrics.

pub mod kinematic;
pub mod metrics;
pub mod physics;

pub use kinematic::KinematicPlant;
pub use metrics::{KinematicProbe, MetricsRecorder, StepView, Summary};
pub use physics::PhysicsPlant;
