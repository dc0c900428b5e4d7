//! From the world file as written to a [`Scenario`]: every value checked
//! (finite, positive where physical, ordered where it is a range), units
//! converted (degrees to radians), defaults filled in, the ring laid out and
//! the initial poses drawn from the seed.

use std::f64::consts::{PI, TAU};
use std::ops::Range;

use toml::Spanned;

use super::error::{Source, WorldError};
use super::ring;
use super::scenario::{
    AgentSpec, Bound, DriveKind, EXPECTABLE_KEYS, Event, EventKind, Expectation, FailurePolicy, NoSlip, Obstacle,
    Scenario, TargetSpec,
};
use super::schema::{self, Number, WorldFile};
use crate::formation::{AgentState, Gains, Law, Leaders, Limits, Maneuver, Path, Slot, UnicycleTrack};
use crate::geometry::{Vec2, wrap_angle};
use crate::rng::Rng;
use crate::safety::Settings;
use crate::surveillance::{Sensor, SpeedLimits};
use crate::tracking::{DetectionModel, ModelKind, PriorSigma, TrackingSpec};

type Result<T> = std::result::Result<T, WorldError>;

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

/// The rules every number obeys, in a world file and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Finite, magnitude at most [`MAX_MAGNITUDE`].
    Finite,
    /// Finite and at least [`MIN_POSITIVE`].
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// A field of view: [`MIN_FOV_DEG`] ≤ γ ≤ 360.
    FovDeg,
}

impl Rule {
    /// `v` if it obeys the rule, else what was expected and what came.
    pub fn check(self, v: f64) -> std::result::Result<f64, String> {
        if !v.is_finite() {
            return Err(format!("expected a finite number, got {v}"));
        }
        if v.abs() > MAX_MAGNITUDE {
            return Err(format!("expected a number of magnitude ≤ {MAX_MAGNITUDE:e}, got {v:e}"));
        }
        let (ok, expected) = match self {
            Rule::Finite => (true, ""),
            Rule::Positive => (v >= MIN_POSITIVE, "a number > 0 (at least 1e-9)"),
            Rule::NonNegative => (v >= 0.0, "a number ≥ 0"),
            Rule::FovDeg => ((MIN_FOV_DEG..=360.0).contains(&v), "0.01 ≤ fov_deg ≤ 360"),
        };
        if ok { Ok(v) } else { Err(format!("expected {expected}, got {}", show(v))) }
    }
}

/// Checks values against the source they came from.
struct Checker<'a> {
    src: Source<'a>,
}

impl Checker<'_> {
    fn fail(&self, span: Range<usize>, key: &str, message: impl Into<String>) -> WorldError {
        self.src.error(Some(span), key, message)
    }

    /// A finite number of at most [`MAX_MAGNITUDE`] (so squares and products stay finite).
    fn finite(&self, value: &Number, key: &str) -> Result<f64> {
        self.rule(value, key, Rule::Finite)
    }

    fn rule(&self, value: &Number, key: &str, rule: Rule) -> Result<f64> {
        rule.check(*value.get_ref()).map_err(|m| self.fail(value.span(), key, m))
    }

    /// A finite number satisfying `ok`, else `expected`.
    fn check(&self, value: &Number, key: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64> {
        let v = self.finite(value, key)?;
        if ok(v) { Ok(v) } else { Err(self.fail(value.span(), key, format!("expected {expected}, got {}", show(v)))) }
    }

    fn positive(&self, value: &Number, key: &str) -> Result<f64> {
        self.rule(value, key, Rule::Positive)
    }

    fn non_negative(&self, value: &Number, key: &str) -> Result<f64> {
        self.rule(value, key, Rule::NonNegative)
    }

    /// Two numbers, each at least [`MIN_POSITIVE`].
    fn positive_pair(&self, value: &Spanned<[f64; 2]>, key: &str, what: &str) -> Result<Vec2> {
        let p = self.pair(value, key)?;
        if p.x >= MIN_POSITIVE && p.y >= MIN_POSITIVE {
            Ok(p)
        } else {
            Err(self.fail(
                value.span(),
                key,
                format!("expected {what} > 0 (at least 1e-9), got [{}, {}]", show(p.x), show(p.y)),
            ))
        }
    }

    fn or(&self, value: Option<&Number>, default: f64, f: impl Fn(&Number) -> Result<f64>) -> Result<f64> {
        value.map_or(Ok(default), f)
    }

    fn pair(&self, value: &Spanned<[f64; 2]>, key: &str) -> Result<Vec2> {
        let [a, b] = *value.get_ref();
        if a.is_finite() && b.is_finite() && a.abs() <= MAX_MAGNITUDE && b.abs() <= MAX_MAGNITUDE {
            Ok(Vec2::new(a, b))
        } else {
            Err(self.fail(
                value.span(),
                key,
                format!("expected two finite numbers of magnitude ≤ {MAX_MAGNITUDE:e}, got [{}, {}]", show(a), show(b)),
            ))
        }
    }

    fn required<'v, T>(&self, value: Option<&'v T>, span: Range<usize>, key: &str, why: &str) -> Result<&'v T> {
        value.ok_or_else(|| self.fail(span, key, format!("missing key `{key}`: {why}")))
    }
}

/// A number as a message shows it: plain, or in e-notation when extreme.
fn show(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

fn deg(value: f64) -> f64 {
    value.to_radians()
}

/// Resolves a parsed world file into a scenario. With `late_settle`, a
/// `settle_time` beyond the duration is accepted (the duration came from the
/// command line).
pub fn resolve(file: &WorldFile, src: Source<'_>, late_settle: bool) -> Result<Scenario> {
    let c = Checker { src };
    let w = &file.world;
    let duration = c.positive(&w.duration, "world.duration")?;
    let dt = c.positive(&w.dt, "world.dt")?;
    if dt > duration {
        return Err(c.fail(w.dt.span(), "world.dt", format!("expected 0 < dt ≤ duration ({duration} s), got {dt}")));
    }
    if duration / dt > MAX_STEPS {
        return Err(c.fail(w.dt.span(), "world.dt", format!("expected at most 10⁸ steps, got {:.3e}", duration / dt)));
    }
    let seed = match &w.seed {
        Some(s) if *s.get_ref() < 0 => {
            return Err(c.fail(s.span(), "world.seed", format!("expected a whole number ≥ 0, got {}", s.get_ref())));
        }
        Some(s) => *s.get_ref() as u64,
        None => 0,
    };
    let settle_time = c.or(w.settle_time.as_ref(), 0.0, |v| {
        c.check(v, "world.settle_time", |x| x >= 0.0 && (late_settle || x <= duration), "0 ≤ settle_time ≤ duration")
    })?;
    let record_every = match &w.record_every {
        Some(k) if *k.get_ref() < 1 => {
            return Err(c.fail(
                k.span(),
                "world.record_every",
                format!("expected a whole number ≥ 1, got {}", k.get_ref()),
            ));
        }
        Some(k) => *k.get_ref() as usize,
        None => ((0.1 / dt).round() as usize).max(1),
    };

    let agent = resolve_agent(&c, &file.agent)?;
    let law = resolve_controller(&c, &file.controller, agent.limits.speed_max)?;
    let (control_period_steps, control_latency_steps) = resolve_timing(&c, &file.controller, dt)?;
    let target = file.target.as_ref().map(|t| resolve_target(&c, t)).transpose()?;
    let formation = file.formation.get_ref();
    let (leaders, slots, ring) = resolve_formation(&c, &file.formation, target.as_ref(), &agent)?;
    if let (Some(target), "target") = (&target, formation.leader.get_ref().as_str()) {
        check_feasible(&c, file, target, &leaders, &slots, &agent)?;
    }
    let initial = resolve_initial(&c, file.initial.as_ref(), &leaders, &agent, slots.len(), seed)?;
    let tracking = file
        .tracking
        .as_ref()
        .map(|t| resolve_tracking(&c, t, target.as_ref(), &file.formation, dt, slots.len()))
        .transpose()?;
    if let Some(o) = file.obstacle.get(MAX_OBSTACLES) {
        return Err(c.fail(
            o.span(),
            "obstacle",
            format!("expected at most {MAX_OBSTACLES} obstacles, got {}", file.obstacle.len()),
        ));
    }
    let safety = file.safety.as_ref().map(|s| resolve_safety(&c, s)).transpose()?.flatten();
    let obstacles = file.obstacle.iter().enumerate().map(|(i, o)| resolve_obstacle(&c, o, i)).collect::<Result<_>>()?;
    let expect = file.expect.as_ref().map(|e| resolve_expect(&c, e)).transpose()?.unwrap_or_default();
    let (on_failure, respace_rate) = resolve_failure_policy(&c, formation)?;
    let events = resolve_events(&c, &file.event, duration, slots.len())?;
    // Bound the commands in flight under a latency: one per agent per tick.
    if control_latency_steps > 0 {
        let in_flight = (control_latency_steps / control_period_steps + 2) as f64 * slots.len() as f64;
        if in_flight > MAX_COMMANDS_IN_FLIGHT {
            let span = file.controller.latency.as_ref().map_or(0..0, Spanned::span);
            return Err(c.fail(
                span,
                "controller.latency",
                format!(
                    "a latency of {control_latency_steps} steps keeps {in_flight:.3e} commands in flight \
                     ({} agents), above {MAX_COMMANDS_IN_FLIGHT:e}: lengthen dt or the period, or shorten the latency",
                    slots.len()
                ),
            ));
        }
    }
    // Bound the work: agents × steps.
    let work = slots.len() as f64 * (duration / dt).round().max(1.0);
    if work > MAX_AGENT_STEPS {
        return Err(c.fail(
            w.duration.span(),
            "world.duration",
            format!(
                "expected at most {MAX_AGENT_STEPS:e} agent-steps, got {} agents × {} steps = {work:.3e} \
                 (about {:.0} min at 2 M agent-steps/s): shorten the run, lengthen dt or use fewer agents",
                slots.len(),
                (duration / dt).round(),
                work / 2e6 / 60.0
            ),
        ));
    }
    Ok(Scenario {
        name: w.name.clone().unwrap_or_else(|| {
            let stem = std::path::Path::new(src.file).file_stem().map(|s| s.to_string_lossy().into_owned());
            stem.filter(|s| !s.is_empty()).unwrap_or_else(|| src.file.to_owned())
        }),
        duration,
        dt,
        seed,
        settle_time,
        record_every,
        agent,
        law,
        control_period_steps,
        control_latency_steps,
        target,
        tracking,
        safety,
        leaders,
        slots,
        ring,
        initial,
        obstacles,
        events,
        on_failure,
        respace_rate,
        expect,
    })
}

/// Default bound on a respacing slot's α̇: 3°/s. A slot moving at α̇ has
/// ring speed |V_t ± d·(φ̇ + α̇)|, so any α̇ spends part of the speed window.
/// At the Fig. 5 point (d = 5 m, ring speeds 1.01–1.79 m/s in a window of
/// [1, 2]) nothing is left: every useful rate holds an agent at its speed
/// limit for part of the ramp. At 3°/s (0.26 m/s along the ring) one agent
/// of `ring-fault-respace.toml` rides at speed_min for 13 s of the 16 s
/// respacing, its slot error reaching 0.33 m and 10.5° before it converges
/// again (75 s), while coverage never breaks. Halving the rate doubles the
/// time the ring is uneven; a world with room in its window can go faster.
pub const RESPACE_RATE_DEG_S: f64 = 3.0;

fn resolve_failure_policy(c: &Checker<'_>, f: &schema::FormationSection) -> Result<(FailurePolicy, f64)> {
    let policy = match f.on_failure.as_ref().map(|p| (p.get_ref().as_str(), p.span())) {
        None | Some(("hold", _)) => FailurePolicy::Hold,
        Some(("respace", _)) => FailurePolicy::Respace,
        Some((other, span)) => {
            return Err(c.fail(
                span,
                "formation.on_failure",
                format!("expected \"hold\" or \"respace\", got \"{other}\""),
            ));
        }
    };
    let rate =
        c.or(f.respace_rate_deg_s.as_ref(), RESPACE_RATE_DEG_S, |v| c.positive(v, "formation.respace_rate_deg_s"))?;
    Ok((policy, deg(rate)))
}

fn resolve_events(
    c: &Checker<'_>,
    events: &[Spanned<schema::EventSection>],
    duration: f64,
    agents: usize,
) -> Result<Vec<Event>> {
    if let Some(e) = events.get(MAX_MANEUVERS) {
        return Err(c.fail(
            e.span(),
            "event",
            format!("expected at most {MAX_MANEUVERS} events, got {}", events.len()),
        ));
    }
    let mut out = Vec::with_capacity(events.len());
    // What each agent is now, as the events go: alive, and its sensor on.
    let mut alive = vec![true; agents];
    let mut seeing = vec![true; agents];
    let mut last = 0.0;
    for (i, spanned) in events.iter().enumerate() {
        let e = spanned.get_ref();
        let key = |k: &str| format!("event[{i}].{k}");
        let at = c.check(
            &e.at,
            &key("at"),
            |v| v > 0.0 && v >= last && v <= duration,
            &format!("a time > 0, not before the event before it ({last} s), within the run (≤ {duration} s)"),
        )?;
        last = at;
        let agent = |kind: &str| -> Result<usize> {
            let a = e
                .agent
                .as_ref()
                .ok_or_else(|| c.fail(spanned.span(), &key("agent"), format!("`{kind}` needs `agent = index`")))?;
            let index = *a.get_ref();
            if index < 0 || index as usize >= alive.len() {
                return Err(c.fail(
                    a.span(),
                    &key("agent"),
                    format!(
                        "expected an agent index in 0 … {} (agents by ring order, then joined ones), got {index}",
                        alive.len().saturating_sub(1)
                    ),
                ));
            }
            let index = index as usize;
            if !alive[index] {
                return Err(c.fail(a.span(), &key("agent"), format!("agent {index} has already failed")));
            }
            Ok(index)
        };
        let no_pose = |kind: &str| -> Result<()> {
            match &e.pose {
                Some(p) => {
                    Err(c.fail(p.span(), &key("pose"), format!("`{kind}` takes no pose (only agent_join does)")))
                }
                None => Ok(()),
            }
        };
        let kind = match e.kind.get_ref().as_str() {
            "agent_fail" => {
                no_pose("agent_fail")?;
                let a = agent("agent_fail")?;
                alive[a] = false;
                EventKind::AgentFail { agent: a }
            }
            "sensor_fail" => {
                no_pose("sensor_fail")?;
                let a = agent("sensor_fail")?;
                if !seeing[a] {
                    return Err(c.fail(e.kind.span(), &key("kind"), format!("agent {a}'s sensor has already failed")));
                }
                seeing[a] = false;
                EventKind::SensorFail { agent: a }
            }
            "sensor_restore" => {
                no_pose("sensor_restore")?;
                let a = agent("sensor_restore")?;
                if seeing[a] {
                    return Err(c.fail(e.kind.span(), &key("kind"), format!("agent {a}'s sensor has not failed")));
                }
                seeing[a] = true;
                EventKind::SensorRestore { agent: a }
            }
            "agent_join" => {
                if let Some(a) = &e.agent {
                    return Err(c.fail(
                        a.span(),
                        &key("agent"),
                        "a joining agent takes the next index: give no `agent`",
                    ));
                }
                let p = e.pose.as_ref().ok_or_else(|| {
                    c.fail(spanned.span(), &key("pose"), "`agent_join` needs `pose = { x, y, heading_deg, speed }`")
                })?;
                let pose = p.get_ref();
                let x = c.finite(&pose.x, &key("pose.x"))?;
                let y = c.finite(&pose.y, &key("pose.y"))?;
                let heading = deg(c.or(pose.heading_deg.as_ref(), 0.0, |v| c.finite(v, &key("pose.heading_deg")))?);
                let speed = c.or(pose.speed.as_ref(), 0.0, |v| c.finite(v, &key("pose.speed")))?;
                alive.push(true);
                seeing.push(true);
                if alive.len() > MAX_AGENTS {
                    return Err(c.fail(spanned.span(), "event", format!("expected at most {MAX_AGENTS} agents")));
                }
                EventKind::AgentJoin { pose: AgentState::new(x, y, heading, speed) }
            }
            other => {
                return Err(c.fail(
                    e.kind.span(),
                    &key("kind"),
                    format!("expected \"agent_fail\", \"sensor_fail\", \"sensor_restore\" or \"agent_join\", got \"{other}\""),
                ));
            }
        };
        out.push(Event { at, kind });
    }
    Ok(out)
}

fn resolve_agent(c: &Checker<'_>, a: &schema::AgentSection) -> Result<AgentSpec> {
    let radius = c.or(a.radius.as_ref(), 0.25, |v| c.positive(v, "agent.radius"))?;
    let mass = c.or(a.mass.as_ref(), 1.0, |v| c.positive(v, "agent.mass"))?;
    let speed_min = c.or(a.speed_min.as_ref(), 1.0, |v| c.non_negative(v, "agent.speed_min"))?;
    let speed_max = c.or(a.speed_max.as_ref(), 2.0, |v| c.positive(v, "agent.speed_max"))?;
    if speed_min >= speed_max {
        let span = a.speed_min.as_ref().or(a.speed_max.as_ref()).map_or(0..0, Spanned::span);
        return Err(c.fail(
            span,
            "agent.speed_min",
            format!("expected speed_min < speed_max ({speed_max}), got {speed_min}"),
        ));
    }
    let accel_max = c.or(a.accel_max.as_ref(), 3.0, |v| c.positive(v, "agent.accel_max"))?;
    let turn_rate_max =
        deg(c.or(a.turn_rate_max_deg_s.as_ref(), 180.0, |v| c.positive(v, "agent.turn_rate_max_deg_s"))?);
    let turn_accel_max =
        deg(c.or(a.turn_accel_max_deg_s2.as_ref(), 3600.0, |v| c.positive(v, "agent.turn_accel_max_deg_s2"))?);
    let safety_distance = c.or(a.safety_distance.as_ref(), 0.3, |v| c.non_negative(v, "agent.safety_distance"))?;
    let no_slip = match &a.no_slip {
        None => NoSlip::Ideal,
        Some(v) => resolve_no_slip(c, v)?,
    };
    let contact_friction = c.or(a.contact_friction.as_ref(), AgentSpec::BUMPER_FRICTION, |v| {
        c.check(v, "agent.contact_friction", |x| (0.0..=10.0).contains(&x), "0 ≤ contact_friction ≤ 10")
    })?;
    let restitution = c.or(a.restitution.as_ref(), AgentSpec::BUMPER_RESTITUTION, |v| {
        c.check(v, "agent.restitution", |x| (0.0..=1.0).contains(&x), "0 ≤ restitution ≤ 1")
    })?;
    let drive = match &a.drive {
        None => DriveKind::Unicycle,
        Some(v) => resolve_drive(c, v)?,
    };
    let noise = match &a.noise {
        None => [0.0; 3],
        Some(n) => {
            let n = n.get_ref();
            let sigma = |v: Option<&Number>, key: &str| c.or(v, 0.0, |v| c.non_negative(v, key));
            [
                sigma(n.position.as_ref(), "agent.noise.position")?,
                deg(sigma(n.heading_deg.as_ref(), "agent.noise.heading_deg")?),
                sigma(n.speed.as_ref(), "agent.noise.speed")?,
            ]
        }
    };
    let sensor = a.sensor.as_ref().map(|s| resolve_sensor(c, s)).transpose()?;
    Ok(AgentSpec {
        radius,
        mass,
        limits: Limits { turn_rate_max, accel_max, speed_min, speed_max },
        turn_accel_max,
        safety_distance,
        no_slip,
        contact_friction,
        restitution,
        drive,
        noise,
        sensor,
    })
}

fn resolve_drive(c: &Checker<'_>, value: &Spanned<toml::Value>) -> Result<DriveKind> {
    let expected = "expected \"unicycle\" or { differential = { track = w } } with w > 0 (m)";
    let track = match value.get_ref() {
        toml::Value::String(s) if s == "unicycle" => return Ok(DriveKind::Unicycle),
        toml::Value::Table(t) if t.len() == 1 => match t.get("differential") {
            Some(toml::Value::Table(d)) if d.len() == 1 => d.get("track"),
            _ => None,
        },
        _ => None,
    };
    let track = match track {
        Some(toml::Value::Float(w)) => *w,
        Some(toml::Value::Integer(w)) => *w as f64,
        Some(other) => {
            return Err(c.fail(value.span(), "agent.drive.differential.track", format!("{expected}, got {other}")));
        }
        None => return Err(c.fail(value.span(), "agent.drive", format!("{expected}, got {}", value.get_ref()))),
    };
    if track.is_finite() && (MIN_POSITIVE..=1e3).contains(&track) {
        Ok(DriveKind::Differential { track })
    } else {
        Err(c.fail(value.span(), "agent.drive.differential.track", format!("{expected} (at most 1000), got {track}")))
    }
}

fn resolve_no_slip(c: &Checker<'_>, value: &Spanned<toml::Value>) -> Result<NoSlip> {
    let expected = "expected \"ideal\" or { friction = μ } with μ > 0";
    match value.get_ref() {
        toml::Value::String(s) if s == "ideal" => Ok(NoSlip::Ideal),
        toml::Value::Table(t) if t.len() == 1 => match t.get("friction") {
            Some(toml::Value::Float(mu)) => Rule::Positive
                .check(*mu)
                .map(|mu| NoSlip::Friction { mu })
                .map_err(|m| c.fail(value.span(), "agent.no_slip.friction", m)),
            Some(toml::Value::Integer(mu)) => Rule::Positive
                .check(*mu as f64)
                .map(|mu| NoSlip::Friction { mu })
                .map_err(|m| c.fail(value.span(), "agent.no_slip.friction", m)),
            Some(other) => Err(c.fail(value.span(), "agent.no_slip.friction", format!("{expected}, got {other}"))),
            None => Err(c.fail(value.span(), "agent.no_slip", format!("{expected}, got {}", value.get_ref()))),
        },
        other => Err(c.fail(value.span(), "agent.no_slip", format!("{expected}, got {other}"))),
    }
}

fn resolve_sensor(c: &Checker<'_>, s: &Spanned<schema::SensorSection>) -> Result<Sensor> {
    let s = s.get_ref();
    let fov = c.rule(&s.fov_deg, "agent.sensor.fov_deg", Rule::FovDeg)?;
    let range_min = c.or(s.range_min.as_ref(), 0.0, |v| c.non_negative(v, "agent.sensor.range_min"))?;
    let range_max = c.check(
        &s.range_max,
        "agent.sensor.range_max",
        |v| v > range_min && v >= MIN_POSITIVE,
        "range_max > range_min (and at least 1e-9)",
    )?;
    let axis = c.or(s.axis_deg.as_ref(), 90.0, |v| c.finite(v, "agent.sensor.axis_deg"))?;
    Sensor::new(deg(fov), range_min, range_max, wrap_angle(deg(axis)))
        .map_err(|e| c.fail(s.fov_deg.span(), "agent.sensor", e.to_string()))
}

/// `[controller] period` and `latency` in steps: the period a whole number
/// of steps (within 1e-9 relative), the latency rounded to whole steps.
fn resolve_timing(c: &Checker<'_>, s: &schema::ControllerSection, dt: f64) -> Result<(u64, u64)> {
    let period = match &s.period {
        None => 1,
        Some(v) => {
            let p = c.positive(v, "controller.period")?;
            let steps = (p / dt).round();
            if steps < 1.0 {
                return Err(c.fail(v.span(), "controller.period", format!("expected a period ≥ dt ({dt} s), got {p}")));
            }
            if (p / dt - steps).abs() > 1e-9 * steps {
                return Err(c.fail(
                    v.span(),
                    "controller.period",
                    format!(
                        "expected a whole number of steps of dt = {dt} s, got {p} s = {} steps (nearest: {steps} steps, {} s)",
                        p / dt,
                        steps * dt
                    ),
                ));
            }
            steps as u64
        }
    };
    let latency = match &s.latency {
        None => 0,
        Some(v) => {
            let l = c.check(v, "controller.latency", |x| (0.0..=10.0).contains(&x), "0 ≤ latency ≤ 10 s")?;
            (l / dt).round() as u64
        }
    };
    Ok((period, latency))
}

fn resolve_controller(c: &Checker<'_>, s: &schema::ControllerSection, speed_max: f64) -> Result<Law> {
    let positive_pair = |v: &Spanned<[f64; 2]>, key: &str| -> Result<[f64; 2]> {
        let p = c.positive_pair(v, key, "two gains")?;
        Ok([p.x, p.y])
    };
    let [lambda_distance, lambda_angle] =
        s.lambda.as_ref().map_or(Ok([1.0, 1.0]), |v| positive_pair(v, "controller.lambda"))?;
    let [gamma_distance, gamma_angle] =
        s.gamma.as_ref().map_or(Ok([2.0, 2.0]), |v| positive_pair(v, "controller.gamma"))?;
    let mut law = Law::new(Gains { lambda_distance, lambda_angle, gamma_distance, gamma_angle });
    law.speed_floor = c.or(s.speed_floor.as_ref(), law.speed_floor, |v| c.positive(v, "controller.speed_floor"))?;
    if let Some(v) = s.speed_floor.as_ref().filter(|_| law.speed_floor >= speed_max) {
        return Err(c.fail(
            v.span(),
            "controller.speed_floor",
            format!("expected a speed floor below speed_max ({speed_max} m/s), got {}", show(law.speed_floor)),
        ));
    }
    law.leader_clearance = c.or(s.leader_clearance.as_ref(), law.leader_clearance, |v| {
        c.check(v, "controller.leader_clearance", |x| (MIN_POSITIVE..1.0).contains(&x), "1e-9 ≤ leader_clearance < 1")
    })?;
    Ok(law)
}

/// Defaults of `[tracking]`: DESIGN.md's example sensing, a constant-turn
/// model, and a start known to within half a metre.
pub const TRACKING_DEFAULTS: TrackingSpec = TrackingSpec {
    detection: DetectionModel { range_sigma: 0.1, bearing_sigma: 1.0 * PI / 180.0, drop: 0.0 },
    latency_steps: 0,
    model: ModelKind::ConstantTurn,
    process_noise: 0.5,
    turn_noise: 5.0 * PI / 180.0,
    initial_sigma: PriorSigma { position: 0.5, heading: 5.0 * PI / 180.0, speed: 0.2, turn_rate: 1.0 * PI / 180.0 },
};

/// `[safety]`'s defaults: margin 0.2 m, gain 2 /s, horizon 5 m.
pub const SAFETY_DEFAULTS: Settings = Settings { margin: 0.2, gain: 2.0, horizon: 5.0 };

/// `[safety]`: None for `filter = "none"` (the default).
fn resolve_safety(c: &Checker<'_>, spanned: &Spanned<schema::SafetySection>) -> Result<Option<Settings>> {
    let s = spanned.get_ref();
    let on = match s.filter.as_ref().map(|f| (f.get_ref().as_str(), f.span())) {
        None | Some(("none", _)) => false,
        Some(("cbf", _)) => true,
        Some((other, span)) => {
            return Err(c.fail(span, "safety.filter", format!("expected \"cbf\" or \"none\", got \"{other}\"")));
        }
    };
    let d = SAFETY_DEFAULTS;
    let margin = c.or(s.margin.as_ref(), d.margin, |v| c.non_negative(v, "safety.margin"))?;
    let gain = c.or(s.gain.as_ref(), d.gain, |v| {
        c.check(v, "safety.gain", |x| x > 0.0 && x <= 1000.0, "0 < gain ≤ 1000 (1/s)")
    })?;
    let horizon = c.or(s.horizon.as_ref(), d.horizon, |v| c.positive(v, "safety.horizon"))?;
    if horizon <= margin {
        let span = s.horizon.as_ref().or(s.margin.as_ref()).map_or(spanned.span(), Spanned::span);
        return Err(c.fail(
            span,
            "safety.horizon",
            format!("expected a horizon beyond the margin ({margin} m), got {horizon} m"),
        ));
    }
    Ok(on.then_some(Settings { margin, gain, horizon }))
}

fn resolve_tracking(
    c: &Checker<'_>,
    spanned: &Spanned<schema::TrackingSection>,
    target: Option<&TargetSpec>,
    formation: &Spanned<schema::FormationSection>,
    dt: f64,
    agents: usize,
) -> Result<TrackingSpec> {
    let t = spanned.get_ref();
    if target.is_none() {
        return Err(c.fail(spanned.span(), "tracking", "[tracking] needs a [target] table to track"));
    }
    let leader = formation.get_ref().leader.get_ref();
    if leader != "target" {
        return Err(c.fail(
            formation.get_ref().leader.span(),
            "formation.leader",
            format!("[tracking] needs leader = \"target\" (VL1 rides on the estimate), got \"{leader}\""),
        ));
    }
    let d = TRACKING_DEFAULTS;
    let non_negative = |v: Option<&Number>, key: &str, default: f64| c.or(v, default, |v| c.non_negative(v, key));
    let range_sigma = non_negative(t.range_sigma.as_ref(), "tracking.range_sigma", d.detection.range_sigma)?;
    let bearing_sigma = deg(non_negative(
        t.bearing_sigma_deg.as_ref(),
        "tracking.bearing_sigma_deg",
        d.detection.bearing_sigma.to_degrees(),
    )?);
    let drop =
        c.or(t.drop.as_ref(), 0.0, |v| c.check(v, "tracking.drop", |x| (0.0..1.0).contains(&x), "0 ≤ drop < 1"))?;
    let latency = c.or(t.latency.as_ref(), 0.0, |v| {
        c.check(v, "tracking.latency", |x| (0.0..=10.0).contains(&x), "0 ≤ latency ≤ 10 s")
    })?;
    let latency_steps = (latency / dt).round() as u64;
    let in_flight = (latency_steps + 1) as f64 * agents as f64;
    if in_flight > MAX_COMMANDS_IN_FLIGHT {
        let span = t.latency.as_ref().map_or(0..0, Spanned::span);
        return Err(c.fail(
            span,
            "tracking.latency",
            format!(
                "a latency of {latency_steps} steps may keep {in_flight:.3e} detections in flight ({agents} agents), \
                 above {MAX_COMMANDS_IN_FLIGHT:e}: lengthen dt or shorten the latency"
            ),
        ));
    }
    let model = match &t.model {
        None => d.model,
        Some(m) => match m.get_ref().as_str() {
            "constant_velocity" => ModelKind::ConstantVelocity,
            "constant_turn" => ModelKind::ConstantTurn,
            other => {
                return Err(c.fail(
                    m.span(),
                    "tracking.model",
                    format!("expected \"constant_velocity\" or \"constant_turn\", got \"{other}\""),
                ));
            }
        },
    };
    let process_noise = non_negative(t.process_noise.as_ref(), "tracking.process_noise", d.process_noise)?;
    let turn_noise =
        deg(non_negative(t.turn_noise_deg_s2.as_ref(), "tracking.turn_noise_deg_s2", d.turn_noise.to_degrees())?);
    let s0 = d.initial_sigma;
    let initial_sigma = match &t.initial_sigma {
        None => s0,
        Some(s) => {
            let s = s.get_ref();
            PriorSigma {
                position: non_negative(s.position.as_ref(), "tracking.initial_sigma.position", s0.position)?,
                heading: deg(non_negative(
                    s.heading_deg.as_ref(),
                    "tracking.initial_sigma.heading_deg",
                    s0.heading.to_degrees(),
                )?),
                speed: non_negative(s.speed.as_ref(), "tracking.initial_sigma.speed", s0.speed)?,
                turn_rate: deg(non_negative(
                    s.turn_rate_deg_s.as_ref(),
                    "tracking.initial_sigma.turn_rate_deg_s",
                    s0.turn_rate.to_degrees(),
                )?),
            }
        }
    };
    Ok(TrackingSpec {
        detection: DetectionModel { range_sigma, bearing_sigma, drop },
        latency_steps,
        model,
        process_noise,
        turn_noise,
        initial_sigma,
    })
}

fn resolve_target(c: &Checker<'_>, t: &schema::TargetSection) -> Result<TargetSpec> {
    let x = c.or(t.x.as_ref(), 0.0, |v| c.finite(v, "target.x"))?;
    let y = c.or(t.y.as_ref(), 0.0, |v| c.finite(v, "target.y"))?;
    let heading = deg(c.or(t.heading_deg.as_ref(), 0.0, |v| c.finite(v, "target.heading_deg"))?);
    let speed = c.positive(&t.speed, "target.speed")?;
    let turn_rate = deg(c.or(t.turn_rate_deg_s.as_ref(), 0.0, |v| c.finite(v, "target.turn_rate_deg_s"))?);
    let radius = c.or(t.radius.as_ref(), 0.3, |v| c.positive(v, "target.radius"))?;
    if let Some(m) = t.maneuvers.get(MAX_MANEUVERS) {
        return Err(c.fail(
            m.span(),
            "target.maneuvers",
            format!("expected at most {MAX_MANEUVERS} maneuvers, got {}", t.maneuvers.len()),
        ));
    }
    let mut maneuvers = Vec::with_capacity(t.maneuvers.len());
    let (mut last_at, mut last_speed, mut last_turn) = (0.0, speed, turn_rate);
    for (i, m) in t.maneuvers.iter().enumerate() {
        let key = |k: &str| format!("target.maneuvers[{i}].{k}");
        let m = m.get_ref();
        let at =
            c.check(&m.at, &key("at"), |v| v > last_at, &format!("a time > {last_at} s (maneuvers in time order)"))?;
        last_speed = c.or(m.speed.as_ref(), last_speed, |v| c.positive(v, &key("speed")))?;
        if let Some(v) = &m.turn_rate_deg_s {
            last_turn = deg(c.finite(v, &key("turn_rate_deg_s"))?);
        }
        maneuvers.push(Maneuver { at, speed: last_speed, turn_rate: last_turn });
        last_at = at;
    }
    let position = Vec2::new(x, y);
    let track = UnicycleTrack::new(position, heading, speed, turn_rate, &maneuvers);
    Ok(TargetSpec { position, heading, speed, turn_rate, maneuvers, radius, track })
}

type FormationParts = (Leaders, Vec<Slot>, Option<super::scenario::RingChoice>);

fn resolve_formation(
    c: &Checker<'_>,
    spanned: &Spanned<schema::FormationSection>,
    target: Option<&TargetSpec>,
    agent: &AgentSpec,
) -> Result<FormationParts> {
    let f = spanned.get_ref();
    let b1 = c.or(f.b1.as_ref(), 1.0, |v| c.positive(v, "formation.b1"))?;
    let phase = deg(c.or(f.phase_deg.as_ref(), 0.0, |v| c.finite(v, "formation.phase_deg"))?);
    let spin = deg(c.or(f.spin_deg_s.as_ref(), 0.0, |v| c.finite(v, "formation.spin_deg_s"))?);
    let path = match f.leader.get_ref().as_str() {
        "target" => {
            let t = c.required(target, f.leader.span(), "target", "leader = \"target\" needs a [target] table")?;
            if f.path.is_some() {
                return Err(c.fail(f.leader.span(), "formation.path", "leader = \"target\" takes no [formation.path]"));
            }
            Path::Unicycle(t.track.clone())
        }
        "path" => {
            let p = c.required(
                f.path.as_ref(),
                f.leader.span(),
                "formation.path",
                "leader = \"path\" needs [formation.path]",
            )?;
            resolve_path(c, p)?
        }
        other => {
            return Err(c.fail(
                f.leader.span(),
                "formation.leader",
                format!("expected \"target\" or \"path\", got \"{other}\""),
            ));
        }
    };
    let leaders = Leaders { path, b1, phase, spin };
    let (slots, ring) = match (&f.slots, &f.radius) {
        (Some(_), Some(r)) => {
            return Err(c.fail(
                r.span(),
                "formation.radius",
                "give either `slots` or a ring (`radius`, `agents`), not both",
            ));
        }
        (Some(slots), None) => {
            if f.agents.is_some() || f.first_alpha_deg.is_some() {
                return Err(c.fail(
                    slots.span(),
                    "formation.slots",
                    "explicit slots take no `agents` or `first_alpha_deg`",
                ));
            }
            if slots.get_ref().is_empty() {
                return Err(c.fail(slots.span(), "formation.slots", "expected at least one slot"));
            }
            if slots.get_ref().len() > MAX_AGENTS {
                let n = slots.get_ref().len();
                return Err(c.fail(
                    slots.span(),
                    "formation.slots",
                    format!("expected at most {MAX_AGENTS} slots, got {n}"),
                ));
            }
            let slots = slots
                .get_ref()
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let s = s.get_ref();
                    let d = c.positive(&s.d, &format!("formation.slots[{i}].d"))?;
                    let alpha = deg(c.finite(&s.alpha_deg, &format!("formation.slots[{i}].alpha_deg"))?);
                    Ok(Slot::new(d, wrap_angle(alpha)))
                })
                .collect::<Result<Vec<_>>>()?;
            (slots, None)
        }
        (None, Some(radius)) => {
            let d = c.positive(radius, "formation.radius")?;
            if let (Some(sensor), Some(_)) = (&agent.sensor, target)
                && !(sensor.range_min..=sensor.range_max).contains(&d)
            {
                return Err(c.fail(
                    radius.span(),
                    "formation.radius",
                    format!(
                        "expected a ring radius within the sensor's range [{}, {}] m so the target can be seen, got {d}",
                        sensor.range_min, sensor.range_max
                    ),
                ));
            }
            let first_alpha = deg(c.or(f.first_alpha_deg.as_ref(), 0.0, |v| c.finite(v, "formation.first_alpha_deg"))?);
            let rule = f.agents.as_ref();
            let (alphas, choice) = ring::layout(
                c.src,
                spanned.span(),
                rule,
                agent,
                target,
                ring::RingGeometry { radius: d, spin, first_alpha },
            )?;
            (alphas.into_iter().map(|a| Slot::new(d, wrap_angle(a))).collect(), Some(choice))
        }
        (None, None) => {
            return Err(c.fail(
                spanned.span(),
                "formation",
                "expected `slots = [...]` or a ring (`radius` with `agents`)",
            ));
        }
    };
    Ok((leaders, slots, ring))
}

fn resolve_path(c: &Checker<'_>, spanned: &Spanned<schema::PathSection>) -> Result<Path> {
    let p = spanned.get_ref();
    let need = |v: Option<&Spanned<[f64; 2]>>, key: &str| -> Result<Vec2> {
        let v = c.required(v, p.kind.span(), key, "this path kind needs it")?;
        c.pair(v, key)
    };
    let extra = |present: bool, key: &str| -> Result<()> {
        if present {
            Err(c.fail(p.kind.span(), key, format!("`{key}` does not apply to kind = \"{}\"", p.kind.get_ref())))
        } else {
            Ok(())
        }
    };
    match p.kind.get_ref().as_str() {
        "line" => {
            extra(p.center.is_some(), "formation.path.center")?;
            extra(p.radius.is_some(), "formation.path.radius")?;
            extra(p.speed.is_some(), "formation.path.speed")?;
            extra(p.phase_deg.is_some(), "formation.path.phase_deg")?;
            Ok(Path::Line {
                start: need(p.start.as_ref(), "formation.path.start")?,
                velocity: need(p.velocity.as_ref(), "formation.path.velocity")?,
            })
        }
        "circle" => {
            extra(p.start.is_some(), "formation.path.start")?;
            extra(p.velocity.is_some(), "formation.path.velocity")?;
            let radius = c.required(p.radius.as_ref(), p.kind.span(), "formation.path.radius", "a circle needs it")?;
            let speed = c.required(p.speed.as_ref(), p.kind.span(), "formation.path.speed", "a circle needs it")?;
            Ok(Path::Circle {
                center: need(p.center.as_ref(), "formation.path.center")?,
                radius: c.positive(radius, "formation.path.radius")?,
                speed: c.finite(speed, "formation.path.speed")?,
                phase: deg(c.or(p.phase_deg.as_ref(), 0.0, |v| c.finite(v, "formation.path.phase_deg"))?),
            })
        }
        other => Err(c.fail(
            p.kind.span(),
            "formation.path.kind",
            format!("expected \"line\" or \"circle\", got \"{other}\""),
        )),
    }
}

/// Eq. (10): every agent's ring speed must stay within [V_min, V_max] at
/// the target's speed before and after each maneuver.
fn check_feasible(
    c: &Checker<'_>,
    file: &WorldFile,
    target: &TargetSpec,
    leaders: &Leaders,
    slots: &[Slot],
    agent: &AgentSpec,
) -> Result<()> {
    let limits = SpeedLimits::new(agent.limits.speed_min, agent.limits.speed_max).map_err(|e| {
        let span = file.agent.speed_min.as_ref().map_or(0..0, Spanned::span);
        c.fail(span, "agent.speed_min", e.to_string())
    })?;
    let target_section = file.target.as_ref().map(|t| &t.speed);
    let speeds = std::iter::once((target.speed, "target.speed".to_owned(), target_section.map(Spanned::span))).chain(
        target.maneuvers.iter().enumerate().map(|(i, m)| {
            let span = file.target.as_ref().and_then(|t| t.maneuvers.get(i)).map(Spanned::span);
            (m.speed, format!("target.maneuvers[{i}].speed"), span)
        }),
    );
    let mut case = None;
    for (v_t, key, span) in speeds {
        for slot in slots {
            let spin_d = leaders.spin * slot.distance;
            match limits.classify(v_t, spin_d) {
                Ok(this) if case.is_none_or(|c| c == this) => case = Some(this),
                Ok(this) => {
                    return Err(c.fail(
                        span.unwrap_or(0..0),
                        &key,
                        format!(
                            "(V_t, φ̇d) = ({v_t}, {spin_d}) is in region {this}, the run started in region {}; \
                             eq. (10)'s regions are disconnected and the paper's scheme stays in one",
                            case.map_or(String::new(), |c| c.to_string())
                        ),
                    ));
                }
                Err(why) => {
                    return Err(c.fail(
                        span.unwrap_or(0..0),
                        &key,
                        format!("(V_t, φ̇d) = ({v_t}, {spin_d}) is infeasible by eq. (10): {why}"),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn resolve_initial(
    c: &Checker<'_>,
    initial: Option<&schema::InitialSection>,
    leaders: &Leaders,
    agent: &AgentSpec,
    count: usize,
    seed: u64,
) -> Result<Vec<AgentState>> {
    let default_speed = agent.limits.speed_min.max(0.0);
    let speed = match initial.and_then(|i| i.speed.as_ref()) {
        Some(v) => c.check(v, "initial.speed", |s| s >= 0.0, "a speed ≥ 0")?,
        None => default_speed,
    };
    if let Some(poses) = initial.and_then(|i| i.poses.as_ref()) {
        if initial.is_some_and(|i| i.region.is_some()) {
            return Err(c.fail(poses.span(), "initial.poses", "give either `poses` or `region`, not both"));
        }
        if poses.get_ref().len() != count {
            return Err(c.fail(
                poses.span(),
                "initial.poses",
                format!("expected one pose per agent ({count}), got {}", poses.get_ref().len()),
            ));
        }
        return poses
            .get_ref()
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p.get_ref();
                let key = |k: &str| format!("initial.poses[{i}].{k}");
                Ok(AgentState::new(
                    c.finite(&p.x, &key("x"))?,
                    c.finite(&p.y, &key("y"))?,
                    wrap_angle(deg(c.or(p.heading_deg.as_ref(), 0.0, |v| c.finite(v, &key("heading_deg")))?)),
                    c.or(p.speed.as_ref(), speed, |v| c.check(v, &key("speed"), |s| s >= 0.0, "a speed ≥ 0"))?,
                ))
            })
            .collect();
    }
    let start = leaders.path.at(0.0).position;
    let (xs, ys) = match initial.and_then(|i| i.region.as_ref()) {
        Some(r) => {
            let r = r.get_ref();
            let ordered = |v: &Spanned<[f64; 2]>, key: &str| -> Result<(f64, f64)> {
                let p = c.pair(v, key)?;
                if p.x < p.y {
                    Ok((p.x, p.y))
                } else {
                    Err(c.fail(v.span(), key, format!("expected [low, high] with low < high, got [{}, {}]", p.x, p.y)))
                }
            };
            (ordered(&r.x, "initial.region.x")?, ordered(&r.y, "initial.region.y")?)
        }
        None => ((start.x - 20.0, start.x + 20.0), (start.y - 20.0, start.y + 20.0)),
    };
    let mut rng = Rng::new(seed);
    Ok((0..count)
        .map(|_| {
            let x = rng.uniform(xs.0, xs.1);
            let y = rng.uniform(ys.0, ys.1);
            let heading = wrap_angle(rng.uniform(-PI, PI));
            AgentState::new(x, y, heading, speed)
        })
        .collect())
}

fn resolve_obstacle(c: &Checker<'_>, spanned: &Spanned<schema::ObstacleSection>, i: usize) -> Result<Obstacle> {
    let o = spanned.get_ref();
    let key = |k: &str| format!("obstacle[{i}].{k}");
    let center = c.pair(&o.center, &key("center"))?;
    match o.shape.get_ref().as_str() {
        "box" => {
            let size = c.required(o.size.as_ref(), o.shape.span(), &key("size"), "a box needs [width, height]")?;
            let s = c.positive_pair(size, &key("size"), "a width and height")?;
            if let Some(r) = &o.radius {
                return Err(c.fail(r.span(), &key("radius"), "a box takes `size`, not `radius`"));
            }
            let angle = deg(c.or(o.angle_deg.as_ref(), 0.0, |v| c.finite(v, &key("angle_deg")))?);
            Ok(Obstacle::Box { center, half_extents: s / 2.0, angle: angle % TAU })
        }
        "circle" => {
            let r = c.required(o.radius.as_ref(), o.shape.span(), &key("radius"), "a circle needs it")?;
            if let Some(s) = &o.size {
                return Err(c.fail(s.span(), &key("size"), "a circle takes `radius`, not `size`"));
            }
            Ok(Obstacle::Circle { center, radius: c.positive(r, &key("radius"))? })
        }
        other => Err(c.fail(o.shape.span(), &key("shape"), format!("expected \"box\" or \"circle\", got \"{other}\""))),
    }
}

fn resolve_expect(c: &Checker<'_>, table: &Spanned<toml::Table>) -> Result<Vec<Expectation>> {
    let mut out = Vec::new();
    for (name, value) in table.get_ref() {
        let key = format!("expect.{name}");
        // The table keeps no span per key: find the key's text inside the table.
        let within = table.span();
        let span = c
            .src
            .text
            .get(within.clone())
            .and_then(|t| t.find(name.as_str()))
            .map_or(within.clone(), |at| within.start + at..within.start + at + name.len());
        let table = Spanned::new(span, ());
        let (metric, bound) = if let Some(m) = name.strip_suffix("_min") {
            (m, Bound::Min)
        } else if let Some(m) = name.strip_suffix("_max") {
            (m, Bound::Max)
        } else {
            return Err(c.fail(table.span(), &key, "expected a summary key ending in _min or _max"));
        };
        if metric == "wall_s" || metric == "agent_steps_per_s" {
            return Err(c.fail(
                table.span(),
                &key,
                format!(
                    "`{metric}` is a timing key: it measures the machine, not the run (the same world and seed \
                     give the same result at any speed), so it cannot be expected; benchmark speed with `cargo bench`"
                ),
            ));
        }
        if !EXPECTABLE_KEYS.contains(&metric) {
            return Err(c.fail(
                table.span(),
                &key,
                format!("`{metric}` is not a summary key; expected one of {}", EXPECTABLE_KEYS.join(", ")),
            ));
        }
        let v = match value {
            toml::Value::Float(f) => *f,
            toml::Value::Integer(i) => *i as f64,
            other => return Err(c.fail(table.span(), &key, format!("expected a finite number, got {other}"))),
        };
        let v = Rule::Finite.check(v).map_err(|m| c.fail(table.span(), &key, m))?;
        out.push(Expectation { key: metric.to_owned(), bound, value: v });
    }
    Ok(out)
}
