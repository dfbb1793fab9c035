//! The suite runner: suite -> simulation -> predictors -> metrics -> outputs.

mod artifacts;
pub mod backend;
mod closed_loop;
mod demand;
mod ego;
pub mod execute;
mod forecast_files;
pub mod merge;
mod observers;
mod outputs;
pub mod progress;
mod report;
pub mod scenes;
mod stability;
pub mod suite;
pub mod summary;
pub mod sweep;
pub mod worker;

use anyhow::Result;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use trafficloop_rundir::RunDir;
use trafficloop_rundir::shard::Shard;

pub use suite::SuiteOptions;

/// Everything `trafficloop run` was asked to do.
pub struct RunRequest {
    /// Suite file.
    pub suite: PathBuf,
    /// Output directory.
    pub out: PathBuf,
    /// How to run it.
    pub options: SuiteOptions,
    /// Only this shard of the suite's runs (`--shard I/N`).
    pub shard: Option<Shard>,
    /// Skip runs already finished in `out`.
    pub resume: bool,
    /// Replace an existing output directory.
    pub overwrite: bool,
    /// No progress display.
    pub quiet: bool,
}

/// Runs a suite (or one shard of it) and writes every output; returns the
/// summary path.
pub fn run(req: RunRequest) -> Result<PathBuf> {
    let started = Instant::now();
    let suite = trafficloop_scenarios::load_suite(&req.suite)?;
    backend::note_sumocfgs(&suite.scenarios);
    // Unknown predictor names, and predictors that cannot serve a scenario's
    // forecasting setting, fail before anything is simulated or written.
    for name in &req.options.predictors {
        let p = trafficloop_predictor::registry::by_name(name, &req.options.predictor_options)?;
        for spec in &suite.scenarios {
            suite::check_setting(p.as_ref(), spec)?;
        }
    }
    let all = suite::jobs(&suite, &req.options.predictors);
    let plan = req
        .shard
        .map(|s| merge::Plan::new(&suite, &all, s, &req.options))
        .transpose()?;
    let runs = match &plan {
        Some(plan) => plan.jobs_of_shard(all),
        None => all,
    };
    let dir = RunDir::prepare(&req.out, req.resume, req.overwrite)?;
    dir.clean_partial();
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
        suite::run_suite(
            &suite,
            &runs,
            &dir,
            &req.options,
            &counters,
            &cancel,
            &|_| display.finished_one(),
        )
    })?;
    if cancel.load(Ordering::SeqCst) {
        anyhow::bail!(
            "interrupted: {} of {} scenario runs are finished and saved in {}; run the same command with --resume to finish",
            dir.finished_runs().len(),
            runs.len(),
            dir.root().display()
        );
    }
    let outputs = outputs::SuiteOutputs {
        suite: &suite.name,
        predictors: &req.options.predictors,
        results: &outcome.results,
        failed: &outcome.failed,
        wall_s: started.elapsed().as_secs_f64(),
        rrd: req.options.rrd,
    };
    let path = outputs.write(&dir)?;
    if let Some(plan) = plan {
        plan.write_manifest(&dir, &suite, &req.options, &outcome, started)?;
    }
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
