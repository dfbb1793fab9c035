//! `trafficloop train`: trains DF-RNN on a dataset folder and writes a
//! checkpoint per epoch (`epoch_NNN.dfrnn`, `last.dfrnn`) and
//! `metrics.jsonl` to `--out`.
//!
//! Data: when `--data` holds `train/` and `val/` folders (what
//! `trafficloop generate` writes, split by seed) they are used as such;
//! otherwise the scenes of `train/` (or of `--data` itself) are split
//! deterministically, every `round(1 / train.val_fraction)`-th scene going
//! to validation.

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use trafficloop_core::Scene;
use trafficloop_dataset::{LoadOptions, load};
use trafficloop_predictor::dfrnn::DfRnnConfig;
use trafficloop_predictor::dfrnn::data::oversample::epoch_pool;
use trafficloop_predictor::dfrnn::train::{EpochReport, TrainObserver, TrainOptions, train};

/// Arguments of `trafficloop train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Dataset folder (native shards, Argoverse 2 or Argoverse 1 files).
    /// Repeat it to train on several corpora at once: their training
    /// scenes are joined in the order given, and so are their validation
    /// scenes.
    #[arg(long, required = true)]
    pub data: Vec<PathBuf>,
    /// Config file (TOML with `[model]` and `[train]` tables); defaults when absent.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder for checkpoints and metrics.
    #[arg(long)]
    pub out: PathBuf,
    /// Continue from `<out>/last.dfrnn` (same config required).
    #[arg(long)]
    pub resume: bool,
    /// Fine-tune: start from this checkpoint's weights with a fresh
    /// optimizer and a new learning-rate / soft-WTA schedule (the
    /// architecture must match it; the map, agent and discount settings may
    /// differ; not with --resume).
    #[arg(long, conflicts_with = "resume")]
    pub init: Option<PathBuf>,
    /// Override `train.epochs`.
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Seed of the run (weights, shuffling, augmentation).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Train on an evenly spaced subset of this many training scenes
    /// (neighbouring windows of one run overlap, so every other one loses little).
    #[arg(long)]
    pub train_scenes: Option<usize>,
}

fn load_dir(dir: &Path) -> anyhow::Result<Vec<Scene>> {
    Ok(load(dir, &LoadOptions::default())
        .with_context(|| format!("loading scenes from {}", dir.display()))?
        .scenes)
}

fn split_data(data: &Path, val_fraction: f64) -> anyhow::Result<(Vec<Scene>, Vec<Scene>)> {
    let (train_dir, val_dir) = (data.join("train"), data.join("val"));
    if train_dir.is_dir() && val_dir.is_dir() {
        return Ok((load_dir(&train_dir)?, load_dir(&val_dir)?));
    }
    let all = load_dir(if train_dir.is_dir() { &train_dir } else { data })?;
    Ok(split_every(all, val_fraction))
}

/// The training and validation scenes of every folder, joined in order.
fn split_all(dirs: &[PathBuf], val_fraction: f64) -> anyhow::Result<(Vec<Scene>, Vec<Scene>)> {
    let (mut train, mut val) = (Vec::new(), Vec::new());
    for dir in dirs {
        let (t, v) = split_data(dir, val_fraction)?;
        train.extend(t);
        val.extend(v);
    }
    Ok((train, val))
}

/// Every `round(1 / val_fraction)`-th scene to validation, the rest to training.
fn split_every(all: Vec<Scene>, val_fraction: f64) -> (Vec<Scene>, Vec<Scene>) {
    if val_fraction <= 0.0 {
        return (all, Vec::new());
    }
    let every = (1.0 / val_fraction).round().max(2.0) as usize;
    let (mut train, mut val) = (Vec::new(), Vec::new());
    for (i, s) in all.into_iter().enumerate() {
        if i % every == every - 1 {
            val.push(s)
        } else {
            train.push(s)
        }
    }
    (train, val)
}

/// Training progress: a bar per epoch, one line per finished epoch and
/// the training curve redrawn into `<out>/training_curve.png`.
pub(crate) struct Bar {
    bar: Option<ProgressBar>,
    out: PathBuf,
}

impl Bar {
    /// A display for a training writing into `out`.
    pub(crate) fn new(out: &Path) -> Self {
        Self {
            bar: None,
            out: out.to_path_buf(),
        }
    }
}

/// File name of the training curve.
pub const CURVE: &str = "training_curve.png";

/// Draws the curve of every epoch in `<dir>/metrics.jsonl` (all epochs,
/// also those before a `--resume`) into `<dir>/training_curve.png`.
pub fn write_curve(dir: &Path) -> anyhow::Result<()> {
    let rows = read_metrics(&dir.join("metrics.jsonl"))?;
    let title = format!("DF-RNN training ({})", dir.display());
    trafficloop_dataset::plot::line_chart_png(&dir.join(CURVE), &curve_chart(&rows, title))?;
    Ok(())
}

/// The epoch records of a `metrics.jsonl` training log, in order.
pub(crate) fn read_metrics(path: &Path) -> anyhow::Result<Vec<serde_json::Value>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let row: serde_json::Value = serde_json::from_str(l).with_context(|| {
                format!("{} line {}: not a JSON epoch record", path.display(), i + 1)
            })?;
            anyhow::ensure!(
                row["epoch"].as_f64().is_some(),
                "{} line {}: no `epoch` number; is this a `trafficloop train` metrics.jsonl?",
                path.display(),
                i + 1
            );
            Ok(row)
        })
        .collect()
}

/// The NLL and validation-metric chart of epoch records (x = their `epoch`).
pub(crate) fn curve_chart(
    rows: &[serde_json::Value],
    title: String,
) -> trafficloop_dataset::plot::LineChart {
    use trafficloop_dataset::plot::{LineChart, Series};
    let series = |label: &str, get: &dyn Fn(&serde_json::Value) -> Option<f64>| Series {
        label: label.to_string(),
        points: rows
            .iter()
            .filter_map(|r| Some((r["epoch"].as_f64()?, get(r)?)))
            .collect(),
    };
    LineChart {
        title,
        x_label: "epoch".into(),
        marker: None,
        panels: vec![
            (
                "mixture NLL".into(),
                vec![
                    series("train NLL", &|r| r["train_nll"].as_f64()),
                    series("val NLL", &|r| r["val"]["nll"].as_f64()),
                ],
            ),
            (
                "metres".into(),
                vec![
                    series("val minFDE6", &|r| r["val"]["min_fde_k6"].as_f64()),
                    series("val minADE6", &|r| r["val"]["min_ade_k6"].as_f64()),
                    series("val minFDE1", &|r| r["val"]["min_fde_k1"].as_f64()),
                ],
            ),
        ],
    }
}

impl TrainObserver for Bar {
    fn epoch_start(&mut self, epoch: usize, epochs: usize, batches: usize) {
        let bar = ProgressBar::new(batches as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "epoch {prefix} [{bar:30}] {pos}/{len} batches {msg} ({elapsed}<{eta})",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(format!("{epoch}/{epochs}"));
        self.bar = Some(bar);
    }

    fn batch_done(&mut self, objective: f64) {
        if let Some(b) = &self.bar {
            b.set_message(format!("loss {objective:.3}"));
            b.inc(1);
        }
    }

    fn epoch_done(&mut self, r: &EpochReport) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        let val = r.val.map_or("no validation scenes".to_string(), |v| {
            if v.forecasts == 0 {
                return format!(
                    "val nll {:.3} | no validation forecast scored ({} unscorable): no metrics this epoch",
                    v.nll, v.unscored
                );
            }
            format!(
                "val nll {:.3} | K=6 minADE {:.3} minFDE {:.3} MR {:.3} off-road {:.3} | K=1 minADE {:.3} minFDE {:.3} MR {:.3} ({} forecasts)",
                v.nll, v.min_ade_k6, v.min_fde_k6, v.miss_rate_k6, v.offroad_modes, v.min_ade_k1, v.min_fde_k1, v.miss_rate_k1, v.forecasts
            )
        });
        eprintln!(
            "epoch {}: loss {:.3} nll {:.3} lr {:.2e} alpha {:.2} | {} | {:.1}s -> {}",
            r.epoch,
            r.train_objective,
            r.train_nll,
            r.lr,
            r.alpha,
            val,
            r.seconds,
            r.checkpoint.display()
        );
        if let Err(e) = write_curve(&self.out) {
            eprintln!("warning: no training curve: {e:#}");
        }
    }
}

/// Runs the subcommand.
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    // Flags first: a bad one fails before any data is loaded.
    let max_epochs = trafficloop_predictor::dfrnn::config::MAX_EPOCHS;
    if let Some(e) = args.epochs.filter(|e| !(1..=max_epochs).contains(e)) {
        bail!(
            "--epochs {e}: must be 1 to {max_epochs} (each epoch writes a checkpoint; 0 would train and write nothing)"
        );
    }
    if args.train_scenes == Some(0) {
        bail!("--train-scenes 0: must be >= 1 (leave it out to train on every scene)");
    }
    let cfg = match &args.config {
        Some(path) => DfRnnConfig::load(path)?,
        None => DfRnnConfig::default(),
    };
    let (train_scenes, val_scenes) = split_all(&args.data, cfg.train.val_fraction)?;
    let train_scenes = super::subset(train_scenes, args.train_scenes);
    if train_scenes.is_empty() {
        let dirs: Vec<String> = args.data.iter().map(|d| d.display().to_string()).collect();
        bail!(
            "no training scenes in {}; write some with `trafficloop generate`",
            dirs.join(", ")
        );
    }
    let visits = epoch_pool(&train_scenes, &cfg.train.oversample).map_err(|e| {
        let file = args.config.as_deref().unwrap_or(Path::new("the config"));
        anyhow::anyhow!("{}: {e}", file.display())
    })?;
    let oversampled = if visits.len() > train_scenes.len() {
        format!(
            " ({} scene visits per epoch with train.oversample)",
            visits.len()
        )
    } else {
        String::new()
    };
    eprintln!(
        "training on {} scenes{oversampled}, validating on {}",
        train_scenes.len(),
        val_scenes.len()
    );
    let opts = TrainOptions {
        seed: args.seed,
        epochs: args.epochs,
        out_dir: args.out.clone(),
        resume: args.resume,
        init: args.init.clone(),
        device: trafficloop_predictor::dfrnn::Device::flex(),
    };
    train(
        &cfg,
        &train_scenes,
        &val_scenes,
        &opts,
        &mut Bar::new(&args.out),
    )?;
    Ok(())
}
