//! Serialisable prediction summaries with the field names of summary.json
//! (README, Outputs of `trafficloop run`: `forecasts, min_ade_k1, ...,
//! dac_k6`, plus the fields added here; definitions in README, Metrics).
//! A mean over zero forecasts is `null`, never a made-up 0.

use crate::accumulate::{BlockStats, GroupStats, KStats, PredictionAccumulator};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Means and rates over one set of forecasts (complete or partial).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MetricBlock {
    /// Forecasts in the set.
    pub forecasts: u64,
    /// Mean minADE, K = 1.
    pub min_ade_k1: Option<f64>,
    /// Mean minFDE, K = 1.
    pub min_fde_k1: Option<f64>,
    /// Miss rate (minFDE > 2 m), K = 1.
    pub miss_rate_k1: Option<f64>,
    /// Mean brier-minFDE, K = 1 (equals minFDE: the one kept mode has p = 1).
    pub brier_min_fde_k1: Option<f64>,
    /// Mean p-minADE, K = 1.
    pub p_min_ade_k1: Option<f64>,
    /// Mean p-minFDE, K = 1.
    pub p_min_fde_k1: Option<f64>,
    /// Mean DAC, K = 1 (`null` without a map or drivable agents).
    pub dac_k1: Option<f64>,
    /// Mean minADE, K = 6.
    pub min_ade_k6: Option<f64>,
    /// Mean minFDE, K = 6.
    pub min_fde_k6: Option<f64>,
    /// Miss rate, K = 6.
    pub miss_rate_k6: Option<f64>,
    /// Mean brier-minFDE, K = 6.
    pub brier_min_fde_k6: Option<f64>,
    /// Mean p-minADE, K = 6.
    pub p_min_ade_k6: Option<f64>,
    /// Mean p-minFDE, K = 6.
    pub p_min_fde_k6: Option<f64>,
    /// Mean DAC, K = 6.
    pub dac_k6: Option<f64>,
    /// minADE over the first 1 s, K = 1.
    pub ade_1s_k1: Option<f64>,
    /// minFDE at 1 s, K = 1.
    pub fde_1s_k1: Option<f64>,
    /// minADE over the first 2 s, K = 1.
    pub ade_2s_k1: Option<f64>,
    /// minFDE at 2 s, K = 1.
    pub fde_2s_k1: Option<f64>,
    /// minADE over the first 3 s, K = 1.
    pub ade_3s_k1: Option<f64>,
    /// minFDE at 3 s, K = 1.
    pub fde_3s_k1: Option<f64>,
    /// minADE over the first 1 s, K = 6.
    pub ade_1s_k6: Option<f64>,
    /// minFDE at 1 s, K = 6.
    pub fde_1s_k6: Option<f64>,
    /// minADE over the first 2 s, K = 6.
    pub ade_2s_k6: Option<f64>,
    /// minFDE at 2 s, K = 6.
    pub fde_2s_k6: Option<f64>,
    /// minADE over the first 3 s, K = 6.
    pub ade_3s_k6: Option<f64>,
    /// minFDE at 3 s, K = 6.
    pub fde_3s_k6: Option<f64>,
}

/// Means of one K: (minADE, minFDE, MR, brier, pADE, pFDE, DAC, horizons).
struct KMeans {
    main: [Option<f64>; 7],
    horizons: [(Option<f64>, Option<f64>); 3],
}

fn k_means(k: &KStats) -> KMeans {
    let n = k.count;
    KMeans {
        main: [
            k.min_ade.mean(n),
            k.min_fde.mean(n),
            (n > 0).then(|| k.misses as f64 / n as f64),
            k.brier_min_fde.mean(n),
            k.p_min_ade.mean(n),
            k.p_min_fde.mean(n),
            k.dac.mean(k.dac_count),
        ],
        horizons: k
            .horizons
            .map(|h| (h.ade.mean(h.count), h.fde.mean(h.count))),
    }
}

impl MetricBlock {
    /// Means and rates of a block of sums.
    pub fn from_stats(b: &BlockStats) -> Self {
        let (k1, k6) = (k_means(&b.k1), k_means(&b.k6));
        let [
            min_ade_k1,
            min_fde_k1,
            miss_rate_k1,
            brier_min_fde_k1,
            p_min_ade_k1,
            p_min_fde_k1,
            dac_k1,
        ] = k1.main;
        let [
            min_ade_k6,
            min_fde_k6,
            miss_rate_k6,
            brier_min_fde_k6,
            p_min_ade_k6,
            p_min_fde_k6,
            dac_k6,
        ] = k6.main;
        let [
            (ade_1s_k1, fde_1s_k1),
            (ade_2s_k1, fde_2s_k1),
            (ade_3s_k1, fde_3s_k1),
        ] = k1.horizons;
        let [
            (ade_1s_k6, fde_1s_k6),
            (ade_2s_k6, fde_2s_k6),
            (ade_3s_k6, fde_3s_k6),
        ] = k6.horizons;
        Self {
            forecasts: b.forecasts(),
            min_ade_k1,
            min_fde_k1,
            miss_rate_k1,
            brier_min_fde_k1,
            p_min_ade_k1,
            p_min_fde_k1,
            dac_k1,
            min_ade_k6,
            min_fde_k6,
            miss_rate_k6,
            brier_min_fde_k6,
            p_min_ade_k6,
            p_min_fde_k6,
            dac_k6,
            ade_1s_k1,
            fde_1s_k1,
            ade_2s_k1,
            fde_2s_k1,
            ade_3s_k1,
            fde_3s_k1,
            ade_1s_k6,
            fde_1s_k6,
            ade_2s_k6,
            fde_2s_k6,
            ade_3s_k6,
            fde_3s_k6,
        }
    }
}

/// A group's numbers: complete futures at the top level (AV1 numbers), the
/// partial-future block apart.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GroupSummary {
    /// Forecasts with a complete future.
    #[serde(flatten)]
    pub complete: MetricBlock,
    /// Forecasts scored on their valid (partial) future steps.
    pub partial: MetricBlock,
}

impl GroupSummary {
    /// Means of a group.
    pub fn from_stats(g: &GroupStats) -> Self {
        Self {
            complete: MetricBlock::from_stats(&g.complete),
            partial: MetricBlock::from_stats(&g.partial),
        }
    }
}

/// The `metrics` object of summary.json: the overall group, and breakdowns
/// keyed by agent kind and maneuver label (`vehicle`, `left_turn`, ...).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PredictionSummary {
    /// All forecasts.
    #[serde(flatten)]
    pub overall: GroupSummary,
    /// By agent kind.
    pub by_kind: BTreeMap<String, GroupSummary>,
    /// By maneuver label.
    pub by_maneuver: BTreeMap<String, GroupSummary>,
}

impl PredictionSummary {
    /// Means of an accumulator.
    pub fn from_accumulator(a: &PredictionAccumulator) -> Self {
        Self {
            overall: a.overall.summary(),
            by_kind: a
                .by_kind
                .iter()
                .map(|(k, g)| (k.as_str().to_string(), g.summary()))
                .collect(),
            by_maneuver: a
                .by_maneuver
                .iter()
                .map(|(m, g)| (m.as_str().to_string(), g.summary()))
                .collect(),
        }
    }
}
