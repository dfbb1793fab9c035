//! Stationary: every agent stays where it was last observed. A deliberately
//! bad predictor: a planner trusting it drives into moving traffic, which the
//! closed-loop tests rely on.

use super::history::{check_request, track_of};
use trafficloop_core::{Forecast, ForecastError, ForecastRequest, Forecaster};

/// The stationary baseline (`stationary`): one mode holding the last
/// observed position.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stationary;

impl Forecaster for Stationary {
    fn name(&self) -> &str {
        "stationary"
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        check_request(request)?;
        let scene = request.scene;
        request
            .targets
            .iter()
            .map(|&id| {
                let track = track_of(scene, id)?;
                let obs = &track.states[..scene.obs_steps.min(track.states.len())];
                let last = obs.iter().rev().find(|s| s.valid).ok_or_else(|| {
                    ForecastError::BadInput(format!(
                        "agent {id} has no valid observed state in scene {}",
                        scene.id
                    ))
                })?;
                Ok(Forecast::single(id, vec![last.position; request.horizon]))
            })
            .collect()
    }
}
