//! The refinements a forecast goes through after its predictor made it, in
//! this order: the lane projection (`crate::lane_projection`), then the
//! lane completion (`crate::lane_completion`). Each agent's present state
//! is worked out once for both. DF-RNN takes them from its
//! `model.lane_projection` and `model.lane_completion`, a Python predictor
//! from its class attributes.

use crate::baselines::LaneFollowConfig;
use crate::baselines::history::{Present, present_state};
use crate::kalman::KalmanConfig;
use crate::lane_completion::LaneCompletionConfig;
use crate::lane_projection::LaneProjectionConfig;
use trafficloop_core::{AgentId, Forecast, ForecastError, Scene};

/// The refinements a predictor's forecasts get (by default none).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Refinements {
    /// Modes moved onto the lanes they follow.
    pub projection: LaneProjectionConfig,
    /// The least likely modes replaced by the lane branches left out.
    pub completion: LaneCompletionConfig,
}

impl Refinements {
    /// Refines every forecast of `scene`'s agents (their present state
    /// smoothed by `kalman`).
    pub fn apply(
        &self,
        scene: &Scene,
        kalman: &KalmanConfig,
        forecasts: &mut [Forecast],
    ) -> Result<(), ForecastError> {
        self.apply_from(scene, forecasts, |id| present_state(scene, id, kalman))
    }

    /// [`Refinements::apply`] with each agent's present state from
    /// `present` (a forecaster that has smoothed the histories already).
    /// On one thread: on the rayon pool the projection was no faster in the
    /// loop bench and slowed the single-threaded predictor timed after it
    /// by 10-20%.
    pub fn apply_from(
        &self,
        scene: &Scene,
        forecasts: &mut [Forecast],
        present: impl Fn(AgentId) -> Result<Present, ForecastError>,
    ) -> Result<(), ForecastError> {
        if !self.projection.enabled && !self.completion.enabled {
            return Ok(());
        }
        let lanes = LaneFollowConfig::default();
        forecasts.iter_mut().try_for_each(|f| {
            let now = present(f.agent)?;
            self.projection
                .project(&scene.map, &lanes, &now, scene.dt, f);
            self.completion.complete(&scene.map, &now, scene.dt, f);
            Ok(())
        })
    }
}
