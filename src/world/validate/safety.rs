//! `[safety]`: the collision filter (`filter = "cbf"` or `"none"`) and its
//! margin, gain and horizon; defaults in [`SAFETY_DEFAULTS`].

use toml::Spanned;

use super::rules::{Checker, Result};
use crate::safety::Settings;
use crate::world::schema;

/// `[safety]`'s defaults: margin 0.2 m, gain 2 /s, horizon 5 m.
pub const SAFETY_DEFAULTS: Settings = Settings { margin: 0.2, gain: 2.0, horizon: 5.0 };

/// The default gain's γ·dt at most. The barrier condition holds at the
/// step's start and the command is held over the step, so the larger γ·dt
/// the more a crowd eats into the margin between samples: the jittered
/// antipodal swap of 16 at dt 0.1 kept 0.188 m of 0.2 at γ = 2 and
/// 0.195 m at 1.5 (`tests/safety_crowds.rs`).
pub const GAIN_TIMES_DT: f64 = 0.15;

/// The default gain at a step of `dt` (s): 2 /s, or less when the step is
/// long ([`GAIN_TIMES_DT`]; 1.5 /s at dt = 0.1 s).
#[must_use]
pub fn default_gain(dt: f64) -> f64 {
    SAFETY_DEFAULTS.gain.min(GAIN_TIMES_DT / dt)
}

/// `[safety]` at a step of `dt` (s): None for `filter = "none"` (the default).
pub(super) fn resolve_safety(
    c: &Checker<'_>,
    spanned: &Spanned<schema::SafetySection>,
    dt: f64,
) -> Result<Option<Settings>> {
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
    let gain = c.or(s.gain.as_ref(), default_gain(dt), |v| {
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
