//! Builds forecasting scenes from the tracks recorded so far (scene-centric:
//! all agents of the map at once, DESIGN §5).

use anyhow::{Context, Result};
use std::sync::Arc;
use trafficloop_metrics::{ForecastEvaluation, ScoreContext, evaluate_forecast, ground_truth};
use trafficloop_sim::{AgentId, Forecast, Map, P2, Scene, Track, TrackRecorder};

/// Window settings of the forecasts made during a run.
#[derive(Debug, Clone, Copy)]
pub struct Window {
    /// Observed steps (including the present one).
    pub obs: usize,
    /// Future steps.
    pub fut: usize,
}

/// The scene at `present` step: every agent with at least one observed
/// state in the window, future left invalid; targets are the agents with a
/// full observed history that are present now (not the ego).
pub fn scene_at(
    id: String,
    map: &Arc<Map>,
    dt: f64,
    recorder: &TrackRecorder,
    present: u64,
    window: Window,
    ego: Option<AgentId>,
) -> Option<Scene> {
    let start = present.checked_sub(window.obs as u64 - 1)?;
    let len = window.obs + window.fut;
    let mut tracks: Vec<Track> = Vec::new();
    let mut targets: Vec<AgentId> = Vec::new();
    for t in recorder.tracks().values() {
        if t.end_step() < start || t.start_step > present {
            continue;
        }
        let mut w = t.window(start, len);
        for s in w.states.iter_mut().skip(window.obs) {
            s.valid = false;
        }
        if !w.states[..window.obs].iter().any(|s| s.valid) {
            continue;
        }
        if Some(t.id) != ego && t.covers(start, window.obs) {
            targets.push(t.id);
        }
        tracks.push(w);
    }
    if targets.is_empty() {
        return None;
    }
    let focal = targets[0];
    Some(Scene {
        id,
        map: map.clone(),
        dt,
        obs_steps: window.obs,
        fut_steps: window.fut,
        tracks,
        focal,
        scored: targets,
        ego,
    })
}

/// Fills the future part of `scene` from the recorded tracks (used when the
/// simulation has reached the horizon: for scoring and for the oracle).
pub fn with_future(scene: &Scene, recorder: &TrackRecorder) -> Scene {
    let mut s = scene.clone();
    for t in &mut s.tracks {
        if let Some(full) = recorder.tracks().get(&t.id) {
            *t = full.window(t.start_step, scene.obs_steps + scene.fut_steps);
        }
    }
    s
}

/// Scores `forecast` against the future of its agent in `scene` (whose
/// tracks carry the future, see [`with_future`]), and returns that future
/// (one point per future step; unknown steps hold their placeholder) with
/// the scores; `None` when the agent has no valid future step (it left the
/// map right after the present step), so there is nothing to score it
/// against. Shared by `trafficloop run` and `trafficloop eval`.
pub fn evaluate_in_scene(
    forecast: &Forecast,
    scene: &Scene,
    ctx: &ScoreContext<'_>,
) -> Result<Option<(ForecastEvaluation, Vec<P2>)>> {
    let track = scene.track(forecast.agent).with_context(|| {
        format!(
            "forecast for agent {}, which scene {} does not have",
            forecast.agent, scene.id
        )
    })?;
    let present = track.start_step + scene.obs_steps as u64 - 1;
    let (gt, valid) = ground_truth(track, present, scene.fut_steps);
    if !valid.contains(&true) {
        return Ok(None);
    }
    let maneuver = track.states[scene.obs_steps - 1].maneuver;
    let e = evaluate_forecast(forecast, &gt, &valid, track.kind, maneuver, ctx)
        .with_context(|| format!("scoring agent {} of scene {}", forecast.agent, scene.id))?;
    Ok(Some((e, gt)))
}
