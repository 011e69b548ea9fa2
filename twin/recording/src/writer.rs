//! The one atomic file writer: every recording, summary, table and plot is written to a
//! temporary beside it, `path.<process id>.partial`, and renamed to `path` once complete, so that
//! a reader never sees half a file, a failed write leaves nothing behind, and two processes
//! writing the same path never write into one file.

use rerun::blueprint::Blueprint;
use rerun::RecordingStream;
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

/// Runs `write` on this process's temporary for `path` (`partial_path`), then renames it to
/// `path`; on an error the temporary is removed and the error names `path`.
pub fn write_atomically_with<F>(path: &Path, write: F) -> Result<(), RecordingError>
where
    F: FnOnce(&Path) -> Result<(), WriteError>,
{
    let partial = partial_path(path);
    let result = write(&partial).and_then(|()| std::fs::rename(&partial, path).map_err(Into::into));
    result.map_err(|source| {
        let _ = std::fs::remove_file(&partial);
        RecordingError::Write {
            path: path.to_owned(),
            source,
        }
    })
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), RecordingError> {
    write_atomically_with(path, |partial| Ok(std::fs::write(partial, bytes)?))
}

/// A recording's identity: its name in the viewer and, when given, a stable recording id (the
/// same scenario gives the same id, so a viewer replaces the old recording with the new).
pub(crate) struct RecordingName {
    pub name: String,
    pub id: Option<String>,
}

impl RecordingName {
    /// A name with a fresh recording id.
    pub fn unnamed(name: String) -> Self {
        Self { name, id: None }
    }
}

/// Writes a recording with the layout `blueprint` to `path` atomically: the layout first (a
/// viewer that sees data before a layout may build its own), then what `log` logs, flushed.
pub(crate) fn write_rrd_atomically(
    path: &Path,
    name: RecordingName,
    blueprint: Blueprint,
    log: impl FnOnce(&RecordingStream) -> Result<(), WriteError>,
) -> Result<(), RecordingError> {
    write_atomically_with(path, |partial| {
        let mut builder = rerun::RecordingStreamBuilder::new(APP_ID).recording_name(name.name);
        if let Some(id) = name.id {
            builder = builder.recording_id(id);
        }
        let rec = builder.with_default_blueprint(blueprint).save(partial)?;
        rec.flush_blocking()?;
        log(&rec)?;
        rec.flush_blocking()?;
        drop(rec);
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
