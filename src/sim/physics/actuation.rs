//! The actuators: a command (ω, u) turned into one step's effort on an
//! agent's body, through the drive train ([`drive`](crate::sim::drive)),
//! the turn-rate loop and the tyre ([`no_slip`](super::no_slip)).
//!
//! Rapier's substeps are symplectic Euler; the velocity change is split
//! between a preset velocity and a force (`Actuation::substep_split`) so
//! that the step's displacement is that of a constant force in continuous
//! time, (V₀ + V₁)·dt/2. The body is given the turn rate that turns it by
//! exactly the rate loop's Δθ over the step ([`engine_rate`]).

use super::convert::vector;
use super::no_slip::{GRAVITY, NoSlip, tyre_impulse};
use crate::formation::Command;
use crate::geometry::Vec2;
use crate::sim::drive::{ActuatorSaturation, DriveKind, DriveTrain};
use crate::sim::timing::IDLE as IDLE_COMMAND;
use crate::small_angle;
use rapier2d_f64::prelude::*;

/// One step's actuator effort, by agent index.
#[derive(Default)]
pub(super) struct Effort {
    /// After [`Limits::saturate`].
    pub command: Vec<Command>,
    pub actuator: Vec<ActuatorSaturation>,
    /// The drive's u, m/s².
    pub accel: Vec<f64>,
    /// The rate loop's ω at the step's end, rad/s.
    pub turn_rate: Vec<f64>,
    /// The angular velocity given to the engine for the step, rad/s.
    pub engine_rate: Vec<f64>,
    /// The friction circle cut the tyre force, or the yaw grip the turn.
    pub traction_limited: Vec<bool>,
}

impl Effort {
    pub fn push_idle(&mut self) {
        self.command.push(IDLE_COMMAND);
        self.actuator.push(ActuatorSaturation::default());
        self.accel.push(0.0);
        self.turn_rate.push(0.0);
        self.engine_rate.push(0.0);
        self.traction_limited.push(false);
    }
}

/// What turning a command into body effort needs: the bounds, the
/// constraint, the body's mass and the steps.
#[derive(Debug, Clone, Copy)]
pub(super) struct Actuation {
    pub train: DriveTrain,
    pub no_slip: NoSlip,
    pub mass: f64,
    pub dt: f64,
    /// h = dt/K, Rapier's substep.
    pub substep: f64,
    /// (a, b): a step's velocity change ΔV is given as ΔV·a set on the
    /// velocity before the step and the force b·m·ΔV/dt over it.
    ///
    /// Rapier's substeps are symplectic Euler: under a constant force the
    /// body's displacement over K substeps is (V₀ + (K+1)/(2K)·ΔV)·dt, ahead
    /// of the exact (V₀ + ΔV/2)·dt by ΔV·dt/(2K). With a = −1/(K−1) and
    /// b = K/(K−1), the velocity still ends at V₀ + ΔV and the displacement
    /// is exactly (V₀ + ΔV/2)·dt: the step moves the body as a constant
    /// force would in continuous time. (K = 1 leaves it as is: (0, 1).)
    pub substep_split: (f64, f64),
    /// (w₀, w₁): the step's displacement is (w₀·V₀ + w₁·V₁)·dt, (½, ½) with
    /// the split and (0, 1) with one substep; slip is measured against
    /// rolling with the same weights.
    pub rolling_weights: (f64, f64),
    /// Soft-CCD margin at least, m (0: CCD off).
    pub ccd_margin: Option<f64>,
}

/// The kinematic state of one agent as the actuators see it.
pub(super) struct Motion {
    pub velocity: Vec2,
    pub turn_rate: f64,
    /// (sin θ, cos θ)
    pub trig: (f64, f64),
}

impl Actuation {
    /// Sets `body`'s force and turn rate for `command` over the next step,
    /// and writes what it did into `effort[i]`. The drive never pushes the
    /// body into another agent it touches: the tyre's impulse loses its
    /// part along each of `touching` (unit directions out of them) that
    /// points in.
    pub fn apply(
        &self,
        body: &mut RigidBody,
        command: &Command,
        motion: &Motion,
        touching: impl Iterator<Item = Vec2>,
        (effort, i): (&mut Effort, usize),
    ) {
        let dt = self.dt;
        let (sin, cos) = motion.trig;
        let speed = motion.velocity.x * cos + motion.velocity.y * sin;
        let drive = self.train.step(command, speed, motion.turn_rate, dt);
        let h1 = rotated(motion.trig, drive.turn.angle);
        let speed_next = speed + drive.accel * dt;
        // A unicycle's one patch carries the turn's yaw moment and the
        // force on one ellipse, the moment first; a differential drive's
        // wheels share theirs below.
        let yaw_used = match self.train.kind {
            DriveKind::Unicycle => (drive.turn.rate - motion.turn_rate).abs() / (dt * self.train.yaw_grip),
            DriveKind::Differential { .. } => 0.0,
        };
        let mut tyre = tyre_impulse(self.no_slip, self.mass, motion.velocity, (h1, speed_next), yaw_used, dt);
        if let (DriveKind::Differential { track }, NoSlip::Friction { mu }) = (self.train.kind, self.no_slip) {
            // Two wheels, each with its own share of the grip: the turn's
            // yaw impulse I·Δω comes first (the rate loop kept it within
            // the yaw grip), the body's impulse gets what is left.
            let yaw = self.mass * self.train.gyration_sq * (drive.turn.rate - motion.turn_rate);
            let share = 0.5 * mu * self.mass * GRAVITY * dt;
            let scale = wheel_scale(tyre.impulse, h1, yaw / track, share);
            if scale < 1.0 {
                tyre.impulse *= scale;
                tyre.on_circle = true;
            }
        }
        for out in touching {
            let into = tyre.impulse.dot(&out);
            if into < 0.0 {
                tyre.impulse -= into * out;
            }
        }
        // The tyre's force D/dt, constant over the step: V₁ = V₀ + D/m, and
        // the displacement that of a constant force, (V₀ + D/2m)·dt (see
        // `substep_split`).
        let (preset, force_scale) = self.substep_split;
        body.reset_forces(false);
        body.add_force(vector(tyre.impulse * (force_scale / dt)), false);
        body.set_linvel(vector(motion.velocity + tyre.impulse * (preset / self.mass)), false);
        if let Some(margin) = self.ccd_margin {
            // Speculative contacts out to where the body can be at the step's end.
            let reach = (motion.velocity.norm() + tyre.impulse.norm() / self.mass) * dt;
            body.set_soft_ccd_prediction(margin.max(1.5 * reach));
        }
        // Turned by exactly Δθ over the step.
        let engine = engine_rate(drive.turn.angle / dt, self.substep);
        body.set_angvel(engine, false);
        effort.command[i] = *command;
        effort.actuator[i] = drive.saturation;
        effort.accel[i] = drive.accel;
        effort.turn_rate[i] = drive.turn.rate;
        effort.engine_rate[i] = engine;
        effort.traction_limited[i] = tyre.on_circle || drive.yaw_grip_limited;
    }
}

/// The largest s in [0, 1] for which a differential drive's two wheels,
/// each within its circle of `share` (N·s), give the body the impulse
/// s·`impulse` while opposed longitudinal impulses ±`opposed` (N·s, the
/// yaw impulse over the track) turn it: with D = s·impulse split evenly,
/// wheel ± carries (D·h/2 ± opposed, D·n/2), and |·| ≤ share for both.
fn wheel_scale(impulse: Vec2, heading: Vec2, opposed: f64, share: f64) -> f64 {
    let (along, across) = (impulse.dot(&heading), impulse.x * -heading.y + impulse.y * heading.x);
    // (s·along/2 ± opposed)² + (s·across/2)² ≤ share²: a·s² ± b·s + c ≤ 0.
    let a = 0.25 * (along * along + across * across);
    if a == 0.0 {
        return 1.0;
    }
    let c = opposed * opposed - share * share;
    if c >= 0.0 {
        // The turn takes a wheel's whole share (the yaw grip's limit): no drive.
        return 0.0;
    }
    [1.0, -1.0]
        .map(|side: f64| {
            let b = side * along * opposed;
            (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
        })
        .into_iter()
        .fold(1.0, f64::min)
        .max(0.0)
}

/// Rapier's 2-D position update turns a body by atan(ω'·h), not ω'·h, in a
/// substep h (it normalises the linearised rotation 1 + i·ω'h). For the body
/// to turn by exactly ω·h the engine is given ω' = tan(ω·h)/h (ω·h capped
/// just below 90°, far beyond any agent's turn rate).
pub(super) fn engine_rate(turn_rate: f64, substep: f64) -> f64 {
    small_angle::tan((turn_rate * substep).clamp(-MAX_SUBSTEP_TURN, MAX_SUBSTEP_TURN)) / substep
}

/// The inverse of [`engine_rate`]: the body's physical turn rate.
pub(super) fn body_rate(engine_rate: f64, substep: f64) -> f64 {
    small_angle::atan(engine_rate * substep) / substep
}

/// rad per substep.
const MAX_SUBSTEP_TURN: f64 = 1.5;

/// The unit heading (sin θ, cos θ) = `trig` turned by `angle` (rad, small).
fn rotated((sin, cos): (f64, f64), angle: f64) -> Vec2 {
    let (sin_w, cos_w) = small_angle::sin_cos(angle);
    Vec2::new(cos * cos_w - sin * sin_w, sin * cos_w + cos * sin_w)
}

/// (sin, cos) of θ + `angle`, from (sin θ, cos θ).
pub(super) fn rotated_trig(trig: (f64, f64), angle: f64) -> (f64, f64) {
    let h = rotated(trig, angle);
    (h.y, h.x)
}
