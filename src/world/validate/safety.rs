//! `[safety]`: the collision filter (`filter = "cbf"` or `"none"`) and its
//! margin, gain and horizon; defaults in [`SAFETY_DEFAULTS`].

use toml::Spanned;

use super::rules::{Checker, Result};
use crate::safety::Settings;
use crate::world::schema;

/// `[safety]`'s defaults: margin 0.2 m, gain 2 /s, horizon 5 m.
pub const SAFETY_DEFAULTS: Settings = Settings { margin: 0.2, gain: 2.0, horizon: 5.0 };

/// `[safety]`: None for `filter = "none"` (the default).
pub(super) fn resolve_safety(c: &Checker<'_>, spanned: &Spanned<schema::SafetySection>) -> Result<Option<Settings>> {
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
