//! `summary.json` (its fields are listed in the README, Outputs of
//! `trafficloop run`) from the finished runs of a suite.

use super::suite::FailedRun;
use indexmap::IndexMap;
use serde::Serialize;
use std::collections::BTreeMap;
use trafficloop_metrics::closed_loop::ClosedLoopStats;
use trafficloop_metrics::closed_loop::summary::{ClosedLoopSummary, TrafficSummary};
use trafficloop_metrics::{
    PredictionAccumulator, PredictionSummary, StabilityStats, StabilitySummary,
};
use trafficloop_rundir::RunResult;

/// One scenario run's metrics for one predictor.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioEntry {
    /// Scenario name.
    pub name: String,
    /// Seed.
    pub seed: u64,
    /// Its metrics.
    pub metrics: PredictionSummary,
}

/// One predictor's block of summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct PredictorSummary {
    /// Prediction metrics over the suite.
    pub metrics: PredictionSummary,
    /// Closed-loop metrics of the ego over the runs with one (`episodes` = 0 without).
    pub closed_loop: ClosedLoopSummary,
    /// How its forecasts change between consecutive forecast steps (README, Metrics).
    pub stability: StabilitySummary,
    /// Mean forecasting time per scene (ms; timing, not deterministic).
    pub latency_ms_per_scene: f64,
    /// Per scenario run.
    pub per_scenario: Vec<ScenarioEntry>,
}

/// summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Suite name.
    pub suite: String,
    /// Backend(s) used, comma-separated.
    pub backend: String,
    /// Seeds run.
    pub seeds: Vec<u64>,
    /// Scenario x seed runs finished (a closed-loop scenario counts once,
    /// though it is simulated once per predictor).
    pub scenarios: usize,
    /// Simulated steps over all runs.
    pub sim_steps: u64,
    /// Agent-steps over all runs.
    pub agent_steps: u64,
    /// Wall-clock seconds of the whole command (timing, not deterministic).
    pub wall_s: f64,
    /// Per predictor, in the order they were named.
    pub predictors: IndexMap<String, PredictorSummary>,
    /// Background traffic.
    pub traffic: TrafficSummary,
    /// Per scenario (seeds and closed-loop predictors merged), in suite
    /// order: the demand requested and admitted.
    pub demand: Vec<ScenarioDemand>,
    /// Runs that failed (the rest of the suite still ran).
    pub failed: Vec<FailedRun>,
    /// With a `[sweep]`: each metric as a function of each swept parameter.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Vec<super::sweep::SweepParameter>>,
}

/// One scenario's demand over its runs: requested and admitted per hour.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioDemand {
    /// Scenario name.
    pub scenario: String,
    /// Requested vehicles per hour (`None`: SUMO's own routes).
    pub requested_vehicles_per_hour: Option<f64>,
    /// Vehicles that entered the map, per simulated hour.
    pub admitted_vehicles_per_hour: f64,
    /// Requested pedestrians per hour (`None`: SUMO's own routes).
    pub requested_pedestrians_per_hour: Option<f64>,
    /// Pedestrians that entered the map, per simulated hour.
    pub admitted_pedestrians_per_hour: f64,
    /// Seconds simulated over its runs (warm-up included).
    pub simulated_s: f64,
}

/// Below this share of the requested vehicles admitted (and beyond the
/// Poisson spread), a scenario's entries count as saturated.
pub const SATURATED_SHARE: f64 = 0.9;

impl ScenarioDemand {
    /// Admitted over requested vehicles (`None` without a request).
    pub fn vehicle_share(&self) -> Option<f64> {
        self.requested_vehicles_per_hour
            .filter(|&r| r > 0.0)
            .map(|r| self.admitted_vehicles_per_hour / r)
    }

    /// Whether fewer vehicles entered than requested by more than chance:
    /// below [`SATURATED_SHARE`] of the expected arrivals and more than
    /// three standard deviations of their Poisson count below them.
    pub fn saturated(&self) -> bool {
        let Some(requested) = self.requested_vehicles_per_hour else {
            return false;
        };
        let hours = self.simulated_s / 3600.0;
        let expected = requested * hours;
        let admitted = self.admitted_vehicles_per_hour * hours;
        admitted < SATURATED_SHARE * expected && admitted < expected - 3.0 * expected.sqrt()
    }
}

/// Each scenario's runs' demand merged, scenarios in order of first run.
fn demand_by_scenario(runs: &[RunResult]) -> Vec<ScenarioDemand> {
    let mut merged: IndexMap<&str, trafficloop_rundir::DemandStats> = IndexMap::new();
    for r in runs {
        merged
            .entry(r.scenario.as_str())
            .or_default()
            .merge(&r.demand);
    }
    merged
        .into_iter()
        .map(|(scenario, d)| {
            let per_hour = |n: u64| {
                if d.simulated_s > 0.0 {
                    n as f64 * 3600.0 / d.simulated_s
                } else {
                    0.0
                }
            };
            ScenarioDemand {
                scenario: scenario.to_string(),
                requested_vehicles_per_hour: d.requested_vehicles_per_hour,
                admitted_vehicles_per_hour: per_hour(d.admitted_vehicles),
                requested_pedestrians_per_hour: d.requested_pedestrians_per_hour,
                admitted_pedestrians_per_hour: per_hour(d.admitted_pedestrians),
                simulated_s: d.simulated_s,
            }
        })
        .collect()
}

/// Builds the summary from runs in suite order.
pub fn build(
    suite: &str,
    predictors: &[String],
    runs: &[RunResult],
    failed: &[FailedRun],
    wall_s: f64,
) -> Summary {
    let mut backends: Vec<String> = runs.iter().map(|r| r.backend.clone()).collect();
    backends.sort();
    backends.dedup();
    let mut seeds: Vec<u64> = runs.iter().map(|r| r.seed).collect();
    seeds.sort();
    seeds.dedup();
    let mut traffic = ClosedLoopStats::default();
    for r in runs {
        traffic.merge(&r.closed_loop);
    }
    let mut blocks = Vec::new();
    for name in predictors {
        let mut total = PredictionAccumulator::new();
        let mut ego = ClosedLoopStats::default();
        let mut stability = StabilityStats::default();
        let mut per_scenario = Vec::new();
        let (mut scenes, mut seconds) = (0u64, 0.0f64);
        for r in runs {
            let Some(p) = r.predictors.iter().find(|p| &p.name == name) else {
                continue;
            };
            total.merge(&p.accumulator);
            stability.merge(&p.stability);
            if r.has_ego {
                ego.merge(&r.closed_loop);
            }
            scenes += p.latency.scenes;
            seconds += p.latency.seconds;
            per_scenario.push(ScenarioEntry {
                name: r.scenario.clone(),
                seed: r.seed,
                metrics: p.accumulator.summary(),
            });
        }
        blocks.push((
            name.clone(),
            PredictorSummary {
                metrics: total.summary(),
                closed_loop: ego.summary().0,
                stability: stability.summary(),
                latency_ms_per_scene: if scenes > 0 {
                    seconds * 1000.0 / scenes as f64
                } else {
                    0.0
                },
                per_scenario,
            },
        ));
    }
    Summary {
        suite: suite.to_string(),
        backend: backends.join(","),
        seeds,
        scenarios: {
            let mut pairs: Vec<(&str, u64)> =
                runs.iter().map(|r| (r.scenario.as_str(), r.seed)).collect();
            pairs.sort();
            pairs.dedup();
            pairs.len()
        },
        sim_steps: runs.iter().map(|r| r.sim_steps).sum(),
        agent_steps: runs.iter().map(|r| r.agent_steps).sum(),
        wall_s,
        predictors: blocks.into_iter().collect(),
        traffic: traffic.summary().1,
        demand: demand_by_scenario(runs),
        failed: failed.to_vec(),
        sweep: super::sweep::build(predictors, runs),
    }
}

/// Groups present in any predictor's breakdown (for report tables).
pub fn group_names(
    summary: &Summary,
    pick: impl Fn(&PredictionSummary) -> Vec<String>,
) -> Vec<String> {
    let mut names: BTreeMap<String, ()> = BTreeMap::new();
    for p in summary.predictors.values() {
        for n in pick(&p.metrics) {
            names.insert(n, ());
        }
    }
    names.into_keys().collect()
}
