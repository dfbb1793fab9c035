//! The one error type of the crate: every failure names the file or the
//! field at fault and, where there is one, the fix.

use std::path::PathBuf;

/// Errors reading or writing the files of a run folder.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// Run data that cannot be written (inconsistent lengths, bad numbers).
    #[error("bad run data: {0}")]
    BadInput(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A run-folder file exists but does not hold what the reader expects.
    #[error("{path}: {reason}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the column or field.
        reason: String,
    },
}

impl RunDirError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// A malformed file.
    pub(crate) fn bad_file(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::BadFile {
            path: path.into(),
            reason: reason.into(),
        }
    }
}
