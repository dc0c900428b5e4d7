//! The physics plant's side of the [pipeline](crate::sim::pipeline): the
//! bodies read back (stage 2, [`read_back`](super::read_back)), the
//! detections of the agents whose footprints held the target (stage 3),
//! what the safety filter reads, joiners' bodies, and the actuators (stage
//! 7, [`actuation`](super::actuation)), which set the next step's effort on
//! the bodies.

use super::actuation::{Actuation, Motion};
use super::bodies::{Agents, Spawn, Target};
use super::contact_map::ContactMap;
use super::read_back::read_back;
use crate::formation::{AgentState, Command, PointState, Slot};
use crate::geometry::Vec2;
use crate::sim::pipeline::Plant;
use crate::sim::ring::LiveRing;
use crate::sim::safety::Surroundings;
use crate::sim::sensing::TargetSensing;
use crate::sim::sight::Sight;
use crate::surveillance::FootprintTest;
use rapier2d_f64::prelude::*;

/// The plant's bodies, lent to the pipeline for one pass.
pub(super) struct Bodies<'a> {
    pub world: &'a mut PhysicsWorld,
    pub agents: &'a mut Agents,
    pub actuation: &'a Actuation,
    /// Scratch for the read-back: how far each agent is moved to hold a
    /// pair apart.
    pub apart: &'a mut Vec<Vec2>,
    /// What each agent touches after the step.
    pub contact_map: &'a ContactMap,
    pub spawn: &'a Spawn,
    pub sensor: Option<&'a FootprintTest>,
    pub sight: Option<&'a Sight>,
    pub target: Option<&'a Target>,
    /// The target's position now, for footprints and detections.
    pub target_position: Option<Vec2>,
    /// The engine has just stepped (not the read-back at building).
    pub stepped: bool,
    /// The actuators set the next step's effort (planning ahead), or, with
    /// commands given from outside, the effort of the step about to be taken.
    pub planning: bool,
}

impl Plant for Bodies<'_> {
    type Agents = Agents;
    const KEEPS_ERRORS: bool = true;

    #[inline]
    fn agents(&self) -> &Agents {
        self.agents
    }

    fn set_slot(&mut self, i: usize, slot: Slot) {
        self.agents.slot[i] = slot;
        self.agents.slot_distance[i] = slot.distance;
    }

    fn join(&mut self, pose: AgentState) {
        self.spawn.insert(self.world, self.agents, Slot::new(0.0, 0.0), pose);
    }

    fn read_back(&mut self, ring: &LiveRing) {
        let stepped = (self.stepped, self.contact_map, &mut *self.apart);
        read_back(
            self.world,
            self.agents,
            self.actuation,
            (self.sensor, self.sight),
            self.target_position,
            ring,
            stepped,
        );
    }

    fn detect(&mut self, sensing: &mut TargetSensing, _ring: &LiveRing, step: u64, _time: f64) -> Option<PointState> {
        let a = &*self.agents;
        let seen = (0..a.handle.len()).filter(|&i| a.sees_target[i]).map(|i| (i, Vec2::new(a.x[i], a.y[i]), a.trig[i]));
        self.target_position.and_then(|t| sensing.sense(step, t, seen))
    }

    fn target(&self, time: f64) -> Option<PointState> {
        self.target.map(|t| t.path.at(time))
    }

    fn surroundings<'s>(&'s self, alive: Option<&'s [bool]>, target: Option<PointState>) -> Surroundings<'s> {
        self.agents.surroundings(alive, target)
    }

    #[inline]
    fn keep_error(&mut self, i: usize, distance: f64, angle: f64) {
        (self.agents.distance_error[i], self.agents.angle_error[i]) = (distance, angle);
    }

    #[inline]
    fn actuate(&mut self, i: usize, command: &Command) {
        let a = &mut *self.agents;
        let motion = Motion { velocity: a.velocity[i], turn_rate: a.turn_rate[i], trig: a.trig[i] };
        let effort = if self.planning { &mut a.planned } else { &mut a.applied };
        let touching = self.contact_map.touching(i);
        self.actuation.apply(&mut self.world.bodies[a.handle[i]], command, &motion, touching, (effort, i));
    }
}
