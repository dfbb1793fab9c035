//! `trafficloop run`: run a suite with one or more predictors.

use crate::runner::{self, RunRequest, SuiteOptions};
use std::path::PathBuf;
use trafficloop_predictor::registry;
use trafficloop_rundir::shard::Shard;

/// The predictors `trafficloop run` scores when none is named: DF-RNN with
/// the shipped checkpoint, and the lane-following baseline beside it for
/// reference.
pub const DEFAULT_PREDICTORS: [&str; 2] = ["dfrnn", "lane-follow"];

/// Arguments of `trafficloop run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Suite file (default: the smoke suite shipped in scenarios/suites/).
    pub suite: Option<PathBuf>,
    /// Predictors to score, comma-separated (see `--list-predictors`, and
    /// `python:FILE.py:Class` or `python:package.module:Class?key=value`
    /// for your own, python/README.md; default: dfrnn with the shipped
    /// checkpoint, and lane-follow).
    #[arg(long, short = 'p', value_delimiter = ',')]
    pub predictor: Vec<String>,
    /// DF-RNN checkpoint (default: the one shipped under models/).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// How `python:` predictors run.
    #[command(flatten)]
    pub python: super::PythonArgs,
    /// Output directory (default: `runs/<suite name>`).
    #[arg(long, short = 'o')]
    pub out: Option<PathBuf>,
    /// Also write `<out>/recording.rrd` for the rerun viewer.
    #[arg(long)]
    pub rrd: bool,
    /// Scenario runs in parallel (default: the number of cores).
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
    /// Run only shard I of N (0-based) of the suite's runs, `I/N`, or
    /// `auto` to read it from the scheduler's environment
    /// (TRAFFICLOOP_SHARD, SLURM_ARRAY_TASK_ID + SLURM_ARRAY_TASK_COUNT,
    /// JOB_COMPLETION_INDEX + TRAFFICLOOP_SHARD_COUNT); join the shard
    /// folders with `trafficloop merge` (docs/scaling.md).
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<String>,
    /// Finish an interrupted run in --out, skipping its finished scenarios.
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
    /// Replace an existing output directory.
    #[arg(long)]
    pub overwrite: bool,
    /// No progress display.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Print the known predictor names and exit.
    #[arg(long)]
    pub list_predictors: bool,
}

/// Runs the subcommand.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    if args.list_predictors {
        for n in registry::names() {
            println!("{n}");
        }
        return Ok(());
    }
    let shard = args.shard.as_deref().map(Shard::from_arg).transpose()?;
    let suite = match args.suite {
        Some(s) => s,
        None => crate::shipped::path(crate::shipped::DEFAULT_SUITE)?,
    };
    let predictors = if args.predictor.is_empty() {
        DEFAULT_PREDICTORS.map(String::from).to_vec()
    } else {
        args.predictor
    };
    let out = match args.out {
        Some(o) => o,
        None => {
            let stem = suite
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "suite".into());
            PathBuf::from("runs").join(stem)
        }
    };
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let options = SuiteOptions {
        predictor_options: super::predictor_options(args.checkpoint, &predictors, &args.python)?,
        python: args.python,
        predictors,
        jobs,
        rrd: args.rrd,
    };
    let summary = runner::run(RunRequest {
        suite,
        out,
        options,
        shard,
        resume: args.resume,
        overwrite: args.overwrite,
        quiet: args.quiet,
    })?;
    if !args.quiet {
        println!("{}", summary.display());
    }
    Ok(())
}
