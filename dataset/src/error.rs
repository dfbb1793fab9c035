//! The one error type of the crate. Every variant names the file it is
//! about, so a user with a thousand scenario files knows which one is bad.

use std::path::{Path, PathBuf};

/// What went wrong reading or writing a dataset file.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The operating system refused (missing file, permissions, disk full).
    #[error("{}: {source}", .path.display())]
    Io {
        /// File or folder concerned.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The file is not in the format it claims (foreign, truncated, a
    /// missing column, a value out of range).
    #[error("{}: {reason}", .path.display())]
    Format {
        /// File concerned.
        path: PathBuf,
        /// What is wrong and, where possible, how to fix it.
        reason: String,
    },
    /// A native shard whose stored checksum does not match its bytes.
    #[error(
        "{}: checksum mismatch (stored {stored:08x}, computed {computed:08x}): the shard is corrupt; regenerate it with `trafficloop generate`",
        .path.display()
    )]
    Checksum {
        /// Shard file.
        path: PathBuf,
        /// CRC32 written in the header.
        stored: u32,
        /// CRC32 of the bytes read.
        computed: u32,
    },
    /// A native shard written by a different format version.
    #[error(
        "{}: native shard format version {found}, this build reads version {expected}; regenerate the shard with this trafficloop",
        .path.display()
    )]
    Version {
        /// Shard file.
        path: PathBuf,
        /// Version in the header.
        found: u32,
        /// Version this build understands.
        expected: u32,
    },
    /// The caller asked for something impossible (e.g. writing a scene whose
    /// tracks do not match its window).
    #[error("invalid input: {0}")]
    Invalid(String),
}

impl DatasetError {
    /// The file the error is about, if any.
    pub fn path(&self) -> Option<&Path> {
        match self {
            DatasetError::Io { path, .. }
            | DatasetError::Format { path, .. }
            | DatasetError::Checksum { path, .. }
            | DatasetError::Version { path, .. } => Some(path),
            DatasetError::Invalid(_) => None,
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        DatasetError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn format(path: &Path, reason: impl Into<String>) -> Self {
        DatasetError::Format {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }
}

/// Result alias of the crate.
pub type Result<T, E = DatasetError> = std::result::Result<T, E>;
