//! `trafficloop generate`: simulate a suite and write the traffic as
//! forecasting scenes in Argoverse 2, Argoverse 1 or native-shard format,
//! split train/val/test by seed, with a dataset report.
//!
//! Each run (scenario x seed) is simulated for its warm-up + duration,
//! recorded with `TrackRecorder`, and cut into scenes by
//! `trafficloop_dataset::extract_scenes` (windows start after the warm-up;
//! the focal/scored rule is documented there). Runs are simulated in
//! parallel batches but written in suite order, so the output does not
//! depend on the thread count. The split rule is `Split::of_seed`
//! (`seed % 10`: 8 -> val, 9 -> test, else train).

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use trafficloop_core::{Scene, TrackRecorder};
use trafficloop_dataset::{
    DatasetStats, DatasetWriter, ExtractConfig, FocalRule, Format, Split, Window, extract_scenes,
};
use trafficloop_rundir::shard::Shard;
use trafficloop_scenarios::RunSpec;

use super::dataset_shards;

/// Arguments of `trafficloop generate`.
#[derive(clap::Args, Debug)]
pub struct GenerateArgs {
    /// Suite file (TOML) whose runs are simulated.
    #[arg(long)]
    pub suite: PathBuf,
    /// Output format: `av2` (parquet + map JSON per scenario), `av1` (CSV) or `native` (shards for training).
    #[arg(long, default_value = "native", value_parser = ["av2", "av1", "native"])]
    pub format: String,
    /// Output folder (created; must be empty or absent).
    #[arg(long)]
    pub out: PathBuf,
    /// Stop after this many scenes (default: every scene the suite gives).
    #[arg(long)]
    pub scenes: Option<usize>,
    /// Window: `av1` (2 s + 3 s) or `av2` (5 s + 6 s). Default: av2 for the av2 format, av1 otherwise.
    #[arg(long, value_parser = ["av1", "av2"])]
    pub window: Option<String>,
    /// How each window's focal agent is chosen: `interest` (turns, lane
    /// changes, stops; Argoverse's habit) or `moving` (any moving agent,
    /// drawn uniformly: the traffic a closed-loop run scores).
    #[arg(long, default_value = "interest", value_parser = ["interest", "moving"])]
    pub focal: String,
    /// Scenes per native shard.
    #[arg(long, default_value_t = trafficloop_dataset::DEFAULT_SHARD_SIZE)]
    pub shard_size: usize,
    /// Generate only shard I of N (0-based) of the suite's runs, `I/N`, or
    /// `auto` to read it from the scheduler's environment (as `run
    /// --shard`); join the shard folders with `trafficloop merge`.
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: GenerateArgs) -> Result<()> {
    let format = Format::parse(&args.format).context("--format must be av2, av1 or native")?;
    let window_name = args
        .window
        .clone()
        .unwrap_or_else(|| if format == Format::Av2 { "av2" } else { "av1" }.into());
    let window = Window::parse(&window_name).context("--window must be av1 or av2")?;
    let focal = FocalRule::parse(&args.focal).context("--focal must be interest or moving")?;
    if format == Format::Av1 && window != Window::AV1 {
        bail!(
            "the Argoverse 1 CSV format holds 2 s + 3 s windows only: use `--window av1`, or `--format av2`/`native` for 5 s + 6 s"
        );
    }
    if args.scenes == Some(0) {
        bail!("--scenes must be at least 1");
    }
    let shard = args.shard.as_deref().map(Shard::from_arg).transpose()?;
    if shard.is_some() && args.scenes.is_some() {
        bail!(
            "--scenes with --shard: a scene count cuts the suite's scene sequence, which one shard cannot see; drop --scenes (each shard writes whole runs) or generate on one machine"
        );
    }
    let suite = trafficloop_scenarios::load_suite(&args.suite)
        .with_context(|| format!("loading suite {}", args.suite.display()))?;
    let all = suite.runs();
    if all.is_empty() {
        bail!("suite {} lists no runs", args.suite.display());
    }
    let plan = shard.map(|s| dataset_shards::Plan::new(&suite, &all, &args, &window_name, s));
    let runs: Vec<RunSpec> = match &plan {
        Some(p) => p.runs_of_shard(&all),
        None => all,
    };
    check_out_dir(&args.out)?;
    let started = std::time::Instant::now();
    let bar = progress(&args, runs.len());
    let mut writer = DatasetWriter::new(&args.out, format);
    writer.shard_size = args.shard_size.max(1);
    let mut per_run: Vec<RunScenes> = Vec::new();
    let target = args.scenes.unwrap_or(usize::MAX);
    let mut written = 0usize;
    let sequential = runs.iter().any(|r| r.scenario.backend.name() == "sumo");
    let batch = if sequential {
        1
    } else {
        rayon::current_num_threads().max(1)
    };
    'runs: for chunk in runs.chunks(batch) {
        let results: Vec<Result<Vec<Scene>>> = if sequential {
            chunk.iter().map(|r| simulate(r, window, focal)).collect()
        } else {
            chunk
                .par_iter()
                .map(|r| simulate(r, window, focal))
                .collect()
        };
        for (run, scenes) in chunk.iter().zip(results) {
            let scenes = scenes?;
            let mut done = RunScenes::new(run);
            for scene in scenes {
                done.stats.add(done.split, &scene);
                done.scenes += 1;
                writer
                    .push(done.split, scene)
                    .context("writing the dataset")?;
                written += 1;
                if written >= target {
                    per_run.push(done);
                    bar.inc(1);
                    break 'runs;
                }
            }
            per_run.push(done);
            bar.inc(1);
            bar.set_message(format!("{written} scenes"));
        }
    }
    writer.finish().context("writing the dataset")?;
    bar.finish_and_clear();
    let title = format!("Dataset from suite `{}`", suite.name);
    let suite_arg = args.suite.display().to_string();
    let about = ReportNotes {
        suite: &suite_arg,
        format: format.as_str(),
        window: &window_name,
        focal: focal.name(),
        scenes: args.scenes,
    };
    write_report(&args.out, &title, &about, &per_run)?;
    if let Some(plan) = plan {
        let shard = plan.shard();
        plan.write_manifest(&args.out, &per_run, started.elapsed().as_secs_f64())?;
        if !args.quiet {
            eprintln!(
                "shard {}: {written} scenes ({}) written to {}",
                shard,
                format.as_str(),
                args.out.display()
            );
        }
        return Ok(());
    }
    if written == 0 {
        bail!("{}", no_scene_message(window));
    }
    if !args.quiet {
        eprintln!(
            "{written} scenes ({}) written to {}; report: {}",
            format.as_str(),
            args.out.display(),
            args.out.join("summary.md").display()
        );
    }
    Ok(())
}

/// Why a dataset can have no scene, and what to change.
pub fn no_scene_message(window: Window) -> String {
    format!(
        "the suite gave no scene: no agent was valid over a whole {}-step window after warm-up; lengthen the scenario durations or raise the demand",
        window.len()
    )
}

/// The scenes one run gave: how many, to which split, and their stats.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RunScenes {
    /// The run.
    pub run: String,
    /// Its seed (which decides the split).
    pub seed: u64,
    /// The split its scenes went to.
    pub split: Split,
    /// Scenes written.
    pub scenes: usize,
    /// Their stats.
    pub stats: DatasetStats,
}

impl RunScenes {
    fn new(run: &RunSpec) -> RunScenes {
        RunScenes {
            run: run.run_id().to_string(),
            seed: run.seed,
            split: Split::of_seed(run.seed),
            scenes: 0,
            stats: DatasetStats::default(),
        }
    }
}

/// What the report's notes say besides the runs.
pub struct ReportNotes<'a> {
    /// The suite file as given.
    pub suite: &'a str,
    /// Output format name.
    pub format: &'a str,
    /// Window name.
    pub window: &'a str,
    /// Focal rule name.
    pub focal: &'a str,
    /// `--scenes`, if given.
    pub scenes: Option<usize>,
}

/// Writes the dataset report of `runs` (in suite order) into `out`.
pub fn write_report(
    out: &Path,
    title: &str,
    about: &ReportNotes,
    runs: &[RunScenes],
) -> Result<()> {
    let mut stats = DatasetStats::default();
    for r in runs {
        stats.merge(&r.stats);
    }
    let written = runs.iter().map(|r| r.scenes).sum();
    let notes = report_notes(about, runs, written);
    stats
        .write_report(out, title, &notes)
        .context("writing the dataset report")
}

/// Simulates one run and cuts its scenes.
fn simulate(run: &RunSpec, window: Window, focal: FocalRule) -> Result<Vec<Scene>> {
    let name = run.run_id().to_string();
    let sc = run
        .instantiate()
        .with_context(|| format!("instantiating run `{name}`"))?;
    // SUMO runs take turns (libsumo: one simulation per process); the
    // guard outlives the simulator.
    let _turn = crate::runner::backend::sumo_turn(&sc);
    let mut sim = crate::runner::backend::build_simulator(&sc)?;
    sim.reset(sc.seed)
        .with_context(|| format!("resetting run `{name}`"))?;
    let mut recorder = TrackRecorder::new();
    recorder.record(sim.step_index(), sim.agents());
    for _ in 0..sc.total_steps() {
        sim.step()
            .with_context(|| format!("simulating run `{name}`"))?;
        recorder.record(sim.step_index(), sim.agents());
    }
    let mut cfg = ExtractConfig::new(window);
    cfg.first_step = sc.warmup_steps();
    cfg.focal = focal;
    let map = sim.map().clone();
    Ok(extract_scenes(
        &name,
        &map,
        &recorder.into_tracks(),
        sim.dt(),
        &cfg,
    ))
}

/// Refuses an `--out` that is not empty, and creates it.
pub fn check_out_dir(out: &Path) -> Result<()> {
    if out.exists() {
        let mut entries =
            std::fs::read_dir(out).with_context(|| format!("reading --out {}", out.display()))?;
        if entries.next().is_some() {
            bail!(
                "--out {} is not empty: choose a new folder (generate never mixes datasets)",
                out.display()
            );
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating --out {}", out.display()))
}

fn progress(args: &GenerateArgs, runs: usize) -> ProgressBar {
    if args.quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(runs as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} runs  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn report_notes(about: &ReportNotes, runs: &[RunScenes], written: usize) -> Vec<String> {
    let mut notes = vec![
        format!("suite: `{}`", about.suite),
        format!("format: `{}`, window: `{}`", about.format, about.window),
        format!(
            "focal agents: `{}` (trafficloop_dataset::extract documents the rule)",
            about.focal
        ),
        "split by simulation seed: seed % 10 == 8 -> val, == 9 -> test, else train".to_string(),
    ];
    let mut seeds: Vec<(Split, u64)> = Vec::new();
    for r in runs {
        if !seeds.contains(&(r.split, r.seed)) {
            seeds.push((r.split, r.seed));
        }
    }
    for split in Split::ALL {
        let s: Vec<String> = seeds
            .iter()
            .filter(|(sp, _)| *sp == split)
            .map(|(_, s)| s.to_string())
            .collect();
        if s.is_empty() {
            notes.push(format!(
                "{}: no seed of the suite falls in this split",
                split.as_str()
            ));
        } else {
            notes.push(format!("{} seeds: {}", split.as_str(), s.join(", ")));
        }
    }
    if let Some(n) = about.scenes
        && written < n
    {
        notes.push(format!(
            "asked for {n} scenes, the suite gave {written}: add seeds or lengthen the scenarios"
        ));
    }
    notes
}
