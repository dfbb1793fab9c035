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

/// The demand a run asked for and what its backend let in (the ego not
/// counted). A backend admits a queued arrival only when its spawn place is
/// free, so a saturated entry admits less than was requested.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DemandStats {
    /// Seconds simulated, warm-up included (arrivals run the whole time).
    pub simulated_s: f64,
    /// Requested vehicle arrivals per hour (every on-road kind, cyclists
    /// included) over all entry lanes; `None` when the backend's own files
    /// hold the demand (SUMO routes).
    pub requested_vehicles_per_hour: Option<f64>,
    /// Requested pedestrian arrivals per hour over all sidewalk entries;
    /// `None` as above.
    pub requested_pedestrians_per_hour: Option<f64>,
    /// Vehicles (every on-road kind) that entered the map.
    pub admitted_vehicles: u64,
    /// Pedestrians that entered the map.
    pub admitted_pedestrians: u64,
}

impl DemandStats {
    /// Adds another run's: counts and seconds add up, requests average
    /// weighted by simulated time. A side with no simulated time (the
    /// default, or a result written before demand was recorded) adds
    /// nothing; otherwise a side without a request (SUMO) makes it `None`.
    pub fn merge(&mut self, o: &DemandStats) {
        let (sa, sb) = (self.simulated_s, o.simulated_s);
        let weighted = |a: Option<f64>, b: Option<f64>| match (a, b) {
            _ if sb == 0.0 => a,
            _ if sa == 0.0 => b,
            (Some(a), Some(b)) => Some((a * sa + b * sb) / (sa + sb)),
            _ => None,
        };
        self.requested_vehicles_per_hour = weighted(
            self.requested_vehicles_per_hour,
            o.requested_vehicles_per_hour,
        );
        self.requested_pedestrians_per_hour = weighted(
            self.requested_pedestrians_per_hour,
            o.requested_pedestrians_per_hour,
        );
        self.simulated_s += o.simulated_s;
        self.admitted_vehicles += o.admitted_vehicles;
        self.admitted_pedestrians += o.admitted_pedestrians;
    }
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
    /// Demand requested and admitted. Zero in results written before it
    /// existed.
    #[serde(default)]
    pub demand: DemandStats,
}

#[cfg(test)]
mod tests {
    use super::DemandStats;

    fn demand(s: f64, vehicles: Option<f64>, admitted: u64) -> DemandStats {
        DemandStats {
            simulated_s: s,
            requested_vehicles_per_hour: vehicles,
            requested_pedestrians_per_hour: vehicles.map(|_| 0.0),
            admitted_vehicles: admitted,
            admitted_pedestrians: 0,
        }
    }

    #[test]
    fn demand_merges_counts_and_time_weighted_requests() {
        let mut d = DemandStats::default();
        d.merge(&demand(10.0, Some(100.0), 3));
        assert_eq!(d, demand(10.0, Some(100.0), 3), "the default adds nothing");
        d.merge(&demand(30.0, Some(500.0), 7));
        assert_eq!(d, demand(40.0, Some(400.0), 10));
        d.merge(&DemandStats::default());
        assert_eq!(d, demand(40.0, Some(400.0), 10));
        d.merge(&demand(10.0, None, 1));
        assert_eq!(
            d.requested_vehicles_per_hour, None,
            "a SUMO run has no request"
        );
        assert_eq!((d.simulated_s, d.admitted_vehicles), (50.0, 11));
    }
}
