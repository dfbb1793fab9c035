//! The one error type of the crate: every failure names the file or the
//! field at fault and, where there is one, the fix.

use std::path::PathBuf;

/// Errors writing recordings and snapshots.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// Input data that cannot be drawn (inconsistent lengths, bad numbers).
    #[error("bad visualisation input: {0}")]
    BadInput(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Reading or writing the run folder failed.
    #[error(transparent)]
    RunDir(#[from] trafficloop_rundir::RunDirError),
    /// The rerun SDK refused to build or encode a chunk.
    #[error("rerun encoding failed: {0}")]
    Rerun(String),
    /// Drawing the PNG snapshot failed.
    #[error("PNG snapshot {path}: {reason}")]
    Snapshot {
        /// The image file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
}

impl VizError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}
