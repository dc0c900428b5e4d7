//! The world file as written: serde types mirroring DESIGN.md's keys one
//! to one, every table closed to unknown keys, every value that validation
//! checks wrapped in [`Spanned`] so an error can point at it.
//!
//! Nothing here is checked beyond TOML types; [`super::validate`] turns a
//! [`WorldFile`] into a [`super::Scenario`].

use serde::Deserialize;
use toml::Spanned;

pub type Number = Spanned<f64>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    pub world: WorldSection,
    #[serde(default)]
    pub agent: AgentSection,
    #[serde(default)]
    pub controller: ControllerSection,
    pub target: Option<TargetSection>,
    pub formation: Option<Spanned<FormationSection>>,
    pub navigation: Option<Spanned<NavigationSection>>,
    pub scenario: Option<Spanned<ScenarioSection>>,
    pub initial: Option<InitialSection>,
    pub tracking: Option<Spanned<TrackingSection>>,
    pub communication: Option<Spanned<CommunicationSection>>,
    pub safety: Option<Spanned<SafetySection>>,
    #[serde(default)]
    pub obstacle: Vec<Spanned<ObstacleSection>>,
    pub map: Option<Spanned<MapSection>>,
    pub output: Option<Spanned<OutputSection>>,
    #[serde(default)]
    pub event: Vec<Spanned<EventSection>>,
    pub expect: Option<Spanned<toml::Table>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    pub name: Option<String>,
    pub duration: Number,
    pub dt: Number,
    pub seed: Option<Spanned<i64>>,
    pub settle_time: Option<Number>,
    /// Record every k-th step in trajectory.csv (default: about 10 rows per second).
    pub record_every: Option<Spanned<i64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSection {
    pub radius: Option<Number>,
    pub mass: Option<Number>,
    pub speed_min: Option<Number>,
    pub speed_max: Option<Number>,
    pub accel_max: Option<Number>,
    pub turn_rate_max_deg_s: Option<Number>,
    pub turn_accel_max_deg_s2: Option<Number>,
    pub safety_distance: Option<Number>,
    /// `"ideal"` or `{ friction = μ }`.
    pub no_slip: Option<Spanned<toml::Value>>,
    pub contact_friction: Option<Number>,
    /// `"unicycle"` or `{ differential = { track = w } }`.
    pub drive: Option<Spanned<toml::Value>>,
    /// σ of what the law reads of its own agent.
    pub noise: Option<Spanned<NoiseSection>>,
    pub restitution: Option<Number>,
    pub sensor: Option<Spanned<SensorSection>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSection {
    pub position: Option<Number>,
    pub heading_deg: Option<Number>,
    pub speed: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    pub fov_deg: Number,
    pub range_min: Option<Number>,
    pub range_max: Number,
    pub axis_deg: Option<Number>,
    /// Obstacles block the line of sight (default: when the world has any).
    pub occlusion: Option<Spanned<bool>>,
    /// Other robots' bodies block it too (default false).
    pub occluded_by_agents: Option<Spanned<bool>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    pub lambda: Option<Spanned<[f64; 2]>>,
    pub gamma: Option<Spanned<[f64; 2]>>,
    pub speed_floor: Option<Number>,
    pub leader_clearance: Option<Number>,
    /// s, a whole number of dt.
    pub period: Option<Number>,
    /// s, 0 to 10.
    pub latency: Option<Number>,
    /// `"aware"` or `"unaware"`.
    pub grip: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSection {
    /// `script` (the default: start, speed, turn rate, maneuvers) or
    /// `track` (a recorded path from `track`).
    pub behaviour: Option<Spanned<String>>,
    /// A CSV of t, x, y[, heading_deg, speed], relative to the world file.
    pub track: Option<Spanned<String>>,
    /// `evade`: robots nearer than this are run from, m.
    pub evade_range: Option<Number>,
    /// `evade`: the turn-rate bound, °/s.
    pub turn_rate_max_deg_s: Option<Number>,
    /// `evade`: the box it stays in.
    pub arena: Option<Spanned<RegionSection>>,
    /// `evade`: σ of its wander angle's walk, °/√s.
    pub wander_deg: Option<Number>,
    pub x: Option<Number>,
    pub y: Option<Number>,
    pub heading_deg: Option<Number>,
    pub speed: Option<Number>,
    pub turn_rate_deg_s: Option<Number>,
    pub radius: Option<Number>,
    #[serde(default)]
    pub maneuvers: Vec<Spanned<ManeuverSection>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingSection {
    pub range_sigma: Option<Number>,
    pub bearing_sigma_deg: Option<Number>,
    /// s, detections reach the estimate this late (whole steps).
    pub latency: Option<Number>,
    pub drop: Option<Number>,
    /// `"constant_velocity"` or `"constant_turn"`.
    pub model: Option<Spanned<String>>,
    /// m/s²
    pub process_noise: Option<Number>,
    /// deg/s², the constant-turn model's turn-rate noise.
    pub turn_noise_deg_s2: Option<Number>,
    pub initial_sigma: Option<Spanned<InitialSigmaSection>>,
    /// `"shared"`, `"local"` or `"ci"`.
    pub fusion: Option<Spanned<String>>,
    /// `"determinant"` or `"trace"`: what covariance intersection minimises.
    pub criterion: Option<Spanned<String>>,
    /// s, σ of each agent's clock offset (per-agent estimates).
    pub clock_sigma: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommunicationSection {
    /// m (topology "range").
    pub range: Option<Number>,
    pub drop: Option<Number>,
    /// s, whole steps.
    pub latency: Option<Number>,
    /// s between an agent's broadcasts, whole steps.
    pub period: Option<Number>,
    /// `"range"` or `"complete"`.
    pub topology: Option<Spanned<String>>,
    pub line_of_sight: Option<Spanned<bool>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetySection {
    /// `"cbf"` or `"none"`.
    pub filter: Option<Spanned<String>>,
    /// m between surfaces.
    pub margin: Option<Number>,
    /// 1/s
    pub gain: Option<Number>,
    /// m
    pub horizon: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSigmaSection {
    pub position: Option<Number>,
    pub heading_deg: Option<Number>,
    pub speed: Option<Number>,
    pub turn_rate_deg_s: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManeuverSection {
    pub at: Number,
    pub speed: Option<Number>,
    pub turn_rate_deg_s: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationSection {
    pub leader: Spanned<String>,
    pub b1: Option<Number>,
    pub phase_deg: Option<Number>,
    pub spin_deg_s: Option<Number>,
    pub radius: Option<Number>,
    /// `"paper"`, `"exact"`, `"naive"` or a whole number.
    pub agents: Option<Spanned<toml::Value>>,
    pub first_alpha_deg: Option<Number>,
    pub slots: Option<Spanned<Vec<Spanned<SlotSection>>>>,
    /// Concentric rings of evenly spaced slots, for a large team.
    pub rings: Option<Spanned<RingsSection>>,
    pub path: Option<Spanned<PathSection>>,
    /// `"hold"` or `"respace"`.
    pub on_failure: Option<Spanned<String>>,
    pub respace_rate_deg_s: Option<Number>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationSection {
    pub goals: Option<Spanned<Vec<Spanned<[f64; 2]>>>>,
    /// m
    pub tolerance: Option<Number>,
    /// `"goal"`.
    pub law: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSection {
    /// `"antipodal"` or `"crossing"`.
    pub kind: Spanned<String>,
    pub agents: Spanned<i64>,
    /// m, antipodal.
    pub radius: Option<Number>,
    /// m, crossing.
    pub width: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JitterSection {
    pub position: Option<Number>,
    pub heading_deg: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingsSection {
    /// Rings, a whole number ≥ 1.
    pub count: Number,
    /// Slots on each ring, a whole number ≥ 1.
    pub per_ring: Number,
    /// The innermost ring's d, m.
    pub radius: Number,
    /// From one ring to the next, m.
    pub spacing: Number,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotSection {
    pub d: Number,
    pub alpha_deg: Number,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSection {
    pub kind: Spanned<String>,
    pub start: Option<Spanned<[f64; 2]>>,
    pub velocity: Option<Spanned<[f64; 2]>>,
    pub center: Option<Spanned<[f64; 2]>>,
    pub radius: Option<Number>,
    pub speed: Option<Number>,
    pub phase_deg: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// Every agent starts on its slot point, moving with it.
    pub at_slots: Option<Spanned<bool>>,
    pub region: Option<Spanned<RegionSection>>,
    pub speed: Option<Number>,
    pub poses: Option<Spanned<Vec<Spanned<PoseSection>>>>,
    pub jitter: Option<Spanned<JitterSection>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSection {
    pub x: Spanned<[f64; 2]>,
    pub y: Spanned<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSection {
    pub x: Number,
    pub y: Number,
    pub heading_deg: Option<Number>,
    pub speed: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSection {
    pub at: Number,
    /// `agent_fail`, `sensor_fail`, `sensor_restore` or `agent_join`.
    pub kind: Spanned<String>,
    pub agent: Option<Spanned<i64>>,
    pub pose: Option<Spanned<PoseSection>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSection {
    pub shape: Spanned<String>,
    /// A box's or circle's.
    pub center: Option<Spanned<[f64; 2]>>,
    pub size: Option<Spanned<[f64; 2]>>,
    pub radius: Option<Number>,
    pub angle_deg: Option<Number>,
    /// A polygon's corners or a polyline's points.
    pub points: Option<Spanned<Vec<[f64; 2]>>>,
    /// A polyline's wall width, m.
    pub thickness: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSection {
    /// An occupancy image (PNG or PGM), relative to the world file.
    pub image: Spanned<String>,
    /// m per pixel.
    pub resolution: Number,
    /// The image's lower-left corner, m [0, 0].
    pub origin: Option<Spanned<[f64; 2]>>,
    /// Darkness above which a pixel is occupied, 0–1 [0.65].
    pub threshold: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Also write run.mcap with `--out` [false].
    pub mcap: Option<Spanned<bool>>,
}
