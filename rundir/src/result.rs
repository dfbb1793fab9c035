//! What one finished scenario run leaves on disk (`result.json`) — enough to
//! rebuild the suite summary on `--resume` without re-simulating.

use serde::{Deserialize, Serialize};
use trafficloop_metrics::closed_loop::ClosedLoopStats;
use trafficloop_metrics::{PredictionAccumulator, StabilityStats};

/// Time a predictor spent forecasting during a run.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct Latency {
    /// Scenes forecast.
    pub scenes: u64,
    /// Total seconds spent in `forecast`.
    pub seconds: f64,
}

/// Per-predictor results of one run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PredictorResult {
    /// Predictor name.
    pub name: String,
    /// Its scored forecasts, accumulated (exact sums: merge order free).
    pub accumulator: PredictionAccumulator,
    /// Forecasting time.
    pub latency: Latency,
    /// How its forecasts of an agent changed between consecutive forecast
    /// steps (exact sums). Absent in results written before it existed.
    #[serde(default)]
    pub stability: StabilityStats,
}

/// The `result.json` of one finished run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunResult {
    /// Unique run name (`<scenario>__seed<k>`, plus `__<predictor>` for
    /// closed-loop runs, which simulate once per predictor).
    pub run: String,
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Backend that simulated it.
    pub backend: String,
    /// Simulated steps.
    pub sim_steps: u64,
    /// Agent-steps simulated.
    pub agent_steps: u64,
    /// Wall-clock seconds the run took (not deterministic; reports only).
    pub wall_s: f64,
    /// The predictors scored in this run, in the order they were named.
    pub predictors: Vec<PredictorResult>,
    /// Whether an ego drove (planning with the run's only predictor).
    pub has_ego: bool,
    /// Closed-loop statistics of the simulation (ego and background).
    pub closed_loop: ClosedLoopStats,
    /// What produced the run (the runner's `Job::fingerprint`); `--resume`
    /// refuses a run whose fingerprint differs from the job's. Empty in
    /// results written before fingerprints existed.
    #[serde(default)]
    pub fingerprint: String,
    /// The values of the suite's `[sweep]` this run is a point of (absent
    /// outside sweeps).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sweep: Vec<trafficloop_core::SweepValue>,
}
