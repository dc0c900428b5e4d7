//! `[expect]`: bounds on the run's summary (`<key>_min`, `<key>_max`) that
//! `vigil run` checks afterwards. Only summary keys of the run itself can be
//! expected, not timings of the machine.

use toml::Spanned;

use super::rules::{Checker, Result, Rule};
use crate::world::scenario::{Bound, EXPECTABLE_KEYS, Expectation};

pub(super) fn resolve_expect(c: &Checker<'_>, table: &Spanned<toml::Table>) -> Result<Vec<Expectation>> {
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
