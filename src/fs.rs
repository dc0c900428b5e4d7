//! File-system helpers below every layer that writes files. Both the
//! study's journal (`study::journal`) and the report's files written whole
//! or not at all (`report::atomic`) make a new file or a rename durable
//! with [`sync_folder`]; it lives here, under both, so that `study` does
//! not reach up into `report` for it.

use std::fs::File;
use std::io;
use std::path::Path;

/// Syncs the folder holding `path` (its entries: a rename, a new file).
/// Where a folder cannot be opened for syncing, as on some file systems,
/// that is not an error: the data is synced already.
pub fn sync_folder(path: &Path) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match File::open(dir) {
        Ok(folder) => {
            folder.sync_all().or_else(|e| if e.kind() == io::ErrorKind::InvalidInput { Ok(()) } else { Err(e) })
        }
        Err(_) => Ok(()),
    }
}
