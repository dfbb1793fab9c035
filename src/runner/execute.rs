//! One scenario run: simulate, forecast every agent every `every` steps with
//! each predictor, score each forecast when the simulation reaches its horizon.

use super::ego::{EgoDriver, future_by_replay};
use super::scenes::{Window, evaluate_in_scene, scene_at, with_future};
use anyhow::{Context, Result};
use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;
use trafficloop_metrics::closed_loop::{ClosedLoopConfig, ClosedLoopRecorder, ClosedLoopStats};
use trafficloop_metrics::{ForecastEvaluation, ScoreContext};
use trafficloop_scenarios::Scenario;
use trafficloop_sim::map::{SignalId, SignalState};
use trafficloop_sim::{
    Forecast, ForecastRequest, Forecaster, Map, Scene, SimEvent, Track, TrackRecorder,
};

/// One forecast with its evaluation, as stored per run.
#[derive(Debug, Clone)]
pub struct ScoredForecast {
    /// Index of the predictor in the run's predictor list.
    pub predictor: usize,
    /// Step the forecast was made at (its present step).
    pub made_at_step: u64,
    /// The forecast.
    pub forecast: Forecast,
    /// Its scores.
    pub evaluation: ForecastEvaluation,
}

/// Time a predictor spent forecasting during a run.
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub struct Latency {
    /// Scenes forecast.
    pub scenes: u64,
    /// Total seconds spent in `forecast`.
    pub seconds: f64,
}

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
    pub ego_plans: Vec<(u64, Vec<trafficloop_sim::P2>)>,
}

/// Shared live counters for the progress display.
#[derive(Default)]
pub struct Progress {
    /// Simulated steps across running scenarios.
    pub steps: AtomicU64,
    /// Forecasts scored so far.
    pub scored: AtomicU64,
}

struct Pending {
    step: u64,
    scene: Scene,
    /// Forecasts per predictor; `None` for those that need the future (made at scoring time).
    forecasts: Vec<Option<Vec<Forecast>>>,
    window: Window,
    modes: usize,
}

/// Runs one scenario with every predictor on the same simulated traffic.
pub fn execute(
    sc: &Scenario,
    predictors: &mut [Box<dyn Forecaster>],
    progress: &Progress,
    cancel: &AtomicBool,
) -> Result<RunOutput> {
    let mut sim = super::backend::build_simulator(sc)?;
    sim.reset(sc.seed)
        .with_context(|| format!("resetting scenario `{}`", sc.name))?;
    let dt = sim.dt();
    let map = sim.map().clone();
    let window = Window {
        obs: sc.forecasting.obs_steps,
        fut: sc.forecasting.fut_steps,
    };
    let every = sc.forecasting.every.max(1) as u64;
    let warmup = (sc.warmup_s / dt).round() as u64;
    let total = warmup + (sc.duration_s / dt).round() as u64;
    let ctx = ScoreContext::new(dt).with_map(&map);
    let mut ego = EgoDriver::for_scenario(sc);
    anyhow::ensure!(
        ego.is_none() || predictors.len() == 1,
        "scenario `{}` has an ego: run it once per predictor (the runner does this)",
        sc.name
    );
    let ego_route = sc.traffic.ego.as_ref().map(|e| e.route.clone());
    let mut closed = ClosedLoopRecorder::new(
        map.clone(),
        ego_route.as_deref(),
        ClosedLoopConfig {
            dt,
            ..Default::default()
        },
    )?;

    let mut recorder = TrackRecorder::new();
    let mut events = Vec::new();
    let mut signals = vec![(0, sim.signal_states())];
    let mut agent_steps = sim.agents().len() as u64;
    recorder.record(0, sim.agents());
    closed.observe(0, sim.agents(), &[])?;
    let mut pending: VecDeque<Pending> = VecDeque::new();
    let mut forecasts = Vec::new();
    let mut latency = vec![Latency::default(); predictors.len()];

    for step in 1..=total {
        if cancel.load(Ordering::Relaxed) {
            anyhow::bail!("interrupted");
        }
        if let Some(driver) = ego.as_mut() {
            let now = &signals.last().expect("step 0 is recorded").1;
            driver.act(sim.as_mut(), step - 1, now)?;
        }
        sim.step()
            .with_context(|| format!("scenario `{}` seed {}", sc.name, sc.seed))?;
        closed.observe(step, sim.agents(), sim.events())?;
        progress.steps.fetch_add(1, Ordering::Relaxed);
        agent_steps += sim.agents().len() as u64;
        recorder.record(step, sim.agents());
        events.extend_from_slice(sim.events());
        let now = sim.signal_states();
        if signals.last().is_none_or(|(_, s)| *s != now) {
            signals.push((step, now));
        }
        let forecast_now = step >= warmup + window.obs as u64 - 1
            && (step - warmup) % every == 0
            && step + window.fut as u64 <= total;
        if forecast_now {
            let id = format!("{}__seed{}__step{}", sc.name, sc.seed, step);
            if let Some(scene) = scene_at(id, &map, dt, &recorder, step, window, sim.ego()) {
                let mut per = Vec::with_capacity(predictors.len());
                for (i, p) in predictors.iter_mut().enumerate() {
                    if p.needs_future() {
                        // It is scored on the real future once that is
                        // known; an ego plans with the future obtained by
                        // re-simulating with its commands so far held.
                        if let Some(driver) = ego.as_mut() {
                            let future = future_by_replay(sc, &driver.commands, step, window.fut)?;
                            let full = with_future(&scene, &future);
                            let request = ForecastRequest {
                                scene: &full,
                                targets: &full.scored,
                                horizon: window.fut,
                                modes: sc.forecasting.modes,
                            };
                            let out = p.forecast(&request).with_context(|| {
                                format!("predictor `{}` at step {step}", p.name())
                            })?;
                            driver.update_forecasts(step, &out);
                        }
                        per.push(None);
                        continue;
                    }
                    let request = ForecastRequest {
                        scene: &scene,
                        targets: &scene.scored,
                        horizon: window.fut,
                        modes: sc.forecasting.modes,
                    };
                    let t0 = Instant::now();
                    let out = p
                        .forecast(&request)
                        .with_context(|| format!("predictor `{}` at step {step}", p.name()))?;
                    latency[i].seconds += t0.elapsed().as_secs_f64();
                    latency[i].scenes += 1;
                    if let Some(driver) = ego.as_mut() {
                        driver.update_forecasts(step, &out);
                    }
                    per.push(Some(out));
                }
                pending.push_back(Pending {
                    step,
                    scene,
                    forecasts: per,
                    window,
                    modes: sc.forecasting.modes,
                });
            }
        }
        while pending
            .front()
            .is_some_and(|p| p.step + window.fut as u64 <= step)
        {
            let due = pending.pop_front().expect("checked non-empty");
            let before = forecasts.len();
            score_due(
                due,
                predictors,
                &recorder,
                &ctx,
                &mut latency,
                &mut forecasts,
            )?;
            progress
                .scored
                .fetch_add((forecasts.len() - before) as u64, Ordering::Relaxed);
        }
    }
    // Forecasts are only made when their horizon lies inside the run, so
    // nothing is left pending here.
    debug_assert!(pending.is_empty());
    Ok(RunOutput {
        map,
        sim_steps: total,
        agent_steps,
        tracks: recorder.into_tracks(),
        events,
        signals,
        forecasts,
        latency,
        closed_loop: closed.finish(),
        ego_plans: ego.map(|d| d.plans).unwrap_or_default(),
    })
}

fn score_due(
    due: Pending,
    predictors: &mut [Box<dyn Forecaster>],
    recorder: &TrackRecorder,
    ctx: &ScoreContext<'_>,
    latency: &mut [Latency],
    out: &mut Vec<ScoredForecast>,
) -> Result<()> {
    let full = with_future(&due.scene, recorder);
    let window = due.window;
    for (i, made) in due.forecasts.into_iter().enumerate() {
        let list = match made {
            Some(list) => list,
            None => {
                let request = ForecastRequest {
                    scene: &full,
                    targets: &full.scored,
                    horizon: window.fut,
                    modes: due.modes,
                };
                let t0 = Instant::now();
                let list = predictors[i].forecast(&request)?;
                latency[i].seconds += t0.elapsed().as_secs_f64();
                latency[i].scenes += 1;
                list
            }
        };
        for f in list {
            let Some((evaluation, _)) = evaluate_in_scene(&f, &full, ctx).with_context(|| {
                format!("predictor `{}` at step {}", predictors[i].name(), due.step)
            })?
            else {
                continue;
            };
            out.push(ScoredForecast {
                predictor: i,
                made_at_step: due.step,
                forecast: f,
                evaluation,
            });
        }
    }
    Ok(())
}
