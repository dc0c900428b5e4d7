//! The `vigil` binary from integration tests, and scratch folders.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `vigil` binary cargo built for these tests.
pub fn vigil(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vigil")).args(args).output().expect("vigil runs")
}

/// An empty folder under the temporary folder, named for the test binary's
/// `family`, the `tag` and the process.
pub fn scratch(family: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-{family}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
