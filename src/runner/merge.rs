//! Sharded suites: the split of a suite's runs over `--shard I/N`, the
//! `shard.json` a shard writes, and `trafficloop merge`, which joins the
//! shard folders into the folder a single machine would have written.
//!
//! A merge needs no suite file and re-simulates nothing: every suite-level
//! file is made from the finished run folders alone (see `outputs`), and
//! each shard's manifest lists every run of the suite with its shard, so a
//! missing, doubled or foreign shard is found before anything is written.

use super::suite::{self, FailedRun, Job, SuiteOptions, SuiteOutcome};
use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;
use trafficloop_rundir::shard::{self, Shard, ShardManifest};
use trafficloop_rundir::{RunDir, RunResult};
use trafficloop_scenarios::Suite;

/// The `kind` of a suite shard's manifest.
pub const KIND: &str = "suite";

/// What a merge needs from a suite shard besides its runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SuiteShard {
    /// Predictor names, in the order they were named.
    pub predictors: Vec<String>,
    /// Whether the shard was run with `--rrd`.
    pub rrd: bool,
    /// The shard's failed runs, in suite order.
    pub failed: Vec<FailedRun>,
}

/// One shard of a suite: its share of the jobs, and the manifest it
/// writes when finished. The split and the fingerprint are computed once,
/// from every job of the suite.
pub struct Plan {
    shard: Shard,
    split: Vec<usize>,
    units: Vec<String>,
    fingerprint: String,
}

impl Plan {
    /// The plan of `shard` for `all` the suite's jobs (in suite order),
    /// balanced by [`Job::cost`].
    pub fn new(suite: &Suite, all: &[Job], shard: Shard, opts: &SuiteOptions) -> Result<Plan> {
        let costs: Vec<f64> = all.iter().map(Job::cost).collect();
        Ok(Plan {
            shard,
            split: shard::assign(&costs, shard.count),
            units: all.iter().map(|j| j.id.to_string()).collect(),
            fingerprint: suite::suite_fingerprint(&suite.name, all, &opts.predictor_options)?,
        })
    }

    /// This shard's jobs of `all` (the same list `new` saw), in suite order.
    pub fn jobs_of_shard(&self, all: Vec<Job>) -> Vec<Job> {
        all.into_iter()
            .zip(&self.split)
            .filter(|(_, s)| **s == self.shard.index)
            .map(|(j, _)| j)
            .collect()
    }

    /// Writes `shard.json` into the finished shard folder `dir`.
    pub fn write_manifest(
        self,
        dir: &RunDir,
        suite: &Suite,
        opts: &SuiteOptions,
        outcome: &SuiteOutcome,
        started: Instant,
    ) -> Result<()> {
        ShardManifest {
            version: shard::MANIFEST_VERSION,
            kind: KIND.into(),
            trafficloop: env!("CARGO_PKG_VERSION").into(),
            suite: suite.name.clone(),
            fingerprint: self.fingerprint,
            shard: self.shard,
            split: self.split,
            units: self.units,
            wall_s: started.elapsed().as_secs_f64(),
            detail: SuiteShard {
                predictors: opts.predictors.clone(),
                rrd: opts.rrd,
                failed: outcome.failed.clone(),
            },
        }
        .write(dir.root())
    }
}

/// Everything `trafficloop merge` was asked to do.
pub struct MergeRequest {
    /// The merged folder.
    pub out: PathBuf,
    /// The shard folders, in any order.
    pub shards: Vec<PathBuf>,
    /// Replace merged results already in `out`.
    pub overwrite: bool,
    /// No progress display.
    pub quiet: bool,
}

/// A shard folder, checked, with what it holds.
struct ReadShard {
    dir: RunDir,
    manifest: ShardManifest<SuiteShard>,
}

/// Merges suite shards into `req.out`; returns the summary path. Fails,
/// writing nothing, when the set is not whole or a shard is unfinished.
pub fn merge_suite(req: &MergeRequest) -> Result<PathBuf> {
    let started = Instant::now();
    let shards = read_set(&req.shards)?;
    let first = &shards[0].manifest;
    let rrd = first.detail.rrd;
    if let Some(s) = shards.iter().find(|s| s.manifest.detail.rrd != rrd) {
        let with = |r: bool| if r { "with" } else { "without" };
        bail!(
            "{} was run {} --rrd and {} {} it: the merged folder would lack a recording; rerun the shards the same way (a shard's runs are kept with --resume)",
            s.dir.root().display(),
            with(s.manifest.detail.rrd),
            shards[0].dir.root().display(),
            with(rrd)
        );
    }
    let (results, failed) = gather(&shards)?;
    let out = prepare_out(&req.out, &req.shards, req.overwrite)?;
    let bar = crate::cmd::bar(results.len() as u64, "runs copied", req.quiet);
    for (result, from) in &results {
        out.adopt(&result.run, from)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    let results: Vec<RunResult> = results.into_iter().map(|(r, _)| r).collect();
    let wall_s: f64 = shards.iter().map(|s| s.manifest.wall_s).sum();
    let outputs = super::outputs::SuiteOutputs {
        suite: &first.suite,
        predictors: &first.detail.predictors,
        results: &results,
        failed: &failed,
        wall_s,
        rrd,
    };
    let path = outputs.write(&out)?;
    if !req.quiet {
        eprintln!(
            "trafficloop merge: {} shards, {} scenario runs ({} failed) in {:.1} s -> {}",
            shards.len(),
            results.len(),
            failed.len(),
            started.elapsed().as_secs_f64(),
            out.root().display()
        );
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} scenario runs failed in their shards (listed in {}); rerun those shards with --resume, then merge again",
            failed.len(),
            first.units.len(),
            path.display()
        );
    }
    Ok(path)
}

/// Reads and checks the shard folders; ordered by shard index.
fn read_set(dirs: &[PathBuf]) -> Result<Vec<ReadShard>> {
    let mut read = Vec::new();
    for d in dirs {
        read.push((d.clone(), ShardManifest::<SuiteShard>::read(d, KIND)?));
    }
    let set = shard::check_set(read)?;
    set.into_iter()
        .map(|(d, manifest)| {
            Ok(ReadShard {
                dir: RunDir::open(&d)?,
                manifest,
            })
        })
        .collect()
}

/// The finished runs with their folders, and the failed ones.
type Gathered = (Vec<(RunResult, PathBuf)>, Vec<FailedRun>);

/// Every run of the suite in suite order: finished ones with the folder
/// they are in, and the failed ones. A run its shard neither finished nor
/// reported failed is an error naming the shard.
fn gather(shards: &[ReadShard]) -> Result<Gathered> {
    let m = &shards[0].manifest;
    let (mut results, mut failed) = (Vec::new(), Vec::new());
    for (run, &index) in m.units.iter().zip(&m.split) {
        let s = &shards[index];
        if let Some(f) = s.manifest.detail.failed.iter().find(|f| &f.run == run) {
            failed.push(f.clone());
            continue;
        }
        let result = match s.dir.load_finished(run) {
            Some(r) => r?,
            None => bail!(
                "{} (shard {}) lacks run `{run}`: the shard was changed after it finished; rerun it with --shard {} --resume",
                s.dir.root().display(),
                s.manifest.shard,
                s.manifest.shard
            ),
        };
        results.push((result, s.dir.run_path(run)));
    }
    Ok((results, failed))
}

/// Opens the merged folder: refuses one that already holds merged results
/// (unless `overwrite`, which clears them and keeps anything else, such as
/// the shard folders inside it) and one that is itself a shard.
fn prepare_out(out: &Path, shards: &[PathBuf], overwrite: bool) -> Result<RunDir> {
    for s in shards {
        if same_path(s, out) {
            bail!(
                "merge OUT {} is also a shard folder; merge into another folder (the shards may sit inside it, e.g. OUT/shards/)",
                out.display()
            );
        }
    }
    let held = RunDir::open(out).is_ok_and(|d| !d.finished_runs().is_empty());
    if held && !overwrite {
        bail!(
            "{} already holds merged results; pass --overwrite to replace them, or merge into another folder",
            out.display()
        );
    }
    let dir = RunDir::prepare(out, true, false)?;
    dir.clear_results()?;
    Ok(dir)
}

fn same_path(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// `trafficloop merge`: suite shards or dataset shards, by their manifests.
pub fn merge(req: MergeRequest) -> Result<PathBuf> {
    let Some(first) = req.shards.first() else {
        bail!("merge needs shard folders: trafficloop merge OUT SHARD_DIR...");
    };
    let kind = shard::kind_of(first)?;
    if kind == crate::cmd::dataset_shards::SHARD_KIND {
        return crate::cmd::dataset_shards::merge_datasets(&req);
    }
    merge_suite(&req)
}
