//! [`KinematicProbe`]: what the [`KinematicPlant`] hands the metrics each
//! step.
//!
//! The kinematic plant integrates the agents exactly and knows nothing of
//! bodies; the probe measures what the physics plant would report: the
//! formation errors of eqs. (2)–(3) through [`formation_error`], the exact
//! sector test of each footprint against the target's track, proximity by
//! the same grid as the physics plant, and contacts as overlaps (bodies pass
//! through each other here). It keeps its per-agent buffers between steps,
//! so a step allocates nothing once they have grown to the team's size.

use super::clearance::surface_clearances;
use super::view::{Headings, StepSink, StepView};
use crate::formation::{AgentState, HeadingVectorState, LeaderState, Path, Slot, formation_error_at};
use crate::geometry::Vec2;
use crate::sim::kinematic::KinematicPlant;
use crate::sim::physics::proximity::Proximity;
use crate::surveillance::{FootprintTest, Sensor};
use crate::world::Obstacle;

/// Feeds a [`MetricsRecorder`](super::MetricsRecorder) from the [`KinematicPlant`]: the exact sector
/// test against the target's track, proximity by the same grid as the
/// physics plant, no slip. The kinematic plant resolves no contact: bodies
/// pass through each other. The probe counts overlaps as contacts, with the
/// physics plant's definition (a pair that starts touching: agent–agent,
/// agent–obstacle, agent–target).
#[derive(Debug, Clone)]
pub struct KinematicProbe {
    radius: f64,
    safety_distance: f64,
    sensor: Option<FootprintTest>,
    target: Option<Path>,
    target_radius: f64,
    obstacles: Vec<Obstacle>,
    /// Pairs touching at the last record, sorted: (agent, other), other an
    /// agent index, `OBSTACLE + k`, or `TARGET`.
    touching: Vec<(u32, u32)>,
    touching_now: Vec<(u32, u32)>,
    proximity: Proximity,
    /// A navigation task: an agent's distance error is to its goal.
    navigation: bool,
    slot_distance: Vec<f64>,
    distance_error: Vec<f64>,
    angle_error: Vec<f64>,
    sees_target: Vec<bool>,
    saturated: Vec<bool>,
    slip: Vec<f64>,
    ground_speed: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading: Vec<f64>,
    speed: Vec<f64>,
    turn_rate: Vec<f64>,
    accel: Vec<f64>,
}

impl KinematicProbe {
    /// Agents are discs of `radius` (m); near pairs are closer than `safety_distance`.
    #[must_use]
    pub fn new(radius: f64, safety_distance: f64) -> Self {
        Self {
            radius,
            safety_distance,
            sensor: None,
            target: None,
            target_radius: 0.0,
            obstacles: Vec::new(),
            touching: Vec::new(),
            touching_now: Vec::new(),
            proximity: Proximity::new(),
            navigation: false,
            slot_distance: Vec::new(),
            distance_error: Vec::new(),
            angle_error: Vec::new(),
            sees_target: Vec::new(),
            saturated: Vec::new(),
            slip: Vec::new(),
            ground_speed: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            heading: Vec::new(),
            speed: Vec::new(),
            turn_rate: Vec::new(),
            accel: Vec::new(),
        }
    }

    /// A navigation task: each agent's distance error is its distance to
    /// its slot point, its goal, and its angle error 0.
    #[must_use]
    pub fn navigation(mut self, navigation: bool) -> Self {
        self.navigation = navigation;
        self
    }

    #[must_use]
    pub fn sensor(mut self, sensor: Sensor) -> Self {
        self.sensor = Some(FootprintTest::new(&sensor));
        self
    }

    #[must_use]
    pub fn target(mut self, path: Path) -> Self {
        self.target = Some(path);
        self
    }

    /// The target's disc radius, m, for contacts (default 0: a point).
    #[must_use]
    pub fn target_radius(mut self, radius: f64) -> Self {
        self.target_radius = radius;
        self
    }

    /// Obstacles the agents may overlap (counted as contacts, not resolved).
    #[must_use]
    pub fn obstacles(mut self, obstacles: &[Obstacle]) -> Self {
        self.obstacles = obstacles.to_vec();
        self
    }

    /// The pairs touching now, into `touching_now`; returns how many started.
    fn contacts(&mut self, target: Option<Vec2>) -> u64 {
        let (x, y, r) = (&self.x, &self.y, self.radius);
        let now = &mut self.touching_now;
        now.clear();
        for &(i, j) in self.proximity.near_pairs() {
            let (i, j) = (i as usize, j as usize);
            if (x[i] - x[j]).hypot(y[i] - y[j]) <= 2.0 * r {
                now.push((i as u32, j as u32));
            }
        }
        for i in 0..x.len() {
            let p = Vec2::new(x[i], y[i]);
            for (k, o) in self.obstacles.iter().enumerate() {
                if o.gap(p) <= r {
                    now.push((i as u32, OBSTACLE + k as u32));
                }
            }
            if let Some(t) = target
                && (t - p).norm() <= r + self.target_radius
            {
                now.push((i as u32, TARGET));
            }
        }
        now.sort_unstable();
        let started = now.iter().filter(|p| self.touching.binary_search(p).is_err()).count() as u64;
        std::mem::swap(&mut self.touching, &mut self.touching_now);
        started
    }

    /// An agent's errors where the law planned none: 0 for a failed agent,
    /// the distance to the goal (its slot point) in a navigation task, eq.
    /// (3) otherwise.
    fn unplanned_error(&self, slot: &Slot, at: &HeadingVectorState, leaders: &LeaderState, failed: bool) -> (f64, f64) {
        match formation_error_at(slot, at, leaders) {
            _ if failed => (0.0, 0.0),
            _ if self.navigation => ((slot.point(leaders).position - at.position).norm(), 0.0),
            Ok(e) => (e.distance, e.angle),
            Err(_) => (-slot.distance, std::f64::consts::PI),
        }
    }

    /// Feeds the plant's state now (after its last step) to `recorder`.
    pub fn record(&mut self, plant: &KinematicPlant, recorder: &mut impl StepSink) {
        let n = plant.len();
        for v in [
            &mut self.slot_distance,
            &mut self.distance_error,
            &mut self.angle_error,
            &mut self.slip,
            &mut self.ground_speed,
            &mut self.x,
            &mut self.y,
            &mut self.heading,
            &mut self.speed,
            &mut self.turn_rate,
            &mut self.accel,
        ] {
            v.resize(n, 0.0);
        }
        self.sees_target.resize(n, false);
        self.saturated.resize(n, false);
        let leaders = plant.leader_state();
        let target = self.target.as_ref().map(|p| p.at(plant.time()));
        let ring = plant.ring();
        let still = ring.is_still();
        let planned = plant.planned_errors();
        for i in 0..n {
            let z: AgentState = plant.agent(i);
            let trig = plant.heading_trig(i);
            let reading = HeadingVectorState { position: Vec2::new(z.x, z.y), speed: z.speed, sin_cos: trig };
            let slot = plant.slot_now(i);
            let command = plant.commands()[i];
            let (d, e) = match planned.as_ref() {
                // The law's plan: eq. (3) as the next step's law reads it.
                Some(error) => error(i),
                None => self.unplanned_error(&slot, &reading, &leaders, !still && !ring.alive(i)),
            };
            self.slot_distance[i] = slot.distance;
            self.distance_error[i] = d;
            self.angle_error[i] = e;
            self.x[i] = z.x;
            self.y[i] = z.y;
            self.heading[i] = z.heading;
            self.speed[i] = z.speed;
            self.turn_rate[i] = plant.turn_rate(i);
            // Rolling exactly: the ground speed is the speed, at its largest over the step.
            self.ground_speed[i] = z.speed.abs().max((z.speed - command.accel * plant.last_dt()).abs());
            self.accel[i] = command.accel;
            self.saturated[i] = command.saturation.any() || plant.actuator_saturation(i).any();
            self.sees_target[i] = match (&self.sensor, &target) {
                (Some(s), Some(t)) => (still || plant.can_see(i)) && s.contains(t.position - Vec2::new(z.x, z.y), trig),
                _ => false,
            };
        }
        self.proximity.update(&self.x, &self.y, self.radius, self.safety_distance);
        let contacts_started = self.contacts(target.map(|t| t.position));
        let has_target = self.sensor.is_some() && target.is_some();
        let (obstacle_clearance, target_clearance) = surface_clearances(
            &self.x,
            &self.y,
            self.radius,
            &self.obstacles,
            target.map(|t| (t.position, self.target_radius)),
        );
        recorder.record(&StepView {
            time: plant.time(),
            slot_distance: &self.slot_distance,
            distance_error: &self.distance_error,
            angle_error: &self.angle_error,
            sees_target: has_target.then_some(&self.sees_target[..]),
            saturated: &self.saturated,
            slip: &self.slip,
            ground_speed: &self.ground_speed,
            traction_limited: None,
            x: &self.x,
            y: &self.y,
            heading: Headings::Angles(&self.heading),
            speed: &self.speed,
            turn_rate: &self.turn_rate,
            accel: &self.accel,
            active: (!still).then_some(ring.alive_mask()),
            target,
            estimate: plant.estimate(),
            min_separation: self.proximity.min_separation(),
            obstacle_clearance,
            target_clearance,
            near_pairs: self.proximity.near_pairs(),
            contacts_started,
            filtered: plant.safety_verdicts(),
            deadlocks_started: plant.safety_deadlocks(),
        });
    }
}

/// Other-body codes of [`KinematicProbe`]'s touching pairs.
const OBSTACLE: u32 = 1 << 31;
const TARGET: u32 = u32::MAX;
