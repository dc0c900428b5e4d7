//! Files written whole or not at all, and an output folder that one run
//! owns at a time.
//!
//! A file is written to a temporary file beside its destination, flushed
//! and synced (sealed), then renamed into place (committed). Temporary
//! files are created exclusively, with unpredictable names
//! (`.trajectory.csv.<pid>.<random>.vigil-tmp`, by the `tempfile` crate: a
//! planted file or symlink is never followed or overwritten), and removed
//! when dropped before their rename.
//!
//! [`OutputDir::lock`] takes an exclusive lock on a folder (`.vigil.lock`
//! in it) for as long as a run writes there: a second run refuses at once.
//! Holding the lock, it removes temporary files of this naming pattern that
//! a killed run left behind.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Syncing a folder is a file-system helper that the study's journal uses
/// too: it lives in [`crate::fs`], below both.
pub use crate::fs::sync_folder;

/// The suffix of every temporary file.
pub const TEMP_SUFFIX: &str = ".vigil-tmp";
/// The lock file in an output folder.
pub const LOCK_FILE: &str = ".vigil.lock";

/// A file being written; it appears at its path only on [`Sealed::commit`].
pub struct AtomicFile {
    path: PathBuf,
    writer: BufWriter<tempfile::NamedTempFile>,
}

/// A complete, synced temporary file waiting to be renamed into place.
/// Dropped without a commit, it is removed.
pub struct Sealed {
    path: PathBuf,
    temp: tempfile::TempPath,
}

fn temp_prefix(path: &Path) -> OsString {
    let mut prefix = OsString::from(".");
    prefix.push(path.file_name().unwrap_or_default());
    prefix.push(format!(".{}.", std::process::id()));
    prefix
}

impl AtomicFile {
    /// Starts writing `path`, through an exclusive temporary file beside it.
    pub fn create(path: &Path) -> io::Result<Self> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        // rw-r--r-- (less the umask), as a plain `File::create` would give.
        let file = tempfile::Builder::new()
            .prefix(&temp_prefix(path))
            .suffix(TEMP_SUFFIX)
            .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644))
            .tempfile_in(dir)?;
        Ok(Self { path: path.to_owned(), writer: BufWriter::with_capacity(1 << 16, file) })
    }

    /// Flushes and syncs the temporary file; nothing is in place yet.
    pub fn seal(self) -> io::Result<Sealed> {
        let file = self.writer.into_inner().map_err(io::IntoInnerError::into_error)?;
        // On an error here `file` is dropped, and with it the temporary file.
        file.as_file().sync_all()?;
        Ok(Sealed { path: self.path, temp: file.into_temp_path() })
    }

    /// Seals and renames the file into place.
    pub fn commit(self) -> io::Result<()> {
        self.seal()?.commit()
    }
}

impl Sealed {
    /// The destination.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the file into place (a symlink at the destination is
    /// replaced, never followed) and syncs the folder, so the rename itself
    /// survives a crash. On failure the temporary file is removed.
    pub fn commit(self) -> io::Result<()> {
        self.temp.persist(&self.path).map_err(|e| e.error)?;
        sync_folder(&self.path)
    }
}

impl io::Seek for AtomicFile {
    fn seek(&mut self, pos: io::SeekFrom) -> io::Result<u64> {
        self.writer.seek(pos)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

/// A sealed file holding `contents`, not yet in place.
pub fn prepare(path: &Path, contents: &[u8]) -> io::Result<Sealed> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(contents)?;
    file.seal()
}

/// Writes `contents` to `path` whole or not at all.
pub fn write_file(path: &Path, contents: &[u8]) -> io::Result<()> {
    prepare(path, contents)?.commit()
}

/// Why a folder cannot take a run's outputs.
#[derive(Debug)]
pub enum OutputDirError {
    /// The path exists and is not a folder.
    NotAFolder,
    /// Another process holds the folder's lock.
    Busy,
    /// A destination exists and cannot be replaced by a file (a folder).
    Blocked(PathBuf),
    Io(io::Error),
}

impl std::fmt::Display for OutputDirError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NotAFolder => f.write_str("it is a file, not a folder"),
            Self::Busy => f.write_str("another vigil run is writing there (it holds .vigil.lock)"),
            Self::Blocked(p) => write!(f, "{} is in the way: it is not a file, so it cannot be replaced", p.display()),
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

impl From<io::Error> for OutputDirError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

/// An output folder locked for one run.
pub struct OutputDir {
    path: PathBuf,
    _lock: File,
}

impl OutputDir {
    /// Creates `path` if needed, takes its lock (or fails at once with
    /// [`OutputDirError::Busy`]), and removes stale temporary files.
    pub fn lock(path: &Path) -> Result<Self, OutputDirError> {
        if path.exists() && !path.is_dir() {
            return Err(OutputDirError::NotAFolder);
        }
        fs::create_dir_all(path)?;
        // Never through a link, never blocking on a FIFO planted there.
        let lock = {
            use std::os::unix::fs::OpenOptionsExt;
            fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
                .open(path.join(LOCK_FILE))
        }
        .map_err(|e| {
            if e.raw_os_error() == Some(libc::ELOOP) {
                OutputDirError::Io(io::Error::other(format!("{LOCK_FILE} is a symbolic link; remove it")))
            } else {
                e.into()
            }
        })?;
        if !lock.metadata()?.is_file() {
            return Err(OutputDirError::Io(io::Error::other(format!("{LOCK_FILE} is not a regular file; remove it"))));
        }
        match lock.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => return Err(OutputDirError::Busy),
            Err(fs::TryLockError::Error(e)) => return Err(e.into()),
        }
        // Holding the lock, no other run writes here: any temporary file of
        // ours is a killed run's.
        for entry in fs::read_dir(path)? {
            let entry = entry?;
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if name.starts_with('.') && name.ends_with(TEMP_SUFFIX) && entry.file_type()?.is_file() {
                let _ = fs::remove_file(entry.path());
            }
        }
        Ok(Self { path: path.to_owned(), _lock: lock })
    }

    /// The folder.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Checks that each of `names` can be replaced by a file: absent, a
    /// file, or a symlink (replaced, not followed).
    pub fn check_replaceable(&self, names: &[&str]) -> Result<(), OutputDirError> {
        for name in names {
            let dest = self.path.join(name);
            match fs::symlink_metadata(&dest) {
                Ok(meta) if meta.is_dir() => return Err(OutputDirError::Blocked(dest)),
                Ok(_) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(e.into()),
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vigil-atomic-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn nothing_appears_until_commit_and_failures_leave_nothing_behind() {
        let dir = scratch("commit");
        let path = dir.join("a.txt");
        {
            let mut f = AtomicFile::create(&path).unwrap();
            f.write_all(b"half").unwrap();
            assert!(!path.exists());
        }
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "an unsealed file was left behind");
        {
            let sealed = prepare(&path, b"sealed").unwrap();
            assert!(!path.exists());
            drop(sealed);
        }
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "a sealed, uncommitted file was left behind");
        // A rename that fails (the destination is a non-empty folder) leaves no temporary file.
        let blocked = dir.join("blocked");
        fs::create_dir_all(blocked.join("inside")).unwrap();
        assert!(write_file(&blocked, b"x").is_err());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "only the blocking folder should remain");
        write_file(&path, b"whole").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"whole");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_folder_is_locked_for_one_run_and_stale_temporaries_go() {
        let dir = scratch("lock");
        let stale = dir.join(format!(".trajectory.csv.1.abcdef{TEMP_SUFFIX}"));
        fs::write(&stale, b"left by a killed run").unwrap();
        let first = OutputDir::lock(&dir).unwrap();
        assert!(!stale.exists(), "a stale temporary file stayed");
        assert!(matches!(OutputDir::lock(&dir), Err(OutputDirError::Busy)));
        drop(first);
        let again = OutputDir::lock(&dir).unwrap();
        fs::create_dir_all(dir.join("plot.svg")).unwrap();
        assert!(matches!(again.check_replaceable(&["trajectory.csv", "plot.svg"]), Err(OutputDirError::Blocked(_))));
        drop(again);
        assert!(matches!(
            OutputDir::lock(&dir.join("plot.svg").join("..").join(LOCK_FILE)),
            Err(OutputDirError::NotAFolder)
        ));
        fs::remove_dir_all(&dir).unwrap();
    }
}
