//! One scenario run: the closed loop with its observers (events, closed-loop
//! metrics, forecasting and scoring), its run folder's files written as it
//! goes, and what it came to.

use super::artifacts::{RunRecord, write_run_artifacts};
use super::closed_loop::ClosedLoop;
use super::forecast_files::ForecastFiles;
use super::observers::{EventLog, Forecasting, Schedule};
use super::progress::Progress;
use anyhow::Result;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use trafficloop_core::{AgentId, Forecaster, Map, RunId, SimEvent};
use trafficloop_metrics::closed_loop::{ClosedLoopConfig, ClosedLoopRecorder, ClosedLoopStats};
use trafficloop_metrics::{PredictionAccumulator, ScoreContext, StabilityStats};
use trafficloop_rundir::Latency;
use trafficloop_rundir::scenario::TrackStream;
use trafficloop_scenarios::Scenario;

/// What a finished run came to; its tables and other files are in its
/// folder already.
pub struct RunOutput {
    /// The map it ran on.
    pub map: Arc<Map>,
    /// Simulated steps.
    pub sim_steps: u64,
    /// Agent-steps simulated.
    pub agent_steps: u64,
    /// Events of every step.
    pub events: Vec<SimEvent>,
    /// The ego, if the run had one.
    pub ego: Option<AgentId>,
    /// Per predictor, the exact accumulator of its scored forecasts.
    pub accumulators: Vec<PredictionAccumulator>,
    /// Per predictor, its forecast stability.
    pub stability: Vec<StabilityStats>,
    /// Per predictor forecasting time.
    pub latency: Vec<Latency>,
    /// Closed-loop statistics (ego, if any, and background traffic).
    pub closed_loop: ClosedLoopStats,
}

/// Runs scenario run `run` with every predictor (named `names`) on the
/// same simulated traffic, writing its folder's files into `dir` as it goes.
pub fn execute(
    sc: &Scenario,
    run: &RunId,
    (predictors, names): (&mut [Box<dyn Forecaster>], &[String]),
    dir: &Path,
    progress: &Progress,
    cancel: &AtomicBool,
) -> Result<RunOutput> {
    anyhow::ensure!(
        sc.traffic.ego.is_none() || predictors.len() == 1,
        "scenario `{}` has an ego: run it once per predictor (the runner does this)",
        sc.name
    );
    let simulation = ClosedLoop::new(sc)?;
    let map = simulation.map().clone();
    let dt = simulation.dt();
    let schedule = Schedule::of(sc, dt);
    let ctx = ScoreContext::new(dt).with_map(&map);
    let ego_route = sc.traffic.ego.as_ref().map(|e| e.route.clone());
    let mut traffic = ClosedLoopRecorder::new(
        map.clone(),
        ego_route.as_deref(),
        ClosedLoopConfig {
            dt,
            ..Default::default()
        },
    )?;
    let name = run.to_string();
    let mut tracks = TrackStream::create(dir, &name)?;
    let files = ForecastFiles::create(dir, &name, (&sc.name, sc.seed), names, schedule.every)?;
    let mut log = EventLog::default();
    let mut forecasting = Forecasting::new(run, predictors, schedule, &ctx, files, progress);
    // Scenes reach back over the history, scoring forward over the future.
    let keep = schedule.window.len() as u64 + 1;
    let out = simulation.run(
        schedule.total,
        &mut [&mut log, &mut traffic, &mut forecasting],
        (&mut tracks, keep),
        progress,
        cancel,
    )?;
    debug_assert!(forecasting.is_done());
    tracks.finish()?;
    let latency = forecasting.latency;
    let totals = forecasting.files.finish()?;
    let record = RunRecord {
        map: &map,
        events: &log.events,
        signals: &log.signals,
        ego_plans: &out.ego_plans,
        fullest: &totals.fullest,
    };
    write_run_artifacts(dir, &name, sc, &record)?;
    Ok(RunOutput {
        map: map.clone(),
        sim_steps: schedule.total,
        agent_steps: out.agent_steps,
        events: log.events,
        ego: log.ego,
        accumulators: totals.accumulators,
        stability: totals.stability,
        latency,
        closed_loop: traffic.finish(),
    })
}
