//! `trafficloop eval`: scores predictors, or an Argoverse 2 submission file
//! (`--submission`), on dataset scenes (a split that `trafficloop generate`
//! wrote, or Argoverse 1/2 files) over the dataset's future window (or
//! `--horizon` steps) and prints a Markdown table; `--out` also writes the
//! full metrics as JSON.

use crate::evaluate::submission::{score_submission, submission_name};
use crate::evaluate::{
    Horizon, PredictorScores, evaluate_scenes, modes_table, reliance_table, scenarios_table,
    scores_table,
};
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use trafficloop_dataset::atomic::write_bytes_atomic;
use trafficloop_dataset::av2::read_submission;
use trafficloop_dataset::{LoadOptions, load};
use trafficloop_predictor::registry;

/// Predictors `trafficloop eval` scores when `-p` and `--submission` are absent.
pub const DEFAULT_PREDICTORS: [&str; 3] = ["dfrnn", "lane-follow", "cv"];

/// Arguments of `trafficloop eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// Dataset folder: the root `trafficloop generate` wrote (then `--split`
    /// picks the folder), or any folder or file of scenes.
    #[arg(long)]
    pub data: PathBuf,
    /// Split folder to score when `--data` has one.
    #[arg(long, default_value = "test", value_parser = ["train", "val", "test"])]
    pub split: String,
    /// Predictors to score, comma-separated (default: dfrnn,lane-follow,cv;
    /// none with `--submission`, which they are then scored beside).
    #[arg(long, short = 'p', value_delimiter = ',')]
    pub predictor: Vec<String>,
    /// Also score this Argoverse 2 submission file (the parquet of av2's
    /// `ChallengeSubmission.to_parquet`: one row per scenario, track and
    /// mode) against the scenes: every scenario and every focal and scored
    /// track, trajectories as long as the dataset's future.
    #[arg(long)]
    pub submission: Option<PathBuf>,
    /// Future steps to forecast and score (default: the dataset's window,
    /// e.g. 60 for Argoverse 2 files); at most the scenes' future.
    #[arg(long)]
    pub horizon: Option<usize>,
    /// DF-RNN checkpoint (default: the one shipped under models/).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// How `python:` predictors run.
    #[command(flatten)]
    pub python: super::PythonArgs,
    /// Also write the metrics (summary.json field names) to this JSON file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also print per-mode diagnostics: which submitted mode wins, its
    /// probability, FDE and drivability, and whether the winner's final
    /// error is along the path (speed) or across it.
    #[arg(long)]
    pub modes: bool,
    /// Also print the metrics per scenario (scenes `trafficloop generate`
    /// wrote name theirs; `--out` always has them).
    #[arg(long)]
    pub by_scenario: bool,
    /// Also forecast every scene without its map and print how much that
    /// changes (the top mode's final point, and the metrics without the
    /// map): how much each predictor relies on the lanes. Doubles the
    /// forecasting time.
    #[arg(long)]
    pub map_reliance: bool,
    /// Skip files that fail to load (listed on stderr) instead of stopping.
    #[arg(long)]
    pub skip_bad_files: bool,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The folder of scenes `--data` and `--split` name.
pub fn split_folder(data: &Path, split: &str) -> PathBuf {
    let sub = data.join(split);
    if sub.is_dir() {
        sub
    } else {
        data.to_path_buf()
    }
}

/// Loads scenes, reporting skipped files.
pub fn load_scenes(dir: &Path, skip_bad: bool) -> Result<Vec<trafficloop_core::Scene>> {
    let opts = LoadOptions {
        skip_bad,
        ..LoadOptions::default()
    };
    let loaded =
        load(dir, &opts).with_context(|| format!("loading scenes from {}", dir.display()))?;
    for s in &loaded.skipped {
        eprintln!("skipped {}: {}", s.path.display(), s.error);
    }
    if loaded.scenes.is_empty() {
        bail!(
            "no scenes in {}; write some with `trafficloop generate --suite S --out DIR`",
            dir.display()
        );
    }
    Ok(loaded.scenes)
}

/// A progress bar over `n` scenes (hidden when quiet).
pub fn scene_bar(n: usize, quiet: bool, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    if quiet {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{what} [{{bar:30}}] {{pos}}/{{len}} scenes ({{elapsed}}<{{eta}})"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}

/// Refuses a predictor that cannot serve the scenes (their time step, their
/// history, the horizon) before any scene is forecast.
fn check_settings(
    scenes: &[trafficloop_core::Scene],
    predictors: &[Box<dyn trafficloop_core::Forecaster>],
    horizon: usize,
    dir: &Path,
) -> Result<()> {
    let mut settings: Vec<trafficloop_core::ForecastSetting> = Vec::new();
    for s in scenes {
        let setting = trafficloop_core::ForecastSetting {
            dt: s.dt,
            obs_steps: s.obs_steps,
            horizon,
            modes: 6,
        };
        if !settings.contains(&setting) {
            settings.push(setting);
        }
    }
    for p in predictors {
        for st in &settings {
            p.check_setting(st).map_err(|m| {
                anyhow::anyhow!(
                    "{}: scenes of {} s steps with {} observed steps: {m}",
                    dir.display(),
                    st.dt,
                    st.obs_steps
                )
            })?;
        }
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(mut args: EvalArgs) -> Result<()> {
    let dir = split_folder(&args.data, &args.split);
    let scenes = load_scenes(&dir, args.skip_bad_files)?;
    let horizon = Horizon::choose(&scenes, args.horizon)?;
    // The submission is checked against the whole scenes before anything
    // is forecast.
    let submission = match &args.submission {
        Some(path) => {
            let matched = read_submission(path)
                .and_then(|s| s.forecasts_for(&scenes))
                .with_context(|| format!("scoring a submission against {}", dir.display()))?;
            if matched.ignored_tracks > 0 {
                eprintln!(
                    "{}: {} submitted tracks are not focal or scored tracks of their scenario; ignored",
                    path.display(),
                    matched.ignored_tracks
                );
            }
            Some((submission_name(path), matched))
        }
        None => None,
    };
    if args.predictor.is_empty() {
        if submission.is_some() {
            if args.map_reliance {
                bail!(
                    "--map-reliance forecasts every scene again without its map, which a submission file cannot: name predictors with -p, or leave out --map-reliance"
                );
            }
        } else {
            args.predictor = DEFAULT_PREDICTORS.iter().map(|p| p.to_string()).collect();
        }
    }
    let scenes = horizon.apply(scenes);
    let opts = super::predictor_options(args.checkpoint.clone(), &args.predictor, &args.python)?;
    let mut predictors = args
        .predictor
        .iter()
        .map(|n| registry::by_name(n, &opts))
        .collect::<Result<Vec<_>, _>>()?;
    check_settings(&scenes, &predictors, horizon.steps, &dir)?;
    let mut scores = Vec::new();
    if let Some((name, matched)) = submission {
        let bar = scene_bar(scenes.len(), args.quiet, "submission");
        scores.push(score_submission(&scenes, matched, &name, Some(&bar))?);
        bar.finish_and_clear();
    }
    if !predictors.is_empty() {
        let bar = scene_bar(scenes.len(), args.quiet, "eval");
        scores.extend(evaluate_scenes(
            &scenes,
            &mut predictors,
            Some(&bar),
            args.map_reliance,
        )?);
        bar.finish_and_clear();
    }
    println!(
        "{} scenes from {} (complete futures; K = 6 and K = 1; {})\n\n{}",
        scenes.len(),
        dir.display(),
        horizon.describe(),
        scores_table(&scores)
    );
    if args.modes {
        println!(
            "Per submitted mode (complete futures):\n\n{}",
            modes_table(&scores)
        );
    }
    if args.by_scenario {
        match scenarios_table(&scores) {
            Some(t) => println!("Per scenario (complete futures):\n\n{t}"),
            None => println!(
                "Per scenario: no scene id names a scenario (not scenes of `trafficloop generate`)"
            ),
        }
    }
    if let Some(t) = reliance_table(&scores) {
        println!(
            "Map reliance (each scene forecast again without its map; complete futures):\n\n{t}"
        );
    }
    if let Some(out) = &args.out {
        write_json(out, &dir, &horizon, args.submission.as_deref(), &scores)?;
    }
    Ok(())
}

fn write_json(
    out: &Path,
    dir: &Path,
    horizon: &Horizon,
    submission: Option<&Path>,
    scores: &[PredictorScores],
) -> Result<()> {
    let mut doc = serde_json::json!({ "data": dir, "horizon": horizon, "predictors": scores });
    if let Some(s) = submission {
        doc["submission"] = serde_json::json!(s);
    }
    let bytes = serde_json::to_vec_pretty(&doc)?;
    Ok(write_bytes_atomic(out, &bytes)?)
}
