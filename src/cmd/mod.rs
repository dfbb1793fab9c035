//! Subcommands, one module each.

pub mod ablate;
pub mod eval;
pub mod generate;
pub mod run;
pub mod train;
pub mod viz;

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use trafficloop_predictor::registry::PredictorOptions;

/// The DF-RNN checkpoint shipped with the repository (models/README.md says
/// how it was trained); used when `dfrnn` runs without `--checkpoint`.
pub const DEFAULT_CHECKPOINT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/dfrnn-h64.dfrnn");

/// Predictor options with the checkpoint given, or the shipped one when
/// `dfrnn` is among `predictors`.
pub fn predictor_options(checkpoint: Option<PathBuf>, predictors: &[String]) -> PredictorOptions {
    let checkpoint = checkpoint.or_else(|| {
        predictors
            .iter()
            .any(|p| p == "dfrnn")
            .then(|| PathBuf::from(DEFAULT_CHECKPOINT))
    });
    PredictorOptions {
        checkpoint,
        ..PredictorOptions::default()
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder, so
/// a reader never sees a partial file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp",
        path.file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default()
    ));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}
