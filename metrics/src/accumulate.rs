//! Mergeable accumulators of forecast scores, grouped by agent kind,
//! maneuver label, horizon (and scenario in [`SuiteAccumulator`]).
//!
//! Every field is a count (`u64`) or an [`ExactSum`], so `merge` is exact
//! integer addition: accumulators of parallel scenario runs combine to the
//! same bits in any merge order (see `crate::exact`). They serialise, so
//! runs in separate processes (SUMO) can be merged too.

use crate::exact::ExactSum;
use crate::score::{ForecastEvaluation, ForecastScore};
use crate::summary::{GroupSummary, PredictionSummary};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use trafficloop_core::{AgentKind, Maneuver};

/// Sums of the errors at one horizon.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct HorizonStats {
    /// Forecasts that reached the horizon.
    pub count: u64,
    /// Sum of minADE at the horizon.
    pub ade: ExactSum,
    /// Sum of minFDE at the horizon.
    pub fde: ExactSum,
}

/// Sums of one K's scores over a set of forecasts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct KStats {
    /// Forecasts added.
    pub count: u64,
    /// Sum of minADE.
    pub min_ade: ExactSum,
    /// Sum of minFDE.
    pub min_fde: ExactSum,
    /// Forecasts that missed.
    pub misses: u64,
    /// Sum of brier-minFDE.
    pub brier_min_fde: ExactSum,
    /// Sum of p-minADE.
    pub p_min_ade: ExactSum,
    /// Sum of p-minFDE.
    pub p_min_fde: ExactSum,
    /// Forecasts with a DAC value.
    pub dac_count: u64,
    /// Sum of per-forecast DAC fractions (AV1 averages the fractions).
    pub dac: ExactSum,
    /// Per horizon of [`crate::HORIZONS_S`].
    pub horizons: [HorizonStats; 3],
}

impl KStats {
    /// Adds one forecast's score.
    pub fn add(&mut self, s: &ForecastScore) {
        self.count += 1;
        self.min_ade.add(s.min_ade);
        self.min_fde.add(s.min_fde);
        self.misses += u64::from(s.miss);
        self.brier_min_fde.add(s.brier_min_fde);
        self.p_min_ade.add(s.p_min_ade);
        self.p_min_fde.add(s.p_min_fde);
        if let Some(d) = s.dac {
            self.dac_count += 1;
            self.dac.add(d);
        }
        for (h, score) in self.horizons.iter_mut().zip(&s.horizons) {
            if let Some(score) = score {
                h.count += 1;
                h.ade.add(score.min_ade);
                h.fde.add(score.min_fde);
            }
        }
    }

    /// Adds another accumulator (exact).
    pub fn merge(&mut self, o: &KStats) {
        self.count += o.count;
        self.min_ade.merge(&o.min_ade);
        self.min_fde.merge(&o.min_fde);
        self.misses += o.misses;
        self.brier_min_fde.merge(&o.brier_min_fde);
        self.p_min_ade.merge(&o.p_min_ade);
        self.p_min_fde.merge(&o.p_min_fde);
        self.dac_count += o.dac_count;
        self.dac.merge(&o.dac);
        for (h, oh) in self.horizons.iter_mut().zip(&o.horizons) {
            h.count += oh.count;
            h.ade.merge(&oh.ade);
            h.fde.merge(&oh.fde);
        }
    }
}

/// K = 1 and K = 6 sums over one set of forecasts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BlockStats {
    /// K = 1.
    pub k1: KStats,
    /// K = 6.
    pub k6: KStats,
}

impl BlockStats {
    /// Forecasts added.
    pub fn forecasts(&self) -> u64 {
        self.k1.count
    }

    fn merge(&mut self, o: &BlockStats) {
        self.k1.merge(&o.k1);
        self.k6.merge(&o.k6);
    }
}

/// Sums of one group, complete and partial futures apart.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GroupStats {
    /// Forecasts with a complete future (the AV1-style numbers).
    pub complete: BlockStats,
    /// Forecasts scored on a partial future.
    pub partial: BlockStats,
}

impl GroupStats {
    /// Adds one evaluation to the complete or the partial block.
    pub fn add(&mut self, e: &ForecastEvaluation) {
        let block = if e.complete {
            &mut self.complete
        } else {
            &mut self.partial
        };
        block.k1.add(&e.k1);
        block.k6.add(&e.k6);
    }

    /// Adds another group (exact).
    pub fn merge(&mut self, o: &GroupStats) {
        self.complete.merge(&o.complete);
        self.partial.merge(&o.partial);
    }

    /// Means and rates of the group.
    pub fn summary(&self) -> GroupSummary {
        GroupSummary::from_stats(self)
    }
}

/// Accumulates the evaluations of one scenario run (or of a whole suite):
/// overall, by agent kind and by maneuver label; horizons live in each
/// [`KStats`].
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PredictionAccumulator {
    /// All forecasts.
    pub overall: GroupStats,
    /// By the agent's kind.
    pub by_kind: BTreeMap<AgentKind, GroupStats>,
    /// By the maneuver label at the forecast's present step.
    pub by_maneuver: BTreeMap<Maneuver, GroupStats>,
}

impl PredictionAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one evaluated forecast.
    pub fn add(&mut self, e: &ForecastEvaluation) {
        self.overall.add(e);
        self.by_kind.entry(e.kind).or_default().add(e);
        self.by_maneuver.entry(e.maneuver).or_default().add(e);
    }

    /// Adds another accumulator; exact, so any merge order gives the same bits.
    pub fn merge(&mut self, o: &PredictionAccumulator) {
        self.overall.merge(&o.overall);
        for (k, g) in &o.by_kind {
            self.by_kind.entry(*k).or_default().merge(g);
        }
        for (m, g) in &o.by_maneuver {
            self.by_maneuver.entry(*m).or_default().merge(g);
        }
    }

    /// The summary in summary.json field names (README, Outputs of
    /// `trafficloop run`).
    pub fn summary(&self) -> PredictionSummary {
        PredictionSummary::from_accumulator(self)
    }
}

/// Identifies one scenario run of a suite.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ScenarioKey {
    /// Scenario name.
    pub name: String,
    /// Seed of the run.
    pub seed: u64,
}

/// One scenario's accumulator inside a [`SuiteAccumulator`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioStats {
    /// Which run.
    pub key: ScenarioKey,
    /// Its forecasts.
    pub stats: PredictionAccumulator,
}

/// Suite-level accumulator: one [`PredictionAccumulator`] per scenario run
/// (kept sorted by key), and their total.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SuiteAccumulator {
    /// Everything.
    pub total: PredictionAccumulator,
    /// Per scenario run, sorted by (name, seed).
    pub per_scenario: Vec<ScenarioStats>,
}

impl SuiteAccumulator {
    /// An empty suite.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a finished scenario run (merging if the key was seen before).
    pub fn add_scenario(&mut self, key: ScenarioKey, stats: &PredictionAccumulator) {
        self.total.merge(stats);
        match self.per_scenario.binary_search_by(|s| s.key.cmp(&key)) {
            Ok(i) => self.per_scenario[i].stats.merge(stats),
            Err(i) => self.per_scenario.insert(
                i,
                ScenarioStats {
                    key,
                    stats: stats.clone(),
                },
            ),
        }
    }

    /// Adds another suite accumulator (e.g. from another process).
    pub fn merge(&mut self, o: &SuiteAccumulator) {
        for s in &o.per_scenario {
            self.add_scenario(s.key.clone(), &s.stats);
        }
    }
}
