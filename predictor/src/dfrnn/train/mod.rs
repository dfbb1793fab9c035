//! Training DF-RNN: this module runs the training loop; [`loss`] holds the
//! mixture losses (and [`loss::scalar`]), [`offroad`] the off-road penalty and
//! rate, [`validation`] the per-epoch validation. They sit together because
//! only training reads them; inference needs none of them.
//!
//! Training: explicit training of the full, social-only and map-only nets
//! (shared weights, losses summed), soft winner-takes-all with alpha
//! annealed linearly from 1 to 0 over all steps (ours: linear), random
//! rotation + translation augmentation, Adam with cosine learning-rate decay
//! and global gradient-norm clipping, per-epoch validation and checkpoints.
//!
//! Each step's gradients come from [`step`]: the batch's micro-batches run
//! forward and backward in parallel on the rayon pool. The next batches are
//! augmented and padded on a thread of their own ([`PREFETCH`] ahead), so
//! a step does not wait for them; the scenes' features are built once, in
//! parallel, before the first epoch ([`prepare`]).
//!
//! Determinism: the weights come from the seeded device RNG, the shuffling
//! and augmentation of epoch `e` from a ChaCha8 stream seeded by `(seed, e)`,
//! so a resumed run continues exactly as an uninterrupted one would; no
//! choice depends on the thread count, so neither do the bytes.

pub mod loss;
pub mod offroad;
pub mod step;
pub mod validation;

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Bytes, Device, Tensor};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;
use trafficloop_core::Scene;

use crate::dfrnn::checkpoint::{Checkpoint, CheckpointError, canonical_optimizer_record};
use crate::dfrnn::config::DfRnnConfig;
use crate::dfrnn::data::batch::Batch;
use crate::dfrnn::data::features::{
    FeatureError, SceneInputs, scene_inputs, supervise_within, transform,
};
use crate::dfrnn::data::oversample::epoch_pool;
use crate::dfrnn::nn::model::{DfRnnModel, Net};
use loss::{SoftWta, mixture_loss, mode_regression, scalar};
use offroad::{OffroadTargets, offroad_loss};
use step::{MicroBatches, StepLoss, gradients};

/// How to run a training.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Seed of the run (weights, shuffling, augmentation).
    pub seed: u64,
    /// Overrides `train.epochs`.
    pub epochs: Option<usize>,
    /// Folder for checkpoints and `metrics.jsonl`.
    pub out_dir: PathBuf,
    /// Continue from `out_dir/last.dfrnn`.
    pub resume: bool,
    /// Start from the weights of this checkpoint with a fresh optimizer and
    /// schedule (fine-tuning; its model config must match). Not with `resume`.
    pub init: Option<PathBuf>,
    /// Device to train on (autodiff is enabled on it).
    pub device: Device,
}

/// What one epoch did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EpochReport {
    /// Epoch number (1-based).
    pub epoch: usize,
    /// Optimizer steps so far.
    pub steps: u64,
    /// Learning rate of the last step.
    pub lr: f64,
    /// Soft-WTA alpha of the last step.
    pub alpha: f64,
    /// Mean training objective (sum over the explicit-training nets).
    pub train_objective: f64,
    /// Mean plain NLL of the full net.
    pub train_nll: f64,
    /// Validation metrics (None without validation scenes).
    pub val: Option<ValMetrics>,
    /// Wall time of the epoch (s).
    pub seconds: f64,
    /// Checkpoint written.
    pub checkpoint: PathBuf,
}

/// Callbacks for progress display.
pub trait TrainObserver {
    /// An epoch starts with `batches` batches.
    fn epoch_start(&mut self, _epoch: usize, _epochs: usize, _batches: usize) {}
    /// A batch finished with this objective.
    fn batch_done(&mut self, _objective: f64) {}
    /// An epoch finished.
    fn epoch_done(&mut self, _report: &EpochReport) {}
}

/// An observer that shows nothing.
pub struct Silent;
impl TrainObserver for Silent {}

/// Why training stopped.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A scene could not be turned into inputs.
    #[error(transparent)]
    Features(#[from] FeatureError),
    /// Checkpoint I/O or mismatch.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Configuration out of range.
    #[error(transparent)]
    Config(#[from] crate::dfrnn::config::ConfigError),
    /// Anything else (file system, backend).
    #[error("training: {0}")]
    Other(String),
}

/// Name of the checkpoint `--resume` continues from.
pub const LAST_CHECKPOINT: &str = "last.dfrnn";

/// Batches the augmenting thread prepares ahead of the step that takes them.
pub const PREFETCH: usize = 2;

/// Features of every scene (no future needed for inputs; targets come
/// along), supervised within `train.loss_radius_m` of the anchor when set;
/// the scenes in parallel on the rayon pool, in order.
pub fn prepare(scenes: &[Scene], cfg: &DfRnnConfig) -> Result<Vec<SceneInputs>, FeatureError> {
    scenes
        .par_iter()
        .map(|s| {
            let mut inputs = scene_inputs(s, &cfg.model, &[])?;
            if cfg.train.loss_radius_m > 0.0 {
                supervise_within(&mut inputs, cfg.train.loss_radius_m);
            }
            Ok(inputs)
        })
        .collect()
}

/// Learning rate at `step` of `total`: cosine from `lr` to `lr_min`.
pub fn cosine_lr(lr: f64, lr_min: f64, step: u64, total: u64) -> f64 {
    let x = (step as f64 / total.max(1) as f64).min(1.0);
    lr_min + 0.5 * (lr - lr_min) * (1.0 + (std::f64::consts::PI * x).cos())
}

pub use crate::dfrnn::nn::init::init_model;
pub use validation::{ValMetrics, validate};

struct SquaredNorm<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredNorm<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let s = g.powi_scalar(2).sum();
            self.total = Some(match self.total.take() {
                Some(t) => t + s,
                None => s,
            });
        }
    }
}

struct ScaleGrads<'a> {
    grads: &'a mut GradientsParams,
    factor: f64,
}

impl ModuleMapper for ScaleGrads<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads
                .register::<D>(param.id, g.mul_scalar(self.factor));
        }
        param
    }
}

/// Scales the gradients so their global L2 norm is at most `max_norm`; returns the norm before.
pub fn clip_global_norm(
    model: DfRnnModel,
    grads: &mut GradientsParams,
    max_norm: f64,
) -> (DfRnnModel, f64) {
    let mut v = SquaredNorm { grads, total: None };
    model.visit(&mut v);
    let norm = v.total.map(|t| scalar(t).sqrt()).unwrap_or(0.0);
    if norm > max_norm {
        let mut m = ScaleGrads {
            grads,
            factor: max_norm / (norm + 1e-6),
        };
        return (model.map(&mut m), norm);
    }
    (model, norm)
}

/// One training step's loss: explicit training sums the three nets.
pub fn training_loss(
    model: &DfRnnModel,
    batch: &Batch,
    cfg: &DfRnnConfig,
    alpha: f64,
) -> (Tensor<1>, Tensor<1>) {
    let targets = batch
        .targets
        .as_ref()
        .expect("training batches carry targets");
    let t = &cfg.train;
    let wta = t.soft_wta.then_some(SoftWta {
        m: t.wta_m,
        d_hat: t.wta_d_hat,
        alpha,
    });
    let nets: &[Net] = if t.explicit_training {
        &Net::ALL
    } else {
        &[Net::Full]
    };
    let offroad = (t.offroad_weight > 0.0)
        .then(|| OffroadTargets::of(batch, cfg.model.fut_steps))
        .flatten();
    let mut objective: Option<Tensor<1>> = None;
    let mut nll = None;
    for &net in nets {
        let pred = model.forward(batch, net, cfg.model.fut_steps);
        let loss = mixture_loss(&pred, targets, wta);
        if net == Net::Full {
            nll = Some(loss.nll.detach());
        }
        let mut net_objective = if t.mode_regression > 0.0 {
            loss.objective + mode_regression(&pred, targets).mul_scalar(t.mode_regression)
        } else {
            loss.objective
        };
        if let Some(o) = offroad.as_ref().filter(|_| net.sees_map(&cfg.model)) {
            net_objective = net_objective
                + offroad_loss(&pred, o, t.offroad_margin_m).mul_scalar(t.offroad_weight);
        }
        objective = Some(match objective {
            Some(o) => o + net_objective,
            None => net_objective,
        });
    }
    (
        objective.expect("at least one net"),
        nll.expect("the full net always runs"),
    )
}

fn augmented(inputs: &SceneInputs, cfg: &DfRnnConfig, rng: &mut ChaCha8Rng) -> SceneInputs {
    let mut s = inputs.clone();
    if cfg.train.augment {
        let max = cfg.train.augment_rotation_deg.to_radians();
        let angle = if max >= std::f64::consts::PI {
            rng.random_range(0.0..std::f64::consts::TAU)
        } else if max > 0.0 {
            rng.random_range(-max..=max)
        } else {
            0.0
        };
        let t = cfg.train.augment_translation_m as f32;
        let shift = [rng.random_range(-t..=t), rng.random_range(-t..=t)];
        transform(&mut s, angle, shift);
    }
    s
}

/// Trains on `train`, validates on `val` after every epoch, writes
/// `epoch_NNN.dfrnn`, `last.dfrnn` and `metrics.jsonl` to `opts.out_dir`.
pub fn train(
    cfg: &DfRnnConfig,
    train: &[Scene],
    val: &[Scene],
    opts: &TrainOptions,
    obs: &mut dyn TrainObserver,
) -> Result<Vec<EpochReport>, TrainError> {
    cfg.validate()?;
    let other = |e: String| TrainError::Other(e);
    let epochs = opts.epochs.unwrap_or(cfg.train.epochs);
    if !(1..=crate::dfrnn::config::MAX_EPOCHS).contains(&epochs) {
        return Err(other(format!(
            "--epochs {epochs}: must be 1 to {} (each epoch writes a checkpoint; 0 would train and write nothing)",
            crate::dfrnn::config::MAX_EPOCHS
        )));
    }
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|e| other(format!("cannot create {}: {e}", opts.out_dir.display())))?;
    let device = opts.device.clone().autodiff();
    let train_inputs = prepare(train, cfg)?;
    let val_inputs = prepare(val, cfg)?;
    if train_inputs.is_empty() {
        return Err(other("no training scenes; point --data at a folder with scenes (trafficloop generate writes them)".into()));
    }
    let pool = epoch_pool(train, &cfg.train.oversample).map_err(other)?;
    let bs = cfg.train.batch_size;
    let batches = pool.len().div_ceil(bs);
    let total_steps = (epochs * batches) as u64;

    let mut model = init_model(&cfg.model, &device, opts.seed);
    let mut optim = AdamConfig::new().init();
    let (mut first_epoch, mut step) = (1usize, 0u64);
    let last_path = opts.out_dir.join(LAST_CHECKPOINT);
    if let Some(init) = &opts.init {
        if opts.resume {
            return Err(other(format!(
                "--init {} starts a new schedule and --resume continues the one in {}; pass one of them",
                init.display(),
                opts.out_dir.display()
            )));
        }
        model = Checkpoint::load(init)?
            .model_for(&cfg.model, &device, init)?
            .fork(&device)
            .train();
    }
    if opts.resume {
        let ckpt = Checkpoint::load(&last_path)?;
        ckpt.check_matches(&cfg.model, &last_path)?;
        model = ckpt.model(&device, &last_path)?.fork(&device).train();
        if !ckpt.optimizer.is_empty() {
            optim = optim
                .from_bytes(Bytes::from_bytes_vec(ckpt.optimizer.clone()))
                .map_err(|e| other(format!("optimizer state in {}: {e}", last_path.display())))?;
        }
        first_epoch = ckpt.header.epoch + 1;
        step = ckpt.header.step;
        if first_epoch > epochs {
            return Err(other(format!(
                "--resume: {} has already completed epoch {} of {epochs}, so there is nothing to train; pass --epochs N with N > {} to train on",
                last_path.display(),
                ckpt.header.epoch,
                ckpt.header.epoch
            )));
        }
    }
    // Parameters no net of this training uses stay untracked throughout.
    model = step::untrack_unused(model, cfg);

    let mut reports = Vec::new();
    for epoch in first_epoch..=epochs {
        let started = Instant::now();
        let mut rng = ChaCha8Rng::seed_from_u64(
            opts.seed ^ (epoch as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        let mut order = pool.clone();
        order.shuffle(&mut rng);
        obs.epoch_start(epoch, epochs, batches);
        let (mut obj_sum, mut nll_sum, mut lr, mut alpha) =
            (0.0, 0.0, cfg.train.lr, cfg.train.wta_alpha_start);
        std::thread::scope(|scope| -> Result<(), TrainError> {
            let (ready, steps) = std::sync::mpsc::sync_channel::<MicroBatches>(PREFETCH);
            let (inputs, device) = (&train_inputs, &device);
            scope.spawn(move || {
                for idx in order.chunks(bs) {
                    let scenes: Vec<SceneInputs> = idx
                        .iter()
                        .map(|&k| augmented(&inputs[k], cfg, &mut rng))
                        .collect();
                    // The receiver is gone when the step loop stopped early.
                    if ready.send(MicroBatches::cut(&scenes, cfg, device)).is_err() {
                        break;
                    }
                }
            });
            for micro in steps {
                alpha = cfg.train.wta_alpha_start
                    * (1.0 - step as f64 / total_steps.max(1) as f64).max(0.0);
                lr = cosine_lr(cfg.train.lr, cfg.train.lr_min, step, total_steps);
                let (mut grads, loss) = gradients(&model, micro, cfg, alpha);
                let StepLoss {
                    objective: o,
                    nll: n,
                } = loss;
                if !(o.is_finite() && n.is_finite()) {
                    return Err(diverged(
                        epoch,
                        step,
                        lr,
                        &format!("the training loss is {o} (NLL {n})"),
                    ));
                }
                let (m, norm) =
                    clip_global_norm(model.clone(), &mut grads, cfg.train.grad_clip_norm);
                if !norm.is_finite() {
                    return Err(diverged(
                        epoch,
                        step,
                        lr,
                        &format!("the gradient norm is {norm}"),
                    ));
                }
                model = optim.step(lr, m, grads);
                step += 1;
                obj_sum += o;
                nll_sum += n;
                obs.batch_done(o);
            }
            Ok(())
        })?;
        if let Some(name) = first_non_finite_parameter(&model) {
            return Err(diverged(
                epoch,
                step,
                lr,
                &format!("parameter {name} holds non-finite values after the epoch"),
            ));
        }
        let val_metrics =
            (!val_inputs.is_empty()).then(|| validate(&model, &val_inputs, cfg, &device));
        if let Some(v) = val_metrics.filter(|v| !v.nll.is_finite()) {
            return Err(diverged(
                epoch,
                step,
                lr,
                &format!(
                    "the validation NLL is {} ({} of {} validation forecasts scored)",
                    v.nll,
                    v.forecasts,
                    v.forecasts + v.unscored
                ),
            ));
        }
        // Only scored metrics go into the checkpoint (a header holds numbers).
        let metrics: Vec<(String, f64)> = val_metrics
            .filter(|v| v.forecasts > 0)
            .map(|v| {
                vec![
                    ("val_nll".into(), v.nll),
                    ("min_ade_k6".into(), v.min_ade_k6),
                    ("min_fde_k6".into(), v.min_fde_k6),
                    ("miss_rate_k6".into(), v.miss_rate_k6),
                ]
            })
            .unwrap_or_default();
        let optim_bytes = optim
            .into_bytes()
            .map_err(|e| e.to_string())
            .and_then(canonical_optimizer_record)
            .map_err(|e| other(format!("optimizer state: {e}")))?;
        let ckpt = Checkpoint::new(
            &model,
            Checkpoint::header(cfg, epoch, step, opts.seed, metrics),
            optim_bytes,
        )
        .map_err(other)?;
        let path = opts.out_dir.join(format!("epoch_{epoch:03}.dfrnn"));
        ckpt.save(&path)?;
        ckpt.save(&last_path)?;
        let report = EpochReport {
            epoch,
            steps: step,
            lr,
            alpha,
            train_objective: obj_sum / batches as f64,
            train_nll: nll_sum / batches as f64,
            val: val_metrics,
            seconds: started.elapsed().as_secs_f64(),
            checkpoint: path,
        };
        append_jsonl(&opts.out_dir.join("metrics.jsonl"), &report).map_err(other)?;
        obs.epoch_done(&report);
        reports.push(report);
    }
    Ok(reports)
}

/// The error of a training whose numbers left the finite range: nothing of
/// this epoch is saved (the checkpoints of earlier epochs stay).
fn diverged(epoch: usize, step: u64, lr: f64, what: &str) -> TrainError {
    TrainError::Other(format!(
        "diverged in epoch {epoch} at optimizer step {step} (learning rate {lr:.3e}): {what}; stopped without saving this epoch's checkpoint. Lower train.lr (default 1e-3) or train.grad_clip_norm (default 5), and check the data for extreme values"
    ))
}

struct NonFinite {
    index: usize,
    found: Option<usize>,
}

impl ModuleVisitor for NonFinite {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if self.found.is_none() {
            let finite = param.val().into_data().iter::<f32>().all(|v| v.is_finite());
            if !finite {
                self.found = Some(self.index);
            }
        }
        self.index += 1;
    }
}

/// The first parameter (as `#index of count`) with a NaN or infinite value.
fn first_non_finite_parameter(model: &DfRnnModel) -> Option<String> {
    let mut v = NonFinite {
        index: 0,
        found: None,
    };
    model.visit(&mut v);
    v.found.map(|i| format!("#{i} of {}", v.index))
}

fn append_jsonl(path: &Path, report: &EpochReport) -> Result<(), String> {
    use std::io::Write;
    let line = serde_json::to_string(report).map_err(|e| e.to_string())?;
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writeln!(f, "{line}").map_err(|e| format!("{}: {e}", path.display()))
}
