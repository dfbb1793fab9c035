//! trafficloop-viz: rerun recordings and PNG snapshots of scenario runs.
//!
//! A recording is a pure function of in-memory run data ([`ScenarioLog`]):
//! the runner adds each scenario to a [`RecordingWriter`] for
//! `trafficloop run --rrd`, and `trafficloop viz` calls [`write_recording`]
//! after reading a run directory with [`rundata`], so live and offline
//! recordings hold the same bytes. Entity paths follow [`layout`] (and
//! `viz/README.md`). [`snapshot_png`] draws a top-down picture for reports.
#![warn(missing_docs)]

pub mod data;
mod error;
pub mod layout;
mod recording;
mod rrd;
pub mod rundata;
mod snapshot;
pub mod style;

pub use data::{EgoPlan, MetricSeries, PredictorForecasts, ScenarioLog, ScoreLabel, SignalSample};
pub use error::VizError;
pub use recording::{
    RecordingWriter, arrow_length, encode_scenario, footprint, recording_id, write_recording,
};
pub use rrd::{SIM_TIME_TIMELINE, STEP_TIMELINE};
pub use snapshot::{Snapshot, snapshot_png, snapshot_scenario};

/// Application id of every trafficloop recording (live and offline use the
/// same, so their store ids match).
pub const APP_ID: &str = "trafficloop";
