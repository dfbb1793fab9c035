//! The oracle: returns the ground-truth future. An upper bound for the
//! closed loop and a self-test of the metrics (it must score zero error).

use super::history::{check_request, track_of};
use trafficloop_core::{Forecast, ForecastError, ForecastRequest, Forecaster};

/// The oracle (`oracle`): reads the scene's future states (so the runner
/// must hand it the full scene, see [`Forecaster::needs_future`]); one mode,
/// probability 1. Where the future is partial (the agent left, or the
/// horizon runs past the scene), it holds the last valid position.
#[derive(Debug, Clone, Copy, Default)]
pub struct Oracle;

impl Forecaster for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn needs_future(&self) -> bool {
        true
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        check_request(request)?;
        let scene = request.scene;
        request
            .targets
            .iter()
            .map(|&id| {
                let track = track_of(scene, id)?;
                let obs = scene.obs_steps.min(track.states.len());
                let mut held = track.states[..obs]
                    .iter()
                    .rev()
                    .find(|s| s.valid)
                    .map(|s| s.position)
                    .ok_or_else(|| {
                        ForecastError::BadInput(format!(
                            "agent {id} has no valid observed state in scene {}",
                            scene.id
                        ))
                    })?;
                let path = (0..request.horizon)
                    .map(|t| {
                        if let Some(s) = track.states.get(obs + t).filter(|s| s.valid) {
                            held = s.position;
                        }
                        held
                    })
                    .collect();
                Ok(Forecast::single(id, path))
            })
            .collect()
    }
}
