//! A point's world: the base world with the point's values set at their
//! dotted keys and the run's seed, validated like any world file.
//!
//! The base's `[expect]` is dropped: a study measures, it does not judge.

use super::resolved::Study;
use crate::world::{Overrides, Scenario, Source, WorldError};

/// Sets `value` at the dotted `key` of `table`, making tables on the way;
/// a whole-number part indexes an array of tables (`event.0.at` is the
/// first `[[event]]`'s time).
pub fn set(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut here: &mut toml::Value = table
        .entry(parts[0].to_owned())
        .or_insert_with(|| if parts.len() == 1 { value.clone() } else { toml::Value::Table(toml::Table::new()) });
    if parts.len() == 1 {
        *here = value;
        return Ok(());
    }
    for (k, part) in parts.iter().enumerate().skip(1) {
        let last = k + 1 == parts.len();
        here = match here {
            toml::Value::Table(t) => {
                if last {
                    t.insert((*part).to_owned(), value);
                    return Ok(());
                }
                t.entry((*part).to_owned()).or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(items) => {
                let index: usize = part.parse().map_err(|_| {
                    format!("cannot set `{key}`: `{}` is an array: index it with a number", parts[k - 1])
                })?;
                let len = items.len();
                let item = items
                    .get_mut(index)
                    .ok_or_else(|| format!("cannot set `{key}`: `{}` has {len} entries", parts[k - 1]))?;
                if last {
                    *item = value;
                    return Ok(());
                }
                item
            }
            other => {
                return Err(format!("cannot set `{key}`: `{}` is a {}, not a table", parts[k - 1], other.type_str()));
            }
        };
    }
    Ok(())
}

/// The base world with `values` set and `seed`, as TOML text.
fn text_with(study: &Study, values: &[(String, toml::Value)], seed: u64) -> Result<String, WorldError> {
    let fail = |key: &str, message: String| WorldError {
        file: study.base_name.clone(),
        line: 0,
        column: 0,
        key: key.to_owned(),
        message,
    };
    let mut table: toml::Table = toml::from_str(&study.base_text).map_err(|e| fail("", e.message().to_owned()))?;
    table.remove("expect");
    for (key, value) in values {
        set(&mut table, key, value.clone()).map_err(|m| fail(key, m))?;
    }
    set(&mut table, "world.seed", toml::Value::Integer(seed as i64)).map_err(|m| fail("world.seed", m))?;
    toml::to_string(&table).map_err(|e| fail("", e.to_string()))
}

/// The world text of `point` with `seed`.
fn text(study: &Study, point: usize, seed: u64) -> Result<String, WorldError> {
    text_with(study, &study.points[point], seed)
}

/// The base world with the one value `value` at `key`, as a run would be
/// built (the base seed), for checking what that value does alone.
pub fn base_with(study: &Study, key: &str, value: &toml::Value) -> Result<Scenario, WorldError> {
    let text = text_with(study, &[(key.to_owned(), value.clone())], study.base_seed)?;
    crate::world::parse(&text, &study.base_name, Overrides::default())
}

/// Point `point`'s world with the base seed.
pub fn world(study: &Study, point: usize) -> Result<Scenario, WorldError> {
    run_world(study, point * study.seeds as usize)
}

/// Run `index`'s world file text: the base with its point's values and
/// its seed (named [`Study::base_name`]).
pub fn run_text(study: &Study, index: usize) -> Result<String, WorldError> {
    let (point, seed) = study.run_at(index);
    text(study, point, seed)
}

/// Run `index`'s world: its point's values and its seed. An error a
/// varied value caused is located at that value in the study file, with
/// its axis; any other names the key and the point's values (no line: the
/// text is the point's, not a file's).
pub fn run_world(study: &Study, index: usize) -> Result<Scenario, WorldError> {
    let (point, _) = study.run_at(index);
    let text = run_text(study, index)?;
    crate::world::parse(&text, &study.base_name, Overrides::default()).map_err(|e| locate(study, point, e))
}

/// Point `point`'s error `e` (from the world its values make), at the study
/// line of the value of the key it names.
fn locate(study: &Study, point: usize, e: WorldError) -> WorldError {
    let names = |k: &str| e.key == k || e.key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{}.", e.key));
    let varied = study.keys().into_iter().find(|k| !e.key.is_empty() && names(k));
    match varied.and_then(|k| study.value_source(point, &k).map(|s| (k, s))) {
        Some((key, (span, value))) => Source { file: &study.file, text: &study.text }.error(
            Some(span),
            &e.key,
            format!("{} (axis `{key}` = {value}, point {point}, on the base world {})", e.message, study.base_name),
        ),
        None => {
            let values: Vec<String> = study.points[point].iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let values = if values.is_empty() { String::new() } else { format!(": {}", values.join(", ")) };
            WorldError { line: 0, column: 0, message: format!("{} (point {point}{values})", e.message), ..e }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dotted_keys_make_tables_and_refuse_to_go_through_values() {
        let mut t: toml::Table = toml::from_str("[agent]\nradius = 0.25\nsensor = { fov_deg = 90.0 }\n").unwrap();
        set(&mut t, "agent.sensor.fov_deg", toml::Value::Float(60.0)).unwrap();
        set(&mut t, "tracking.drop", toml::Value::Float(0.1)).unwrap();
        assert_eq!(t["agent"]["sensor"]["fov_deg"].as_float(), Some(60.0));
        assert_eq!(t["tracking"]["drop"].as_float(), Some(0.1));
        assert!(set(&mut t, "agent.radius.x", toml::Value::Float(1.0)).unwrap_err().contains("not a table"));
        // An array of tables, by index.
        let mut t: toml::Table = toml::from_str("[[event]]\nat = 1.0\n[[event]]\nat = 2.0\n").unwrap();
        set(&mut t, "event.1.at", toml::Value::Float(5.0)).unwrap();
        assert_eq!(t["event"][1]["at"].as_float(), Some(5.0));
        assert!(set(&mut t, "event.2.at", toml::Value::Float(5.0)).unwrap_err().contains("has 2 entries"));
    }
}
