//! Files written whole or not at all: write to a temporary file beside the
//! destination, flush and sync it (seal), then rename it into place
//! (commit). A temporary file that is dropped before its rename is removed.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporary files made by one process (threads included).
static NEXT_TEMP: AtomicU64 = AtomicU64::new(0);

/// A file being written; it appears at its path only on [`Sealed::commit`].
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// A complete, synced temporary file waiting to be renamed into place.
/// Dropped without a commit, it is removed.
pub struct Sealed {
    path: PathBuf,
    temp: PathBuf,
    renamed: bool,
}

impl AtomicFile {
    /// Starts writing `path`, through `path.<pid>-<n>.tmp` beside it.
    pub fn create(path: &Path) -> io::Result<Self> {
        let mut name = path.file_name().unwrap_or_default().to_os_string();
        name.push(format!(".{}-{}.tmp", std::process::id(), NEXT_TEMP.fetch_add(1, Ordering::Relaxed)));
        let temp = path.with_file_name(name);
        let file = File::create(&temp)?;
        Ok(Self { path: path.to_owned(), temp, writer: Some(BufWriter::with_capacity(1 << 16, file)) })
    }

    /// Flushes and syncs the temporary file; nothing is in place yet.
    pub fn seal(mut self) -> io::Result<Sealed> {
        let sealed = Sealed { path: self.path.clone(), temp: self.temp.clone(), renamed: false };
        // From here on `sealed` owns the temporary file (and removes it on failure).
        let writer = self.writer.take();
        if let Some(writer) = writer {
            let file = writer.into_inner().map_err(io::IntoInnerError::into_error)?;
            file.sync_all()?;
        }
        Ok(sealed)
    }

    /// Seals and renames the file into place.
    pub fn commit(self) -> io::Result<()> {
        self.seal()?.commit()
    }
}

impl Sealed {
    /// Renames the file into place.
    pub fn commit(mut self) -> io::Result<()> {
        fs::rename(&self.temp, &self.path)?;
        self.renamed = true;
        Ok(())
    }
}

impl Drop for Sealed {
    fn drop(&mut self) {
        if !self.renamed {
            let _ = fs::remove_file(&self.temp);
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.as_mut().map_or(Ok(0), |w| w.write(buf))
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.as_mut().map_or(Ok(()), Write::flush)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = fs::remove_file(&self.temp);
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_appears_until_commit_and_failures_leave_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("vigil-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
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
}
