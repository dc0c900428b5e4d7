//! Every script the test command, the benches and CI run finds the binary
//! where cargo put it (`tests/release-bin.sh`: from `cargo metadata`), so
//! that `./test.sh` passes whatever `CARGO_TARGET_DIR` a user has set: no
//! script under `tests/`, `benches/`, `.ci/` or the repository's root names
//! `target/release`.

use std::path::{Path, PathBuf};

/// The scripts: shell, JavaScript and Python files, and `.ci/run`.
fn scripts(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if name != "node_modules" && name != "target" && !name.starts_with('.') || name == ".ci" {
                scripts(&path, out);
            }
        } else if ["sh", "mjs", "js", "py"].iter().any(|e| name.ends_with(&format!(".{e}"))) || name == "run" {
            out.push(path);
        }
    }
}

#[test]
fn no_script_looks_for_the_binary_under_the_checkout() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut found = Vec::new();
    for dir in ["tests", "benches", ".ci"] {
        scripts(&root.join(dir), &mut found);
    }
    for entry in std::fs::read_dir(root).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "sh") {
            found.push(path);
        }
    }
    assert!(found.iter().any(|p| p.ends_with("test.sh")) && found.iter().any(|p| p.ends_with(".ci/run")));
    let offenders: Vec<String> = found
        .iter()
        .filter(|p| std::fs::read_to_string(p).is_ok_and(|text| text.contains("target/release")))
        .map(|p| p.strip_prefix(root).unwrap_or(p).display().to_string())
        .collect();
    assert!(offenders.is_empty(), "scripts that name target/release (use tests/release-bin.sh): {offenders:?}");
}
