//! The one error type of the crate: every failure names the file or the
//! field at fault and, where there is one, the fix.

use std::path::PathBuf;

/// Errors writing recordings and snapshots.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// Input data that cannot be drawn, or a file of the run folder
    /// (the `.rrd` included) that cannot be read or written.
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
