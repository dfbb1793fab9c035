//! Forecast stability of a finished run: every predictor's forecasts of an
//! agent at consecutive forecast steps compared by `metrics::stability`.

use std::collections::HashMap;
use trafficloop_core::{AgentId, Forecast, Track};
use trafficloop_metrics::{StabilityStats, stability};
use trafficloop_rundir::ScoredForecast;

/// Per predictor (`n` of them), the stability of `forecasts` (in the order
/// made) made every `every` steps, the agents' poses read from `tracks`
/// (sorted by id).
pub fn of_run(
    forecasts: &[ScoredForecast],
    tracks: &[Track],
    every: u64,
    n: usize,
) -> Vec<StabilityStats> {
    let mut stats = vec![StabilityStats::default(); n];
    let mut last: HashMap<(usize, AgentId), (u64, &Forecast)> = HashMap::new();
    for f in forecasts {
        let key = (f.predictor, f.forecast.agent);
        let s2 = f.made_at_step;
        if let Some(&(s1, prev)) = last.get(&key)
            && s1 + every == s2
            && let Some(state) = pose(tracks, f.forecast.agent, s2)
            && let Some(pair) =
                stability::compare(prev, s1, &f.forecast, s2, state.position, state.heading)
        {
            stats[f.predictor].add(&pair);
        }
        last.insert(key, (s2, &f.forecast));
    }
    stats
}

fn pose(tracks: &[Track], id: AgentId, step: u64) -> Option<&trafficloop_core::AgentState> {
    let i = tracks.binary_search_by_key(&id, |t| t.id).ok()?;
    tracks[i].at(step)
}
