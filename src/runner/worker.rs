//! Worker processes for SUMO runs. libsumo holds one simulation per
//! process and is not thread-safe, so the runner gives every SUMO run its
//! own process of this same binary (`trafficloop worker`, hidden): the
//! worker runs that one job exactly as the in-process path would and saves
//! its run directory; the parent then reads the finished run back as
//! `--resume` does. A worker that fails (a SUMO error, a crash) fails that
//! run only, with the worker's error in the summary.

use super::suite::{Job, SuiteOptions};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use trafficloop_rundir::{RunDir, RunResult};
use trafficloop_scenarios::Suite;

/// Arguments of the hidden `trafficloop worker` subcommand.
#[derive(clap::Args, Debug)]
pub struct WorkerArgs {
    /// Suite file the job comes from.
    #[arg(long)]
    pub suite: PathBuf,
    /// Job (run directory) name within the suite.
    #[arg(long)]
    pub job: String,
    /// Output directory of the parent run (already prepared).
    #[arg(long)]
    pub out: PathBuf,
    /// The parent's predictor list (it decides the suite's job list).
    #[arg(long, value_delimiter = ',')]
    pub predictors: Vec<String>,
    /// DF-RNN checkpoint.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// How `python:` predictors run.
    #[command(flatten)]
    pub python: crate::cmd::PythonArgs,
}

/// Runs one job in a worker process and returns its result.
pub fn run_in_worker(
    suite: &Suite,
    job: &Job,
    dir: &RunDir,
    opts: &SuiteOptions,
) -> Result<RunResult> {
    let exe = std::env::current_exe().context("finding the trafficloop binary for a worker")?;
    let mut cmd = Command::new(exe);
    cmd.arg("worker")
        .arg("--suite")
        .arg(&suite.path)
        .arg("--job")
        .arg(job.id.to_string())
        .arg("--out")
        .arg(dir.root())
        .arg("--predictors")
        .arg(opts.predictors.join(","));
    if let Some(c) = &opts.predictor_options.checkpoint {
        cmd.arg("--checkpoint").arg(c);
    }
    cmd.args(opts.python.to_args());
    let out = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .with_context(|| format!("starting the worker process of run `{}`", job.id))?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = stderr.lines().collect();
        let tail = &lines[lines.len().saturating_sub(8)..];
        bail!(
            "worker process of run `{}` failed ({}): {}",
            job.id,
            out.status,
            tail.join("\n").trim()
        );
    }
    dir.load_finished(&job.id.to_string()).with_context(|| {
        format!(
            "the worker process of run `{}` exited without saving the run",
            job.id
        )
    })?
}

/// The worker side: runs the named job of the suite into `--out`.
pub fn main(args: WorkerArgs) -> Result<()> {
    let suite = trafficloop_scenarios::load_suite(&args.suite)?;
    let jobs = super::suite::jobs(&suite, &args.predictors);
    let Some(job) = jobs.iter().find(|j| j.id.to_string() == args.job) else {
        bail!("suite {} has no run `{}`", args.suite.display(), args.job);
    };
    let opts = SuiteOptions {
        predictor_options: crate::cmd::predictor_options(
            args.checkpoint,
            &job.predictors,
            &args.python,
        )?,
        python: args.python,
        predictors: args.predictors,
        jobs: 1,
        rrd: false,
    };
    let dir = RunDir::open(&args.out)?;
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = cancel.clone();
        let _ = ctrlc::set_handler(move || cancel.store(true, Ordering::SeqCst));
    }
    let progress = super::progress::Progress::default();
    super::suite::run_one(job, &dir, &opts, &progress, &cancel)?;
    Ok(())
}
