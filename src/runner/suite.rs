//! Runs every scenario x seed of a suite in parallel, writing each finished
//! run atomically so nothing is lost on Ctrl-C or a crash, and `--resume`
//! picks up where a run stopped.

use super::execute::{RunOutput, execute};
use super::progress::Progress;
use anyhow::{Context, Result};
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use trafficloop_core::{ForecastSetting, Forecaster, RunId, SettingField};
use trafficloop_predictor::registry::{self, PredictorOptions};
use trafficloop_rundir::{PredictorResult, RunDir, RunResult};
use trafficloop_scenarios::spec::fnv1a;
use trafficloop_scenarios::{Backend, RunSpec, ScenarioSpec, Suite};

/// How to run a suite.
pub struct SuiteOptions {
    /// Predictor names.
    pub predictors: Vec<String>,
    /// Options shared by the predictors (checkpoint, ...).
    pub predictor_options: PredictorOptions,
    /// The `python:` predictor flags, for worker processes.
    pub python: crate::cmd::PythonArgs,
    /// Parallel scenario runs.
    pub jobs: usize,
    /// Write a rerun recording per run.
    pub rrd: bool,
}

/// A run that failed, reported in the summary while the suite goes on.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct FailedRun {
    /// Run name.
    pub run: String,
    /// The error, with its causes.
    pub error: String,
}

/// What a suite run produced, in suite order.
pub struct SuiteOutcome {
    /// Finished runs (newly run or resumed from disk), in suite order.
    pub results: Vec<RunResult>,
    /// Failed runs.
    pub failed: Vec<FailedRun>,
    /// Runs skipped because they were already on disk.
    pub resumed: usize,
}

/// One unit of work: a scenario run with the predictors scored in it.
/// Without an ego all predictors share one simulation; with an ego the
/// traffic depends on the ego's plans, so each predictor gets its own.
pub struct Job {
    /// Scenario x seed.
    pub spec: RunSpec,
    /// Predictors of this job.
    pub predictors: Vec<String>,
    /// The run's identity; its folder is `scenarios/{id}/`.
    pub id: RunId,
}

/// Version of what a run folder holds; part of every fingerprint, so a
/// trafficloop that writes runs differently does not resume older ones.
pub const RUN_FORMAT_VERSION: u32 = 2;

impl Job {
    /// Everything that decides this job's results: the scenario spec (not
    /// its file), the seed, the predictor names, and what they load (the
    /// DF-RNN checkpoint's bytes, a `python:` predictor's file).
    pub fn fingerprint(&self, opts: &PredictorOptions) -> Result<String> {
        let mut text = format!(
            "v{RUN_FORMAT_VERSION}|{}|seed {}|",
            self.spec.scenario.fingerprint(),
            self.spec.seed
        );
        for p in &self.predictors {
            text.push_str(p);
            text.push('|');
            if let Some(path) = loaded_file(p, opts) {
                text.push_str(&format!("{:016x}|", file_hash(&path)?));
            }
        }
        Ok(format!("{:016x}", fnv1a(text.as_bytes())))
    }
}

impl Job {
    /// The job's estimated cost, for balancing shards: its simulation's
    /// [`simulation_cost`] x its predictors.
    pub fn cost(&self) -> f64 {
        simulation_cost(&self.spec) * self.predictors.len() as f64
    }
}

/// A run's estimated simulation cost, for balancing shards: simulated
/// steps x (1 + requested agents per hour / 1000). Only its ratios to other
/// runs' costs matter.
pub fn simulation_cost(spec: &RunSpec) -> f64 {
    let s = &spec.scenario;
    let steps = (s.warmup_s + s.duration_s) / s.dt;
    let d = &s.demand;
    let per_hour =
        d.default_per_hour + d.flows.iter().map(|(_, v)| v).sum::<f64>() + d.pedestrians_per_hour;
    steps * (1.0 + per_hour.max(0.0) / 1000.0)
}

/// The fingerprint of a whole suite run: every job's id and fingerprint in
/// suite order, and this trafficloop's version. Shards of one suite share
/// it; anything that changes a result changes it.
pub fn suite_fingerprint(suite: &str, jobs: &[Job], opts: &PredictorOptions) -> Result<String> {
    let mut text = format!("{}|{suite}|", env!("CARGO_PKG_VERSION"));
    for j in jobs {
        text.push_str(&format!("{}={}|", j.id, j.fingerprint(opts)?));
    }
    Ok(format!("{:016x}", fnv1a(text.as_bytes())))
}

/// The FNV-1a hash of a file's bytes, read once per process and path (a
/// suite of many runs names the same checkpoint in every fingerprint).
fn file_hash(path: &std::path::Path) -> Result<u64> {
    static HASHES: std::sync::Mutex<Vec<(std::path::PathBuf, u64)>> =
        std::sync::Mutex::new(Vec::new());
    let mut known = HASHES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, h)) = known.iter().find(|(p, _)| p == path) {
        return Ok(*h);
    }
    let bytes = std::fs::read(path)
        .with_context(|| format!("reading {} (for the run fingerprint)", path.display()))?;
    let h = fnv1a(&bytes);
    known.push((path.to_path_buf(), h));
    Ok(h)
}

/// The file predictor `name` loads, whose content is part of a fingerprint.
fn loaded_file(name: &str, opts: &PredictorOptions) -> Option<std::path::PathBuf> {
    if name == "dfrnn" {
        return opts.checkpoint.clone();
    }
    match trafficloop_predictor::python::spec::PythonSpec::parse(name)
        .ok()?
        .target
    {
        trafficloop_predictor::python::spec::Target::File(f) => Some(f),
        trafficloop_predictor::python::spec::Target::Module(_) => None,
    }
}

/// Refuses to resume into `dir` when a finished run there was made by
/// something else than `jobs` (another suite, seed set, predictor set,
/// checkpoint or trafficloop format), naming the run and what to do.
pub fn check_resumable(jobs: &[Job], dir: &RunDir, opts: &PredictorOptions) -> Result<()> {
    for run in dir.finished_runs() {
        let Some(job) = jobs.iter().find(|j| j.id.to_string() == run) else {
            anyhow::bail!(
                "--resume: {} holds run `{run}`, which this suite, predictor set and shard do not make; resume with the suite, predictors and --shard that wrote it, or use --overwrite or a new --out",
                dir.root().display()
            );
        };
        let Some(Ok(existing)) = dir.load_finished(&run) else {
            continue; // unreadable results are rerun
        };
        let want = job.fingerprint(opts)?;
        if existing.fingerprint != want {
            let why = if existing.fingerprint.is_empty() {
                "was written by an older trafficloop without a run fingerprint".to_string()
            } else {
                format!(
                    "was made by a different scenario spec, seed, predictor set or checkpoint (fingerprint {} here, {want} now)",
                    existing.fingerprint
                )
            };
            anyhow::bail!(
                "--resume: run `{run}` in {} {why}; resume with what made it, or use --overwrite or a new --out",
                dir.root().display()
            );
        }
    }
    Ok(())
}

/// Refuses a scenario whose forecasting setting `predictor` cannot serve,
/// naming the scenario's file, line and field.
pub fn check_setting(predictor: &dyn Forecaster, spec: &ScenarioSpec) -> Result<()> {
    let f = &spec.forecasting;
    let setting = ForecastSetting {
        dt: spec.dt,
        obs_steps: f.obs_steps,
        horizon: f.fut_steps,
        modes: f.modes,
    };
    predictor.check_setting(&setting).map_err(|m| {
        let field = match m.field {
            SettingField::Dt => "dt",
            SettingField::ObsSteps => "forecasting.obs_steps",
            SettingField::Horizon => "forecasting.fut_steps",
            SettingField::Modes => "forecasting.modes",
        };
        anyhow::Error::from(spec.error(field, m.message))
    })
}

/// The jobs of a suite, in suite order.
pub fn jobs(suite: &Suite, predictors: &[String]) -> Vec<Job> {
    let mut out = Vec::new();
    for spec in suite.runs() {
        if spec.scenario.ego.is_some() {
            for p in predictors {
                let id = spec.run_id().for_predictor(file_safe(p));
                out.push(Job {
                    spec: RunSpec {
                        scenario: spec.scenario.clone(),
                        seed: spec.seed,
                    },
                    predictors: vec![p.clone()],
                    id,
                });
            }
        } else {
            out.push(Job {
                id: spec.run_id(),
                spec,
                predictors: predictors.to_vec(),
            });
        }
    }
    out
}

/// `name` as one safe path component: unchanged when it is made of
/// letters, digits, `-`, `_` and `.` (every built-in predictor); else those
/// characters kept, the rest `_`, and a hash of the whole name appended so
/// two names never share a folder (`python:` predictors name files).
pub fn file_safe(name: &str) -> String {
    let ok = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    if !name.is_empty() && name.chars().all(ok) && !name.starts_with('.') {
        return name.to_string();
    }
    let kept: String = name.chars().map(|c| if ok(c) { c } else { '_' }).collect();
    // FNV-1a: stable across runs and platforms.
    let hash = name.bytes().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    });
    let tail: String = kept
        .chars()
        .rev()
        .take(40)
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    format!("{}-{hash:016x}", tail.trim_start_matches('.'))
}

/// Runs `runs` (jobs of `suite`) into `dir`; `done` reports each finished
/// run to the progress display.
pub fn run_suite(
    suite: &Suite,
    runs: &[Job],
    dir: &RunDir,
    opts: &SuiteOptions,
    progress: &Progress,
    cancel: &AtomicBool,
    done: &(dyn Fn(&str) + Sync),
) -> Result<SuiteOutcome> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .context("starting the worker threads")?;
    let outcomes: Vec<(String, Result<(RunResult, bool)>)> = pool.install(|| {
        runs.par_iter()
            .map(|job| {
                let name = job.id.to_string();
                let r = if let Some(existing) = dir.load_finished(&name) {
                    existing.map(|r| (r, true))
                } else if matches!(job.spec.scenario.backend, Backend::Sumo(_)) {
                    super::worker::run_in_worker(suite, job, dir, opts).map(|r| (r, false))
                } else {
                    run_one(job, dir, opts, progress, cancel).map(|r| (r, false))
                };
                done(&name);
                (name, r)
            })
            .collect()
    });
    let mut results = Vec::new();
    let mut failed = Vec::new();
    let mut resumed = 0;
    for (run, r) in outcomes {
        match r {
            Ok((res, was_resumed)) => {
                resumed += usize::from(was_resumed);
                results.push(res);
            }
            Err(e) => failed.push(FailedRun {
                run,
                error: format!("{e:#}"),
            }),
        }
    }
    Ok(SuiteOutcome {
        results,
        failed,
        resumed,
    })
}

/// Runs one job in this process and saves its run directory.
pub fn run_one(
    job: &Job,
    dir: &RunDir,
    opts: &SuiteOptions,
    progress: &Progress,
    cancel: &AtomicBool,
) -> Result<RunResult> {
    let t0 = Instant::now();
    let sc = job
        .spec
        .instantiate()
        .with_context(|| format!("preparing run `{}`", job.id))?;
    let mut predictors = job
        .predictors
        .iter()
        .map(|n| registry::by_name(n, &opts.predictor_options).map_err(anyhow::Error::from))
        .collect::<Result<Vec<_>>>()?;
    let names: Vec<String> = job.predictors.clone();
    let partial = dir.begin(&job.id.to_string())?;
    // A panic inside a backend or predictor fails this run only (and the
    // partial folder goes with it).
    let out: RunOutput = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        execute(
            &sc,
            &job.id,
            (&mut predictors, &names),
            partial.path(),
            progress,
            cancel,
        )
    }))
    .map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "unknown panic".into());
        anyhow::anyhow!("panicked: {msg}")
    })??;
    let result = RunResult {
        run: job.id.to_string(),
        scenario: sc.name.clone(),
        seed: sc.seed,
        backend: sc.backend.name().to_string(),
        sim_steps: out.sim_steps,
        agent_steps: out.agent_steps,
        wall_s: t0.elapsed().as_secs_f64(),
        predictors: names
            .iter()
            .zip(out.accumulators)
            .zip(&out.latency)
            .zip(out.stability)
            .map(
                |(((name, accumulator), latency), stability)| PredictorResult {
                    name: name.clone(),
                    accumulator,
                    latency: *latency,
                    stability,
                },
            )
            .collect(),
        has_ego: sc.traffic.ego.is_some(),
        closed_loop: out.closed_loop.clone(),
        fingerprint: job.fingerprint(&opts.predictor_options)?,
        sweep: job.spec.scenario.sweep.clone(),
        demand: super::demand::of_run(&sc, &out.map, &out.events, out.ego, out.sim_steps),
    };
    partial.finish(&result)?;
    Ok(result)
}
