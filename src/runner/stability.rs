//! Forecast stability during a run: every predictor's forecasts of an
//! agent at consecutive forecast steps compared by `metrics::stability`,
//! as they are scored.

use std::collections::HashMap;
use trafficloop_core::{AgentId, AgentState, Forecast};
use trafficloop_metrics::{StabilityStats, stability};
use trafficloop_rundir::ScoredForecast;

/// The stability of the forecasts of `n` predictors made every `every`
/// steps, fed in the order they were made. It keeps each agent's last
/// forecast only while a next one can still follow it.
pub struct StabilityTracker {
    every: u64,
    stats: Vec<StabilityStats>,
    last: HashMap<(usize, AgentId), (u64, Forecast)>,
    /// The step forecasts were last made at.
    step: u64,
}

impl StabilityTracker {
    /// A tracker for `n` predictors forecasting every `every` steps.
    pub fn new(n: usize, every: u64) -> Self {
        Self {
            every,
            stats: vec![StabilityStats::default(); n],
            last: HashMap::new(),
            step: 0,
        }
    }

    /// Compares `f` with its agent's forecast one cadence earlier, at the
    /// agent's pose `now` (its state at the step `f` was made).
    pub fn add(&mut self, f: &ScoredForecast, now: Option<&AgentState>) {
        let s2 = f.made_at_step;
        if s2 > self.step {
            self.step = s2;
            let every = self.every;
            self.last.retain(|_, (s1, _)| *s1 + every >= s2);
        }
        let key = (f.predictor, f.forecast.agent);
        if let Some((s1, prev)) = self.last.get(&key)
            && s1 + self.every == s2
            && let Some(state) = now
            && let Some(pair) =
                stability::compare(prev, *s1, &f.forecast, s2, state.position, state.heading)
        {
            self.stats[f.predictor].add(&pair);
        }
        self.last.insert(key, (s2, f.forecast.clone()));
    }

    /// Per predictor, the stability of everything added.
    pub fn finish(self) -> Vec<StabilityStats> {
        self.stats
    }
}
