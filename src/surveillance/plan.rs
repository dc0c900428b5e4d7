//! `vigil plan`'s library side: naive, paper and exact counts side by side,
//! and the ring slot angles for a world file's `agents = ...`.
//!
//! ```
//! use vigil::surveillance::PlanRequest;
//! let plan = PlanRequest::new(90f64.to_radians(), 1.0, 2.0).build().unwrap();
//! assert_eq!((plan.naive, plan.paper, plan.exact), (4, Some(6), 6));
//! println!("{plan}");
//! ```

use super::envelope::Envelope;
use super::fault::{FaultMargin, fault_margin};
use super::feasible::{Case, LimitsError, SpeedLimits};
use super::paper::{PaperCount, max_separation_case_ii, naive_count, paper_case_ii, paper_count};
use super::sensor::{Aperture, SensorError};
use super::separation::RingMotion;
use super::sizing::{Certificate, Family, MAX_AGENTS, SizingError, envelope_gap, size_exact};
use crate::geometry::wrap_angle;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, TAU};
use std::fmt;
use std::str::FromStr;

/// Why a plan or a ring layout cannot be made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanError {
    Sensor(SensorError),
    Limits(LimitsError),
    Sizing(SizingError),
    /// The ring radius must be positive and finite.
    BadRadius {
        radius: f64,
    },
    /// `agents = 0`.
    ZeroAgents,
    /// `agents = "paper"` where the paper has no rule (case II with q ≠ 90°
    /// or φ̇ < 0).
    NoPaperRule,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Sensor(e) => e.fmt(f),
            Self::Limits(e) => e.fmt(f),
            Self::Sizing(e) => e.fmt(f),
            Self::BadRadius { radius } => write!(f, "ring radius must be positive, got {radius}"),
            Self::ZeroAgents => f.write_str("a ring needs at least one agent"),
            Self::NoPaperRule => f.write_str(
                "the paper's case-II rule (eq. 16) needs a sensor axis of 90° and φ̇ > 0; \
                 use agents = \"exact\"",
            ),
        }
    }
}

impl std::error::Error for PlanError {}

impl From<SensorError> for PlanError {
    fn from(e: SensorError) -> Self {
        Self::Sensor(e)
    }
}
impl From<LimitsError> for PlanError {
    fn from(e: LimitsError) -> Self {
        Self::Limits(e)
    }
}
impl From<SizingError> for PlanError {
    fn from(e: SizingError) -> Self {
        Self::Sizing(e)
    }
}

/// A request for a [`Plan`]: sensor angles, speed limits and envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRequest {
    fov_rad: f64,
    axis_rad: f64,
    v_min: f64,
    v_max: f64,
    envelope: Envelope,
}

impl PlanRequest {
    /// Field of view γ and limits; the axis defaults to q = π/2 and the
    /// envelope to all of region I.
    #[must_use]
    pub fn new(fov_rad: f64, v_min: f64, v_max: f64) -> Self {
        Self { fov_rad, axis_rad: FRAC_PI_2, v_min, v_max, envelope: Envelope::Region(Case::I) }
    }

    /// Sensor axis q, rad.
    #[must_use]
    pub fn axis(self, axis_rad: f64) -> Self {
        Self { axis_rad, ..self }
    }

    /// One operating point: ring radius d, spin φ̇ (rad/s), target speed V_t.
    #[must_use]
    pub fn ring(self, radius: f64, spin: f64, v_t: f64) -> Self {
        self.envelope(Envelope::Point { v_t, spin_d: spin * radius })
    }

    /// Any envelope.
    #[must_use]
    pub fn envelope(self, envelope: Envelope) -> Self {
        Self { envelope, ..self }
    }

    /// Sizes the ring every way.
    pub fn build(self) -> Result<Plan, PlanError> {
        let ap = Aperture::new(self.fov_rad, self.axis_rad)?;
        let limits = SpeedLimits::new(self.v_min, self.v_max)?;
        Plan::new(&ap, &limits, &self.envelope)
    }

    /// The fault margin of a ring with slot angles `alphas` (rad, ring
    /// order) whose footprints sweep round the target at `sweep_rate`
    /// (rad/s, φ̇ − θ̇_t), in this envelope.
    pub fn fault_margin(&self, alphas: &[f64], sweep_rate: f64) -> Result<FaultMargin, PlanError> {
        let ap = Aperture::new(self.fov_rad, self.axis_rad)?;
        let limits = SpeedLimits::new(self.v_min, self.v_max)?;
        let r = self.envelope.resolve(&limits).map_err(SizingError::from)?;
        let points: Vec<_> = (0..=16).map(|k| r.along(f64::from(k) / 16.0)).collect();
        Ok(fault_margin(&ap, &limits, &self.envelope, alphas, &points, sweep_rate)?)
    }
}

/// Naive, paper and exact agent counts for one sensor, limits and envelope.
/// Counts are agents on the ring; spacings are α_{i+1} − α_i.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub fov_deg: f64,
    pub axis_deg: f64,
    pub speed_min: f64,
    pub speed_max: f64,
    /// The envelope, in words.
    pub envelope: String,
    pub case: Case,
    /// ⌈2π/γ⌉, full circle.
    pub naive: usize,
    /// Whether the naive ring sees the target throughout the envelope.
    pub naive_sees_all: bool,
    /// The paper's N (eq. 14 or 16); `None` where it has no rule.
    pub paper: Option<usize>,
    pub paper_rule: Option<&'static str>,
    pub paper_spacing_deg: Option<f64>,
    pub paper_family: Option<Family>,
    pub paper_sees_all: Option<bool>,
    /// The exact smallest N over the searched families.
    pub exact: usize,
    pub exact_family: Family,
    /// Spacing of the exact layout.
    pub spacing_deg: f64,
    /// No layout of any shape does with fewer than this.
    pub lower_bound: usize,
    pub optimal_over_all_layouts: bool,
    pub certificate: Certificate,
    /// V_t at the binding envelope point, m/s.
    pub target_speed: f64,
    /// φ̇d at the binding envelope point (the φ̇d used), m/s.
    pub spin_d: f64,
    /// Case II: max|β| over the envelope (eq. 15 at the binding point), deg.
    pub max_separation_deg: Option<f64>,
    /// What a world's ring can lose (plans from a world only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<FaultMargin>,
    /// How far each agent's estimate of the target may be off before a
    /// gap can open (plans from a world with per-agent estimates only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate_budget: Option<EstimateBudget>,
}

/// The leader error a ring absorbs: at every settled instant of the world's
/// run with exact knowledge, some footprint holds the target at least
/// `metres` deep, so agents whose leaders (their estimates) are each off by
/// less than that still keep the target in some footprint, to first order
/// (the leaders' translation; an error in the estimate's heading turns the
/// leaders' frame too, which this leaves out).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EstimateBudget {
    /// The smallest, over the settled steps, of the target's largest depth
    /// in any footprint, m.
    pub metres: f64,
    /// When that smallest depth occurs, s.
    pub at_s: f64,
}

impl Plan {
    /// Sizes the ring for validated inputs.
    pub fn new(ap: &Aperture, limits: &SpeedLimits, envelope: &Envelope) -> Result<Plan, PlanError> {
        let exact = size_exact(ap, limits, envelope)?;
        let r = envelope.resolve(limits).map_err(SizingError::from)?;
        let sees =
            |offsets: &[f64]| -> Result<bool, PlanError> { Ok(envelope_gap(ap, limits, envelope, offsets)?.is_none()) };
        let naive = naive_count(ap);
        if naive > MAX_AGENTS {
            return Err(SizingError::TooManyAgents.into());
        }
        let naive_sees_all = sees(&Family::FullCircle.offsets(naive))?;
        let paper = paper_for(ap, limits, envelope, r.case, r.low.v_t, r.low.spin_d);
        if paper.is_some_and(|p| p.count > MAX_AGENTS) {
            return Err(SizingError::TooManyAgents.into());
        }
        let paper_sees_all = match paper {
            Some(p) => Some(sees(&slots_from(p.count, p.spacing))?),
            None => None,
        };
        let max_separation_deg = match r.case {
            Case::I => None,
            Case::II => {
                // Half-width of β's range about β₀, largest at the largest V_t/|φ̇d|.
                let ratio = |m: RingMotion| m.v_t / m.spin_d.abs();
                Some(ratio(r.low).max(ratio(r.high)).min(1.0).asin().to_degrees())
            }
        };
        Ok(Plan {
            fov_deg: ap.fov_rad.to_degrees(),
            axis_deg: ap.axis_rad.to_degrees(),
            speed_min: limits.v_min(),
            speed_max: limits.v_max(),
            envelope: envelope.to_string(),
            case: r.case,
            naive,
            naive_sees_all,
            paper: paper.map(|p| p.count),
            paper_rule: paper.map(|p| p.rule),
            paper_spacing_deg: paper.map(|p| p.family.spacing_deg(p.count)),
            paper_family: paper.map(|p| p.family),
            paper_sees_all,
            exact: exact.count,
            exact_family: exact.family,
            spacing_deg: exact.family.spacing_deg(exact.count),
            lower_bound: exact.lower_bound,
            optimal_over_all_layouts: exact.optimal_over_all_layouts(),
            certificate: exact.certificate,
            target_speed: exact.worst.v_t,
            spin_d: exact.worst.spin_d,
            max_separation_deg,
            fault: None,
            estimate_budget: None,
        })
    }
}

/// The paper's rule for an envelope: eq. (14) in case I; eq. (16) in case II
/// at the envelope point with the smallest φ̇d/V_t (where Δ₂ is smallest),
/// against eq. (15) for the whole region or that point's max|β| otherwise.
fn paper_for(
    ap: &Aperture,
    limits: &SpeedLimits,
    envelope: &Envelope,
    case: Case,
    v_t: f64,
    spin_d: f64,
) -> Option<PaperCount> {
    match envelope {
        Envelope::Region(Case::II) => paper_case_ii(ap, v_t, spin_d, max_separation_case_ii(limits)),
        _ => paper_count(ap, limits, case, v_t, spin_d),
    }
}

fn slots_from(count: usize, spacing: f64) -> Vec<f64> {
    (0..count).map(|i| spacing * i as f64).collect()
}

fn fmt_count(n: Option<usize>) -> String {
    n.map_or_else(|| "—".to_owned(), |n| n.to_string())
}

fn fmt_yes(b: Option<bool>) -> &'static str {
    match b {
        Some(true) => "yes",
        Some(false) => "NO",
        None => "—",
    }
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "sensor fov {:.1}°, axis {:.1}°; speeds [{}, {}] m/s; {}",
            self.fov_deg, self.axis_deg, self.speed_min, self.speed_max, self.envelope
        )?;
        writeln!(f, "{:<6} {:>6} {:>9}  {:<11}  {:<8}  note", "rule", "agents", "spacing", "layout", "covers")?;
        writeln!(
            f,
            "{:<6} {:>6} {:>8.2}°  {:<11}  {:<8}  ⌈2π/γ⌉",
            "naive",
            self.naive,
            360.0 / self.naive as f64,
            Family::FullCircle.to_string(),
            fmt_yes(Some(self.naive_sees_all))
        )?;
        writeln!(
            f,
            "{:<6} {:>6} {:>9}  {:<11}  {:<8}  {}",
            "paper",
            fmt_count(self.paper),
            self.paper_spacing_deg.map_or_else(|| "—".to_owned(), |s| format!("{s:.2}°")),
            self.paper_family.map_or_else(|| "—".to_owned(), |f| f.to_string()),
            fmt_yes(self.paper_sees_all),
            self.paper_rule.unwrap_or("no rule (needs q = 90°, φ̇ > 0)")
        )?;
        let note = if self.optimal_over_all_layouts {
            "fewest for any layout".to_owned()
        } else {
            format!("any layout needs ≥ {}", self.lower_bound)
        };
        let cert = match self.certificate {
            Certificate::Exact => String::new(),
            Certificate::Sampled { points } => format!(" (envelope sampled at {points} points)"),
        };
        writeln!(
            f,
            "{:<6} {:>6} {:>8.2}°  {:<11}  {:<8}  {note}{cert}",
            "exact",
            self.exact,
            self.spacing_deg,
            self.exact_family.to_string(),
            "yes"
        )?;
        write!(f, "case {}; binding point V_t = {:.4} m/s, φ̇d = {:.4} m/s", self.case, self.target_speed, self.spin_d)?;
        if let Some(m) = self.max_separation_deg {
            write!(f, "; max|β| = {m:.2}°")?;
        }
        writeln!(f)?;
        if let Some(fault) = &self.fault {
            match (fault.margin, fault.respaced_needs) {
                (Some(m), Some(k)) => writeln!(
                    f,
                    "fault margin: {m} of the world's {} agents may fail; respaced, {k} still cover the target",
                    fault.agents
                )?,
                _ => writeln!(
                    f,
                    "fault margin: none: the world's {} agents do not cover the target whole",
                    fault.agents
                )?,
            }
            match &fault.hold_gap {
                None => writeln!(f, "held slots: no single failure leaves a gap")?,
                Some(g) => writeln!(
                    f,
                    "held slots: losing agent {} leaves the target unseen {:.1} % of each revolution{}",
                    g.agent,
                    100.0 * g.share,
                    match (g.seconds_per_revolution, g.revolution_s) {
                        (Some(s), Some(r)) => format!(" ({s:.1} s of every {r:.1} s)"),
                        _ => String::new(),
                    }
                )?,
            }
        }
        if let Some(b) = &self.estimate_budget {
            writeln!(
                f,
                "estimate budget: {:.3} m: some footprint holds the target at least this deep at every settled \
                 instant (the least at {:.2} s), so each agent's estimate may be off by less than that",
                b.metres, b.at_s
            )?;
        }
        Ok(())
    }
}

/// The world file's `agents = "paper" | "exact" | "naive" | N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgentRule {
    Naive,
    Paper,
    Exact,
    Count(usize),
}

/// An `agents` value that is none of the above.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadAgentRule(pub String);

impl fmt::Display for BadAgentRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "agents must be \"paper\", \"exact\", \"naive\" or a positive integer, got {:?}", self.0)
    }
}

impl std::error::Error for BadAgentRule {}

impl FromStr for AgentRule {
    type Err = BadAgentRule;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "naive" => Ok(Self::Naive),
            "paper" => Ok(Self::Paper),
            "exact" => Ok(Self::Exact),
            _ => match s.parse::<usize>() {
                Ok(n) if n > 0 => Ok(Self::Count(n)),
                _ => Err(BadAgentRule(s.to_owned())),
            },
        }
    }
}

/// A ring's operating point and its first slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingSpec {
    /// d, m.
    pub radius: f64,
    /// φ̇, rad/s (signed).
    pub spin: f64,
    /// V_t, m/s: the target's speed, or the lowest of several (maneuvers).
    pub target_speed: f64,
    /// The highest target speed the ring must handle (= `target_speed` for one).
    pub target_speed_max: f64,
    /// α₁, rad.
    pub first_alpha: f64,
}

/// The ring slot angles αᵢ (rad, wrapped to (−π, π]) for `rule` at the
/// ring's operating points (V_t from `target_speed` to `target_speed_max`
/// at φ̇d = spin·radius): naive and N on the full circle; paper by eq. (14)
/// or (16) with that rule's spacing; exact by [`size_exact`] over them.
/// The ring radius is assumed inside the sensor's range.
pub fn ring_slots(
    rule: AgentRule,
    ap: &Aperture,
    limits: &SpeedLimits,
    ring: &RingSpec,
) -> Result<Vec<f64>, PlanError> {
    if !(ring.radius.is_finite() && ring.radius > 0.0) {
        return Err(PlanError::BadRadius { radius: ring.radius });
    }
    let spin_d = ring.spin * ring.radius;
    let point = if ring.target_speed_max > ring.target_speed {
        Envelope::Range { v_t: (ring.target_speed, ring.target_speed_max), spin_d: (spin_d, spin_d) }
    } else {
        Envelope::Point { v_t: ring.target_speed, spin_d }
    };
    let (count, spacing) = match rule {
        AgentRule::Count(0) => return Err(PlanError::ZeroAgents),
        AgentRule::Count(n) => (n, TAU / n as f64),
        AgentRule::Naive => {
            let n = naive_count(ap);
            (n, TAU / n as f64)
        }
        AgentRule::Paper => {
            let r = point.resolve(limits).map_err(SizingError::from)?;
            let p = paper_for(ap, limits, &point, r.case, r.low.v_t, r.low.spin_d).ok_or(PlanError::NoPaperRule)?;
            (p.count, p.spacing)
        }
        AgentRule::Exact => {
            let s = size_exact(ap, limits, &point)?;
            (s.count, s.spacing)
        }
    };
    if count > MAX_AGENTS && !matches!(rule, AgentRule::Count(_)) {
        return Err(SizingError::TooManyAgents.into());
    }
    Ok((0..count).map(|i| wrap_angle(ring.first_alpha + spacing * i as f64)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_agent_rules() {
        assert_eq!("paper".parse(), Ok(AgentRule::Paper));
        assert_eq!("exact".parse(), Ok(AgentRule::Exact));
        assert_eq!("naive".parse(), Ok(AgentRule::Naive));
        assert_eq!("7".parse(), Ok(AgentRule::Count(7)));
        assert!("0".parse::<AgentRule>().is_err());
        assert!("Paper".parse::<AgentRule>().is_err());
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(matches!(
            PlanRequest::new(0.0, 1.0, 2.0).build(),
            Err(PlanError::Sensor(SensorError::FovNotPositive { .. }))
        ));
        assert!(matches!(
            PlanRequest::new(1.0, 2.0, 1.0).build(),
            Err(PlanError::Limits(LimitsError::MinNotBelowMax { .. }))
        ));
        assert!(matches!(
            PlanRequest::new(1.0, 1.0, 2.0).ring(5.0, 1.0, 1.5).build(),
            Err(PlanError::Sizing(SizingError::Envelope(_)))
        ));
    }
}
