//! The journal: finished runs appended to `DIR/journal.jsonl` as they end,
//! each line written, flushed and synced before the next run is counted,
//! so that a sweep killed at any moment loses at most the runs in flight.
//!
//! The first line names the study (a fingerprint of its resolved form, the
//! base world's text and the program's version), the number of runs and
//! the shard; every other line is one [`RunRecord`]. On `--resume` a last
//! line cut short by the kill is dropped; any other damage is an error.

use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// The journal's file name in a sweep's folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// It ran; its metrics are in the record.
    Ok,
    /// Its world is not valid (the point's values make a bad world).
    Invalid,
    /// It could not be built or it diverged.
    Failed,
}

impl Status {
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
        }
    }
}

/// One finished run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub index: usize,
    pub status: Status,
    pub error: Option<String>,
    /// The summary's metrics (timing ones excluded), for `ok` runs.
    pub metrics: Option<Map<String, Value>>,
    /// s of wall clock for the whole run in its worker (world, simulation,
    /// summary; the journal line is written by another thread).
    pub wall_s: f64,
    /// s of wall clock inside the simulation.
    pub sim_s: f64,
}

/// The journal's first line.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    /// Fingerprint of the study (see the module docs), hex.
    pub study: String,
    /// The controller of the user's own that drives the runs (None: the
    /// world's law; the key is absent then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// The study file, as named when the journal was started.
    pub file: String,
    pub runs: usize,
    /// (K, N) of a shard, or None for the whole study.
    pub shard: Option<(usize, usize)>,
    /// The study file's text, the base world's path and text: what
    /// `merge` rebuilds the study from.
    pub study_text: String,
    pub base_path: String,
    pub base_text: String,
}

/// Why a journal cannot be used.
#[derive(Debug)]
pub enum JournalError {
    /// The folder holds another study's journal (or another shard's).
    Other(String),
    /// The journal is damaged before its last line.
    Damaged {
        line: usize,
        reason: String,
    },
    Io(std::io::Error),
}

impl std::fmt::Display for JournalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Other(why) => f.write_str(why),
            Self::Damaged { line, reason } => write!(f, "the journal is damaged at line {line}: {reason}"),
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

impl From<std::io::Error> for JournalError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// An open journal, appended to from any thread.
pub struct Journal {
    file: Mutex<File>,
    path: PathBuf,
}

/// Reads a journal: its header and its records (a last line cut short, one
/// without its newline, is left out), and the byte length of the good part.
pub fn read(path: &Path) -> Result<(Header, Vec<RunRecord>, u64), JournalError> {
    let bytes = std::fs::read(path)?;
    let mut header = None;
    let mut records = Vec::new();
    let mut good = 0u64;
    for (k, piece) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        let Some(line) = piece.strip_suffix(b"\n") else {
            break;
        };
        let damaged = |reason: String| JournalError::Damaged { line: k + 1, reason };
        let text = std::str::from_utf8(line).map_err(|e| damaged(e.to_string()))?;
        if k == 0 {
            header = Some(serde_json::from_str::<Header>(text).map_err(|e| damaged(e.to_string()))?);
        } else {
            records.push(serde_json::from_str::<RunRecord>(text).map_err(|e| damaged(e.to_string()))?);
        }
        good += piece.len() as u64;
    }
    let header = header.ok_or_else(|| JournalError::Damaged { line: 1, reason: "no header".into() })?;
    Ok((header, records, good))
}

impl Journal {
    /// Opens `DIR/journal.jsonl` for `header`'s study. With `resume`, the
    /// runs it holds are returned and appended to; without, it starts over.
    /// A journal of another study (or shard) is refused either way.
    pub fn open(dir: &Path, header: &Header, resume: bool) -> Result<(Self, Vec<RunRecord>), JournalError> {
        let path = dir.join(JOURNAL_FILE);
        let mut kept = Vec::new();
        let mut length = 0;
        // A journal killed before its header was whole is no journal.
        let started = std::fs::read(&path).is_ok_and(|b| b.contains(&b'\n'));
        if started {
            let (found, records, good) = read(&path)?;
            if found.study != header.study {
                return Err(JournalError::Other(format!(
                    "{} holds the journal of another study ({}, {} runs): use another folder, or remove it to start over",
                    dir.display(),
                    found.file,
                    found.runs
                )));
            }
            if found.controller != header.controller {
                let show =
                    |c: &Option<String>| c.as_ref().map_or("the world's law".to_owned(), |c| format!("controller {c}"));
                return Err(JournalError::Other(format!(
                    "{} holds the journal of this study run by {}, not by {}: use another folder, or remove it to \
                     start over",
                    dir.display(),
                    show(&found.controller),
                    show(&header.controller)
                )));
            }
            if found.shard != header.shard {
                let show = |s: Option<(usize, usize)>| {
                    s.map_or("the whole study".to_owned(), |(k, n)| format!("shard {k}/{n}"))
                };
                return Err(JournalError::Other(format!(
                    "{} holds the journal of {} of this study, not of {}",
                    dir.display(),
                    show(found.shard),
                    show(header.shard)
                )));
            }
            if !resume {
                return Err(JournalError::Other(format!(
                    "{} holds this study's journal ({} of {} runs done): add --resume to go on from it, \
                     or remove {} to start over",
                    dir.display(),
                    records.len(),
                    found.runs,
                    path.display()
                )));
            }
            kept = records;
            length = good;
        }
        let mut file = OpenOptions::new().create(true).read(true).write(true).truncate(false).open(&path)?;
        if length == 0 {
            file.set_len(0)?;
            file.seek(SeekFrom::Start(0))?;
            let mut line = serde_json::to_string(header).map_err(std::io::Error::other)?;
            line.push('\n');
            file.write_all(line.as_bytes())?;
        } else {
            // Drop a last line cut short, then append after the good part.
            file.set_len(length)?;
            file.seek(SeekFrom::Start(length))?;
        }
        file.sync_all()?;
        crate::fs::sync_folder(&path)?;
        // Resumed runs are unique by index; keep the first of any repeat.
        kept.sort_by_key(|r| r.index);
        kept.dedup_by_key(|r| r.index);
        kept.retain(|r| r.index < header.runs);
        Ok((Self { file: Mutex::new(file), path }, kept))
    }

    /// Appends `records`, one line each, synced once before it returns.
    pub fn append_all(&self, records: &[RunRecord]) -> std::io::Result<()> {
        let mut text = String::new();
        for record in records {
            text.push_str(&serde_json::to_string(record).map_err(std::io::Error::other)?);
            text.push('\n');
        }
        let mut file = self.file.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        file.write_all(text.as_bytes())?;
        file.sync_data()
    }

    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// FNV-1a, 64 bits: a fingerprint stable across builds and platforms.
#[must_use]
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}
