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
use crate::sim::kinematic::{AgentsNow, KinematicPlant};
use crate::sim::parallel;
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
    blocked: Vec<bool>,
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
            blocked: Vec::new(),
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
        self.blocked.resize(n, false);
        self.saturated.resize(n, false);
        let target = self.target.as_ref().map(|p| p.at(plant.time()));
        let ring = plant.ring();
        let still = ring.is_still();
        let at = Reading {
            now: plant.now(),
            leaders: plant.leader_state(),
            target: target.map(|t| t.position),
            sensor: self.sensor.as_ref(),
            navigation: self.navigation,
            dt: plant.last_dt(),
        };
        let columns = Columns {
            slot_distance: &mut self.slot_distance,
            distance_error: &mut self.distance_error,
            angle_error: &mut self.angle_error,
            x: &mut self.x,
            y: &mut self.y,
            heading: &mut self.heading,
            speed: &mut self.speed,
            turn_rate: &mut self.turn_rate,
            ground_speed: &mut self.ground_speed,
            accel: &mut self.accel,
            saturated: &mut self.saturated,
            sees_target: &mut self.sees_target,
            blocked: &mut self.blocked,
        };
        parallel::by_runs(columns, n, &|start, c: Columns<'_>| c.fill(start, &at));
        self.proximity.update(&self.x, &self.y, self.radius, self.safety_distance);
        let contacts_started = self.contacts(target.map(|t| t.position));
        let has_target = self.sensor.is_some() && target.is_some();
        let occluded = has_target && plant.now().sight.is_some();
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
            blocked: occluded.then_some(&self.blocked[..]),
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
            leaders: plant.leaders(),
            estimate: plant.estimate(),
            agent_estimates: plant.agent_estimates(),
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

/// What every agent's row is read from after a step.
struct Reading<'a> {
    now: AgentsNow<'a>,
    leaders: LeaderState,
    target: Option<Vec2>,
    sensor: Option<&'a FootprintTest>,
    navigation: bool,
    /// The last step, s.
    dt: f64,
}

/// The probe's per-agent arrays for a run of agents.
struct Columns<'a> {
    slot_distance: &'a mut [f64],
    distance_error: &'a mut [f64],
    angle_error: &'a mut [f64],
    x: &'a mut [f64],
    y: &'a mut [f64],
    heading: &'a mut [f64],
    speed: &'a mut [f64],
    turn_rate: &'a mut [f64],
    ground_speed: &'a mut [f64],
    accel: &'a mut [f64],
    saturated: &'a mut [bool],
    sees_target: &'a mut [bool],
    blocked: &'a mut [bool],
}

impl parallel::Columns for Columns<'_> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (slot_distance, slot_distance_b) = self.slot_distance.split_at_mut(mid);
        let (distance_error, distance_error_b) = self.distance_error.split_at_mut(mid);
        let (angle_error, angle_error_b) = self.angle_error.split_at_mut(mid);
        let (x, x_b) = self.x.split_at_mut(mid);
        let (y, y_b) = self.y.split_at_mut(mid);
        let (heading, heading_b) = self.heading.split_at_mut(mid);
        let (speed, speed_b) = self.speed.split_at_mut(mid);
        let (turn_rate, turn_rate_b) = self.turn_rate.split_at_mut(mid);
        let (ground_speed, ground_speed_b) = self.ground_speed.split_at_mut(mid);
        let (accel, accel_b) = self.accel.split_at_mut(mid);
        let (saturated, saturated_b) = self.saturated.split_at_mut(mid);
        let (sees_target, sees_target_b) = self.sees_target.split_at_mut(mid);
        let (blocked, blocked_b) = self.blocked.split_at_mut(mid);
        let a = Columns {
            slot_distance,
            distance_error,
            angle_error,
            x,
            y,
            heading,
            speed,
            turn_rate,
            ground_speed,
            accel,
            saturated,
            sees_target,
            blocked,
        };
        let b = Columns {
            slot_distance: slot_distance_b,
            distance_error: distance_error_b,
            angle_error: angle_error_b,
            x: x_b,
            y: y_b,
            heading: heading_b,
            speed: speed_b,
            turn_rate: turn_rate_b,
            ground_speed: ground_speed_b,
            accel: accel_b,
            saturated: saturated_b,
            sees_target: sees_target_b,
            blocked: blocked_b,
        };
        (a, b)
    }
}

impl Columns<'_> {
    /// The rows of agents `start..` (as many as the columns hold).
    fn fill(self, start: usize, at: &Reading<'_>) {
        let now = &at.now;
        for k in 0..self.x.len() {
            let i = start + k;
            let z: AgentState = now.state[i];
            let trig = now.trig[i];
            let slot = now.slot(i);
            let command = now.commands[i];
            let (d, e) = match now.planned {
                // The law's plan: eq. (3) as the next step's law reads it.
                Some(planned) => planned[i].error,
                None => unplanned_error(&slot, &z, trig, at, !now.lives(i)),
            };
            self.slot_distance[k] = slot.distance;
            self.distance_error[k] = d;
            self.angle_error[k] = e;
            self.x[k] = z.x;
            self.y[k] = z.y;
            self.heading[k] = z.heading;
            self.speed[k] = z.speed;
            self.turn_rate[k] = now.turn_rate[i];
            // Rolling exactly: the ground speed is the speed, at its largest over the step.
            self.ground_speed[k] = z.speed.abs().max((z.speed - command.accel * at.dt).abs());
            self.accel[k] = command.accel;
            self.saturated[k] = command.saturation.any() || now.actuator[i].any();
            let (sees, blocked) = match (at.sensor, at.target) {
                (Some(s), Some(t)) if now.sees(i) && s.contains(t - Vec2::new(z.x, z.y), trig) => {
                    let blocked = now.blocked(i, t);
                    (!blocked, blocked)
                }
                _ => (false, false),
            };
            self.sees_target[k] = sees;
            self.blocked[k] = blocked;
        }
    }
}

/// An agent's errors where the law planned none: 0 for a `failed` agent,
/// the distance to the goal (its slot point) in a navigation task, eq. (3)
/// otherwise.
fn unplanned_error(slot: &Slot, z: &AgentState, trig: (f64, f64), at: &Reading<'_>, failed: bool) -> (f64, f64) {
    let reading = HeadingVectorState { position: Vec2::new(z.x, z.y), speed: z.speed, sin_cos: trig };
    match formation_error_at(slot, &reading, &at.leaders) {
        _ if failed => (0.0, 0.0),
        _ if at.navigation => ((slot.point(&at.leaders).position - reading.position).norm(), 0.0),
        Ok(e) => (e.distance, e.angle),
        Err(_) => (-slot.distance, std::f64::consts::PI),
    }
}
