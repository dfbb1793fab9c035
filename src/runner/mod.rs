//! The suite runner: suite -> simulation -> predictors -> metrics -> outputs.

mod artifacts;
pub mod backend;
mod closed_loop;
mod ego;
pub mod execute;
mod observers;
pub mod progress;
mod report;
pub mod scenes;
pub mod suite;
pub mod summary;
pub mod worker;

use anyhow::{Context, Result};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use trafficloop_rundir::concat::concat_parquet;
use trafficloop_rundir::{RunDir, layout};

pub use suite::SuiteOptions;

/// Everything `trafficloop run` was asked to do.
pub struct RunRequest {
    /// Suite file.
    pub suite: PathBuf,
    /// Output directory.
    pub out: PathBuf,
    /// How to run it.
    pub options: SuiteOptions,
    /// Skip runs already finished in `out`.
    pub resume: bool,
    /// Replace an existing output directory.
    pub overwrite: bool,
    /// No progress display.
    pub quiet: bool,
}

/// Runs a suite and writes every output; returns the summary path.
pub fn run(req: RunRequest) -> Result<PathBuf> {
    let started = Instant::now();
    let suite = trafficloop_scenarios::load_suite(&req.suite)?;
    // Unknown predictor names fail before anything is simulated or written.
    for name in &req.options.predictors {
        trafficloop_predictor::registry::by_name(name, &req.options.predictor_options)?;
    }
    let dir = RunDir::prepare(&req.out, req.resume, req.overwrite)?;
    dir.clean_partial();
    let runs = suite::jobs(&suite, &req.options.predictors);
    if req.resume {
        suite::check_resumable(&runs, &dir, &req.options.predictor_options)?;
    }
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = cancel.clone();
        // A second handler cannot be installed in the same process (tests
        // call `run` once per process); ignore that case.
        let _ = ctrlc::set_handler(move || cancel.store(true, Ordering::SeqCst));
    }
    let display = progress::Display::new(runs.len(), req.quiet);
    let counters = progress::Progress::default();
    let outcome = display.watch(&counters, || {
        suite::run_suite(&suite, &dir, &req.options, &counters, &cancel, &|_| {
            display.finished_one()
        })
    })?;
    if cancel.load(Ordering::SeqCst) {
        anyhow::bail!(
            "interrupted: {} of {} scenario runs are finished and saved in {}; run the same command with --resume to finish",
            dir.finished_runs().len(),
            runs.len(),
            dir.root().display()
        );
    }
    let summary = summary::build(
        &suite.name,
        &req.options.predictors,
        &outcome.results,
        &outcome.failed,
        started.elapsed().as_secs_f64(),
    );
    let finished: Vec<String> = outcome.results.iter().map(|r| r.run.clone()).collect();
    concat_parquet(
        &finished
            .iter()
            .map(|r| dir.run_path(r).join(layout::FORECASTS))
            .collect::<Vec<_>>(),
        &dir.root().join(layout::FORECASTS),
    )?;
    concat_parquet(
        &finished
            .iter()
            .map(|r| dir.run_path(r).join(layout::TRACKS))
            .collect::<Vec<_>>(),
        &dir.root().join(layout::TRACKS),
    )?;
    if req.options.rrd {
        let dirs: Vec<PathBuf> = finished.iter().map(|r| dir.run_path(r)).collect();
        artifacts::write_suite_recording(dir.root(), &dirs)?;
    }
    let snapshots: Vec<(String, String)> = finished
        .iter()
        .filter(|r| dir.run_path(r).join(layout::SNAPSHOT).is_file())
        .map(|r| {
            (
                r.clone(),
                format!("{}/{r}/{}", layout::SCENARIOS_DIR, layout::SNAPSHOT),
            )
        })
        .collect();
    let json = serde_json::to_string_pretty(&summary).context("encoding summary.json")?;
    dir.write_atomic(
        layout::SUMMARY_MD,
        report::render(&summary, &snapshots).as_bytes(),
    )?;
    dir.write_atomic(layout::SUMMARY_JSON, json.as_bytes())?;
    let path = dir.root().join(layout::SUMMARY_JSON);
    if !req.quiet {
        eprintln!(
            "trafficloop: {} scenario runs ({} resumed, {} failed) -> {}",
            outcome.results.len(),
            outcome.resumed,
            outcome.failed.len(),
            dir.root().display()
        );
    }
    if !outcome.failed.is_empty() {
        anyhow::bail!(
            "{} of {} scenario runs failed (listed in {}); the others are saved",
            outcome.failed.len(),
            runs.len(),
            path.display()
        );
    }
    Ok(path)
}
