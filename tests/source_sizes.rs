//! The house rules on the shape of the source (issue 23), checked on the
//! files as they are: one idea per file, so no file is long without saying
//! why, and no `use` circle between two files.
//!
//! # Sizes
//!
//! Every `.rs` file under `src/` and `python/src/` has at most
//! [`MAX_LINES`] lines, or says why within its first [`NOTE_LINES`] lines
//! in a note `// size: <reason>` (`//! size: <reason>` in the module doc
//! counts too).
//!
//! # Circles
//!
//! No two files under `src/` (the library; `main.rs` is the binary's own
//! crate), nor two under `python/src/` (the Python module's crate), refer
//! to each other. What the check sees:
//!
//! - Each file is the module its path names: `a/b.rs` and `a/b/mod.rs` are
//!   `a::b`, `lib.rs` the crate. Inline `mod name { … }` blocks belong to
//!   their file, so a `use super::*` in a `#[cfg(test)] mod tests` is the
//!   file using itself, and is not counted.
//! - The paths of `use` declarations, grouped ones (`use crate::x::{a::B,
//!   c::{self, D}}`) spread to each leaf, and the paths written in code
//!   (`crate::sim::physics::GRAVITY`, `super::points::world(…)`), starting
//!   at `crate`, `super` or `self`, or at a child module's name in a file
//!   that has children (`ring::layout` in `world/mod.rs`). Comments and
//!   string literals are left out first.
//! - A path names the file of its longest prefix that is a file's module:
//!   `crate::formation::law::Gains` is `formation/law.rs`, and
//!   `crate::formation::Gains`, an item `formation/mod.rs` re-exports, is
//!   `formation/mod.rs` itself: importing through a parent is using the
//!   parent.
//! - A parent's `pub use` of its own descendants' items is wiring, not use:
//!   it is counted only where the parent's own code names the item (a
//!   `pub use child::*`, never). Otherwise every child that imports through
//!   its parent would close a circle with it.
//! - `use` lines in `#[cfg(test)]` blocks count as the file's, like any.
//!
//! What it does not see: which names a glob (`use a::*`) brings in (it
//! counts as using `a`'s file, once); macros' expansions; `#[path]`
//! attributes; a path that starts at a name imported from elsewhere
//! (`use super::ring;` then `ring::layout`: the `use` is counted); a
//! parent's code that names a re-exported item only through a path the
//! check does not resolve; circles through three or more files.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A file longer than this says why.
const MAX_LINES: usize = 600;
/// The note `// size: <reason>` stands within this many first lines.
const NOTE_LINES: usize = 10;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file below `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

fn relative(path: &Path) -> String {
    path.strip_prefix(root()).unwrap_or(path).display().to_string()
}

/// True when one of the first lines is `// size: <reason>` (or `//!`).
fn states_its_size(text: &str) -> bool {
    text.lines().take(NOTE_LINES).any(|line| {
        let note = line.trim_start().trim_start_matches("//!").trim_start_matches("//").trim_start();
        note.strip_prefix("size:").is_some_and(|reason| !reason.trim().is_empty())
    })
}

#[test]
fn long_files_say_why() {
    let mut long = String::new();
    for dir in ["src", "python/src"] {
        for path in rust_files(&root().join(dir)) {
            let text = std::fs::read_to_string(&path).unwrap();
            let lines = text.lines().count();
            if lines > MAX_LINES && !states_its_size(&text) {
                writeln!(long, "  {}: {lines} lines", relative(&path)).unwrap();
            }
        }
    }
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines without a `// size: <reason>` note in their first {NOTE_LINES} lines:\n{long}\
         split them by idea, or say in the note why one file serves better"
    );
}

/// `text` with comments and the insides of string and character literals
/// blanked out, newlines kept (so line numbers still hold).
fn code_only(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, c: char| out.push(if c == '\n' { '\n' } else { ' ' });
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    blank(&mut out, ' ');
                    i += 1;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    blank(&mut out, ' ');
                    i += 1;
                }
                blank(&mut out, chars[i]);
                i += 1;
                if depth == 0 {
                    break;
                }
            }
        } else if c == 'r'
            && (i == 0 || !ident(chars[i - 1]) || (chars[i - 1] == 'b' && (i < 2 || !ident(chars[i - 2]))))
            && matches!(next, Some('"' | '#'))
            && {
                let hashes = chars[i + 1..].iter().take_while(|&&h| h == '#').count();
                chars.get(i + 1 + hashes) == Some(&'"')
            }
        {
            // r"…", r#"…"#: ends at a quote followed by as many hashes.
            let hashes = chars[i + 1..].iter().take_while(|&&h| h == '#').count();
            out.push('r');
            i += 2 + hashes;
            out.push('"');
            while i < chars.len() {
                if chars[i] == '"' && chars[i + 1..].iter().take(hashes).filter(|&&h| h == '#').count() == hashes {
                    i += 1 + hashes;
                    break;
                }
                blank(&mut out, chars[i]);
                i += 1;
            }
            out.push('"');
        } else if c == '"' {
            out.push('"');
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    blank(&mut out, ' ');
                    i += 1;
                }
                blank(&mut out, chars[i]);
                i += 1;
            }
            out.push('"');
            i += 1;
        } else if c == '\'' && (next == Some('\\') || chars.get(i + 2) == Some(&'\'')) {
            // A character literal ('x', '\n', '\u{7f}'), not a lifetime.
            out.push_str("' '");
            i += if next == Some('\\') { 3 } else { 2 };
            while i < chars.len() && chars[i] != '\'' {
                i += 1;
            }
            i += 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Word(String),
    Path, // ::
    Punct(char),
}

/// The tokens of code (as [`code_only`] leaves it), each with its line.
fn tokens(code: &str) -> Vec<(Token, usize)> {
    let chars: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < chars.len() {
        let c = chars[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c.is_alphanumeric() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Token::Word(chars[start..i].iter().collect()), line));
        } else if c == ':' && chars.get(i + 1) == Some(&':') {
            out.push((Token::Path, line));
            i += 2;
        } else if c == '"' {
            // A literal, blanked: one token.
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                line += usize::from(chars[i] == '\n');
                i += 1;
            }
            out.push((Token::Punct('"'), line));
            i += 1;
        } else {
            out.push((Token::Punct(c), line));
            i += 1;
        }
    }
    out
}

/// One path a file names: its segments (leading `crate`, `super` … kept),
/// where, and whether it is a `pub use` and under which name.
#[derive(Debug, Clone)]
struct Reference {
    /// The module (file and inline `mod` blocks) the path is written in.
    module: Vec<String>,
    segments: Vec<String>,
    line: usize,
    /// For a `pub use`, the name it brings in (None: not a `pub use`).
    reexported_as: Option<String>,
}

fn word(tokens: &[(Token, usize)], i: usize) -> Option<&str> {
    match tokens.get(i) {
        Some((Token::Word(w), _)) => Some(w),
        _ => None,
    }
}

/// True when the `use` at `tokens[i]` is `pub`, `pub(crate)`, `pub(in …)`.
fn is_public(tokens: &[(Token, usize)], i: usize) -> bool {
    let mut before = i.checked_sub(1);
    if let Some(close) = before.filter(|&b| tokens[b].0 == Token::Punct(')')) {
        before = tokens[..close].iter().rposition(|t| t.0 == Token::Punct('(')).and_then(|open| open.checked_sub(1));
    }
    before.is_some_and(|b| word(tokens, b) == Some("pub"))
}

/// Spreads the use tree at `tokens[*i..]` to its leaves' paths, appended
/// to `prefix`; each leaf with the name it binds (None for a glob).
fn use_tree(
    tokens: &[(Token, usize)],
    i: &mut usize,
    prefix: &[String],
    leaves: &mut Vec<(Vec<String>, Option<String>)>,
) {
    let mut path = prefix.to_vec();
    loop {
        match tokens.get(*i).map(|t| &t.0) {
            Some(Token::Word(w)) => {
                path.push(w.clone());
                *i += 1;
            }
            Some(Token::Punct('*')) => {
                *i += 1;
                leaves.push((path, None));
                return;
            }
            Some(Token::Punct('{')) => {
                *i += 1;
                while !matches!(tokens.get(*i).map(|t| &t.0), Some(Token::Punct('}')) | None) {
                    let at = *i;
                    use_tree(tokens, i, &path, leaves);
                    *i = (*i).max(at + 1);
                    if matches!(tokens.get(*i).map(|t| &t.0), Some(Token::Punct(','))) {
                        *i += 1;
                    }
                }
                *i += 1;
                return;
            }
            _ => return,
        }
        match tokens.get(*i).map(|t| &t.0) {
            Some(Token::Path) => *i += 1,
            _ => break,
        }
    }
    // `a::b::{self}` is `a::b`.
    if path.last().is_some_and(|s| s == "self") && path.len() > 1 {
        path.pop();
    }
    let mut name = path.last().cloned();
    if word(tokens, *i) == Some("as") {
        name = word(tokens, *i + 1).map(str::to_string);
        *i += 2;
    }
    leaves.push((path, name));
}

/// Every path `code` names, written in the file of module `file_module`
/// whose child modules are `children`.
fn references(code: &str, file_module: &[String], children: &BTreeSet<String>) -> (Vec<Reference>, BTreeSet<String>) {
    let tokens = tokens(code);
    let mut found = Vec::new();
    // Words named outside `use` declarations: what the file's code uses.
    let mut named = BTreeSet::new();
    // Inline `mod name {`: the name and the brace depth inside it.
    let mut inline: Vec<(String, i64)> = Vec::new();
    let mut depth: i64 = 0;
    let mut i = 0;
    while i < tokens.len() {
        let module: Vec<String> =
            file_module.iter().cloned().chain(inline.iter().map(|(name, _)| name.clone())).collect();
        let (token, line) = (&tokens[i].0, tokens[i].1);
        match token {
            Token::Punct('{') => depth += 1,
            Token::Punct('}') => {
                if inline.last().is_some_and(|&(_, d)| d == depth) {
                    inline.pop();
                }
                depth -= 1;
            }
            Token::Word(w) if w == "mod" && matches!(tokens.get(i + 2), Some((Token::Punct('{'), _))) => {
                inline.push((word(&tokens, i + 1).unwrap_or_default().to_string(), depth + 1));
                i += 1;
            }
            Token::Word(w) if w == "use" && !matches!(tokens.get(i.wrapping_sub(1)), Some((Token::Path, _))) => {
                let public = is_public(&tokens, i);
                let mut j = i + 1;
                if matches!(tokens.get(j), Some((Token::Path, _))) {
                    j += 1; // `use ::std::…`
                }
                let mut leaves = Vec::new();
                use_tree(&tokens, &mut j, &[], &mut leaves);
                for (segments, name) in leaves {
                    let reexported_as = public.then(|| name.unwrap_or_else(|| "*".to_string()));
                    found.push(Reference { module: module.clone(), segments, line, reexported_as });
                }
                i = j;
                continue;
            }
            Token::Word(w) => {
                let after_path = matches!(tokens.get(i.wrapping_sub(1)), Some((Token::Path | Token::Punct('$'), _)));
                let starts_path = matches!(tokens.get(i + 1), Some((Token::Path, _)));
                let relative =
                    w == "crate" || w == "super" || w == "self" || (inline.is_empty() && children.contains(w));
                if starts_path && !after_path && relative {
                    let mut segments = vec![w.clone()];
                    let mut j = i + 1;
                    while matches!(tokens.get(j), Some((Token::Path, _))) {
                        match word(&tokens, j + 1) {
                            Some(s) => segments.push(s.to_string()),
                            None => break,
                        }
                        j += 2;
                    }
                    found.push(Reference { module, segments, line, reexported_as: None });
                    i = j;
                    continue;
                }
                named.insert(w.clone());
            }
            _ => {}
        }
        i += 1;
    }
    // Balanced braces show that comments and literals were read right.
    assert!(depth == 0 && inline.is_empty(), "module {file_module:?}: braces unbalanced as read; fix code_only");
    (found, named)
}

/// The module a path names, from the crate root, if it is in this crate.
fn absolute(reference: &Reference, modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut segments = reference.segments.iter().peekable();
    let mut base = match segments.peek().map(|s| s.as_str()) {
        Some("crate") => {
            segments.next();
            Vec::new()
        }
        Some("super" | "self") => reference.module.clone(),
        Some(first) => {
            let mut child = reference.module.clone();
            child.push(first.to_string());
            if !modules.iter().any(|m| m.starts_with(&child)) {
                return None; // another crate's, or a name in scope
            }
            reference.module.clone()
        }
        None => return None,
    };
    while segments.peek().is_some_and(|s| *s == "super" || *s == "self") {
        if segments.next().unwrap() == "super" {
            base.pop()?;
        }
    }
    base.extend(segments.cloned());
    Some(base)
}

#[test]
fn no_two_files_use_each_other() {
    let mut circles = circles_in(&root().join("src"), Some("main.rs"));
    circles.push_str(&circles_in(&root().join("python/src"), None));
    assert!(
        circles.is_empty(),
        "files that use each other (each with the first line that uses the other):\n{circles}\
         move what both need to the lower file or to a small file of its own"
    );
}

/// The circles between two files of the crate rooted at `src` (its
/// `lib.rs`), leaving out the file `skip` (a binary's own crate), one line
/// each.
fn circles_in(src: &Path, skip: Option<&str>) -> String {
    // Each library file and the module it is.
    let files: BTreeMap<Vec<String>, PathBuf> = rust_files(src)
        .into_iter()
        .filter(|path| skip.is_none_or(|skip| path != &src.join(skip)))
        .map(|path| {
            let rel = path.strip_prefix(src).unwrap().with_extension("");
            let mut module: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
            if matches!(module.last().map(String::as_str), Some("mod" | "lib")) {
                module.pop();
            }
            (module, path)
        })
        .collect();
    let modules: BTreeSet<Vec<String>> = files.keys().cloned().collect();
    // file → file it uses → the first line that does.
    let mut uses: BTreeMap<&Vec<String>, BTreeMap<&Vec<String>, usize>> = BTreeMap::new();
    for (module, path) in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let children: BTreeSet<String> = modules
            .iter()
            .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
            .map(|m| m.last().unwrap().clone())
            .collect();
        let (found, named) = references(&code_only(&text), module, &children);
        for reference in found {
            let Some(target) = absolute(&reference, &modules) else { continue };
            let Some(used) = (0..=target.len()).rev().map(|n| &target[..n]).find_map(|m| files.get_key_value(m)) else {
                continue;
            };
            let used = used.0;
            if used == module {
                continue;
            }
            // A parent re-exporting its descendants' items counts only where
            // its own code names them.
            let wiring = used.starts_with(module)
                && reference.reexported_as.as_ref().is_some_and(|name| !named.contains(name.as_str()));
            if !wiring {
                uses.entry(module).or_default().entry(used).or_insert(reference.line);
            }
        }
    }
    let name = |module: &Vec<String>| relative(&files[module]);
    let mut circles = String::new();
    for (a, used) in &uses {
        for (b, line) in used {
            if let Some(back) = uses.get(b).and_then(|u| u.get(a)).filter(|_| a < b) {
                writeln!(circles, "  {} (line {line}) ↔ {} (line {back})", name(a), name(b)).unwrap();
            }
        }
    }
    circles
}

#[test]
fn the_circle_check_reads_paths_as_rust_does() {
    let code = code_only(
        "use crate::x::{a::B, c::{self, D as E}};\n// use crate::comment::X;\nlet s = \"crate::string::Y\";\n\
         pub use super::sibling::*;\nmod tests { use super::*; }\nlet c = '{'; let q = '\\''; crate::inline::f(r#\"}\"#);\n",
    );
    let module = vec!["m".to_string()];
    let (found, _) = references(&code, &module, &BTreeSet::new());
    let paths: Vec<String> = found.iter().map(|r| format!("{}@{}", r.segments.join("::"), r.line)).collect();
    assert_eq!(
        paths,
        ["crate::x::a::B@1", "crate::x::c@1", "crate::x::c::D@1", "super::sibling@4", "super@5", "crate::inline::f@6"]
    );
    assert_eq!(found[3].reexported_as.as_deref(), Some("*"));
    // Inside `mod tests`, `super` is the file's own module.
    let modules: BTreeSet<Vec<String>> = [vec![], module.clone()].into_iter().collect();
    assert_eq!(absolute(&found[4], &modules), Some(module));
}
