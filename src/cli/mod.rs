//! The commands behind `vigil run`, `check` and `plan`.

pub mod check;
pub mod plan;
pub mod run;

use std::fmt;

/// A command's failure, with its exit status.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: usage, an unreadable or invalid world (exit 2).
    Input(String),
    /// The run failed or an expectation was not met (exit 1).
    Failed(String),
}

impl CliError {
    pub fn status(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Failed(m) => f.write_str(m),
        }
    }
}

impl From<crate::world::WorldError> for CliError {
    fn from(e: crate::world::WorldError) -> Self {
        CliError::Input(e.to_string())
    }
}
