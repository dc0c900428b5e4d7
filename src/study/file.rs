//! The study file: a base world, the axes to vary, seeds per point, and
//! the figures to draw. Every table is closed to unknown keys and every
//! value is located, as in a world file.
//!
//! ```toml
//! base = "../worlds/ring-naive.toml"   # relative to the study file
//! plant = "physics"                    # or "kinematic" [physics]
//! seeds = 10                           # runs per point: the base seed + 0 … 9 [1]
//! keep = "trajectory"                  # also write DIR/runs/run-NNNNNN.csv ("mcap": run-NNNNNN.mcap) [nothing]
//!
//! [[axis]]
//! key = "formation.agents"             # a dotted world key
//! values = [3, 4, 5, 6]                # numbers or strings …
//! [[axis]]
//! key = "formation.spin_deg_s"
//! range = { from = -17.0, to = 17.0, steps = 9 }   # … or a range, by count or `step`
//!
//! [sample]                             # Monte Carlo points instead of (or times) the grid
//! count = 100
//! seed = 7
//! uniform = { "agent.speed_max" = [1.5, 3.0] }
//!
//! [[figure]]
//! x = "formation.agents"               # an axis
//! y = "coverage_settled"               # a summary metric
//! group = "formation.spin_deg_s"       # another axis, one line per value [none]
//! ```
//!
//! [`resolve`] checks it into a [`Study`], and checks the first point's
//! world through [`points`](super::points). The study's types live in
//! `resolved.rs`, below this file and `points.rs` alike (`points` reads a
//! `Study`, so neither file may own it); they are re-exported here.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

pub use super::resolved::{Axis, Figure, Sample, Study};
use crate::rng::Rng;
use crate::sim::PlantKind;
use crate::world::Source;
use crate::world::WorldError;

/// Most points a study may have.
pub const MAX_POINTS: usize = 1_000_000;
/// Most runs a study may have.
pub const MAX_RUNS: usize = 10_000_000;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    base: Spanned<String>,
    plant: Option<Spanned<String>>,
    seeds: Option<Spanned<i64>>,
    keep: Option<Spanned<String>>,
    #[serde(default)]
    axis: Vec<Spanned<AxisSection>>,
    sample: Option<Spanned<SampleSection>>,
    #[serde(default)]
    figure: Vec<Spanned<FigureSection>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisSection {
    key: Spanned<String>,
    values: Option<Spanned<Vec<Spanned<toml::Value>>>>,
    range: Option<Spanned<RangeSection>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSection {
    from: Spanned<toml::Value>,
    to: Spanned<toml::Value>,
    steps: Option<Spanned<i64>>,
    step: Option<Spanned<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SampleSection {
    count: Spanned<i64>,
    seed: Option<Spanned<i64>>,
    uniform: Spanned<toml::Table>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FigureSection {
    x: Spanned<String>,
    y: Spanned<String>,
    group: Option<Spanned<String>>,
}

/// Reads and resolves a study file.
pub fn load(path: &Path) -> Result<Study, WorldError> {
    let file = path.display().to_string();
    let bytes = crate::world::read_bounded(path, "study")?;
    let text = String::from_utf8(bytes).map_err(|e| WorldError {
        file: file.clone(),
        line: 0,
        column: 0,
        key: String::new(),
        message: format!(
            "expected UTF-8 text (a TOML study file), found invalid bytes at byte {}",
            e.utf8_error().valid_up_to()
        ),
    })?;
    let folder = path.parent().unwrap_or(Path::new("."));
    parse(&text, &file, folder)
}

/// Resolves a study file's text; `file` names it in errors, relative paths
/// are taken from `folder`.
pub fn parse(text: &str, file: &str, folder: &Path) -> Result<Study, WorldError> {
    let raw = raw(text, file)?;
    let base_path = folder.join(raw.base.get_ref());
    let base_text = crate::world::read_bounded(&base_path, "world")
        .and_then(|bytes| {
            String::from_utf8(bytes).map_err(|_| WorldError {
                file: base_path.display().to_string(),
                line: 0,
                column: 0,
                key: String::new(),
                message: "expected UTF-8 text (a TOML world file)".into(),
            })
        })
        .map_err(|e| {
            Source { file, text }.error(
                Some(raw.base.span()),
                "base",
                format!("cannot read the base world {}: {}", base_path.display(), e.message),
            )
        })?;
    resolve(text, file, base_path, base_text)
}

fn raw(text: &str, file: &str) -> Result<StudyFile, WorldError> {
    let src = Source { file, text };
    toml::from_str(text).map_err(|e| {
        let span = e.span();
        let key = span.as_ref().map_or_else(String::new, |s| src.key_at(s.start));
        src.error(span, &key, e.message().trim().to_owned())
    })
}

/// Resolves a study file's text with its base world's path and text
/// already read (as `merge` does, from a shard's journal).
pub fn resolve(text: &str, file: &str, base_path: PathBuf, base_text: String) -> Result<Study, WorldError> {
    let src = Source { file, text };
    let fail = |span: Range<usize>, key: &str, message: String| src.error(Some(span), key, message);
    let raw = raw(text, file)?;
    // The base must be a valid world itself.
    let base = crate::world::parse(&base_text, &base_path.display().to_string(), crate::world::Overrides::default())?;
    let plant = match raw.plant.as_ref().map(|p| p.get_ref().as_str()) {
        None | Some("physics") => PlantKind::Physics,
        Some("kinematic") => PlantKind::Kinematic,
        Some(other) => {
            let span = raw.plant.as_ref().map_or(0..0, Spanned::span);
            return Err(fail(span, "plant", format!("expected \"physics\" or \"kinematic\", got \"{other}\"")));
        }
    };
    let seeds = match &raw.seeds {
        None => 1,
        Some(s) if *s.get_ref() >= 1 => *s.get_ref() as u64,
        Some(s) => return Err(fail(s.span(), "seeds", format!("expected a whole number ≥ 1, got {}", s.get_ref()))),
    };
    let (keep_trajectory, keep_recording) = match raw.keep.as_ref().map(|k| k.get_ref().as_str()) {
        None => (false, false),
        Some("trajectory") => (true, false),
        Some("mcap") => (false, true),
        Some(other) => {
            let span = raw.keep.as_ref().map_or(0..0, Spanned::span);
            return Err(fail(span, "keep", format!("expected \"trajectory\" or \"mcap\", got \"{other}\"")));
        }
    };
    // The grid's size from its axes, before any value is made: refusing a
    // grid costs nothing, whatever it would have held.
    let mut sizes = Vec::with_capacity(raw.axis.len());
    for (i, a) in raw.axis.iter().enumerate() {
        let a = a.get_ref();
        check_key(&fail, &a.key, &format!("axis[{i}].key"))?;
        if raw.axis[..i].iter().any(|b| b.get_ref().key.get_ref() == a.key.get_ref()) {
            let key = a.key.get_ref();
            return Err(fail(a.key.span(), &format!("axis[{i}].key"), format!("`{key}` is already an axis")));
        }
        sizes.push(match (&a.values, &a.range) {
            (Some(v), None) => {
                if v.get_ref().is_empty() {
                    return Err(fail(v.span(), &format!("axis[{i}].values"), "expected at least one value".into()));
                }
                v.get_ref().len()
            }
            (None, Some(r)) => range_count(&fail, r, i)?,
            (Some(v), Some(_)) => {
                return Err(fail(v.span(), &format!("axis[{i}]"), "give `values` or `range`, not both".into()));
            }
            (None, None) => {
                return Err(fail(
                    a.key.span(),
                    &format!("axis[{i}]"),
                    "expected `values = [...]` or `range = { ... }`".into(),
                ));
            }
        });
    }
    let axis_keys: Vec<&str> = raw.axis.iter().map(|a| a.get_ref().key.get_ref().as_str()).collect();
    let sample = raw.sample.as_ref().map(|s| resolve_sample(&fail, s, &axis_keys)).transpose()?;
    let grid = sizes.iter().fold(1u128, |n, &k| n.saturating_mul(k as u128));
    let points_count = grid.saturating_mul(sample.as_ref().map_or(1, |s| s.count as u128));
    let runs_count = points_count.saturating_mul(u128::from(seeds));
    if points_count > MAX_POINTS as u128 || runs_count > MAX_RUNS as u128 {
        let largest = sizes.iter().enumerate().max_by_key(|(_, n)| **n).map(|(i, _)| i);
        let span = largest.map_or(0..0, |i| raw.axis[i].span());
        let shape = sizes.iter().map(usize::to_string).collect::<Vec<_>>().join(" × ");
        let shape = match &sample {
            Some(s) if shape.is_empty() => format!("{} sampled", s.count),
            Some(s) => format!("{shape} × {} sampled", s.count),
            None => shape,
        };
        return Err(fail(
            span,
            "axis",
            format!(
                "expected at most {MAX_POINTS} points and {MAX_RUNS} runs, got {} points ({shape}) × {seeds} seeds = {} runs",
                count_text(points_count),
                count_text(runs_count)
            ),
        ));
    }
    let mut axes = Vec::with_capacity(raw.axis.len());
    for (i, a) in raw.axis.iter().enumerate() {
        let a = a.get_ref();
        let (values, spans) = match (&a.values, &a.range) {
            (Some(v), _) => {
                for value in v.get_ref() {
                    if !matches!(
                        value.get_ref(),
                        toml::Value::Integer(_)
                            | toml::Value::Float(_)
                            | toml::Value::String(_)
                            | toml::Value::Boolean(_)
                    ) {
                        return Err(fail(
                            value.span(),
                            &format!("axis[{i}].values"),
                            format!("expected numbers, strings or booleans, got {}", value.get_ref().type_str()),
                        ));
                    }
                }
                (
                    v.get_ref().iter().map(|x| x.get_ref().clone()).collect(),
                    v.get_ref().iter().map(Spanned::span).collect(),
                )
            }
            (None, Some(r)) => (range_values(&fail, r, i)?, vec![r.span()]),
            (None, None) => unreachable!("refused above"),
        };
        axes.push(Axis { key: a.key.get_ref().clone(), values, spans });
    }
    let points = cartesian(&axes, sample.as_ref());
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    let mut figures = Vec::new();
    for (i, f) in raw.figure.iter().enumerate() {
        let f = f.get_ref();
        let is_varied =
            |k: &str| keys.contains(&k) || sample.as_ref().is_some_and(|s| s.uniform.iter().any(|u| u.0 == k));
        if !is_varied(f.x.get_ref()) {
            return Err(fail(
                f.x.span(),
                &format!("figure[{i}].x"),
                format!("`{}` is not a varied key of the study", f.x.get_ref()),
            ));
        }
        if !crate::world::EXPECTABLE_KEYS.contains(&f.y.get_ref().as_str()) {
            return Err(fail(
                f.y.span(),
                &format!("figure[{i}].y"),
                format!(
                    "`{}` is not a summary metric; expected one of {}",
                    f.y.get_ref(),
                    crate::world::EXPECTABLE_KEYS.join(", ")
                ),
            ));
        }
        if let Some(g) = &f.group
            && (!keys.contains(&g.get_ref().as_str()) || g.get_ref() == f.x.get_ref())
        {
            return Err(fail(
                g.span(),
                &format!("figure[{i}].group"),
                format!("`{}` is not another axis of the study", g.get_ref()),
            ));
        }
        figures.push(Figure {
            x: f.x.get_ref().clone(),
            y: f.y.get_ref().clone(),
            group: f.group.as_ref().map(|g| g.get_ref().clone()),
        });
    }
    let study = Study {
        file: file.to_owned(),
        base_name: raw.base.get_ref().clone(),
        text: text.to_owned(),
        base_path,
        base_text,
        plant,
        seeds,
        base_seed: base.seed,
        axes,
        sample,
        figures,
        keep_trajectory,
        keep_recording,
        points,
    };
    check_value_types(&study, &fail)?;
    Ok(study)
}

/// Each varied key must be a world key and each of its values of a type
/// the key takes: one value of each TOML type an axis holds (and a sampled
/// key's low end) is set alone on the base world, which is valid, so an
/// "unknown field" or "invalid type" can only be that value's. The study
/// is refused at the value; a value of the right type that the world
/// refuses (a radius of −1) only makes its points invalid.
fn check_value_types(
    study: &Study,
    fail: &impl Fn(Range<usize>, &str, String) -> WorldError,
) -> Result<(), WorldError> {
    let mut trials: Vec<(&str, toml::Value, Range<usize>)> = Vec::new();
    for a in &study.axes {
        let mut seen = Vec::new();
        for (k, v) in a.values.iter().enumerate() {
            let kind = std::mem::discriminant(v);
            if !seen.contains(&kind) {
                seen.push(kind);
                trials.push((&a.key, v.clone(), a.span(k)));
            }
        }
    }
    if let Some(s) = &study.sample {
        trials.extend(s.uniform.iter().map(|(k, lo, _)| (k.as_str(), toml::Value::Float(*lo), s.span.clone())));
    }
    for (key, value, span) in trials {
        let Err(e) = super::points::base_with(study, key, &value) else { continue };
        let m = &e.message;
        let what = if m.contains("invalid type") {
            format!("{value} is a value of the wrong type for `{key}`")
        } else if m.contains("unknown key") || m.contains("unknown field") || m.contains("cannot set") {
            format!("`{key}` is not a world key")
        } else {
            continue;
        };
        return Err(fail(span, key, format!("{what}: {}", e.message)));
    }
    Ok(())
}

/// A dotted key: names separated by dots, none empty.
fn check_key(
    fail: &impl Fn(Range<usize>, &str, String) -> WorldError,
    key: &Spanned<String>,
    name: &str,
) -> Result<(), WorldError> {
    let k = key.get_ref();
    let ok = !k.is_empty()
        && k.split('.').all(|part| !part.is_empty() && part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
    if !ok {
        return Err(fail(
            key.span(),
            name,
            format!("expected a dotted world key such as \"formation.agents\", got \"{k}\""),
        ));
    }
    if k == "world.seed" {
        return Err(fail(
            key.span(),
            name,
            "the seed is the study's: each point runs `seeds` seeds from the base world's seed; vary `seeds` instead"
                .into(),
        ));
    }
    Ok(())
}

/// A TOML number as f64 (None for anything else, and for ±inf and NaN).
pub(crate) fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) if f.is_finite() => Some(*f),
        _ => None,
    }
}

/// `v` to 12 significant digits: a range's values without the binary noise
/// of their arithmetic (0.1·3 is 0.3, and a value meant to be 0 is 0).
fn tidy(v: f64, scale: f64) -> f64 {
    // Below 1e-12 of the range's scale a value is the zero it was meant to be.
    if v.abs() <= 1e-12 * scale || !v.is_finite() {
        return if v.is_finite() { 0.0 } else { v };
    }
    format!("{v:.*e}", 11).parse().unwrap_or(v)
}

/// A range, checked: its ends, its count of values, and its step when
/// given by `step`.
struct RangeSpec {
    from: f64,
    to: f64,
    count: usize,
    /// `step = S` (None: `steps = N`, evenly from `from` to `to`).
    step: Option<f64>,
    /// `from`, `to` and `step` are all whole numbers.
    integers: bool,
}

/// A range's count of values, without making them.
fn range_count(
    fail: &impl Fn(Range<usize>, &str, String) -> WorldError,
    r: &Spanned<RangeSection>,
    i: usize,
) -> Result<usize, WorldError> {
    range_spec(fail, r, i).map(|spec| spec.count)
}

fn range_spec(
    fail: &impl Fn(Range<usize>, &str, String) -> WorldError,
    r: &Spanned<RangeSection>,
    i: usize,
) -> Result<RangeSpec, WorldError> {
    let key = format!("axis[{i}].range");
    let g = r.get_ref();
    let from = number(g.from.get_ref())
        .ok_or_else(|| fail(g.from.span(), &format!("{key}.from"), "expected a number".into()))?;
    let to =
        number(g.to.get_ref()).ok_or_else(|| fail(g.to.span(), &format!("{key}.to"), "expected a number".into()))?;
    let integers =
        matches!(g.from.get_ref(), toml::Value::Integer(_)) && matches!(g.to.get_ref(), toml::Value::Integer(_));
    match (&g.steps, &g.step) {
        (Some(n), None) => {
            let n = *n.get_ref();
            if !(1..=MAX_POINTS as i64).contains(&n) {
                return Err(fail(
                    r.span(),
                    &format!("{key}.steps"),
                    format!("expected 1 ≤ steps ≤ {MAX_POINTS}, got {n}"),
                ));
            }
            let whole_span = n == 1 || ((to - from) / (n - 1) as f64).fract() == 0.0;
            Ok(RangeSpec { from, to, count: n as usize, step: None, integers: integers && whole_span })
        }
        (None, Some(s)) => {
            let step = number(s.get_ref())
                .ok_or_else(|| fail(s.span(), &format!("{key}.step"), "expected a number".into()))?;
            if step == 0.0 || (to - from) * step < 0.0 {
                return Err(fail(
                    s.span(),
                    &format!("{key}.step"),
                    format!("expected a step that goes from {from} to {to}, got {step}"),
                ));
            }
            let count = ((to - from) / step + 1e-9).floor() + 1.0;
            if count > MAX_POINTS as f64 {
                return Err(fail(
                    s.span(),
                    &format!("{key}.step"),
                    format!("expected at most {MAX_POINTS} values, got {count:e}"),
                ));
            }
            let integers = integers && matches!(s.get_ref(), toml::Value::Integer(_));
            Ok(RangeSpec { from, to, count: count as usize, step: Some(step), integers })
        }
        _ => Err(fail(r.span(), &key, "expected `steps = N` or `step = S`, one of them".into())),
    }
}

/// A range's values: `steps` evenly from `from` to `to` inclusive, or from
/// `from` by `step` up to `to` (inclusive within 1e-9 of a step). Whole
/// numbers stay whole when `from`, `to` and `step` all are.
fn range_values(
    fail: &impl Fn(Range<usize>, &str, String) -> WorldError,
    r: &Spanned<RangeSection>,
    i: usize,
) -> Result<Vec<toml::Value>, WorldError> {
    let RangeSpec { from, to, count, step, integers } = range_spec(fail, r, i)?;
    let values: Vec<f64> = match step {
        None if count == 1 => vec![from],
        None => {
            let last = (count - 1) as f64;
            let scale = from.abs().max(to.abs());
            (0..count).map(|k| tidy((from * (last - k as f64) + to * k as f64) / last, scale)).collect()
        }
        Some(step) => {
            let scale = from.abs().max(to.abs()).max(step.abs());
            (0..count).map(|k| tidy(from + step * k as f64, scale)).collect()
        }
    };
    Ok(values
        .into_iter()
        .map(|v| if integers { toml::Value::Integer(v.round() as i64) } else { toml::Value::Float(v) })
        .collect())
}

/// A count for a message: whole below 10¹⁵, then in powers of ten (a
/// saturated count reads "more than 10³⁸").
fn count_text(n: u128) -> String {
    if n == u128::MAX {
        "more than 3.4e38".to_owned()
    } else if n < 1_000_000_000_000_000 {
        n.to_string()
    } else {
        format!("{:.3e}", n as f64)
    }
}

fn resolve_sample(
    fail: &impl Fn(Range<usize>, &str, String) -> WorldError,
    s: &Spanned<SampleSection>,
    axes: &[&str],
) -> Result<Sample, WorldError> {
    let g = s.get_ref();
    let count = *g.count.get_ref();
    if !(1..=MAX_POINTS as i64).contains(&count) {
        return Err(fail(g.count.span(), "sample.count", format!("expected 1 ≤ count ≤ {MAX_POINTS}, got {count}")));
    }
    let seed = match &g.seed {
        None => 0,
        Some(v) if *v.get_ref() >= 0 => *v.get_ref() as u64,
        Some(v) => {
            return Err(fail(v.span(), "sample.seed", format!("expected a whole number ≥ 0, got {}", v.get_ref())));
        }
    };
    let mut uniform = Vec::new();
    for (key, value) in g.uniform.get_ref() {
        let name = format!("sample.uniform.{key}");
        let here = g.uniform.span();
        check_key(fail, &Spanned::new(here.clone(), key.clone()), &name)?;
        if axes.contains(&key.as_str()) {
            return Err(fail(here, &name, format!("`{key}` is already an axis")));
        }
        let pair = value.as_array().filter(|a| a.len() == 2).and_then(|a| Some((number(&a[0])?, number(&a[1])?)));
        match pair {
            Some((lo, hi)) if lo <= hi => uniform.push((key.clone(), lo, hi)),
            _ => return Err(fail(here, &name, format!("expected [low, high] with low ≤ high, got {value}"))),
        }
    }
    if uniform.is_empty() {
        return Err(fail(g.uniform.span(), "sample.uniform", "expected at least one key = [low, high]".into()));
    }
    uniform.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(Sample { count: count as usize, seed, uniform, span: g.uniform.span() })
}

/// Every point: the axes' Cartesian product (the last axis fastest), each
/// combined with every sampled point.
fn cartesian(axes: &[Axis], sample: Option<&Sample>) -> Vec<Vec<(String, toml::Value)>> {
    let mut points: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    for axis in axes {
        let mut next = Vec::with_capacity(points.len().saturating_mul(axis.values.len()).min(MAX_POINTS + 1));
        for p in &points {
            for v in &axis.values {
                let mut q = p.clone();
                q.push((axis.key.clone(), v.clone()));
                next.push(q);
                if next.len() > MAX_POINTS {
                    return next;
                }
            }
        }
        points = next;
    }
    if let Some(s) = sample {
        let mut rng = Rng::new(s.seed ^ 0x7361_6D70_6C65_0000);
        let draws: Vec<Vec<(String, toml::Value)>> = (0..s.count)
            .map(|_| {
                s.uniform.iter().map(|(k, lo, hi)| (k.clone(), toml::Value::Float(rng.uniform(*lo, *hi)))).collect()
            })
            .collect();
        points = points
            .iter()
            .flat_map(|p| draws.iter().map(move |d| p.iter().cloned().chain(d.iter().cloned()).collect()))
            .take(MAX_POINTS + 1)
            .collect();
    }
    points
}
