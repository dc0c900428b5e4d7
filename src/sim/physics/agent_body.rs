//! Every agent's body and actuator bounds: the world file's `[agent]` as
//! the physics plant builds its bodies from it.

use crate::world::{AgentSpec, DriveKind};

/// Every agent's body and actuator bounds (the world file's `[agent]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentBody {
    /// Ball collider radius, m.
    pub radius: f64,
    /// kg; the force limit is mass · `Limits::accel_max`.
    pub mass: f64,
    /// α_max, rad/s²; the torque limit is I · α_max, I from the collider.
    pub turn_accel_max: f64,
    /// Surfaces closer than this (m) make a near pair.
    pub safety_distance: f64,
    /// Coulomb friction of the bumper against other agents, obstacles and
    /// the target (Rapier combines two colliders' by their mean).
    pub contact_friction: f64,
    /// Restitution of the bumper, 0 (dead) to 1 (elastic).
    pub restitution: f64,
    /// The paper's unicycle, or a differential drive.
    pub drive: DriveKind,
}

impl Default for AgentBody {
    fn default() -> Self {
        Self {
            radius: 0.25,
            mass: 1.0,
            turn_accel_max: 3600f64.to_radians(),
            safety_distance: 0.3,
            contact_friction: AgentSpec::BUMPER_FRICTION,
            restitution: AgentSpec::BUMPER_RESTITUTION,
            drive: DriveKind::Unicycle,
        }
    }
}
