//! Every file name of a run folder, in one place. A suite folder and each of
//! its scenario runs use the same name for the same table: a suite's
//! `forecasts.parquet` is its runs' `forecasts.parquet` one after another,
//! and likewise `tracks.parquet`.
//!
//! ```text
//! <out>/
//!   summary.json        the suite's metrics (README, Outputs)
//!   summary.md          the same as tables, for people
//!   forecasts.parquet   one row per scored forecast: every run's, in run order
//!   tracks.parquet      every simulated agent state: every run's, in run order
//!   recording.rrd       with --rrd: one rerun recording per run
//!   scenarios/<run>/    one finished run (<run> is a `RunId`)
//!     result.json       exact accumulators and the fingerprint, for --resume
//!     forecasts.parquet the run's scored forecasts
//!     tracks.parquet    the run's agent states
//!     modes.parquet     every point of every forecast mode, for recordings
//!     map.json          the map (`MapSpec`)
//!     events.json       the backend's events
//!     scenario.json     what a recording needs besides (`ScenarioMeta`)
//!     snapshot.png      a picture of the run's last step
//! ```

/// The folder of finished scenario runs, inside a suite folder.
pub const SCENARIOS_DIR: &str = "scenarios";
/// The suite's machine-readable summary.
pub const SUMMARY_JSON: &str = "summary.json";
/// The suite's summary as markdown tables.
pub const SUMMARY_MD: &str = "summary.md";
/// Scored forecasts, one row each (suite and run).
pub const FORECASTS: &str = "forecasts.parquet";
/// Agent states, one row each (suite and run).
pub const TRACKS: &str = "tracks.parquet";
/// The suite's rerun recording (`--rrd`).
pub const RECORDING: &str = "recording.rrd";
/// A run's exact accumulators and fingerprint.
pub const RESULT: &str = "result.json";
/// A run's forecasts point by point, as recordings draw them.
pub const MODES: &str = "modes.parquet";
/// A run's map.
pub const MAP: &str = "map.json";
/// A run's backend events.
pub const EVENTS: &str = "events.json";
/// A run's recording metadata.
pub const SCENARIO: &str = "scenario.json";
/// A run's PNG snapshot.
pub const SNAPSHOT: &str = "snapshot.png";
/// A run's tracks on their way to `tracks.parquet`, while the run goes on
/// (`scenario::track_stream`); gone once it has ended.
pub const TRACKS_SPILL: &str = ".tracks.spill";
