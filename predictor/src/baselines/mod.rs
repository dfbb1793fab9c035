//! Baseline predictors, all implementing [`trafficloop_core::Forecaster`]:
//! constant velocity (`cv`), constant velocity with K heading/speed samples
//! (`cv-samples`), lane following along every reachable branch
//! (`lane-follow`), the ground-truth oracle (`oracle`) and a standing-still
//! predictor (`stationary`) that the closed-loop tests use as a bad planner input.

mod cv;
mod cv_samples;
pub mod history;
mod lane_follow;
mod oracle;
mod stationary;

pub use cv::ConstantVelocity;
pub use cv_samples::{CvSamples, SampleSpread, sample_pattern};
pub use lane_follow::{
    LaneFollow, LaneFollowConfig, LanePath, ROAD_BRAKING_MPS2, ROAD_SPEED_MARGIN, Stretch, along,
    lane_kinds,
};
pub use oracle::Oracle;
pub use stationary::Stationary;
