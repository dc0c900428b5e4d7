//! Errors in a world file: where (file, line, column), which key, and what
//! was expected.

use std::fmt;
use std::ops::Range;

/// One problem with a world file, located in its source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorldError {
    /// The file as named on the command line.
    pub file: String,
    /// 1-based line and column (in characters) of the offending value; 0 when unknown.
    pub line: usize,
    pub column: usize,
    /// Dotted key path, e.g. `agent.sensor.fov_deg`; empty when the whole file is at fault.
    pub key: String,
    /// What was wrong and what was expected.
    pub message: String,
}

impl fmt::Display for WorldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": `{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for WorldError {}

/// A world file's text, for turning byte offsets into lines and columns.
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl<'a> Source<'a> {
    /// An error at a byte span of the text (or at no place).
    #[must_use]
    pub fn error(&self, span: Option<Range<usize>>, key: &str, message: impl Into<String>) -> WorldError {
        let (line, column) = span.map_or((0, 0), |s| self.line_column(s.start));
        WorldError { file: self.file.to_owned(), line, column, key: key.to_owned(), message: message.into() }
    }

    /// 1-based line and column of a byte offset.
    #[must_use]
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = self.text.get(..offset).unwrap_or(self.text);
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        (line, column)
    }

    /// The dotted key at a byte offset, read off the text: the nearest
    /// table header above it and the key assigned on its line.
    #[must_use]
    pub fn key_at(&self, offset: usize) -> String {
        let offset = offset.min(self.text.len());
        let before = self.text.get(..offset).unwrap_or("");
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[line_start..].find('\n').map_or(self.text.len(), |i| line_start + i);
        let line = &self.text[line_start..line_end];
        let header = |l: &str| l.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_owned();
        if line.trim_start().starts_with('[') {
            return shorten(header(line.trim()));
        }
        let table = before[..line_start]
            .lines()
            .rev()
            .map(str::trim)
            .find(|l| l.starts_with('['))
            .map(header)
            .unwrap_or_default();
        let key = line.split_once('=').map(|(k, _)| k.trim().trim_matches('"').to_owned()).unwrap_or_default();
        let full = match (table.is_empty(), key.is_empty()) {
            (true, _) => key,
            (false, true) => table,
            (false, false) => format!("{table}.{key}"),
        };
        shorten(full)
    }
}

/// Keys longer than this many characters are cut in messages.
const MAX_KEY_CHARS: usize = 80;

fn shorten(key: String) -> String {
    if key.chars().count() <= MAX_KEY_CHARS {
        key
    } else {
        key.chars().take(MAX_KEY_CHARS).chain("…".chars()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_keys_are_read_off_the_text() {
        let text = "[world]\nduration = 1\n\n[agent]\nsensor = { fov_deg = 400 }\n";
        let src = Source { file: "w.toml", text };
        let at = text.find("400").unwrap();
        assert_eq!(src.line_column(at), (5, 22));
        assert_eq!(src.key_at(at), "agent.sensor");
        assert_eq!(src.key_at(text.find('1').unwrap()), "world.duration");
        let e = src.error(Some(at..at + 3), "agent.sensor.fov_deg", "expected 0 < fov_deg ≤ 360");
        assert_eq!(e.to_string(), "w.toml:5:22: `agent.sensor.fov_deg`: expected 0 < fov_deg ≤ 360");
    }
}
