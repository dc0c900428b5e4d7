//! The commands behind `vigil run`, `check`, `plan` and `sweep`.

pub mod check;
pub mod check_study;
pub mod plan;
pub mod run;
pub mod sweep;
pub mod sweep_workers;

use std::fmt;
use std::io::{self, Write};

/// A command's failure, with its exit status.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: usage, an unreadable or invalid world (exit 2).
    Input(String),
    /// The run failed or an expectation was not met (exit 1).
    Failed(String),
    /// Standard output was closed by its reader (a pipe to `head`): the
    /// command ends quietly, as Unix tools do (exit 0).
    OutputClosed,
    /// SIGINT or SIGTERM ended the run: exit 128 + the signal (130, 143).
    Interrupted { signal: i32 },
}

impl CliError {
    pub fn status(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
            CliError::OutputClosed => 0,
            CliError::Interrupted { signal } => u8::try_from(128 + signal).unwrap_or(1),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Failed(m) => f.write_str(m),
            CliError::OutputClosed => f.write_str("standard output was closed"),
            CliError::Interrupted { signal } => write!(f, "interrupted by signal {signal}; no outputs were written"),
        }
    }
}

/// `text` with every control character but newline and tab written as an
/// escape (`\u{7}`), so that nothing a world file holds can drive the
/// terminal.
#[must_use]
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    // Controls, and the bidirectional overrides that reorder what a terminal shows.
    let unsafe_char = |c: char| {
        (c.is_control() && c != '\n' && c != '\t') || matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
    };
    if !text.chars().any(unsafe_char) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if unsafe_char(c) {
            out.push_str(&c.escape_unicode().to_string());
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// Prints one message line on standard error, [`printable`].
pub fn warn(text: &str) {
    let mut err = io::stderr().lock();
    let _ = writeln!(err, "{}", printable(text));
}

/// Writes `text` to standard output, [`printable`]: a closed pipe is
/// [`CliError::OutputClosed`], any other failure (a full disk) an error
/// with exit 1. Never a panic.
pub fn emit(text: &str) -> Result<(), CliError> {
    emit_bytes(printable(text).as_bytes())
}

/// Writes JSON to standard output as it is (serde_json escapes what JSON
/// must; escaping more would make it invalid).
pub fn emit_json(text: &str) -> Result<(), CliError> {
    emit_bytes(text.as_bytes())
}

fn emit_bytes(bytes: &[u8]) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Err(CliError::OutputClosed),
        Err(e) => Err(CliError::Failed(format!("cannot write to standard output: {e}"))),
    }
}

/// Appends one formatted line to a `String` (which cannot fail).
macro_rules! say {
    ($out:expr, $($arg:tt)*) => {{
        $out.push_str(&format!($($arg)*));
        $out.push('\n');
    }};
}
pub(crate) use say;

impl From<crate::world::WorldError> for CliError {
    fn from(e: crate::world::WorldError) -> Self {
        CliError::Input(e.to_string())
    }
}
