//! Builds forecasting scenes from the tracks recorded so far. Scenes are
//! scene-centric: one scene holds every agent of the map, and every agent
//! with a full history that is present now is a target.

use anyhow::{Context, Result};
use std::sync::Arc;
use trafficloop_core::{
    AgentId, AgentState, Forecast, Map, P2, Scene, Track, TrackRecorder, Window,
};
use trafficloop_metrics::{ForecastEvaluation, ScoreContext, evaluate_forecast, ground_truth};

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
    let start = present.checked_sub(window.obs_steps as u64 - 1)?;
    let len = window.len();
    let mut tracks: Vec<Track> = Vec::new();
    let mut targets: Vec<AgentId> = Vec::new();
    for t in recorder.tracks().values() {
        if t.end_step() < start || t.start_step > present {
            continue;
        }
        let mut w = t.window(start, len);
        for s in w.states.iter_mut().skip(window.obs_steps) {
            s.valid = false;
        }
        if !w.states[..window.obs_steps].iter().any(|s| s.valid) {
            continue;
        }
        if Some(t.id) != ego && t.covers(start, window.obs_steps) {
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
        obs_steps: window.obs_steps,
        fut_steps: window.fut_steps,
        tracks,
        focal,
        scored: targets,
        ego,
    })
}

/// `scene` with its future filled from `recorder`, which must hold the
/// scene's future steps (the run's own tracks once the simulation has
/// reached the horizon, for scoring and the oracle; or a look-ahead).
/// Steps the recorder does not have stay invalid.
pub fn with_future(scene: &Scene, recorder: &TrackRecorder) -> Scene {
    let mut s = scene.clone();
    for t in &mut s.tracks {
        let Some(recorded) = recorder.tracks().get(&t.id) else {
            continue;
        };
        for k in scene.obs_steps..scene.obs_steps + scene.fut_steps {
            let step = t.start_step + k as u64;
            t.states[k] = recorded
                .at(step)
                .copied()
                .unwrap_or_else(|| AgentState::invalid(t.id, t.kind));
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
