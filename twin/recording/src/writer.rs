//! The one atomic file writer: every recording, summary, table and plot is written to a
//! temporary beside it, `path.<process id>.partial`, and renamed to `path` once complete, so that
//! a reader never sees half a file, a failed write leaves nothing behind, and two processes
//! writing the same path never write into one file.

use std::path::{Path, PathBuf};

/// The git commit the twin was built from (`unknown` outside a git checkout; uncommitted changes
/// are not marked).
pub const GIT_COMMIT: &str = env!("TWIN_GIT_COMMIT");

/// The twin's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The recordings' application id.
pub const APP_ID: &str = "drill_string_twin";

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The file system is full; nothing is left at `path` or at its temporary.
    #[error("no space left on device writing {path}")]
    NoSpace {
        /// The file that was to be written.
        path: PathBuf,
    },
    /// Writing `path` failed; nothing is left at `path` or at its temporary.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file that was to be written.
        path: PathBuf,
        /// What failed.
        #[source]
        source: WriteError,
    },
}

impl RecordingError {
    /// The error of writing `path`: a full disk by its own name.
    pub fn from_write(path: &Path, source: WriteError) -> Self {
        let no_space = match &source {
            WriteError::Io(e) => {
                e.kind() == std::io::ErrorKind::StorageFull || e.raw_os_error() == Some(ENOSPC)
            }
            _ => false,
        };
        if no_space {
            RecordingError::NoSpace {
                path: path.to_owned(),
            }
        } else {
            RecordingError::Write {
                path: path.to_owned(),
                source,
            }
        }
    }
}

/// Linux's "no space left on device".
const ENOSPC: i32 = 28;

/// What failed while a file was written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The file system.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The Rerun recording stream.
    #[error(transparent)]
    Stream(#[from] rerun::RecordingStreamError),
    /// Flushing the Rerun recording to its file.
    #[error(transparent)]
    Flush(#[from] rerun::sink::SinkFlushError),
    /// Building a Rerun archetype's columns.
    #[error(transparent)]
    Serialize(#[from] rerun::SerializationError),
    /// An analysis needed for the recording (the time–frequency map).
    #[error(transparent)]
    Analysis(#[from] twin_signal::AnalysisError),
    /// JSON serialisation.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// Anything else a caller's writer reports (e.g. a plotting back end).
    #[error("{0}")]
    Other(String),
}

/// The temporary file this process writes `path` to before it is complete:
/// `path.<process id>.partial`, its own (another process writing the same path has another).
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".{}.partial", std::process::id()));
    PathBuf::from(name)
}

/// A file written completely to this process's temporary, not yet renamed into place. Dropped
/// without [`PendingFile::commit`], it removes its temporary.
#[derive(Debug)]
pub struct PendingFile {
    path: PathBuf,
    committed: bool,
}

impl PendingFile {
    /// The file `path`, to be written at `partial_path(path)`.
    pub fn new(path: &Path) -> Self {
        PendingFile {
            path: path.to_owned(),
            committed: false,
        }
    }

    /// The target.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the temporary to the target.
    pub fn commit(self) -> Result<(), RecordingError> {
        commit_together(vec![self])
    }

    fn rename(&mut self) -> Result<(), RecordingError> {
        std::fs::rename(partial_path(&self.path), &self.path)
            .map_err(|e| RecordingError::from_write(&self.path, e.into()))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(partial_path(&self.path));
        }
    }
}

/// Renames several complete files into place as one: under an exclusive lock on their folder,
/// so that of two processes writing the same pair (a recording and its summary), the pair left
/// is one process's, never a mix.
pub fn commit_together(mut files: Vec<PendingFile>) -> Result<(), RecordingError> {
    let folder = files.first().map(|f| {
        let parent = f.path.parent().unwrap_or(Path::new(""));
        if parent.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            parent.to_owned()
        }
    });
    // The lock is advisory and released when `lock` is dropped; a folder that cannot be opened
    // for it (no read permission) is renamed into without it.
    let lock = folder.and_then(|d| std::fs::File::open(d).ok());
    if let Some(lock) = &lock {
        let _ = lock.lock();
    }
    for f in &mut files {
        f.rename()?;
    }
    Ok(())
}

/// Runs `write` on this process's temporary for `path` (`partial_path`), then renames it to
/// `path`; on an error the temporary is removed and the error names `path`.
pub fn write_atomically_with<F>(path: &Path, write: F) -> Result<(), RecordingError>
where
    F: FnOnce(&Path) -> Result<(), WriteError>,
{
    write_pending_with(path, write)?.commit()
}

/// Runs `write` on this process's temporary for `path` and returns it complete, not yet in place.
pub fn write_pending_with<F>(path: &Path, write: F) -> Result<PendingFile, RecordingError>
where
    F: FnOnce(&Path) -> Result<(), WriteError>,
{
    let pending = PendingFile::new(path);
    write(&partial_path(path)).map_err(|source| RecordingError::from_write(path, source))?;
    Ok(pending)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), RecordingError> {
    write_pending(path, bytes)?.commit()
}

/// Writes `bytes` to this process's temporary for `path`, complete, not yet in place.
pub fn write_pending(path: &Path, bytes: &[u8]) -> Result<PendingFile, RecordingError> {
    write_pending_with(path, |partial| {
        use std::io::Write;
        let mut file = std::fs::File::create(partial)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        Ok(())
    })
}

/// A stable 64-bit FNV-1a hash (the recording id must not change between runs or builds).
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("twin-writer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        let err = write_atomically_with(&path, |partial| {
            std::fs::write(partial, b"half")?;
            Err(WriteError::Other("disk full".into()))
        })
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("cannot write {}: disk full", path.display())
        );
        assert!(!path.exists() && !partial_path(&path).exists());
        write_atomically(&path, b"whole").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"whole");
        assert!(!partial_path(&path).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
