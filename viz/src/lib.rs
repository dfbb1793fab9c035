//! trafficloop-viz: rerun recordings and PNG snapshots of scenario runs.
//!
//! A recording is a pure function of in-memory run data ([`ScenarioLog`]):
//! the runner adds each scenario to a [`RecordingWriter`] for
//! `trafficloop run --rrd`, and `trafficloop viz` calls [`write_recording`]
//! after reading a run folder with `trafficloop_rundir::scenario`, so live and offline
//! recordings hold the same bytes. Entity paths follow [`layout`] (and
//! `viz/README.md`). [`snapshot_png`] draws a top-down picture for reports.
#![warn(missing_docs)]

mod error;
pub mod layout;
mod recording;
mod rrd;
mod snapshot;
pub mod style;

pub use error::VizError;
pub use recording::{
    RecordingWriter, arrow_length, encode_scenario, footprint, recording_id, write_recording,
};
pub use rrd::{SIM_TIME_TIMELINE, STEP_TIMELINE};
mod annotate;
pub use snapshot::{Snapshot, snapshot_png, snapshot_scenario};
pub use trafficloop_rundir::log::{
    EgoPlan, MetricSeries, PredictorForecasts, ScenarioLog, ScoreLabel, SignalSample,
};

/// Application id of every trafficloop recording (live and offline use the
/// same, so their store ids match).
pub const APP_ID: &str = "trafficloop";
