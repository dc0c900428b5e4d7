//! Formation errors Eᵢ (eq. 3), their rates, and the terms of their second
//! derivatives (eq. 4), as derived here rather than as printed.
//!
//! With r̃ = rᵢ − r_v1, ṽ = ṙᵢ − ṙ_v1, R = ‖r̃‖², h = (cos θ, sin θ) and
//! n = (−sin θ, cos θ):
//!
//! ```text
//! e_l  = R − d²                          ė_l = 2 r̃·ṽ
//! e_θ  = wrap(∠r̃ − ∠(r_v2 − r_v1) − α)    ė_θ = (r̃ × ṽ)/R − φ̇_B − α̇
//! ë_l  = A  + B·u  + C·ω      ë_θ = AA + BB·u + CC·ω
//! A  = 2‖ṽ‖² − 2 r̃·r̈_v1                 B  = 2 r̃·h      C  = 2v (r̃·n)
//! AA = −(r̃ × r̈_v1)/R − (r̃ × ṽ)(2 r̃·ṽ)/R² − φ̈_B − α̈
//! BB = (r̃ × h)/R = −(r̃·n)/R             CC = v (r̃·h)/R
//! ```
//!
//! where φ_B = ∠(r_v2 − r_v1) is the frame angle and × the planar cross
//! product. A slot whose angle moves (respacing) adds −α̇ to ė_θ and −α̈ to
//! AA: e_θ has −α(t) in it, and nothing else does (the paper's slots are
//! fixed: α̇ = α̈ = 0). Corrections to the printed eq. (4):
//!
//! - BB is printed (x̃ cos θ − ỹ sin θ)/R; the derivative of
//!   (x̃ỹ' − ỹx̃')/R with respect to u is (x̃ sin θ − ỹ cos θ)/R.
//! - The VL2 term of AA is printed with absolute accelerations (ẍ_v2, ÿ_v2);
//!   it is the second derivative of the frame angle, which takes VL2's
//!   acceleration relative to VL1.
//!
//! A, B, C and CC are as printed. The determinant of eq. (5)'s matrix is
//! C·BB − B·CC = −2v exactly, whatever the position: the system is singular
//! only at zero speed, and ill-conditioned (terms ∝ 1/R) near VL1.

use super::agent::{AgentState, HeadingVectorState};
use super::leaders::LeaderState;
use super::slot::Slot;
use crate::geometry::{UndefinedAngle, Vec2, cross};

/// Eq. (3) and its time derivative for one agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationError {
    /// e_l = ‖r̃‖² − d², m².
    pub distance_sq: f64,
    /// e_θ, rad, wrapped to (−π, π].
    pub angle: f64,
    /// ė_l, m²/s.
    pub distance_sq_rate: f64,
    /// ė_θ, rad/s.
    pub angle_rate: f64,
    /// ‖r̃‖ − d, m: the distance error reported in metrics.
    pub distance: f64,
}

/// The terms of eq. (4): ë_l = A + B·u + C·ω, ë_θ = AA + BB·u + CC·ω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorTerms {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub aa: f64,
    pub bb: f64,
    pub cc: f64,
}

/// What one law evaluation needs: the errors and the drift terms A, AA.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Relative {
    /// r̃ = rᵢ − r_v1
    pub position: Vec2,
    /// ‖r̃‖²
    pub range_sq: f64,
    /// 1/‖r̃‖², the one division every 1/R term shares.
    pub inv_range_sq: f64,
    pub error: FormationError,
    /// A of eq. (4)
    pub a: f64,
    /// AA of eq. (4)
    pub aa: f64,
}

impl Relative {
    /// Fails when the agent is exactly on VL1, where ∠r̃ is undefined.
    #[inline(always)]
    pub(crate) fn new(slot: &Slot, agent: &HeadingVectorState, leaders: &LeaderState) -> Result<Self, UndefinedAngle> {
        let (sin, cos) = agent.sin_cos;
        let rel = agent.position - leaders.first.position;
        let rel_vel = agent.speed * Vec2::new(cos, sin) - leaders.first.velocity;
        let range_sq = rel.norm_squared();
        if range_sq == 0.0 {
            return Err(UndefinedAngle);
        }
        let inv_range_sq = 1.0 / range_sq;
        // e_θ = ∠r̃ − φ_B − αᵢ, wrapped: the angle of r̃ seen from the slot's
        // direction b = e(φ_B + αᵢ), atan2(b × r̃, b·r̃).
        let b = slot.direction(leaders.frame_sin_cos());
        let angle = angle_from(b.dot(&rel), cross(b, rel));
        let angular_momentum = cross(rel, rel_vel); // N = x̃ỹ' − ỹx̃'
        let range_sq_rate = 2.0 * rel.dot(&rel_vel); // R' = ė_l
        let accel1 = leaders.first.acceleration;
        let d = slot.distance;
        let mut error = FormationError {
            distance_sq: range_sq - d * d,
            angle,
            distance_sq_rate: range_sq_rate,
            angle_rate: angular_momentum * inv_range_sq - leaders.frame_rate(),
            distance: range_sq.sqrt() - d,
        };
        if slot.is_moving() {
            error.angle_rate -= slot.alpha_rate;
        }
        // A = 2‖ṽ‖² − 2 r̃·r̈_v1
        let a = 2.0 * rel_vel.norm_squared() - 2.0 * rel.dot(&accel1);
        // AA = −(r̃ × r̈_v1)/R − N·R'/R² − φ̈_B
        let mut aa = -cross(rel, accel1) * inv_range_sq
            - angular_momentum * range_sq_rate * (inv_range_sq * inv_range_sq)
            - leaders.frame_accel();
        if slot.is_moving() {
            aa -= slot.alpha_accel;
        }
        Ok(Self { position: rel, range_sq, inv_range_sq, error, a, aa })
    }
}

/// atan2(y, x) in (−π, π]: by the series of `small_angle` where the
/// angle is small (a formation near its slots), the library otherwise.
#[inline]
fn angle_from(x: f64, y: f64) -> f64 {
    if x > 0.0 && y.abs() <= crate::small_angle::SMALL * x {
        return crate::small_angle::atan(y / x);
    }
    let a = y.atan2(x);
    // atan2 gives −π for (x < 0, y = −0.0); the range is (−π, π].
    if a == -std::f64::consts::PI { std::f64::consts::PI } else { a }
}

/// Eq. (3): agent i's formation error and its rate.
pub fn formation_error(
    slot: &Slot,
    agent: &AgentState,
    leaders: &LeaderState,
) -> Result<FormationError, UndefinedAngle> {
    Relative::new(slot, &agent.into(), leaders).map(|r| r.error)
}

/// Eq. (3) for a state whose heading is given as (sin θ, cos θ): what a
/// plant that carries its headings' unit vectors measures.
pub fn formation_error_at(
    slot: &Slot,
    agent: &HeadingVectorState,
    leaders: &LeaderState,
) -> Result<FormationError, UndefinedAngle> {
    Relative::new(slot, agent, leaders).map(|r| r.error)
}

/// Eq. (4), corrected: the drift and control terms of ë_l and ë_θ, for a
/// fixed slot (the terms do not depend on which).
pub fn error_terms(agent: &AgentState, leaders: &LeaderState) -> Result<ErrorTerms, UndefinedAngle> {
    slot_error_terms(&Slot::new(0.0, 0.0), agent, leaders)
}

/// Eq. (4) for `slot`: a slot whose angle moves adds −α̈ to AA.
pub fn slot_error_terms(slot: &Slot, agent: &AgentState, leaders: &LeaderState) -> Result<ErrorTerms, UndefinedAngle> {
    let state = HeadingVectorState::from(agent);
    let (sin, cos) = state.sin_cos;
    let rel = Relative::new(slot, &state, leaders)?;
    let along = rel.position.dot(&Vec2::new(cos, sin)); // r̃·h
    let across = rel.position.dot(&Vec2::new(-sin, cos)); // r̃·n
    let v = agent.speed;
    Ok(ErrorTerms {
        a: rel.a,
        b: 2.0 * along,
        c: 2.0 * v * across,
        aa: rel.aa,
        bb: -across * rel.inv_range_sq,
        cc: v * along * rel.inv_range_sq,
    })
}
