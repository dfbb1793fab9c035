//! The refinements a forecast goes through after its predictor made it, in
//! this order: the lane projection (`crate::lane_projection`), the lane
//! completion (`crate::lane_completion`), then the mode ranking
//! (`crate::mode_ranking`). Each agent's present state is worked out once
//! for all three, and `lane-follow`'s forecast (and the lane paths it
//! follows) once for the last two.
//! DF-RNN takes them from its `model.lane_projection`,
//! `model.lane_completion` and `model.mode_ranking`, a Python predictor
//! from its class attributes.

use crate::baselines::history::{Present, present_state};
use crate::baselines::{LaneFollow, LaneFollowConfig};
use crate::kalman::KalmanConfig;
use crate::lane_completion::LaneCompletionConfig;
use crate::lane_projection::LaneProjectionConfig;
use crate::mode_ranking::ModeRankingConfig;
use trafficloop_core::{AgentId, Forecast, ForecastError, Scene};

/// The refinements a predictor's forecasts get (by default none).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Refinements {
    /// Modes moved onto the lanes they follow.
    pub projection: LaneProjectionConfig,
    /// The least likely modes replaced by the lane branches left out.
    pub completion: LaneCompletionConfig,
    /// The probabilities re-weighed by where the modes end.
    pub ranking: ModeRankingConfig,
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
        let follow = self.completion.enabled || self.ranking.enabled;
        if !self.projection.enabled && !follow {
            return Ok(());
        }
        let lane_config = LaneFollowConfig::default();
        forecasts.iter_mut().try_for_each(|f| {
            let now = present(f.agent)?;
            self.projection
                .project(&scene.map, &lane_config, &now, scene.dt, f);
            if follow {
                let follow = LaneFollow::default();
                let (horizon, k) = (f.horizon(), f.num_modes());
                let paths = follow.constant_speed_paths(&scene.map, scene.dt, horizon, &now);
                let lanes = follow.forecast_on(&paths, scene.dt, horizon, k, now);
                let pool = self
                    .completion
                    .pool(&scene.map, &now, scene.dt, &lanes, &paths);
                self.completion.complete(&pool, f);
                self.ranking.rank(&lanes, f);
            }
            Ok(())
        })
    }
}
