//! The feedback-linearization law of eq. (5), with its singular cases
//! handled on purpose.
//!
//! # How it works
//!
//! Sliding surfaces s = ė + λe driven by ṡ = −γs ask for
//! ë = −(λ+γ)ė − λγe on both errors. By eq. (4) that is two linear
//! equations in (ω, u):
//!
//! ```text
//! C·ω + B·u = F = −λ_l ė_l − γ_l (ė_l + λ_l e_l) − A
//! CC·ω + BB·u = G = −λ_θ ė_θ − γ_θ (ė_θ + λ_θ e_θ) − AA
//! ```
//!
//! The agent's acceleration is r̈ = u·h + v·ω·n, and B·u + C·ω = 2 r̃·r̈,
//! BB·u + CC·ω = (r̃ × r̈)/R. So eq. (5) says: give the agent the
//! acceleration
//!
//! ```text
//! a* = F/(2R) · r̃ + G · perp(r̃)
//! ```
//!
//! and produce it with the unicycle's two controls, u = a*·h and
//! ω = (a*·n)/v. This is eq. (5) solved in closed form (its determinant is
//! −2v), and it shows the two singular cases plainly:
//!
//! - **Zero speed** (Brockett): at v = 0 no turn rate makes a lateral
//!   acceleration. Below the speed floor v_f the law turns with
//!   ω = (a*·n)/v_f and drives forwards with u = max(a*·h, k_v·(v_f − v)),
//!   so an agent at rest, or one whose transient brakes through zero,
//!   speeds up forwards while it turns towards a*, and never settles driving
//!   backwards (its side-looking sensor would face the wrong way). The
//!   formation must move faster than v_f for the agent to settle: there
//!   is no smooth law that parks a unicycle.
//! - **On top of VL1**: ∠r̃ is undefined at r̃ = 0 and the terms grow as 1/R
//!   nearby. Inside a clearance ε·dᵢ of VL1 the law tracks the slot point
//!   r* = r_v1 + dᵢ·(cos(φ_B+αᵢ), sin(φ_B+αᵢ)) directly,
//!   a* = r̈* + (λ_l+γ_l)(ṙ* − ṙ) + λ_lγ_l(r* − r), which has the same error
//!   poles and drives the agent out to its slot.
//!
//! [`LawCase`] says which case produced a command.
//!
//! # A real controller's clock
//!
//! The design is continuous-time; a robot evaluates the law every period T
//! and holds its command (zero-order hold), and the command acts a latency
//! L late (`[controller] period`, `latency`; `sim::timing`). The error
//! dynamics then only approximate ë + (λ+γ)ė + λγe = 0. With the paper's
//! gains (λ = 1, γ = 2), measured on both plants (`tests/control_stability.rs`):
//!
//! | world | converges up to | fails from |
//! | --- | --- | --- |
//! | Fig. 2 hexagon | T = 0.5 s (converged at 15.3 s), L = 0.3 s (17.2 s) | T = 0.7 s, L = 0.4 s |
//! | Fig. 5(b) ring | T = 0.4 s, coverage 1.0; L = 0.2 s, coverage 1.0 | T = 0.5 s (coverage 0.68–0.80), L = 0.3 s (converges at 66 s, coverage 0.87) |
//!
//! A 20 Hz controller (T = 0.05 s) with 100 ms latency is well inside both:
//! the hexagon converges 0.55 s later (14.4 s against 13.9 s) than with the
//! ideal controller. The limits hold with the speed window enforced on the
//! command as it acts.

use super::agent::{AgentState, HeadingVectorState};
use super::command::{Command, LawCase, Saturation};
use super::error::{FormationError, Relative};
use super::leaders::LeaderState;
use super::slot::Slot;
use crate::geometry::{Vec2, perp};

/// λ and γ of the sliding surfaces, for the distance (l) and angle (θ) errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// λ_l, 1/s
    pub lambda_distance: f64,
    /// λ_θ, 1/s
    pub lambda_angle: f64,
    /// γ_l, 1/s
    pub gamma_distance: f64,
    /// γ_θ, 1/s
    pub gamma_angle: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Self { lambda_distance: 1.0, lambda_angle: 1.0, gamma_distance: 2.0, gamma_angle: 2.0 }
    }
}

/// The feedback-linearization law of eq. (5) with its regularisation.
///
/// ```
/// use vigil::formation::{AgentState, Law, Leaders, Path, Slot};
/// use vigil::geometry::Vec2;
/// let leaders = Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.0) },
///                         b1: 1.0, phase: 0.0, spin: 0.0 };
/// let law = Law::default();
/// let agent = AgentState::new(0.0, 3.0, 0.0, 1.0);
/// let command = law.command(&Slot::new(3.0, std::f64::consts::FRAC_PI_2), &agent, &leaders.at(0.0));
/// // Already in its slot and moving with it: nothing to correct.
/// assert!(command.turn_rate.abs() < 1e-12 && command.accel.abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    pub gains: Gains,
    /// v_f, m/s: below it the turn rate is regularised and forward drive kept.
    pub speed_floor: f64,
    /// k_v, 1/s: how fast an agent below the floor is brought back up to it.
    pub speed_recovery: f64,
    /// ε: the law tracks the slot point directly within ε·dᵢ of VL1.
    pub leader_clearance: f64,
}

impl Default for Law {
    fn default() -> Self {
        Self { gains: Gains::default(), speed_floor: 0.25, speed_recovery: 2.0, leader_clearance: 0.1 }
    }
}

impl Law {
    #[must_use]
    pub fn new(gains: Gains) -> Self {
        Self { gains, ..Self::default() }
    }

    #[must_use]
    pub fn speed_floor(mut self, speed_floor: f64) -> Self {
        self.speed_floor = speed_floor;
        self
    }

    #[must_use]
    pub fn leader_clearance(mut self, fraction_of_distance: f64) -> Self {
        self.leader_clearance = fraction_of_distance;
        self
    }

    /// Eq. (5): agent i's (ω, u) from its own state and the leaders' only.
    #[must_use]
    pub fn command(&self, slot: &Slot, agent: &AgentState, leaders: &LeaderState) -> Command {
        self.evaluate(slot, &agent.into(), leaders).0
    }

    /// [`command`](Self::command) for a state whose heading is given as
    /// (sin θ, cos θ), and the formation error (eq. 3) it was computed from,
    /// None exactly on VL1: one evaluation serves the controller and the
    /// metrics.
    #[must_use]
    pub(crate) fn evaluate(
        &self,
        slot: &Slot,
        agent: &HeadingVectorState,
        leaders: &LeaderState,
    ) -> (Command, Option<FormationError>) {
        let clearance = self.leader_clearance * slot.distance;
        match Relative::new(slot, agent, leaders) {
            Ok(rel) if rel.range_sq > clearance * clearance => {
                (self.drive(agent, self.polar_acceleration(&rel), LawCase::Regular), Some(rel.error))
            }
            rel => {
                let wanted = self.slot_tracking_acceleration(slot, agent, leaders);
                (self.drive(agent, wanted, LawCase::NearLeader), rel.ok().map(|r| r.error))
            }
        }
    }

    /// The formation error (eq. 3) alone, as [`evaluate`](Self::evaluate)
    /// gives it, for steps between the controller's ticks.
    #[must_use]
    pub(crate) fn error(
        &self,
        slot: &Slot,
        agent: &HeadingVectorState,
        leaders: &LeaderState,
    ) -> Option<FormationError> {
        Relative::new(slot, agent, leaders).ok().map(|r| r.error)
    }

    /// a* = F/(2R)·r̃ + G·perp(r̃), the acceleration eq. (5) asks for.
    fn polar_acceleration(&self, rel: &Relative) -> Vec2 {
        let g = &self.gains;
        let e = &rel.error;
        // F = −λ_l ė_l − γ_l (ė_l + λ_l e_l) − A
        let f = -g.lambda_distance * e.distance_sq_rate
            - g.gamma_distance * (e.distance_sq_rate + g.lambda_distance * e.distance_sq)
            - rel.a;
        // G = −λ_θ ė_θ − γ_θ (ė_θ + λ_θ e_θ) − AA
        let gg = -g.lambda_angle * e.angle_rate - g.gamma_angle * (e.angle_rate + g.lambda_angle * e.angle) - rel.aa;
        (0.5 * f * rel.inv_range_sq) * rel.position + gg * perp(rel.position)
    }

    /// Near VL1: a* = r̈* + (λ_l+γ_l)(ṙ* − ṙ) + λ_lγ_l(r* − r) for the slot point r*.
    fn slot_tracking_acceleration(&self, slot: &Slot, agent: &HeadingVectorState, leaders: &LeaderState) -> Vec2 {
        let target = slot.point(leaders);
        let g = &self.gains;
        let (sin, cos) = agent.sin_cos;
        target.acceleration
            + (g.lambda_distance + g.gamma_distance) * (target.velocity - agent.speed * Vec2::new(cos, sin))
            + (g.lambda_distance * g.gamma_distance) * (target.position - agent.position)
    }

    /// u = a*·h, ω = (a*·n)/v, regularised below the speed floor.
    fn drive(&self, agent: &HeadingVectorState, wanted: Vec2, case: LawCase) -> Command {
        let (sin, cos) = agent.sin_cos;
        let along = wanted.x * cos + wanted.y * sin;
        let across = -wanted.x * sin + wanted.y * cos;
        if agent.speed >= self.speed_floor {
            return Command { turn_rate: across / agent.speed, accel: along, case, saturation: Saturation::NONE };
        }
        let recovery = self.speed_recovery * (self.speed_floor - agent.speed);
        let case = if case == LawCase::Regular { LawCase::LowSpeed } else { case };
        Command { turn_rate: across / self.speed_floor, accel: along.max(recovery), case, saturation: Saturation::NONE }
    }
}
