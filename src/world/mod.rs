//! The world file: TOML in, a checked [`Scenario`] out.
//!
//! Loading goes in three stages, each with errors that name the file, the
//! line and column, the key and what was expected:
//!
//! 1. **Bytes**: at most [`MAX_WORLD_BYTES`], UTF-8, nesting at most
//!    [`MAX_NESTING`] deep (so no input can exhaust the parser's stack).
//! 2. **Shape**: `toml` and serde against [`schema`]: TOML syntax,
//!    duplicate keys, value types, missing and unknown keys.
//! 3. **Values**: [`validate`]: finite numbers, positive where physical,
//!    ordered ranges, a slot layout, feasibility by eq. (10) when agents ring
//!    a target, initial poses drawn from the seed.
//!
//! Keys, units and defaults are listed in the README's "World format".

pub mod error;
mod limits;
pub mod map;
pub mod obstacle;
mod ring;
pub mod scenario;
pub mod schema;
pub mod track_file;
pub mod validate;

pub use error::{Source, WorldError};
pub use scenario::{
    AgentSpec, Bound, DriveKind, EXPECTABLE_KEYS, Event, EventKind, Expectation, FailurePolicy, GripMode, Navigation,
    NoSlip, Obstacle, Occlusion, RingChoice, Scenario, TargetSpec,
};

/// Largest world file accepted, bytes.
pub const MAX_WORLD_BYTES: usize = 16 * 1024 * 1024;
/// Deepest nesting of arrays and inline tables accepted.
pub const MAX_NESTING: usize = 32;

/// Values from the command line that replace the world file's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Replaces `world.seed`.
    pub seed: Option<u64>,
    /// Replaces `world.duration`, s. A `settle_time` beyond it is kept (the
    /// settled metrics are then null).
    pub duration: Option<f64>,
}

/// Reads and resolves a world file.
pub fn load(path: &std::path::Path) -> Result<Scenario, WorldError> {
    load_with(path, Overrides::default())
}

/// Reads and resolves a world file, with command-line overrides.
pub fn load_with(path: &std::path::Path, overrides: Overrides) -> Result<Scenario, WorldError> {
    let bytes = read_bounded(path, "world")?;
    parse_bytes(&bytes, &path.display().to_string(), overrides)
}

/// A world or study file's bytes, refused past [`MAX_WORLD_BYTES`]: at
/// most one byte past the limit is read, whatever the file claims to be
/// (a device, a pipe, a file growing while read). `what` names the file
/// in errors ("world", "study").
pub fn read_bounded(path: &std::path::Path, what: &str) -> Result<Vec<u8>, WorldError> {
    let file = path.display().to_string();
    let fail = |message: String| WorldError { file: file.clone(), line: 0, column: 0, key: String::new(), message };
    let reader = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the {what} file: {e}")))?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut std::io::Read::take(reader, MAX_WORLD_BYTES as u64 + 1), &mut bytes)
        .map_err(|e| fail(format!("cannot read the {what} file: {e}")))?;
    if bytes.len() > MAX_WORLD_BYTES {
        return Err(fail(format!("the file is larger than {MAX_WORLD_BYTES} bytes, the limit for {what} files")));
    }
    Ok(bytes)
}

/// Resolves a world file's bytes; `file` names it in errors.
pub fn parse_bytes(bytes: &[u8], file: &str, overrides: Overrides) -> Result<Scenario, WorldError> {
    if bytes.len() > MAX_WORLD_BYTES {
        let message = format!("the file is {} bytes; world files are limited to {MAX_WORLD_BYTES} bytes", bytes.len());
        return Err(WorldError { file: file.to_owned(), line: 0, column: 0, key: String::new(), message });
    }
    let text = match std::str::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => {
            let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
            let src = Source { file, text: valid };
            let (line, column) = src.line_column(valid.len());
            return Err(WorldError {
                file: file.to_owned(),
                line,
                column,
                key: String::new(),
                message: "expected UTF-8 text (a TOML world file), found invalid bytes".to_owned(),
            });
        }
    };
    parse(text, file, overrides)
}

/// Resolves a world file's text; `file` names it in errors.
pub fn parse(text: &str, file: &str, overrides: Overrides) -> Result<Scenario, WorldError> {
    let src = Source { file, text };
    if text.trim().is_empty() {
        return Err(src.error(
            Some(0..0),
            "",
            "the file is empty; expected a world with [world] and [formation] tables",
        ));
    }
    if let Some(offset) = too_deep(text) {
        return Err(src.error(
            Some(offset..offset + 1),
            &src.key_at(offset),
            format!("arrays and inline tables nest deeper than {MAX_NESTING} levels"),
        ));
    }
    let mut raw: schema::WorldFile = toml::from_str(text).map_err(|e| shape_error(&src, &e))?;
    if let Some(seed) = overrides.seed {
        let span = raw.world.seed.as_ref().map_or(0..0, toml::Spanned::span);
        let seed = i64::try_from(seed).map_err(|_| WorldError {
            file: file.to_owned(),
            line: 0,
            column: 0,
            key: "--seed".to_owned(),
            message: format!("expected a seed from 0 to {}, got {seed}", i64::MAX),
        })?;
        raw.world.seed = Some(toml::Spanned::new(span, seed));
    }
    if let Some(duration) = overrides.duration {
        let fail = |message: String| WorldError {
            file: file.to_owned(),
            line: 0,
            column: 0,
            key: "--duration".to_owned(),
            message,
        };
        let duration = validate::Rule::Positive.check(duration).map_err(fail)?;
        if *raw.world.dt.get_ref() > duration {
            return Err(fail(format!(
                "expected a duration ≥ the world's dt ({} s), got {duration}",
                raw.world.dt.get_ref()
            )));
        }
        if duration > validate::MAX_MAGNITUDE {
            return Err(fail(format!("expected a duration ≤ {:e} s, got {duration:e}", validate::MAX_MAGNITUDE)));
        }
        let dt = *raw.world.dt.get_ref();
        if duration / dt > validate::MAX_STEPS {
            return Err(fail(format!(
                "expected at most 10⁸ steps of the world's dt = {dt} s (a duration ≤ {} s), got {:.3e} steps",
                validate::MAX_STEPS * dt,
                duration / dt
            )));
        }
        raw.world.duration = toml::Spanned::new(raw.world.duration.span(), duration);
    }
    // A run cut short by --duration may end before settle_time: its settled
    // metrics are then null (no settled steps), not an error in the file.
    validate::resolve(&raw, src, overrides.duration.is_some())
}

/// A TOML or serde error, with the key it concerns. serde names a missing or
/// unknown field without its table; the table is read off the text at the
/// error's position.
fn shape_error(src: &Source<'_>, e: &toml::de::Error) -> WorldError {
    let span = e.span();
    let message = e.message().trim();
    // A span over the whole document means the top level, not its first table.
    let whole = span.as_ref().is_some_and(|s| s.start == 0 && (s.end == 0 || s.end >= src.text.trim_end().len()));
    let here = if whole { String::new() } else { span.as_ref().map(|s| src.key_at(s.start)).unwrap_or_default() };
    let field = |prefix: &str| {
        message.strip_prefix(prefix).and_then(|rest| rest.strip_prefix('`')).and_then(|rest| rest.split('`').next())
    };
    if let Some(name) = field("missing field ") {
        // The span covers the table that lacks the field.
        let key = if here.is_empty() { name.to_owned() } else { format!("{here}.{name}") };
        return src.error(span, &key, format!("missing key `{key}`"));
    }
    if let Some(name) = field("unknown field ") {
        let expected = message.split_once(", expected ").map_or(String::new(), |(_, e)| format!("; expected {e}"));
        let key = if here.ends_with(name) {
            here
        } else if here.is_empty() {
            name.to_owned()
        } else {
            format!("{here}.{name}")
        };
        return src.error(span, &key, format!("unknown key `{name}`{expected}"));
    }
    src.error(span, &here, message.to_owned())
}

/// The offset where brackets or braces first nest deeper than
/// [`MAX_NESTING`], outside strings and comments (table headers count as one).
fn too_deep(text: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'#' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            quote @ (b'"' | b'\'') => {
                let triple = bytes.get(i..i + 3) == Some(&[quote, quote, quote]);
                i += if triple { 3 } else { 1 };
                while i < bytes.len() {
                    if quote == b'"' && bytes[i] == b'\\' {
                        i += 2;
                        continue;
                    }
                    if triple {
                        if bytes.get(i..i + 3) == Some(&[quote, quote, quote]) {
                            i += 2;
                            break;
                        }
                    } else if bytes[i] == quote || bytes[i] == b'\n' {
                        break;
                    }
                    i += 1;
                }
            }
            b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(i);
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}
