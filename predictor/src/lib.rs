//! trafficloop-predictor: trajectory predictors for the closed loop.
//!
//! - [`kalman`]: constant-acceleration Kalman filter + RTS smoother, shared
//!   by every predictor's input pipeline.
//! - [`baselines`]: constant velocity, sampled constant velocity, lane
//!   following, the oracle and a stationary predictor.
//! - [`lane_projection`]: a forecast's modes moved onto the centerlines
//!   they follow (DF-RNN's `model.lane_projection`).
//! - [`lane_completion`]: a forecast's least likely modes replaced by the
//!   lane branches it left out (DF-RNN's `model.lane_completion`).
//! - [`mode_ranking`]: a forecast's probabilities re-weighed by where its
//!   modes end (DF-RNN's `model.mode_ranking`).
//! - [`refinement`]: the three, in order, on a predictor's forecasts.
//! - [`python`]: predictors written in Python, in their own process.
//! - [`registry`]: predictors by name, for `--predictor NAME`.
#![warn(missing_docs)]

// The unit tests share `tests/dfrnn_support` with the integration tests,
// which name this crate by its name.
#[cfg(test)]
extern crate self as trafficloop_predictor;

pub mod baselines;
pub mod dfrnn;
pub mod kalman;
pub mod lane_completion;
pub mod lane_projection;
pub mod mode_ranking;
pub mod python;
pub mod refinement;
pub mod registry;

pub use kalman::{KalmanConfig, KalmanError, Smoothed, smooth_states, smooth_track};
pub use registry::{PredictorOptions, RegistryError, UnknownPredictor, by_name, names};
