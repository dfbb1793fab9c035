//! Datasets generated in shards (`generate --shard I/N`) and their merge.
//!
//! A shard folder is a dataset of its runs plus `shard.json`, which lists
//! every run of the suite with its shard and, for this shard's runs, how
//! many scenes each gave and their stats. The merge puts the scenes of all
//! runs in suite order into one dataset: Argoverse files are copied as they
//! are (one file or folder per scene), native shards are read back (exactly)
//! and re-packed, so the merged dataset equals one generated at once.

use super::generate::{GenerateArgs, ReportNotes, RunScenes, check_out_dir, no_scene_message};
use crate::runner::merge::MergeRequest;
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use trafficloop_core::Scene;
use trafficloop_dataset::{DatasetWriter, Format, Split, Window, native};
use trafficloop_rundir::folder::link_tree;
use trafficloop_rundir::shard::{self, Shard, ShardManifest};
use trafficloop_scenarios::spec::fnv1a;
use trafficloop_scenarios::{RunSpec, Suite};

/// The `kind` of a dataset shard's manifest.
pub const SHARD_KIND: &str = "dataset";

/// What a merge needs from a dataset shard besides its files.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DatasetShard {
    /// The suite file as given to `generate` (for the report's notes).
    pub suite_arg: String,
    /// Output format (`av2`, `av1`, `native`).
    pub format: String,
    /// Window name (`av1`, `av2`).
    pub window: String,
    /// Focal rule name (`interest`, `moving`); shards written before the
    /// rule was a choice used `interest`.
    #[serde(default = "interest")]
    pub focal: String,
    /// Scenes per native shard file.
    pub shard_size: usize,
    /// This shard's runs, in suite order.
    pub runs: Vec<RunScenes>,
}

/// The split of a suite's runs for one `generate --shard`.
pub struct Plan {
    shard: Shard,
    units: Vec<String>,
    split: Vec<usize>,
    fingerprint: String,
    suite: String,
    suite_arg: String,
    format: String,
    window: String,
    focal: String,
    shard_size: usize,
}

fn interest() -> String {
    "interest".into()
}

impl Plan {
    /// The plan of shard `shard` of `runs` (the suite's, in order).
    pub fn new(
        suite: &Suite,
        runs: &[RunSpec],
        args: &GenerateArgs,
        window: &str,
        shard: Shard,
    ) -> Plan {
        let costs: Vec<f64> = runs
            .iter()
            .map(crate::runner::suite::simulation_cost)
            .collect();
        let shard_size = args.shard_size.max(1);
        let mut text = format!(
            "{}|{}|{}|{window}|{}|{shard_size}|",
            env!("CARGO_PKG_VERSION"),
            suite.name,
            args.format,
            args.focal
        );
        for r in runs {
            text.push_str(&format!("{}={}|", r.run_id(), r.scenario.fingerprint()));
        }
        Plan {
            shard,
            units: runs.iter().map(|r| r.run_id().to_string()).collect(),
            split: shard::assign(&costs, shard.count),
            fingerprint: format!("{:016x}", fnv1a(text.as_bytes())),
            suite: suite.name.clone(),
            suite_arg: args.suite.display().to_string(),
            format: args.format.clone(),
            window: window.to_string(),
            focal: args.focal.clone(),
            shard_size,
        }
    }

    /// This shard.
    pub fn shard(&self) -> Shard {
        self.shard
    }

    /// The runs of this shard, in suite order.
    pub fn runs_of_shard(&self, runs: &[RunSpec]) -> Vec<RunSpec> {
        runs.iter()
            .zip(&self.split)
            .filter(|(_, s)| **s == self.shard.index)
            .map(|(r, _)| r.clone())
            .collect()
    }

    /// Writes `shard.json` into the finished shard folder `out`.
    pub fn write_manifest(self, out: &Path, runs: &[RunScenes], wall_s: f64) -> Result<()> {
        ShardManifest {
            version: shard::MANIFEST_VERSION,
            kind: SHARD_KIND.into(),
            trafficloop: env!("CARGO_PKG_VERSION").into(),
            suite: self.suite,
            fingerprint: self.fingerprint,
            shard: self.shard,
            units: self.units,
            split: self.split,
            wall_s,
            detail: DatasetShard {
                suite_arg: self.suite_arg,
                format: self.format,
                window: self.window,
                focal: self.focal,
                shard_size: self.shard_size,
                runs: runs.to_vec(),
            },
        }
        .write(out)
    }
}

/// Merges dataset shards into `req.out` (which must be empty or absent).
pub fn merge_datasets(req: &MergeRequest) -> Result<PathBuf> {
    let mut read = Vec::new();
    for d in &req.shards {
        read.push((
            d.clone(),
            ShardManifest::<DatasetShard>::read(d, SHARD_KIND)?,
        ));
    }
    let shards = shard::check_set(read)?;
    let first = &shards[0].1;
    let d = &first.detail;
    let format = Format::parse(&d.format)
        .with_context(|| format!("{}: unknown format `{}`", shards[0].0.display(), d.format))?;
    let window = Window::parse(&d.window)
        .with_context(|| format!("{}: unknown window `{}`", shards[0].0.display(), d.window))?;
    let runs = runs_in_suite_order(&shards)?;
    if req.overwrite && req.out.exists() {
        bail!(
            "merge --overwrite is for suite folders; a dataset merges into an empty or new folder (remove {} first)",
            req.out.display()
        );
    }
    check_out_dir(&req.out)?;
    let bar = super::bar(shards.len() as u64, "shards merged", req.quiet);
    match format {
        Format::Native => repack_native(&req.out, &shards, &runs, d.shard_size, &bar)?,
        Format::Av2 | Format::Av1 => {
            for (dir, _) in &shards {
                for split in Split::ALL {
                    let from = dir.join(split.as_str());
                    if from.is_dir() {
                        link_tree(&from, &req.out.join(split.as_str()))?;
                    }
                }
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    let runs: Vec<RunScenes> = runs.into_iter().map(|(r, _)| r).collect();
    let about = ReportNotes {
        suite: &d.suite_arg,
        format: format.as_str(),
        window: &d.window,
        focal: &d.focal,
        scenes: None,
    };
    let title = format!("Dataset from suite `{}`", first.suite);
    super::generate::write_report(&req.out, &title, &about, &runs)?;
    let written: usize = runs.iter().map(|r| r.scenes).sum();
    if written == 0 {
        bail!("{}", no_scene_message(window));
    }
    if !req.quiet {
        eprintln!(
            "trafficloop merge: {} shards, {written} scenes ({}) -> {}",
            shards.len(),
            format.as_str(),
            req.out.display()
        );
    }
    Ok(req.out.join("summary.md"))
}

/// Every run of the suite with the index of its shard, in suite order; a
/// run its shard does not report is an error naming the shard.
fn runs_in_suite_order(
    shards: &[(PathBuf, ShardManifest<DatasetShard>)],
) -> Result<Vec<(RunScenes, usize)>> {
    let m = &shards[0].1;
    for (dir, s) in shards {
        let (a, b) = (&s.detail, &m.detail);
        if (&a.format, &a.window, &a.focal, a.shard_size)
            != (&b.format, &b.window, &b.focal, b.shard_size)
        {
            bail!(
                "{} was generated as {} / {} / focal {} / {} scenes per file, {} as {} / {} / focal {} / {}; merge shards of one generate command",
                dir.display(),
                a.format,
                a.window,
                a.focal,
                a.shard_size,
                shards[0].0.display(),
                b.format,
                b.window,
                b.focal,
                b.shard_size
            );
        }
    }
    m.units
        .iter()
        .zip(&m.split)
        .map(|(run, &i)| {
            let (dir, s) = &shards[i];
            let found = s
                .detail
                .runs
                .iter()
                .find(|r| &r.run == run)
                .with_context(|| {
                    format!(
                        "{} (shard {}) does not report run `{run}`; generate that shard again",
                        dir.display(),
                        s.shard
                    )
                })?;
            Ok((found.clone(), i))
        })
        .collect()
}

/// The scenes of one split of a shard folder, file by file, in order.
struct SplitReader {
    files: VecDeque<PathBuf>,
    scenes: VecDeque<Scene>,
}

impl SplitReader {
    fn open(dir: &Path) -> Result<SplitReader> {
        let mut files: Vec<PathBuf> = match std::fs::read_dir(dir) {
            Ok(entries) => entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == native::EXTENSION))
                .collect(),
            Err(_) => Vec::new(),
        };
        files.sort();
        Ok(SplitReader {
            files: files.into(),
            scenes: VecDeque::new(),
        })
    }

    fn next(&mut self, dir: &Path) -> Result<Scene> {
        while self.scenes.is_empty() {
            let Some(f) = self.files.pop_front() else {
                bail!(
                    "{} holds fewer scenes than its shard.json reports; generate that shard again",
                    dir.display()
                );
            };
            self.scenes = native::read_shard(&f)
                .with_context(|| format!("reading {}", f.display()))?
                .into();
        }
        Ok(self.scenes.pop_front().expect("not empty"))
    }
}

/// Writes every run's scenes, in suite order, into native shards of `out`.
fn repack_native(
    out: &Path,
    shards: &[(PathBuf, ShardManifest<DatasetShard>)],
    runs: &[(RunScenes, usize)],
    shard_size: usize,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    let mut readers: Vec<Vec<SplitReader>> = shards
        .iter()
        .map(|(dir, _)| {
            Split::ALL
                .iter()
                .map(|s| SplitReader::open(&dir.join(s.as_str())))
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<_>>()?;
    let mut writer = DatasetWriter::new(out, Format::Native);
    writer.shard_size = shard_size;
    for (run, i) in runs {
        let k = Split::ALL
            .iter()
            .position(|s| *s == run.split)
            .expect("a split");
        let dir = shards[*i].0.join(run.split.as_str());
        for _ in 0..run.scenes {
            let scene = readers[*i][k].next(&dir)?;
            writer
                .push(run.split, scene)
                .context("writing the merged dataset")?;
        }
    }
    writer.finish().context("writing the merged dataset")?;
    bar.inc(shards.len() as u64);
    Ok(())
}
