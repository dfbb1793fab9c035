//! One scenario run: the closed loop with its observers (events, closed-loop
//! metrics, forecasting and scoring), and what they produced.

use super::closed_loop::ClosedLoop;
use super::observers::{EventLog, Forecasting, Schedule};
use super::progress::Progress;
use anyhow::Result;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use trafficloop_core::map::{SignalId, SignalState};
use trafficloop_core::{Forecaster, Map, RunId, SimEvent, Track};
use trafficloop_metrics::ScoreContext;
use trafficloop_metrics::closed_loop::{ClosedLoopConfig, ClosedLoopRecorder, ClosedLoopStats};
use trafficloop_rundir::{Latency, ScoredForecast};
use trafficloop_scenarios::Scenario;

/// Everything a finished run produced.
pub struct RunOutput {
    /// The map it ran on.
    pub map: Arc<Map>,
    /// Simulated steps.
    pub sim_steps: u64,
    /// Agent-steps simulated.
    pub agent_steps: u64,
    /// Recorded tracks, sorted by agent id.
    pub tracks: Vec<Track>,
    /// Events of every step.
    pub events: Vec<SimEvent>,
    /// Signal states whenever they changed (and at step 0).
    pub signals: Vec<(u64, Vec<(SignalId, SignalState)>)>,
    /// Scored forecasts, in the order they were made (then predictor order).
    pub forecasts: Vec<ScoredForecast>,
    /// Per predictor forecasting time.
    pub latency: Vec<Latency>,
    /// Closed-loop statistics (ego, if any, and background traffic).
    pub closed_loop: ClosedLoopStats,
    /// The ego's planned paths every few steps.
    pub ego_plans: Vec<(u64, Vec<trafficloop_core::P2>)>,
}

/// Runs scenario run `run` with every predictor on the same simulated
/// traffic.
pub fn execute(
    sc: &Scenario,
    run: &RunId,
    predictors: &mut [Box<dyn Forecaster>],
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
    let mut log = EventLog::default();
    let mut forecasting = Forecasting::new(run, predictors, schedule, &ctx, progress);
    let out = simulation.run(
        schedule.total,
        &mut [&mut log, &mut traffic, &mut forecasting],
        progress,
        cancel,
    )?;
    debug_assert!(forecasting.is_done());
    Ok(RunOutput {
        map: map.clone(),
        sim_steps: schedule.total,
        agent_steps: out.agent_steps,
        tracks: out.tracks.into_tracks(),
        events: log.events,
        signals: log.signals,
        forecasts: forecasting.scored,
        latency: forecasting.latency,
        closed_loop: traffic.finish(),
        ego_plans: out.ego_plans,
    })
}
