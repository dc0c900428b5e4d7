//! Sensor footprints, the separation angle β, feasible regions and ring
//! sizing (paper §3): how many agents, and where on a ring of radius d about
//! a moving target, so that the target is always inside some footprint.
//!
//! # The equations as implemented
//!
//! The target moves as a unicycle at speed V_t, heading θ_t. Agent i holds
//! the slot at angle ψ = φ + αᵢ on the ring and drives along the ring's
//! velocity (eq. 6); write w = φ̇d and κ = ψ − θ_t.
//!
//! | eq. | quantity | as implemented |
//! | --- | --- | --- |
//! | (8) | separation angle | β = (ψ + π) − (θᵢ + q): direction to the target minus the sensor axis |
//! | (9) | agent speed | Vᵢ² = V_t² + w² − 2V_t·w·sin κ |
//! | (10) | feasibility | \|V_t − \|w\|\| ≥ V_min and V_t + \|w\| ≤ V_max |
//! | (11) | β on the ring, q = π/2 | β = ∠(w − V_t sin κ, V_t cos κ); for any q add π/2 − q |
//! | (12) | ∂β/∂κ | (V_t² − V_t w sin κ)/(w² + V_t² − 2V_t w sin κ) |
//! | (13) | max ∂β/∂κ, case I | V_t/(V_t − \|w\|), over region I (V_max + V_min)/(2V_min) |
//! | (14) | N_I* | ⌈π(V_max + V_min)/(γ V_min)⌉, spacing 2π/N |
//! | (15) | max\|β\|, case II | arcsin(V_t/\|w\|), over region II arctan((V_max − V_min)/(2√(V_max V_min))) |
//! | (16) | N_II* | 1 if γ/2 ≥ max\|β\|, else ⌈π/Δ₂⌉, Δ₂ = 2 arcsin((w/V_t) sin(γ/2)) − γ, spacing π/N |
//!
//! The target is seen when |β| ≤ γ/2 and d ∈ [L_min, L_max].
//!
//! # Corrections to the printed text
//!
//! - Eq. (8) prints β = q − θᵢ + (φ + αᵢ); that is the geometry only at
//!   q = π/2, the paper's value. For any q, β = π − q − θᵢ + φ + αᵢ.
//! - Eq. (9) prints 2Vᵢ φ̇d sin(θ_t + φ + αᵢ): the factor is V_t and the
//!   sine is of θ_t − φ − αᵢ = −κ (eq. 12's denominator agrees).
//! - Eq. (13) prints |φ| for |φ̇|.
//! - Eq. (15) prints (V_max − V_min)/(2√V_max V_min), the root over V_max
//!   only; the value is arctan((V_max − V_min)/(2√(V_max V_min))) = arcsin(ρ),
//!   ρ = (V_max − V_min)/(V_max + V_min), as the text after it prints.
//! - Eq. (16) needs Δ₂ where it is smallest, which over region II is the
//!   apex ((V_max − V_min)/2, (V_max + V_min)/2); it is defined only where
//!   (w/V_t) sin(γ/2) ≤ 1, i.e. where that point's own max|β| > γ/2.
//! - "β ≤ γ/2" in the text means |β| ≤ γ/2.
//!
//! Eqs. (11), (12), (14) and the case-II argument check out. With those
//! corrections the paper's counts never miss (the tests brute-force this),
//! but they are conservative: eq. (14) bounds |∂β/∂κ| over all κ, while only
//! the κ near the sensor matter. Exactly (see [`visibility`]), at q = π/2 in
//! case I the target is seen on one arc of κ of length
//! γ + 2 arcsin((w/V_t) sin(γ/2)): wider than γ for φ̇ > 0 (so the naive
//! ⌈2π/γ⌉ then suffices) and narrowest at the φ̇ < 0 apex, giving
//! N = ⌈2π/(γ − 2 arcsin(ρ sin(γ/2)))⌉ ≤ N_I*. [`sizing`] computes this for
//! any envelope and axis, and [`plan`] puts it beside the paper's N.
//!
//! # Files
//!
//! | file | holds |
//! | --- | --- |
//! | [`sensor`] | the footprint: exact containment, convex pieces, AABB |
//! | [`separation`] | β and ∂β/∂κ on the ring (eqs. 8, 9, 11–13, 15) |
//! | [`feasible`] | regions I and II of eq. (10) |
//! | [`visibility`] | the exact set of κ where the target is seen |
//! | [`arcs`] | arcs on the circle and the gaps they leave |
//! | [`layout`] | the ring's layout families (full and half circle) and ⌈x⌉ for counts |
//! | [`paper`] | naive, N_I* and N_II* (eqs. 14–16) |
//! | [`envelope`] | the (V_t, φ̇d) set a ring must handle |
//! | [`sizing`] | the exact minimal ring and its minimality witnesses |
//! | [`plan`] | `vigil plan`'s table and the world file's ring slots |
//! | [`fault`] | the fault margin: failures a respaced ring survives, the gap one leaves in a held ring |

pub mod arcs;
pub mod envelope;
pub mod evasion;
pub mod fault;
pub mod feasible;
pub mod layout;
pub mod paper;
pub mod plan;
pub mod sensor;
pub mod separation;
pub mod sizing;
pub mod visibility;

pub use envelope::{Envelope, EnvelopeError};
pub use fault::{FaultMargin, HoldGap, fault_margin};
pub use feasible::{Case, Infeasible, LimitsError, SpeedLimits};
pub use plan::{AgentRule, EstimateBudget, Plan, PlanError, PlanRequest, RingSpec, ring_slots};
pub use sensor::{Aabb, Aperture, EDGE_TOL, FootprintTest, PieceFit, Sensor, SensorError};
pub use separation::{RingMotion, separation_from_pose};
pub use sizing::{Certificate, ExactSizing, Family, SizingError, size_exact};
pub use visibility::{Visible, visible_set};
