//! What the physics plant tells of itself between steps: its agents'
//! state and last effort, the target, the leaders, the ring, sensing,
//! proximity and contacts, and the Rapier world for inspection.

use super::{ActuatorSaturation, AgentBody, PhysicsPlant, Proximity};
use crate::formation::{AgentState, Command, Controls, LeaderState, PointState, Slot};
use crate::geometry::Vec2;
use crate::sim::ring::LiveRing;
use crate::sim::sensing::{EstimateView, TargetSensing};
use rapier2d_f64::prelude::*;

impl PhysicsPlant {
    /// Number of agents.
    #[must_use]
    pub fn len(&self) -> usize {
        self.agents.handle.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.agents.handle.is_empty()
    }

    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The step, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The paper's law (eq. 5) for every agent now, before the limits, as
    /// the next [`step`](Self::step) would evaluate it (a failed agent's
    /// coasting command).
    #[must_use]
    pub fn law_commands(&self) -> Vec<Controls> {
        self.pipeline.law_commands(&self.agents, self.time, self.dt)
    }

    /// Agent `i`'s state z = (x, y, θ, v), v along the heading.
    #[must_use]
    pub fn agent(&self, i: usize) -> AgentState {
        let a = &self.agents;
        let (sin, cos) = a.trig[i];
        AgentState::new(a.x[i], a.y[i], sin.atan2(cos), a.speed[i])
    }

    /// Agent `i`'s turn rate ω, rad/s.
    #[must_use]
    pub fn turn_rate(&self, i: usize) -> f64 {
        self.agents.turn_rate[i]
    }

    /// Agent `i`'s lateral speed over the ground in the last step (m/s, left
    /// positive): its displacement across the mid-step heading over dt.
    #[must_use]
    pub fn slip(&self, i: usize) -> f64 {
        self.agents.slip[i]
    }

    /// Whether agent `i`'s footprint held the target point after the last step.
    #[must_use]
    pub fn sees_target(&self, i: usize) -> bool {
        self.agents.sees_target[i]
    }

    /// The command applied to agent `i` over the last step, after
    /// [`Limits::saturate`](crate::formation::Limits::saturate) (its
    /// `saturation` says which limits it hit).
    #[must_use]
    pub fn command(&self, i: usize) -> Command {
        self.agents.applied.command[i]
    }

    /// Which actuator bounds agent `i`'s last step hit.
    #[must_use]
    pub fn actuator_saturation(&self, i: usize) -> ActuatorSaturation {
        self.agents.applied.actuator[i]
    }

    /// The drive's forward acceleration u over the last step, m/s².
    #[must_use]
    pub fn accel(&self, i: usize) -> f64 {
        self.agents.applied.accel[i]
    }

    /// Whether agent `i`'s tyre was on its friction circle in the last step
    /// (the patch slid or the wheel spun), or its turn was held to the
    /// yaw grip (friction mode only).
    #[must_use]
    pub fn traction_limited(&self, i: usize) -> bool {
        self.agents.applied.traction_limited[i]
    }

    /// Agent `i`'s speed over the ground in the last step (m/s): its
    /// displacement over dt.
    #[must_use]
    pub fn ground_speed(&self, i: usize) -> f64 {
        self.agents.ground_speed[i]
    }

    /// Agent `i`'s velocity over the ground now, m/s.
    #[must_use]
    pub fn velocity(&self, i: usize) -> Vec2 {
        self.agents.velocity[i]
    }

    /// The slots, by agent index.
    #[must_use]
    pub fn slots(&self) -> &[Slot] {
        &self.agents.slot
    }

    /// The target's position, velocity and heading now, if there is one.
    #[must_use]
    pub fn target_state(&self) -> Option<PointState> {
        self.target.as_ref().map(|t| t.path.at(self.time))
    }

    /// The target's collider radius, m.
    #[must_use]
    pub fn target_radius(&self) -> Option<f64> {
        self.target.as_ref().map(|t| t.radius)
    }

    /// The team's view now, as a controller of your own reads it at a tick
    /// but from the truth (see [`crate::control::TeamView`]), agents seeing
    /// their neighbours within `sensing_range` (m).
    pub fn team_view<R>(&self, sensing_range: f64, f: impl FnOnce(&crate::control::TeamView<'_>) -> R) -> R {
        let clock = crate::sim::pipeline::Clock { step: self.steps, time: self.time, dt: self.dt };
        self.pipeline.team_view(&self.agents, self.target_state(), clock, sensing_range, f)
    }

    /// The leaders' state now, as the law sees them: on their path, or
    /// around the team's estimate of the target.
    #[must_use]
    pub fn leader_state(&self) -> LeaderState {
        self.pipeline.leader_now
    }

    /// The live ring: who is alive and can see, each slot over time.
    #[must_use]
    pub fn ring(&self) -> &LiveRing {
        &self.pipeline.ring
    }

    /// The team's estimate of the target now, with `[tracking]`.
    #[must_use]
    pub fn estimate(&self) -> Option<EstimateView> {
        self.pipeline.estimate()
    }

    /// Detections, the tracker and its estimate, with `[tracking]`.
    #[must_use]
    pub fn sensing(&self) -> Option<&TargetSensing> {
        self.pipeline.sensing.as_ref()
    }

    /// Minimum separation and near pairs after the last step.
    #[must_use]
    pub fn proximity(&self) -> &Proximity {
        &self.proximity
    }

    /// Contact pairs that started in the last step.
    #[must_use]
    pub fn contacts_started(&self) -> u64 {
        self.contacts_started
    }

    /// Contact pairs that started since the plant was built.
    #[must_use]
    pub fn contacts_total(&self) -> u64 {
        self.contacts_total
    }

    /// The agent body every agent uses.
    #[must_use]
    pub fn agent_body(&self) -> &AgentBody {
        &self.body
    }

    /// The body's mass (kg) and moment of inertia (kg·m²) from its collider.
    #[must_use]
    pub fn mass_properties(&self) -> (f64, f64) {
        (self.mass, self.inertia)
    }

    /// The Rapier world, for inspection. Between steps its bodies already
    /// carry the effort planned for the next step (forces, commanded turn
    /// rate); the last step's turn rate is [`turn_rate`](Self::turn_rate).
    #[must_use]
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Agent `i`'s rigid body handle in [`world`](Self::world).
    #[must_use]
    pub fn body_handle(&self, i: usize) -> RigidBodyHandle {
        self.agents.handle[i]
    }
}
