//! Subcommands, one module each.

pub mod ablate;
pub mod curve;
pub mod eval;
pub mod export;
pub mod generate;
pub mod run;
pub mod train;
pub mod viz;

use std::path::PathBuf;
use trafficloop_predictor::registry::PredictorOptions;

/// The DF-RNN checkpoint shipped with the repository (models/README.md says
/// how it was trained); used when `dfrnn` runs without `--checkpoint`.
pub const DEFAULT_CHECKPOINT: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/models/dfrnn-h64r.dfrnn");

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
