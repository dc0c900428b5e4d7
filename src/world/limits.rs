//! The bounds on a world's size and numbers: how large a value, how many
//! steps, agents, obstacles and maneuvers a world file may ask for. Each is
//! far beyond any scenario and small enough that no input can make the run
//! overflow, exhaust memory or run for days.
//!
//! [`super::validate`] checks every table against them; [`super::ring`]
//! bounds a ring's `agents = N` by [`MAX_AGENTS`]. Both read them here, so
//! neither has to read the other.

/// Largest magnitude of any number in a world (m, s, m/s, …): far beyond any
/// scenario, small enough that squares and products stay finite.
pub const MAX_MAGNITUDE: f64 = 1e9;
/// Smallest value of a quantity that must be positive.
pub const MIN_POSITIVE: f64 = 1e-9;
/// The most steps a run may take.
pub const MAX_STEPS: f64 = 1e8;
/// The most commands a latency may keep in flight (about 1.6 GB).
pub const MAX_COMMANDS_IN_FLIGHT: f64 = 4e7;
/// The most agent-steps a run may take (about 17 minutes at 2 M agent-steps/s).
pub const MAX_AGENT_STEPS: f64 = 2e9;
/// Most obstacles a world may have.
pub const MAX_OBSTACLES: usize = 1_000;
/// Most target maneuvers a world may have.
pub const MAX_MANEUVERS: usize = 10_000;
/// Most agents a world may have (explicit slots or `agents = N`).
pub const MAX_AGENTS: usize = 100_000;

/// Smallest sensor field of view, degrees: narrower is no sensor a ring
/// could be sized for.
pub const MIN_FOV_DEG: f64 = 0.01;
