//! The suite-level files of a run folder (`summary.json`, `summary.md`,
//! the joined tables and the recording), made from its finished runs alone,
//! so that a run, a resumed run and a merge of shards write the same bytes.

use super::suite::FailedRun;
use super::{artifacts, report, summary};
use anyhow::{Context, Result};
use std::path::PathBuf;
use trafficloop_rundir::concat::concat_parquet;
use trafficloop_rundir::scenario::columns::TRACK_ROWS_PER_GROUP;
use trafficloop_rundir::scores::FORECAST_ROWS_PER_GROUP;
use trafficloop_rundir::{RunDir, RunResult, layout};

/// What the suite-level files are made from.
pub struct SuiteOutputs<'a> {
    /// Suite name.
    pub suite: &'a str,
    /// Predictor names, in the order they were named.
    pub predictors: &'a [String],
    /// Finished runs, in suite order.
    pub results: &'a [RunResult],
    /// Failed runs, in suite order.
    pub failed: &'a [FailedRun],
    /// Wall-clock seconds (timing).
    pub wall_s: f64,
    /// Whether to write `recording.rrd`.
    pub rrd: bool,
}

impl SuiteOutputs<'_> {
    /// Writes the suite-level files into `dir`; returns the summary path.
    pub fn write(&self, dir: &RunDir) -> Result<PathBuf> {
        let summary = summary::build(
            self.suite,
            self.predictors,
            self.results,
            self.failed,
            self.wall_s,
        );
        let finished: Vec<PathBuf> = self.results.iter().map(|r| dir.run_path(&r.run)).collect();
        for (table, rows_per_group) in [
            (layout::FORECASTS, FORECAST_ROWS_PER_GROUP),
            (layout::TRACKS, TRACK_ROWS_PER_GROUP),
        ] {
            let inputs: Vec<PathBuf> = finished.iter().map(|d| d.join(table)).collect();
            concat_parquet(&inputs, &dir.root().join(table), rows_per_group)?;
        }
        if self.rrd {
            artifacts::write_suite_recording(dir.root(), &finished)?;
        }
        let snapshots: Vec<(String, String)> = self
            .results
            .iter()
            .filter(|r| dir.run_path(&r.run).join(layout::SNAPSHOT).is_file())
            .map(|r| {
                let png = format!("{}/{}/{}", layout::SCENARIOS_DIR, r.run, layout::SNAPSHOT);
                (r.run.clone(), png)
            })
            .collect();
        let plots = match &summary.sweep {
            Some(sweep) => super::sweep::write_plots(dir.root(), sweep),
            None => Ok(Vec::new()),
        };
        let json = serde_json::to_string_pretty(&summary).context("encoding summary.json")?;
        dir.write_atomic(
            layout::SUMMARY_MD,
            report::render(&summary, &snapshots, &plots).as_bytes(),
        )?;
        dir.write_atomic(layout::SUMMARY_JSON, json.as_bytes())?;
        Ok(dir.root().join(layout::SUMMARY_JSON))
    }
}
