//! The shared rules: what every number in a world obeys ([`Rule`]), and the
//! [`Checker`] every table reads its values through, so that a failing value
//! is reported with the file, line and column, the key, what was expected and
//! what came.
//!
//! Every rule first asks for a finite number of magnitude at most
//! [`MAX_MAGNITUDE`] (so squares and products stay finite), then:
//!
//! | rule | a number passes when |
//! | --- | --- |
//! | [`Rule::Finite`] | always |
//! | [`Rule::Positive`] | ≥ [`MIN_POSITIVE`] |
//! | [`Rule::NonNegative`] | ≥ 0 |
//! | [`Rule::FovDeg`] | [`MIN_FOV_DEG`] ≤ γ ≤ 360 (degrees) |
//!
//! Messages show numbers with [`show`]; angles in degrees become radians
//! with [`deg`].

use std::ops::Range;

use toml::Spanned;

use crate::geometry::Vec2;
use crate::world::error::{Source, WorldError};
use crate::world::limits::{MAX_MAGNITUDE, MIN_FOV_DEG, MIN_POSITIVE};
use crate::world::schema::Number;

pub(super) type Result<T> = std::result::Result<T, WorldError>;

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
pub(super) struct Checker<'a> {
    pub(super) src: Source<'a>,
}

impl Checker<'_> {
    pub(super) fn fail(&self, span: Range<usize>, key: &str, message: impl Into<String>) -> WorldError {
        self.src.error(Some(span), key, message)
    }

    /// The first of `given` (key, its span when the file sets it) that the
    /// file sets, refused at `{prefix}{key}` with `why(key)`.
    pub(super) fn refuse_given(
        &self,
        prefix: &str,
        given: &[(&str, Option<Range<usize>>)],
        why: impl Fn(&str) -> String,
    ) -> Result<()> {
        match given.iter().find_map(|(key, span)| span.clone().map(|s| (key, s))) {
            Some((key, span)) => Err(self.fail(span, &format!("{prefix}{key}"), why(key))),
            None => Ok(()),
        }
    }

    /// The bytes of the file `name` (relative to the world file) that the
    /// world's `key` (at `span`) names, read under the world file's bound
    /// as `what`; and its path. A failure is located at `key`.
    pub(super) fn read_beside(
        &self,
        name: &str,
        (span, key): (Range<usize>, &str),
        what: &str,
    ) -> Result<(std::path::PathBuf, Vec<u8>)> {
        let path = std::path::Path::new(self.src.file).parent().unwrap_or(std::path::Path::new("")).join(name);
        let bytes = crate::world::read_bounded(&path, what)
            .map_err(|e| self.fail(span, key, format!("{}: {}", path.display(), e.message)))?;
        Ok((path, bytes))
    }

    /// A finite number of at most [`MAX_MAGNITUDE`] (so squares and products stay finite).
    pub(super) fn finite(&self, value: &Number, key: &str) -> Result<f64> {
        self.rule(value, key, Rule::Finite)
    }

    pub(super) fn rule(&self, value: &Number, key: &str, rule: Rule) -> Result<f64> {
        rule.check(*value.get_ref()).map_err(|m| self.fail(value.span(), key, m))
    }

    /// A finite number satisfying `ok`, else `expected`.
    pub(super) fn check(&self, value: &Number, key: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64> {
        let v = self.finite(value, key)?;
        if ok(v) { Ok(v) } else { Err(self.fail(value.span(), key, format!("expected {expected}, got {}", show(v)))) }
    }

    pub(super) fn positive(&self, value: &Number, key: &str) -> Result<f64> {
        self.rule(value, key, Rule::Positive)
    }

    pub(super) fn non_negative(&self, value: &Number, key: &str) -> Result<f64> {
        self.rule(value, key, Rule::NonNegative)
    }

    /// Two numbers, each at least [`MIN_POSITIVE`].
    pub(super) fn positive_pair(&self, value: &Spanned<[f64; 2]>, key: &str, what: &str) -> Result<Vec2> {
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

    pub(super) fn or(&self, value: Option<&Number>, default: f64, f: impl Fn(&Number) -> Result<f64>) -> Result<f64> {
        value.map_or(Ok(default), f)
    }

    pub(super) fn pair(&self, value: &Spanned<[f64; 2]>, key: &str) -> Result<Vec2> {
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

    pub(super) fn required<'v, T>(
        &self,
        value: Option<&'v T>,
        span: Range<usize>,
        key: &str,
        why: &str,
    ) -> Result<&'v T> {
        value.ok_or_else(|| self.fail(span, key, format!("missing key `{key}`: {why}")))
    }
}

/// A number as a message shows it: plain, or in e-notation when extreme.
pub(super) fn show(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

pub(super) fn deg(value: f64) -> f64 {
    value.to_radians()
}
