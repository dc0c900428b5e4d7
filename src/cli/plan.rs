//! `vigil plan`: naive, paper and exact ring sizes, from a world or flags.

use std::path::Path;
use std::process::ExitCode;

use super::CliError;
use crate::geometry::Vec2;
use crate::surveillance::{EstimateBudget, Plan, PlanRequest};
use crate::world;
use crate::world::validate::Rule;

/// The sizing flags of `vigil plan` (degrees and m/s, as typed).
#[derive(Debug, Clone, Copy)]
pub struct PlanFlags {
    pub fov_deg: Option<f64>,
    pub speed_min: Option<f64>,
    pub speed_max: Option<f64>,
    pub axis_deg: Option<f64>,
    pub radius: Option<f64>,
    pub spin_deg_s: Option<f64>,
    pub target_speed: Option<f64>,
}

impl PlanFlags {
    /// The names of the values given (world-file spelling).
    fn given(&self) -> Vec<&'static str> {
        [
            ("fov_deg", self.fov_deg),
            ("speed_min", self.speed_min),
            ("speed_max", self.speed_max),
            ("axis_deg", self.axis_deg),
            ("radius", self.radius),
            ("spin_deg_s", self.spin_deg_s),
            ("target_speed", self.target_speed),
        ]
        .into_iter()
        .filter_map(|(name, v)| v.map(|_| name))
        .collect()
    }
}

fn request_from_world(path: &Path) -> Result<(PlanRequest, world::Scenario), CliError> {
    let s = world::load(path)?;
    let request = s.plan_request().ok_or_else(|| {
        CliError::Input(format!(
            "{}: `agent.sensor`: plan sizes a sensor ring; the world has no sensor",
            path.display()
        ))
    })?;
    Ok((request, s))
}

fn request_from_flags(f: &PlanFlags) -> Result<PlanRequest, CliError> {
    // The flags obey the world file's rules for the same quantities.
    let check = |v: f64, flag: &str, rule: Rule| rule.check(v).map_err(|m| CliError::Input(format!("`--{flag}`: {m}")));
    let need = |v: Option<f64>, flag: &str, rule: Rule| {
        let v = v.ok_or_else(|| CliError::Input(format!("plan needs --{flag} (or a world file)")))?;
        check(v, flag, rule)
    };
    let mut request = PlanRequest::new(
        need(f.fov_deg, "fov-deg", Rule::FovDeg)?.to_radians(),
        need(f.speed_min, "speed-min", Rule::Positive)?,
        need(f.speed_max, "speed-max", Rule::Positive)?,
    );
    if let Some(axis) = f.axis_deg {
        request = request.axis(check(axis, "axis-deg", Rule::Finite)?.to_radians());
    }
    if let (Some(d), Some(spin), Some(v_t)) = (f.radius, f.spin_deg_s, f.target_speed) {
        let d = check(d, "radius", Rule::Positive)?;
        let spin = check(spin, "spin-deg-s", Rule::Finite)?;
        let v_t = check(v_t, "target-speed", Rule::Positive)?;
        request = request.ring(d, spin.to_radians(), v_t);
    }
    Ok(request)
}

pub fn plan(world: Option<&Path>, flags: &PlanFlags, json: bool) -> Result<ExitCode, CliError> {
    let (request, scenario) = match world {
        Some(path) => {
            let (r, s) = request_from_world(path)?;
            (r, Some(s))
        }
        None => (request_from_flags(flags)?, None),
    };
    let plan = sized(request, scenario)?;
    if json {
        let text = serde_json::to_string_pretty(&plan).map_err(|e| CliError::Failed(e.to_string()))?;
        super::emit_json(&format!("{text}\n"))?;
    } else {
        super::emit(&plan.to_string())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The plan, as `vigil plan --json` prints it, for a resolved world
/// (`scenario`) or for the flags given.
pub fn plan_json(scenario: Option<&world::Scenario>, flags: &PlanFlags) -> Result<serde_json::Value, CliError> {
    let given = flags.given();
    let (request, scenario) = match scenario {
        Some(_) if !given.is_empty() => {
            return Err(CliError::Input(format!(
                "plan sizes a world's ring or one from the values given, not both (given with a world: {})",
                given.join(", ")
            )));
        }
        Some(s) => {
            let request = s.plan_request().ok_or_else(|| {
                CliError::Input("`agent.sensor`: plan sizes a sensor ring; the world has no sensor".to_owned())
            })?;
            (request, Some(s.clone()))
        }
        None => (request_from_flags(flags)?, None),
    };
    serde_json::to_value(sized(request, scenario)?).map_err(|e| CliError::Failed(e.to_string()))
}

/// The ring sized for `request`, with the fault margin of a world's ring.
fn sized(request: PlanRequest, scenario: Option<world::Scenario>) -> Result<Plan, CliError> {
    let mut plan: Plan = request.build().map_err(|e| CliError::Input(format!("cannot size the ring: {e}")))?;
    // A world's ring round its target: what it can lose.
    if let Some(s) = scenario.filter(|s| s.target.is_some() && !s.slots.is_empty()) {
        let alphas: Vec<f64> = s.slots.iter().map(|slot| slot.alpha).collect();
        plan.fault = Some(
            request
                .fault_margin(&alphas, s.leaders.spin - s.target.as_ref().map_or(0.0, |t| t.turn_rate))
                .map_err(|e| CliError::Input(format!("cannot size the ring: {e}")))?,
        );
        if s.tracking.is_some_and(|t| t.fusion.per_agent()) {
            plan.estimate_budget = estimate_budget(&s)?;
        }
    }
    Ok(plan)
}

/// The world's ring run with exact knowledge of the target (its
/// `[tracking]` and `[communication]` left out), on the kinematic plant:
/// the smallest, over the settled steps, of the target's largest depth in
/// any live agent's footprint (see [`EstimateBudget`]).
fn estimate_budget(s: &world::Scenario) -> Result<Option<EstimateBudget>, CliError> {
    let Some(sensor) = s.agent.sensor else { return Ok(None) };
    let exact = world::Scenario { tracking: None, communication: None, ..s.clone() };
    let mut depths = Depths { sensor, settle_time: s.settle_time, least: None };
    crate::sim::run::run(&exact, crate::sim::PlantKind::Kinematic, &mut depths, &mut |_| true)
        .map_err(|e| CliError::Failed(format!("the estimate budget's run failed: {e}")))?;
    Ok(depths.least.map(|(metres, at_s)| EstimateBudget { metres, at_s }))
}

/// The least, over settled views, of the target's largest footprint depth.
struct Depths {
    sensor: crate::surveillance::Sensor,
    settle_time: f64,
    least: Option<(f64, f64)>,
}

impl crate::sim::Observer for Depths {
    fn observe(&mut self, v: &crate::sim::StepView<'_>) -> Result<(), String> {
        let Some(target) = v.target.filter(|_| v.time >= self.settle_time) else { return Ok(()) };
        let deepest = (0..v.x.len())
            .filter(|&i| v.live(i))
            .map(|i| self.sensor.depth(Vec2::new(v.x[i], v.y[i]), v.heading.angle(i), target.position))
            .fold(0.0, f64::max);
        if self.least.is_none_or(|(d, _)| deepest < d) {
            self.least = Some((deepest, v.time));
        }
        Ok(())
    }
}
