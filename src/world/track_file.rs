//! A recorded target track (`[target] behaviour = "track"`, `track =
//! "file.csv"`): a CSV with a header naming its columns, `t`, `x`, `y`
//! (s, m) and optionally `heading_deg` and `speed` (°, m/s; both or
//! neither), one sample per row, times strictly increasing. Blank lines
//! and lines starting with `#` are skipped. Every malformed row is an
//! error at its line and column in the CSV.

use crate::formation::Sample;
use crate::geometry::{Vec2, unit};
use crate::world::WorldError;
use crate::world::limits::MAX_MAGNITUDE;

/// Rows accepted in one track.
pub const MAX_SAMPLES: usize = 1_000_000;

/// The samples of the CSV `text`; `file` names it in errors.
///
/// # Errors
/// A [`WorldError`] at the CSV's line and column.
pub fn samples(text: &str, file: &str) -> Result<Vec<Sample>, WorldError> {
    let fail = |line: usize, column: usize, message: String| WorldError {
        file: file.to_owned(),
        line,
        column,
        key: "target.track".to_owned(),
        message,
    };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_at, header)) = lines.next() else {
        return Err(fail(1, 1, "the track is empty; expected a header `t,x,y` and rows".to_owned()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|&n| n == name);
    for (k, name) in names.iter().enumerate() {
        if !["t", "x", "y", "heading_deg", "speed"].contains(name) {
            let hint = if *name == "heading" { " (the heading is in degrees: name it heading_deg)" } else { "" };
            return Err(fail(
                header_at + 1,
                offset_of(header, k) + 1,
                format!("unknown column `{name}`; expected t, x, y[, heading_deg, speed]{hint}"),
            ));
        }
        if names[..k].contains(name) {
            return Err(fail(header_at + 1, offset_of(header, k) + 1, format!("column `{name}` twice")));
        }
    }
    let (Some(ct), Some(cx), Some(cy)) = (column("t"), column("x"), column("y")) else {
        let missing: Vec<&str> = ["t", "x", "y"].into_iter().filter(|n| column(n).is_none()).collect();
        return Err(fail(
            header_at + 1,
            1,
            format!("missing column `{}`; expected t, x, y[, heading_deg, speed]", missing.join("`, `")),
        ));
    };
    let motion = match (column("heading_deg"), column("speed")) {
        (Some(h), Some(s)) => Some((h, s)),
        (None, None) => None,
        _ => return Err(fail(header_at + 1, 1, "give heading_deg and speed together, or neither".to_owned())),
    };
    let mut out: Vec<Sample> = Vec::new();
    for (at, line) in lines {
        if out.len() == MAX_SAMPLES {
            return Err(fail(at + 1, 1, format!("more than {MAX_SAMPLES} rows")));
        }
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != names.len() {
            return Err(fail(at + 1, 1, format!("expected {} values, got {}", names.len(), cells.len())));
        }
        let value = |k: usize| -> Result<f64, WorldError> {
            let cell = cells[k].trim();
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() && v.abs() <= MAX_MAGNITUDE => Ok(v),
                _ => Err(fail(
                    at + 1,
                    offset_of(line, k) + 1,
                    format!("`{}`: expected a finite number of magnitude ≤ {MAX_MAGNITUDE:e}, got `{cell}`", names[k]),
                )),
            }
        };
        let t = value(ct)?;
        if let Some(last) = out.last()
            && t <= last.t
        {
            return Err(fail(
                at + 1,
                offset_of(line, ct) + 1,
                format!("time {t} s is not after the row before's {} s", last.t),
            ));
        }
        let velocity = match motion {
            Some((h, s)) => Some(value(s)? * unit(value(h)?.to_radians())),
            None => None,
        };
        out.push(Sample { t, position: Vec2::new(value(cx)?, value(cy)?), velocity });
    }
    if out.len() < 2 {
        return Err(fail(header_at + 1, 1, format!("expected at least 2 rows, got {}", out.len())));
    }
    Ok(out)
}

/// The byte offset of comma-separated field `k` in `line`.
fn offset_of(line: &str, k: usize) -> usize {
    line.match_indices(',').nth(k.wrapping_sub(1)).map_or(0, |(i, _)| if k == 0 { 0 } else { i + 1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_track_reads_its_columns_in_any_order() {
        let s = samples("# a log\ny,t,x\n2.0,0.0,1.0\n\n3.0,0.5,1.5\n", "log.csv").unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!((s[1].t, s[1].position, s[1].velocity), (0.5, Vec2::new(1.5, 3.0), None));
        let m = samples("t,x,y,heading_deg,speed\n0,0,0,90,2\n1,0,2,90,2\n", "log.csv").unwrap();
        assert!((m[0].velocity.unwrap() - Vec2::new(0.0, 2.0)).norm() < 1e-15);
    }

    #[test]
    fn malformed_rows_are_located() {
        let at = |text: &str| {
            let e = samples(text, "log.csv").unwrap_err();
            (e.line, e.column, e.message)
        };
        let (line, column, message) = at("t,x,y\n0,0,0\n1,nan,0\n");
        assert_eq!((line, column), (3, 3), "{message}");
        let (line, column, message) = at("t,x,y\n0,0,0\n1,1,0\n0.5,2,0\n");
        assert_eq!((line, column), (4, 1), "{message}");
        assert!(message.contains("not after"));
        assert!(at("t,x\n0,0\n1,1\n").2.contains("missing column `y`"));
        assert!(at("t,x,y,heading\n0,0,0,1\n1,1,0,1\n").2.contains("heading_deg"));
        assert!(at("t,x,y,speed\n0,0,0,1\n1,1,0,1\n").2.contains("together"));
        assert_eq!(at("t,x,y\n0,0\n").0, 2);
        assert!(at("t,x,y\n0,0,0\n").2.contains("at least 2 rows"));
        assert!(at("").2.contains("empty"));
    }
}
