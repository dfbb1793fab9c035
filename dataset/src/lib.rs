//! trafficloop-dataset: cutting forecasting scenes from simulation tracks,
//! and reading/writing them as Argoverse 2 (parquet + map JSON), Argoverse 1
//! (CSV) and native training shards, with a dataset report.
//!
//! - [`extract`]: scenes from recorded tracks (focal/scored selection rule).
//! - [`av2`], [`av1`], [`native`]: the formats, each with writer and reader.
//! - [`mod@load`]: a whole folder of any format, with `skip_bad`.
//! - [`parquet_input`]: bounded, panic-free reading of untrusted parquet.
//! - [`DatasetWriter`]: scenes into `<root>/<split>/` in a format.
//! - [`split`]: the train/val/test rule (by simulation seed).
//! - [`report`]: `summary.md` and PNG histograms.
#![warn(missing_docs)]

pub mod atomic;
pub mod av1;
pub mod av2;
pub mod error;
pub mod extract;
pub mod format;
pub mod load;
pub mod motion;
pub mod native;
pub mod parquet_input;
pub mod plot;
pub mod report;
pub mod scene_record;
pub mod split;
pub mod synthetic;
mod writer;

pub use error::DatasetError;
pub use extract::{ExtractConfig, FocalRule, extract_scenes};
pub use format::Format;
pub use load::{LoadOptions, Loaded, Skipped, load};
pub use report::DatasetStats;
pub use split::Split;
pub use trafficloop_core::Window;
pub use writer::{DEFAULT_SHARD_SIZE, DatasetWriter};
