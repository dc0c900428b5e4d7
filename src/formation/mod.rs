//! Formation control by two virtual leaders (paper §2).
//!
//! A formation is set by two virtual leaders VL1 and VL2 ([`Leaders`]):
//! agent i holds distance dᵢ from VL1 and angle αᵢ from the VL1→VL2 axis
//! ([`Slot`]). Each agent's error involves that agent only (eq. 3), so each
//! agent's law reads its own state and the leaders', and the scheme scales
//! to any number of agents.
//!
//! | paper | here |
//! | --- | --- |
//! | eq. (1), z = (x, y, θ, v), u = (ω, u) | [`AgentState`], [`Controls`] |
//! | eq. (2)–(3), Eᵢ = (e_l, e_θ) | [`formation_error`] |
//! | eq. (4), A, B, C, AA, BB, CC | [`error_terms`] (two printed typos corrected, see [`error`]) |
//! | eq. (5), the 2×2 solve | [`Law::command`] (closed form, singular cases in [`law`]) |
//! | agent limits | [`Limits::saturate`] |
//! | a ring respaced after a failure: slots whose α moves | [`respace`], [`Slot::moving`] |
//!
//! The errors are
//!
//! ```text
//! e_l = ‖rᵢ − r_v1‖² − dᵢ²
//! e_θ = wrap(∠(rᵢ − r_v1) − ∠(r_v2 − r_v1) − αᵢ)
//! ```
//!
//! and the law makes each obey ë + (λ+γ)ė + λγe = 0.

pub mod agent;
pub mod command;
pub mod error;
pub mod grip;
pub mod law;
pub mod leaders;
pub mod limits;
pub mod live_track;
pub mod path;
pub mod recorded;
pub mod respace;
pub mod slot;

pub use agent::{AgentState, HeadingVectorState};
pub use command::{Command, Controls, LawCase, Saturation};
pub use error::{ErrorTerms, FormationError, error_terms, formation_error, formation_error_at, slot_error_terms};
pub use grip::Grip;
pub use law::{Gains, Law};
pub use leaders::{LeaderState, Leaders};
pub use limits::Limits;
pub use live_track::LiveTrack;
pub use path::{Maneuver, Path, PointState, UnicycleTrack};
pub use recorded::{RecordedTrack, Sample};
pub use slot::Slot;
