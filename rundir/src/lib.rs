//! trafficloop-rundir: the run folder `trafficloop run` writes and
//! `trafficloop viz`, `--resume` and the Python package read. It owns the
//! layout ([`layout`]: every file name, the same for a suite and its runs),
//! and the reader and writer of every file:
//!
//! - [`folder`]: the folder itself: preparing `--out`, finished runs, and
//!   saving a run atomically (written aside, renamed into place).
//! - [`result`]: `result.json`, a run's exact accumulators and fingerprint.
//! - [`scores`]: `forecasts.parquet`, one row per scored forecast, written
//!   as forecasts are scored.
//! - [`scenario`]: the files a recording is rebuilt from (map, tracks,
//!   modes, events, `scenario.json`), read back bit-exact, and the writers
//!   a run streams its tables with while it goes on (the tracks through a
//!   spill file, `scenario::track_stream`), each holding one row group.
//! - [`log`]: [`ScenarioLog`], a run's data in memory, what recordings and
//!   snapshots are drawn from.
//! - [`concat`](mod@concat): the suite-level tables from the runs' tables.
//! - [`shard`]: splitting a suite over machines, `shard.json`, and the
//!   checks that a set of shard folders is whole before a merge.
#![warn(missing_docs)]

pub mod concat;
mod error;
pub mod folder;
pub mod layout;
pub mod log;
pub mod result;
pub mod scenario;
pub mod scores;
pub mod shard;

pub use error::RunDirError;
pub use folder::RunDir;
pub use log::{EgoPlan, MetricSeries, PredictorForecasts, ScenarioLog, ScoreLabel, SignalSample};
pub use result::{DemandStats, Latency, PredictorResult, RunResult};
pub use scores::{RunKeys, ScoredForecast};
