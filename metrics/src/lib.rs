//! trafficloop-metrics: exact prediction metrics (defined in README,
//! Metrics; the semantics of argoverse-api `eval_forecasting` and av2-api
//! `eval.metrics`, checked against the real av2 package in
//! `tests/av2_crosscheck.rs`), closed-loop driving metrics, and mergeable
//! accumulators whose totals do not depend on the order parallel scenario
//! runs are merged in.
//!
//! Prediction: [`evaluate_forecast`] scores one forecast with K = 1 and
//! K = 6 ([`score_forecast`] for any K), [`PredictionAccumulator`] sums
//! evaluations by kind and maneuver, [`SuiteAccumulator`] by scenario, and
//! [`PredictionSummary`] serialises the means with the summary.json field
//! names (README, Outputs of `trafficloop run`).
//!
//! Closed loop: [`closed_loop::ClosedLoopRecorder`] watches a run step by
//! step (agent states and `SimEvent`s) and yields ego and traffic statistics
//! that merge and summarise the same way.
#![warn(missing_docs)]

pub mod accumulate;
pub mod closed_loop;
pub mod dac;
pub mod displacement;
pub mod error;
pub mod exact;
pub mod excursion;
pub mod modes;
pub mod prune;
pub mod score;
pub mod stability;
pub mod summary;
pub mod truth;
pub mod validate;

pub use accumulate::{
    BlockStats, GroupStats, HorizonStats, KStats, PredictionAccumulator, ScenarioKey,
    ScenarioStats, SuiteAccumulator,
};
pub use dac::{DacRule, drivable_area_compliance};
pub use displacement::{Displacement, displacement};
pub use error::MetricsError;
pub use exact::ExactSum;
pub use excursion::{
    DepthShare, EXCURSION_DEPTH_BINS_M, EXCURSION_SEARCH_RADIUS_M, ExcursionReport, ExcursionStats,
};
pub use modes::{ModeDiagnostics, ModeReport, ModeRow};
pub use prune::{PrunedModes, prune_top_k};
pub use score::{
    ForecastEvaluation, ForecastScore, HORIZONS_S, HorizonScore, K_VALUES, LOW_PROB_THRESHOLD,
    MISS_THRESHOLD_M, ScoreContext, evaluate_forecast, score_forecast,
};
pub use stability::{Manoeuvre, StabilityPair, StabilityStats, StabilitySummary};
pub use summary::{GroupSummary, MetricBlock, PredictionSummary};
pub use truth::ground_truth;
