//! What the law hands the plant: the controls u = (ω, u) of eq. (1), and
//! the [`Command`] that carries them with how they were obtained — which
//! branch of the law ([`LawCase`]) and which limits clamped them
//! ([`Saturation`]).
//!
//! The law ([`law`](super::law)) makes commands and the limits
//! ([`limits`](super::limits)) clamp them; both read this file and neither
//! reads the other.

/// The controls of eq. (1): turn rate ω (rad/s) and forward acceleration u (m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    pub turn_rate: f64,
    pub accel: f64,
}

/// Which branch of the law produced a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LawCase {
    /// Eq. (5) exactly.
    Regular,
    /// Speed below the floor: turn rate regularised, forward drive kept.
    LowSpeed,
    /// Within the clearance of VL1: Cartesian tracking of the slot point.
    /// Takes precedence over `LowSpeed`.
    NearLeader,
    /// No law: the agent has failed and its motors are off; it coasts
    /// (`sim::coast`), its drive train acting as tyres only.
    Unpowered,
}

/// One agent's controls from the law, with how they were obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// ω, rad/s.
    pub turn_rate: f64,
    /// u, m/s².
    pub accel: f64,
    pub case: LawCase,
    /// The limits this command was clamped to, if any (see
    /// [`Limits::saturate`](super::Limits::saturate)).
    pub saturation: Saturation,
}

/// Which bounds a saturated command hit (a set of flags).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Saturation(u8);

impl Saturation {
    pub const NONE: Self = Self(0);
    /// |ω| was clamped to ω_max.
    pub const TURN_RATE: Self = Self(1);
    /// |u| was clamped to u_max.
    pub const ACCEL: Self = Self(2);
    /// u was raised so the speed stays at or above V_min.
    pub const SPEED_MIN: Self = Self(4);
    /// u was lowered so the speed stays at or below V_max.
    pub const SPEED_MAX: Self = Self(8);
    /// (ω, u) were brought onto what the tyres can give ([`Grip`](super::Grip)).
    pub const GRIP: Self = Self(16);

    #[must_use]
    pub fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// True when any bound was hit.
    #[must_use]
    pub fn any(self) -> bool {
        self.0 != 0
    }
}

impl std::ops::BitOr for Saturation {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

impl std::ops::BitOrAssign for Saturation {
    fn bitor_assign(&mut self, rhs: Self) {
        self.0 |= rhs.0;
    }
}
