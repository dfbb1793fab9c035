//! Constant velocity: every agent keeps its last Kalman-smoothed velocity.

use super::history::{check_request, constant_velocity, present_state};
use crate::kalman::KalmanConfig;
use trafficloop_core::{Forecast, ForecastError, ForecastRequest, Forecaster};

/// The constant-velocity baseline (`cv`): one mode, probability 1,
/// starting at the smoothed present position.
#[derive(Debug, Clone, Default)]
pub struct ConstantVelocity {
    /// Smoother applied to the observed history.
    pub kalman: KalmanConfig,
}

impl ConstantVelocity {
    /// A constant-velocity forecaster with the given smoother.
    pub fn new(kalman: KalmanConfig) -> Self {
        Self { kalman }
    }
}

impl Forecaster for ConstantVelocity {
    fn name(&self) -> &str {
        "cv"
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        check_request(request)?;
        let scene = request.scene;
        request
            .targets
            .iter()
            .map(|&id| {
                let now = present_state(scene, id, &self.kalman)?;
                let path = constant_velocity(now.position, now.velocity, scene.dt, request.horizon);
                Ok(Forecast::single(id, path))
            })
            .collect()
    }
}
