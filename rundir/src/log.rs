//! The in-memory run data a recording is a pure function of.
//!
//! The runner fills a [`ScenarioLog`] from what it simulated (live, `--rrd`);
//! `trafficloop viz` fills the same struct from the run directory
//! ([`crate::scenario::read_scenario_dir`]). Both then hand it to
//! `trafficloop_viz::write_recording`, so a live and an offline recording
//! are identical by construction.

use serde::{Deserialize, Serialize};
use trafficloop_core::map::{SignalId, SignalState};
use trafficloop_core::{Forecast, Map, P2, SimEvent, Track};

/// Everything drawn for one scenario run.
#[derive(Debug, Clone, Copy)]
pub struct ScenarioLog<'a> {
    /// Scenario run name (unique within the run; names the recording).
    pub name: &'a str,
    /// Seed of the run (part of the recording id).
    pub seed: u64,
    /// Step length in seconds (the `sim_time` timeline is `step * dt`).
    pub dt: f64,
    /// Length of the observed-history trail drawn behind each agent (steps,
    /// including the present one).
    pub history_steps: usize,
    /// Length of the ground-truth future drawn ahead of each agent (steps).
    pub future_steps: usize,
    /// The map, drawn once as static data.
    pub map: &'a Map,
    /// Every agent's track (`valid == false` states are gaps).
    pub tracks: &'a [Track],
    /// Signal states at the steps given (only changes are logged, so every
    /// step or only the changes give the same recording).
    pub signals: &'a [SignalSample],
    /// Forecast sets, one per predictor and forecasting step.
    pub forecasts: &'a [PredictorForecasts],
    /// Simulation events (collisions, spawns, ...), logged as a text log.
    pub events: &'a [SimEvent],
    /// The ego's planned path at each planning step.
    pub ego_plans: &'a [EgoPlan],
    /// Extra metric time series (anything beyond the running minADE/minFDE/
    /// miss rate, which are derived from the forecast scores).
    pub metric_series: &'a [MetricSeries],
}

/// States of the signal heads at one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalSample {
    /// Simulation step.
    pub step: u64,
    /// State of each head listed.
    pub states: Vec<(SignalId, SignalState)>,
}

/// The ego planner's path at one planning step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EgoPlan {
    /// Simulation step the plan was made at.
    pub step: u64,
    /// Planned positions (world metres).
    pub points: Vec<P2>,
}

/// The forecasts one predictor made at one step, with their scores.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictorForecasts {
    /// Predictor name (`cv`, `lane-follow`, `dfrnn`, ...).
    pub predictor: String,
    /// Step the forecasts were made at (their present step).
    pub made_at_step: u64,
    /// One forecast per agent.
    pub forecasts: Vec<Forecast>,
    /// Empty (nothing scored yet) or one entry per forecast: `None` when that
    /// forecast could not be scored (its future was not fully observed).
    pub scores: Vec<Option<ScoreLabel>>,
}

/// The errors a recording shows beside one forecast: a view of the K = 6
/// `ForecastScore` of `trafficloop-metrics`, which owns the scores
/// (definitions in the README, Metrics).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScoreLabel {
    /// ADE of the best-FDE mode (m).
    pub min_ade: f64,
    /// FDE of the best mode (m).
    pub min_fde: f64,
    /// minFDE > 2 m.
    pub miss: bool,
}

/// A named metric over time for one predictor (e.g. a running DAC).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricSeries {
    /// Predictor it belongs to.
    pub predictor: String,
    /// Series name (one entity path part: `dac_k6`, `brier_min_fde_k6`, ...).
    pub name: String,
    /// `(step, value)` points, in step order.
    pub points: Vec<(u64, f64)>,
}

impl ScenarioLog<'_> {
    /// Checks what the drawing code relies on, naming the offending item.
    pub fn validate(&self) -> Result<(), crate::RunDirError> {
        let bad = |m: String| {
            Err(crate::RunDirError::BadInput(format!(
                "scenario `{}`: {m}",
                self.name
            )))
        };
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return bad(format!("dt must be > 0 s, got {}", self.dt));
        }
        for t in self.tracks {
            if t.states.is_empty() {
                return bad(format!("track of agent {} has no states", t.id));
            }
        }
        for set in self.forecasts {
            if set.predictor.is_empty() {
                return bad(format!(
                    "a forecast set at step {} has an empty predictor name",
                    set.made_at_step
                ));
            }
            if !set.scores.is_empty() && set.scores.len() != set.forecasts.len() {
                return bad(format!(
                    "predictor `{}` at step {}: {} scores for {} forecasts (give none or one per forecast)",
                    set.predictor,
                    set.made_at_step,
                    set.scores.len(),
                    set.forecasts.len()
                ));
            }
            for f in &set.forecasts {
                if f.modes.len() != f.probabilities.len() {
                    return bad(format!(
                        "predictor `{}` step {} agent {}: {} modes but {} probabilities",
                        set.predictor,
                        set.made_at_step,
                        f.agent,
                        f.modes.len(),
                        f.probabilities.len()
                    ));
                }
                if f.probabilities.iter().any(|p| !p.is_finite()) {
                    return bad(format!(
                        "predictor `{}` step {} agent {}: a mode probability is NaN or infinite",
                        set.predictor, set.made_at_step, f.agent
                    ));
                }
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        for set in self.forecasts {
            if !seen.insert((set.predictor.as_str(), set.made_at_step)) {
                return bad(format!(
                    "predictor `{}` has two forecast sets at step {} (merge them into one)",
                    set.predictor, set.made_at_step
                ));
            }
        }
        let heads: std::collections::BTreeSet<SignalId> =
            self.map.signal_heads().iter().map(|h| h.id).collect();
        for sample in self.signals {
            if let Some((id, _)) = sample.states.iter().find(|(id, _)| !heads.contains(id)) {
                return bad(format!(
                    "signal state at step {} names signal {}, which the map does not have",
                    sample.step, id.0
                ));
            }
        }
        for s in self.metric_series {
            if s.name.is_empty() || s.predictor.is_empty() {
                return bad("a metric series has an empty name or predictor".to_owned());
            }
        }
        Ok(())
    }
}

/// Mode indices ordered by probability, most likely first (stable, so equal
/// probabilities keep the predictor's order). Rank `r` is drawn in colour `r`.
pub fn rank_modes(probabilities: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..probabilities.len()).collect();
    order.sort_by(|&a, &b| probabilities[b].total_cmp(&probabilities[a]));
    order
}
