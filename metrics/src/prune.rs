//! K-mode pruning: the top-K modes by probability, in a stable descending
//! order, with the kept probabilities renormalised to sum to 1 (AV1
//! `eval_forecasting`, av2 `compute_brier_fde(normalize=True)`).

use std::cmp::Ordering;

/// The modes kept after pruning, best probability first.
#[derive(Debug, Clone, PartialEq)]
pub struct PrunedModes {
    /// Indices into the submitted modes, sorted by descending probability;
    /// equal probabilities keep their submitted order (stable sort).
    pub indices: Vec<usize>,
    /// Renormalised probabilities, aligned with `indices`.
    pub probabilities: Vec<f64>,
}

/// Keeps the `k` most probable modes (all of them when there are fewer) and
/// renormalises their probabilities by their sum.
///
/// The caller guarantees finite, non-negative probabilities with a positive
/// sum over the kept modes (see [`crate::score_forecast`], which checks).
/// The sum runs in the sorted order, as numpy sums the pruned array.
pub fn prune_top_k(probabilities: &[f64], k: usize) -> PrunedModes {
    let mut indices: Vec<usize> = (0..probabilities.len()).collect();
    // `sort_by` is stable; comparing b to a gives descending order.
    indices.sort_by(|&a, &b| {
        probabilities[b]
            .partial_cmp(&probabilities[a])
            .unwrap_or(Ordering::Equal)
    });
    indices.truncate(k.min(probabilities.len()));
    let sum: f64 = indices
        .iter()
        .map(|&i| probabilities[i])
        .fold(0.0, |acc, p| acc + p);
    let probabilities = indices.iter().map(|&i| probabilities[i] / sum).collect();
    PrunedModes {
        indices,
        probabilities,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_top_k_stably_and_renormalises() {
        let p = [0.1, 0.3, 0.2, 0.3, 0.1];
        let pr = prune_top_k(&p, 3);
        // 0.3 at index 1 precedes the equal 0.3 at index 3 (stable).
        assert_eq!(pr.indices, vec![1, 3, 2]);
        let s: f64 = pr.probabilities.iter().sum();
        assert!((s - 1.0).abs() < 1e-15);
        assert!((pr.probabilities[2] - 0.2 / 0.8).abs() < 1e-15);
    }

    #[test]
    fn k_larger_than_modes_keeps_all() {
        let pr = prune_top_k(&[0.25, 0.75], 6);
        assert_eq!(pr.indices, vec![1, 0]);
        assert_eq!(pr.probabilities, vec![0.75, 0.25]);
    }
}
