//! Subcommands, one module each.

pub mod ablate;
pub mod curve;
pub mod dataset_shards;
pub mod eval;
pub mod export;
pub mod generate;
pub mod merge;
pub mod reconfigure;
pub mod run;
pub mod train;
pub mod viz;

use std::path::PathBuf;
use trafficloop_predictor::registry::PredictorOptions;

/// The DF-RNN checkpoint shipped with trafficloop (models/README.md says
/// how it was trained), used when `dfrnn` runs without `--checkpoint`:
/// found on disk or built into the binary ([`crate::shipped`]).
pub fn default_checkpoint() -> anyhow::Result<PathBuf> {
    crate::shipped::path(crate::shipped::DEFAULT_CHECKPOINT)
}

/// How `python:` predictors are run (flags of `run` and `eval`).
#[derive(clap::Args, Debug, Clone)]
pub struct PythonArgs {
    /// Interpreter for `python:` predictors (default: $TRAFFICLOOP_PYTHON,
    /// else the active virtual environment's python, else python3).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Seconds a `python:` predictor may take to start (its constructor)
    /// and to answer each request before it is stopped.
    #[arg(long, default_value_t = 120.0)]
    pub python_timeout: f64,
}

impl Default for PythonArgs {
    fn default() -> Self {
        Self {
            python: None,
            python_timeout: trafficloop_predictor::python::DEFAULT_TIMEOUT.as_secs_f64(),
        }
    }
}

impl PythonArgs {
    /// The flags again, for a worker process.
    pub fn to_args(&self) -> Vec<std::ffi::OsString> {
        let mut out = Vec::new();
        if let Some(p) = &self.python {
            out.push("--python".into());
            out.push(p.clone().into_os_string());
        }
        out.push("--python-timeout".into());
        out.push(self.python_timeout.to_string().into());
        out
    }
}

/// Predictor options with the checkpoint given, or the shipped one when
/// `dfrnn` is among `predictors`.
pub fn predictor_options(
    checkpoint: Option<PathBuf>,
    predictors: &[String],
    python: &PythonArgs,
) -> anyhow::Result<PredictorOptions> {
    let timeout = python.python_timeout;
    if !(timeout.is_finite() && timeout > 0.0 && timeout < 1e9) {
        anyhow::bail!("--python-timeout {timeout}: must be a positive number of seconds");
    }
    if let Some(path) = &checkpoint {
        let uses = predictors.iter().any(|p| p == "dfrnn");
        let only = format!(
            "only the dfrnn predictor reads --checkpoint, and -p {} does not include it",
            predictors.join(",")
        );
        if !path.is_file() {
            let what = if path.exists() {
                "is not a file"
            } else {
                "does not exist"
            };
            if uses {
                anyhow::bail!(
                    "--checkpoint {}: {what}; pass a .dfrnn file written by `trafficloop train`, or leave --checkpoint out for the shipped model",
                    path.display()
                );
            }
            anyhow::bail!(
                "--checkpoint {}: {what} ({only}; leave --checkpoint out)",
                path.display()
            );
        }
        if !uses {
            eprintln!("note: --checkpoint {} is not used: {only}", path.display());
        }
    }
    let checkpoint = match checkpoint {
        Some(c) => Some(c),
        None if predictors.iter().any(|p| p == "dfrnn") => Some(default_checkpoint()?),
        None => None,
    };
    Ok(PredictorOptions {
        checkpoint,
        python: python.python.clone(),
        python_timeout: std::time::Duration::from_secs_f64(timeout),
        ..PredictorOptions::default()
    })
}

/// An evenly spaced subset of exactly `n` items (all when `n` is absent or larger).
pub fn subset<T>(items: Vec<T>, n: Option<usize>) -> Vec<T> {
    match n {
        Some(n) if n > 0 && n < items.len() => {
            let len = items.len();
            items
                .into_iter()
                .enumerate()
                .filter(|(i, _)| (i * n) % len < n)
                .map(|(_, s)| s)
                .collect()
        }
        _ => items,
    }
}

/// A progress bar over `n` items on stderr, `what` after the count
/// (hidden when quiet).
pub fn bar(n: u64, what: &str, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(n);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "[{{bar:30}}] {{pos}}/{{len}} {what} ({{elapsed}}<{{eta}})"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subset_is_evenly_spaced_and_exact() {
        let pick = |len: usize, n: Option<usize>| subset((0..len).collect::<Vec<_>>(), n);
        assert_eq!(pick(10, Some(5)), vec![0, 2, 4, 6, 8]);
        assert_eq!(pick(9, Some(3)), vec![0, 3, 6]);
        assert_eq!(pick(10, Some(4)), vec![0, 3, 5, 8]);
        for (len, n) in [(11537, 3000), (100, 7), (13, 12)] {
            assert_eq!(pick(len, Some(n)).len(), n, "{len} {n}");
        }
        assert_eq!(pick(7, Some(9)).len(), 7);
        assert_eq!(pick(7, None).len(), 7);
    }
}
