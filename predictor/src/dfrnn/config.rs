//! The DF-RNN configuration: every paper fact (kept as defaults) and every
//! default we chose where the paper is silent, in one serialisable struct.
//!
//! The file format is TOML (or JSON); unknown fields are errors, missing
//! fields take the defaults below. Paper facts are marked "(paper)"; the rest
//! are "(ours)", as listed below. `models/dfrnn.toml` writes the defaults out
//! with the same marks.
//!
//! # What the paper fixes (kept)
//!
//! Mello Rella, Zaech, Liniger and Van Gool (IROS 2021) pin down the
//! architecture and the training scheme; all of it is kept:
//!
//! - encoder: temporal convolutions, then an LSTM over each agent's
//!   history (`encoder`); multi-head attention between agents, H = 8 heads,
//!   whose output is fused by a linear layer and added back through a skip
//!   (`social`);
//! - map: each lane polyline through two convolutions and a weighted average
//!   into a 64-d embedding (`polyline`); multi-head attention among lanes
//!   (`lane_attn`); single-head attention from each agent to the lanes,
//!   with a skip and a distance discount that takes direction into account
//!   (`agent_lane`);
//! - the map enters only in the decoder, once every n = 10 steps (once a
//!   second at 10 Hz);
//! - decoder: the Triple Recurrent Cell (`trc`, equations there), its cell
//!   state started from the encoder embedding; social attention at every
//!   decoder step, whose output is the next step's social input `s` and
//!   goes through three FC layers to the prediction (`mixture`);
//! - output: velocities, integrated to positions as `p_t = p_{t-1} + T v_t`,
//!   with a mixture of I = 6 diagonal Gaussians over velocity and position;
//!   every mixture parameter is fed back into the TRC as its input `p`;
//! - loss: the negative log-likelihood of `z = [X, Y, vX, vY]` under the
//!   mixture, with soft winner-takes-all: each mode weight `w_i` times
//!   `a_i = exp(m (1 - alpha) (d_hat - FDE_i))`, m = 20, d_hat = 2 m, alpha
//!   going from 1 to 0 over training (`loss`);
//! - explicit training: the full net, a social-only net (no agent-to-lane
//!   attention) and a map-only net (no encoder, no interaction layers, `h0`
//!   an FC layer of the last observed position), sharing their weights and
//!   trained together (`model`, `train`);
//! - random rotation and translation of the training scenes; every agent
//!   predicted; inputs smoothed by a bidirectional Kalman filter that also
//!   yields velocity and acceleration and fills gaps, plus the time-step
//!   value as a feature; the mode means are the trajectories evaluated.
//!
//! # What we chose where the paper is silent (ours)
//!
//! - smoother: a constant-acceleration model, a forward filter and a
//!   Rauch-Tung-Striebel backward pass, the step length taken from the
//!   sample times ([`ModelConfig::smoother`], `crate::kalman`);
//! - frame: the origin at the anchor's last observed position, not turned
//!   to its heading by default ([`ModelConfig::rotate_to_anchor`]; the
//!   paper lets the network learn rotation invariance);
//! - sizes: agent hidden size 128; the 64-d map embedding projected to 128
//!   where it meets the agent state; 64 temporal convolution channels,
//!   kernel 3; 8 lane-to-lane heads; 128-wide output FC layers; at most 64
//!   agents and 128 polylines per scene; lanes within 50 m of the anchor,
//!   centerlines resampled every 2 m; inputs divided by 20 m and 10 m/s;
//!   predicted log standard deviations held within +-6;
//! - the agent-to-lane discount, added to the attention logits:
//!   `-d/lambda - beta (1 - cos dpsi)`, with d the agent's distance to the
//!   polyline and dpsi the heading difference at the polyline's closest
//!   point; lambda = 10 m, beta = 2, the heading term dropped below 0.5 m/s;
//!   recomputed at every fusion step from the current mixture-mean
//!   position, with no gradient through it;
//! - output head: position standard deviations predicted at each step (not
//!   integrated), mode logits at each step, and the mode probability used
//!   for evaluation the softmax of the logits averaged over the steps;
//! - soft WTA: applied in log space, no gradient through `a_i`, the mode
//!   weights not renormalised, alpha annealed linearly; the plain mixture
//!   NLL logged beside it;
//! - optimiser: Adam with a learning rate of 1e-3 decayed on a cosine to
//!   1e-5, 32 scenes per batch, 36 epochs, the global gradient norm clipped
//!   at 5; augmentation by up to 5 m per axis and any angle;
//! - a switch for each row of the paper's Table II: social interaction, map
//!   information and map in the decoder or the encoder ([`Ablation`]), soft
//!   WTA, random transformations and explicit training ([`TrainConfig`]);
//! - additions the paper does not have, all off by default:
//!   [`ModelConfig::lane_relation`] and, in [`TrainConfig`], the per-mode
//!   regression, the supervision radius, the off-road loss and its margin,
//!   and oversampling.
//!
//! The shipped checkpoint's recipe differs from these defaults (smaller
//! sizes, the anchor's heading frame, some additions on): `models/README.md`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Model architecture and input settings. Changing any of these changes the
/// weights' shapes or meaning, so a checkpoint stores them and loading checks them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// Observed steps the encoder reads (paper: 20 at 10 Hz, Argoverse 1).
    pub obs_steps: usize,
    /// Future steps predicted in training (paper: 30 at 10 Hz); inference may ask for this many or fewer (a longer horizon is refused).
    pub fut_steps: usize,
    /// Step length in seconds, `T` in `p_t = p_{t-1} + T v_t` (paper: 0.1 s).
    pub dt: f64,
    /// Agent hidden size (ours: 128).
    pub hidden: usize,
    /// Channels of the encoder's temporal convolutions (ours: 64).
    pub enc_conv_channels: usize,
    /// Kernel size of every temporal / polyline convolution (ours: 3, "same" padding).
    pub conv_kernel: usize,
    /// Heads of the encoder and decoder social attention (paper: H = 8).
    pub social_heads: usize,
    /// Map (polyline) embedding size (paper: 64).
    pub map_hidden: usize,
    /// Heads of the lane-to-lane attention (ours: 8; the paper says multi-head).
    pub lane_heads: usize,
    /// Mixture modes (paper: I = 6).
    pub modes: usize,
    /// Map fused every `map_every` decoder steps (paper: n = 10 at 10 Hz).
    pub map_every: usize,
    /// Hidden size of the first two of the three output FC layers (ours: 128).
    pub head_hidden: usize,
    /// Distance scale `lambda` (m) of the agent-to-lane discount `-d/lambda - beta (1 - cos dpsi)` (ours: 10 m).
    pub discount_lambda_m: f64,
    /// Heading weight `beta` of the discount (ours: 2).
    pub discount_beta: f64,
    /// Below this speed (m/s) the heading term of the discount is dropped: the heading is unknown (ours: 0.5).
    pub discount_min_speed: f64,
    /// Lanes whose centerline comes within this radius (m) of the anchor become polylines (ours: 50 m).
    pub map_radius_m: f64,
    /// The map's disc is centred this many seconds ahead of the anchor at
    /// its present velocity instead of on the anchor (ours: 0). At 25 m/s a
    /// 3 s future runs 75 m, past a 50 m disc around the anchor; 1.5 s
    /// centres the disc 37.5 m ahead, so it reaches 87.5 m ahead and 12.5 m
    /// behind (models/README.md, "Map window ahead").
    pub map_lookahead_s: f64,
    /// Points per polyline segment (paper: at most 10).
    pub polyline_points: usize,
    /// Spacing (m) at which centerlines are resampled before splitting (ours: 2 m).
    pub polyline_spacing_m: f64,
    /// Most polylines per scene, nearest to the anchor first (ours: 128).
    pub max_polylines: usize,
    /// Most agents per scene, nearest to the anchor first (ours: 64).
    pub max_agents: usize,
    /// Positions are divided by this (m) before they enter a network (ours: 20 m).
    pub position_scale_m: f64,
    /// Velocities are divided by this (m/s) before they enter a network (ours: 10 m/s).
    pub velocity_scale: f64,
    /// Predicted log standard deviations are clamped to `[-log_std_limit, log_std_limit]` (ours: 6).
    pub log_std_limit: f64,
    /// Rotate the frame to the anchor's heading (ours: off; the paper learns invariance).
    pub rotate_to_anchor: bool,
    /// The agent-to-lane attention also passes on where the attended lanes
    /// lie relative to the agent: the attention-weighted offset to each
    /// lane's closest point (in the agent's heading frame) and the lane's
    /// heading there and at its end, relative to the agent's, through a
    /// zero-initialised linear layer (ours: off; the paper's values are the
    /// lanes' embeddings alone, so the decoder must work out the relative
    /// geometry itself, and a model without it follows curves poorly:
    /// models/README.md).
    pub lane_relation: bool,
    /// Kalman smoother of the observed tracks (constant acceleration + RTS, ours; see `crate::kalman`).
    pub smoother: crate::kalman::KalmanConfig,
    /// The forecaster moves each mode that follows a lane onto its
    /// centerline (ours: off; `crate::lane_projection`). No weight depends on
    /// it; the network is trained on, and outputs, the unprojected modes.
    pub lane_projection: crate::lane_projection::LaneProjectionConfig,
    /// The forecaster replaces the least likely modes with the lane
    /// branches the others left out, after the projection (ours: off;
    /// `crate::lane_completion`). No weight depends on it either.
    pub lane_completion: crate::lane_completion::LaneCompletionConfig,
    /// The forecaster re-weighs the modes' probabilities by where they end,
    /// last (ours: off; `crate::mode_ranking`). No weight depends on it.
    pub mode_ranking: crate::mode_ranking::ModeRankingConfig,
    /// Table II ablations that change the network.
    pub ablation: Ablation,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            obs_steps: 20,
            fut_steps: 30,
            dt: 0.1,
            hidden: 128,
            enc_conv_channels: 64,
            conv_kernel: 3,
            social_heads: 8,
            map_hidden: 64,
            lane_heads: 8,
            modes: 6,
            map_every: 10,
            head_hidden: 128,
            discount_lambda_m: 10.0,
            discount_beta: 2.0,
            discount_min_speed: 0.5,
            map_radius_m: 50.0,
            map_lookahead_s: 0.0,
            polyline_points: 10,
            polyline_spacing_m: 2.0,
            max_polylines: 128,
            max_agents: 64,
            position_scale_m: 20.0,
            velocity_scale: 10.0,
            log_std_limit: 6.0,
            rotate_to_anchor: false,
            lane_relation: false,
            smoother: crate::kalman::KalmanConfig::default(),
            lane_projection: Default::default(),
            lane_completion: Default::default(),
            mode_ranking: Default::default(),
            ablation: Ablation::default(),
        }
    }
}

/// The architecture rows of the paper's Table II (all on = the full DF-RNN).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ablation {
    /// Social interaction: encoder and decoder social attention.
    pub social: bool,
    /// Map information: polyline encoder, lane-to-lane and agent-to-lane attention.
    pub map: bool,
    /// Map fused in the decoder every `map_every` steps (true, the paper) or
    /// once in the encoder at the last observed position (false).
    pub decoder_map: bool,
}

impl Default for Ablation {
    fn default() -> Self {
        Self {
            social: true,
            map: true,
            decoder_map: true,
        }
    }
}

/// Training settings (do not change the weights' shapes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Epochs (ours: 36).
    pub epochs: usize,
    /// Scenes per batch (ours: 32).
    pub batch_size: usize,
    /// Scenes per micro-batch (ours: 8): each optimizer step cuts its batch
    /// into micro-batches of this many scenes, runs them forward and
    /// backward in parallel on the rayon pool and sums their gradients in
    /// order (`dfrnn::train::step`). A fixed size, not one per thread, so
    /// the checkpoint's bits do not depend on the thread count; a batch of
    /// `batch_size` scenes keeps at most `batch_size / micro_batch` threads
    /// busy. The loss is the batch's, whatever the size: each
    /// micro-batch's is weighted by its share of the supervised agent-steps.
    pub micro_batch: usize,
    /// Adam learning rate at the start of the cosine decay (ours: 1e-3).
    pub lr: f64,
    /// Learning rate at the end of the cosine decay (ours: 1e-5).
    pub lr_min: f64,
    /// Global gradient-norm clip (ours: 5).
    pub grad_clip_norm: f64,
    /// Soft WTA sharpness `m` (paper: 20).
    pub wta_m: f64,
    /// Soft WTA distance threshold `d_hat` in metres (paper: 2).
    pub wta_d_hat: f64,
    /// Soft WTA alpha at the first step, annealed linearly to 0 over the
    /// schedule (paper: 1). Below 1 when fine-tuning a model whose modes
    /// have already specialised (`trafficloop train --init`).
    pub wta_alpha_start: f64,
    /// Soft winner-takes-all on (Table II row).
    pub soft_wta: bool,
    /// Explicit training: full + social-only + map-only nets, weights shared (Table II row).
    pub explicit_training: bool,
    /// Random rotation + translation augmentation (Table II row).
    pub augment: bool,
    /// Largest random translation per axis (m) of the augmentation (ours: 5 m).
    pub augment_translation_m: f64,
    /// Largest random rotation (degrees, either way) of the augmentation
    /// (ours: 180 = any angle; with `model.rotate_to_anchor` the frame is
    /// already canonical and a small jitter keeps it so).
    pub augment_rotation_deg: f64,
    /// Fraction of the data held out for validation when no val split is given (ours: 0.1).
    pub val_fraction: f64,
    /// Weight of the per-mode Huber regression added to each net's loss
    /// (ours; relaxed WTA: trains the modes soft WTA leaves without
    /// gradient). 0 = the paper's loss (the default); the shipped model
    /// uses 0.05.
    pub mode_regression: f64,
    /// Agents whose future is supervised (and scored by validation): those
    /// within this distance (m) of the anchor at the present step (ours).
    /// Inference centres an input scene on every group of targets within
    /// `forecaster::GROUP_RADIUS_M` (15 m), so its lanes are the ones around
    /// them; in training the lanes are the ones around the anchor, and the
    /// map does not reach the futures of ~40% of the other agents
    /// (models/README.md). 0 = every agent with a future (the default).
    pub loss_radius_m: f64,
    /// Weight of the off-road loss added to the loss of each net that sees
    /// the map (ours; `dfrnn::offroad`): the mean distance (m) by which
    /// the modes' mean paths leave the input's drivable lanes beyond the
    /// ground truth. 0 = the paper's loss (the default).
    pub offroad_weight: f64,
    /// How far (m) inside its lane strip the off-road loss asks each mode
    /// to stay, where the truth does (ours; `dfrnn::offroad`). 0 = a hinge
    /// at the strip's edge (the default). Between two lanes of one road
    /// the strips' edges count too, so a mode on a lane line pays up to
    /// the margin: keep it below half a lane width.
    pub offroad_margin_m: f64,
    /// Scenario name -> how many times each of its training scenes enters
    /// every epoch (ours; `dfrnn::oversample`): more steps on geometry the
    /// corpus holds little of, such as `s_curve = 3`. Absent names count
    /// once; empty (the default) = every scene once, the plain epoch.
    pub oversample: BTreeMap<String, usize>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            epochs: 36,
            batch_size: 32,
            micro_batch: 8,
            lr: 1e-3,
            lr_min: 1e-5,
            grad_clip_norm: 5.0,
            wta_m: 20.0,
            wta_d_hat: 2.0,
            wta_alpha_start: 1.0,
            soft_wta: true,
            explicit_training: true,
            augment: true,
            augment_translation_m: 5.0,
            augment_rotation_deg: 180.0,
            val_fraction: 0.1,
            mode_regression: 0.0,
            loss_radius_m: 0.0,
            offroad_weight: 0.0,
            offroad_margin_m: 0.0,
            oversample: BTreeMap::new(),
        }
    }
}

/// The whole configuration file: `[model]` and `[train]` tables.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DfRnnConfig {
    /// Architecture and inputs.
    pub model: ModelConfig,
    /// Training.
    pub train: TrainConfig,
}

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The file does not parse (the message names line and field).
    #[error("config {path}: {message}")]
    Parse {
        /// File.
        path: String,
        /// Parser message.
        message: String,
    },
    /// A value is out of range.
    #[error("config field `{field}`: {message}")]
    Invalid {
        /// Dotted field name.
        field: &'static str,
        /// What is wrong and what would work.
        message: String,
    },
    /// A value read from a file is out of range.
    #[error("config {path}: field `{field}`: {message}")]
    InvalidIn {
        /// File.
        path: String,
        /// Dotted field name.
        field: &'static str,
        /// What is wrong and what would work.
        message: String,
    },
}

impl DfRnnConfig {
    /// Reads a TOML (or, for `.json` files, JSON) config and validates it.
    pub fn load(path: &std::path::Path) -> Result<Self, ConfigError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: p.clone(),
            source,
        })?;
        let cfg: Self = if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_str(&text).map_err(|e| ConfigError::Parse {
                path: p.clone(),
                message: e.to_string(),
            })?
        } else {
            toml::from_str(&text).map_err(|e| ConfigError::Parse {
                path: p.clone(),
                message: e.to_string(),
            })?
        };
        cfg.validate().map_err(|e| match e {
            ConfigError::Invalid { field, message } => ConfigError::InvalidIn {
                path: p,
                field,
                message,
            },
            e => e,
        })?;
        Ok(cfg)
    }

    /// Checks value ranges, naming the field, the bounds and a working
    /// value: every number finite and within the bounds of [`ModelConfig::validate`]
    /// and those below (the upper bounds keep a typo from allocating
    /// terabytes). Checkpoints are checked with the same rules when they load.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.model.validate()?;
        let t = &self.train;
        let bad = |field, message: String| Err(ConfigError::Invalid { field, message });
        count_in("train.epochs", t.epochs, 1, MAX_EPOCHS, "default 36")?;
        count_in("train.batch_size", t.batch_size, 1, MAX_BATCH, "default 32")?;
        count_in(
            "train.micro_batch",
            t.micro_batch,
            1,
            MAX_BATCH,
            "default 8; scenes per parallel micro-batch",
        )?;
        if !(t.lr > 0.0 && t.lr.is_finite() && t.lr_min >= 0.0 && t.lr_min <= t.lr) {
            return bad(
                "train.lr",
                format!(
                    "need 0 <= lr_min <= lr and lr > 0, got lr {} lr_min {}",
                    t.lr, t.lr_min
                ),
            );
        }
        if !(t.grad_clip_norm > 0.0 && t.grad_clip_norm.is_finite()) {
            return bad(
                "train.grad_clip_norm",
                format!(
                    "must be a finite number > 0 (default 5), got {}",
                    t.grad_clip_norm
                ),
            );
        }
        positive_in("train.wta_m", t.wta_m, 1e6, "the paper's 20")?;
        positive_in("train.wta_d_hat", t.wta_d_hat, 1e4, "the paper's 2 m")?;
        if !(0.0..1.0).contains(&t.val_fraction) {
            return bad(
                "train.val_fraction",
                format!("must be in [0, 1), got {}", t.val_fraction),
            );
        }
        if !(0.0..=180.0).contains(&t.augment_rotation_deg) {
            return bad(
                "train.augment_rotation_deg",
                format!(
                    "must be in [0, 180] degrees (180 = any angle), got {}",
                    t.augment_rotation_deg
                ),
            );
        }
        if !(0.0..=1000.0).contains(&t.augment_translation_m) {
            return bad(
                "train.augment_translation_m",
                format!(
                    "must be in [0, 1000] m (default 5), got {}",
                    t.augment_translation_m
                ),
            );
        }
        if !(0.0..=1.0).contains(&t.wta_alpha_start) {
            return bad(
                "train.wta_alpha_start",
                format!(
                    "must be in [0, 1] (1 = the paper), got {}",
                    t.wta_alpha_start
                ),
            );
        }
        // Weights and distances that are >= 0 and finite: (field, value, what the bounds mean).
        let non_negative = [
            (
                "train.mode_regression",
                t.mode_regression,
                "must be >= 0 (0 = the paper's loss, 0.05 = the shipped model)",
            ),
            (
                "train.loss_radius_m",
                t.loss_radius_m,
                "must be >= 0 m (0 = every agent, 15 = the inference grouping radius)",
            ),
            (
                "train.offroad_weight",
                t.offroad_weight,
                "must be >= 0 (0 = the paper's loss, no off-road term)",
            ),
            (
                "train.offroad_margin_m",
                t.offroad_margin_m,
                "must be >= 0 m (0 = the hinge at the lane strip's edge)",
            ),
        ];
        for (field, value, rule) in non_negative {
            if !(value >= 0.0 && value.is_finite()) {
                return bad(field, format!("{rule}, got {value}"));
            }
        }
        if let Some((name, _)) = t.oversample.iter().find(|(_, n)| **n == 0) {
            return bad(
                "train.oversample",
                format!(
                    "scenario {name:?} has factor 0; factors are how many times each scene enters an epoch (>= 1), remove the entry to count it once"
                ),
            );
        }
        if let Some((name, n)) = t.oversample.iter().find(|(_, n)| **n > MAX_OVERSAMPLE) {
            return bad(
                "train.oversample",
                format!(
                    "scenario {name:?} has factor {n}; factors are 1 to {MAX_OVERSAMPLE} (each scene enters an epoch that many times)"
                ),
            );
        }
        Ok(())
    }
}

/// Upper bounds of the size fields, far above any useful value (the
/// paper's sizes are 64-128) and low enough that no single one allocates
/// more than a few hundred megabytes of weights.
pub const MAX_WIDTH: usize = 2048;
/// Most attention heads (paper: 8).
pub const MAX_HEADS: usize = 64;
/// Most mixture modes (paper: 6).
pub const MAX_MODES: usize = 64;
/// Most observed or future steps (paper: 20 and 30).
pub const MAX_STEPS: usize = 1000;
/// Largest odd convolution kernel (ours: 3).
pub const MAX_KERNEL: usize = 31;
/// Most points per polyline segment (paper: 10).
pub const MAX_POLYLINE_POINTS: usize = 100;
/// Most polylines per scene (ours: 128).
pub const MAX_POLYLINES: usize = 2048;
/// Most agents per scene (ours: 64).
pub const MAX_AGENTS: usize = 1024;
/// Most epochs (ours: 36).
pub const MAX_EPOCHS: usize = 100_000;
/// Largest batch (ours: 32).
pub const MAX_BATCH: usize = 1024;
/// Largest oversampling factor.
pub const MAX_OVERSAMPLE: usize = 100;

fn count_in(
    field: &'static str,
    value: usize,
    lo: usize,
    hi: usize,
    note: &str,
) -> Result<(), ConfigError> {
    if (lo..=hi).contains(&value) {
        return Ok(());
    }
    Err(ConfigError::Invalid {
        field,
        message: format!("must be {lo} to {hi} ({note}), got {value}"),
    })
}

fn positive_in(field: &'static str, value: f64, hi: f64, note: &str) -> Result<(), ConfigError> {
    if value > 0.0 && value <= hi {
        return Ok(());
    }
    Err(ConfigError::Invalid {
        field,
        message: format!("must be a number > 0 and <= {hi} ({note}), got {value}"),
    })
}

fn range_in(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    note: &str,
) -> Result<(), ConfigError> {
    if value >= lo && value <= hi {
        return Ok(());
    }
    Err(ConfigError::Invalid {
        field,
        message: format!("must be a number in [{lo}, {hi}] ({note}), got {value}"),
    })
}

impl ModelConfig {
    /// Checks value ranges, naming the field, the bounds and a working
    /// value: every count in its range (sizes at most [`MAX_WIDTH`],
    /// [`MAX_AGENTS`] agents, ...), every number finite and in range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field, message: String| Err(ConfigError::Invalid { field, message });
        count_in(
            "model.obs_steps",
            self.obs_steps,
            2,
            MAX_STEPS,
            "the paper's 20",
        )?;
        count_in(
            "model.fut_steps",
            self.fut_steps,
            1,
            MAX_STEPS,
            "the paper's 30",
        )?;
        range_in("model.dt", self.dt, 1e-3, 10.0, "s; 0.1 at 10 Hz")?;
        count_in(
            "model.social_heads",
            self.social_heads,
            1,
            MAX_HEADS,
            "the paper's 8",
        )?;
        count_in("model.lane_heads", self.lane_heads, 1, MAX_HEADS, "ours: 8")?;
        count_in("model.hidden", self.hidden, 1, MAX_WIDTH, "ours: 128")?;
        if !self.hidden.is_multiple_of(self.social_heads) {
            return bad(
                "model.hidden",
                format!(
                    "must be a positive multiple of social_heads ({}), got {}",
                    self.social_heads, self.hidden
                ),
            );
        }
        count_in(
            "model.map_hidden",
            self.map_hidden,
            1,
            MAX_WIDTH,
            "the paper's 64",
        )?;
        if !self.map_hidden.is_multiple_of(self.lane_heads) {
            return bad(
                "model.map_hidden",
                format!(
                    "must be a positive multiple of lane_heads ({}), got {}",
                    self.lane_heads, self.map_hidden
                ),
            );
        }
        count_in(
            "model.enc_conv_channels",
            self.enc_conv_channels,
            1,
            MAX_WIDTH,
            "ours: 64",
        )?;
        count_in(
            "model.head_hidden",
            self.head_hidden,
            1,
            MAX_WIDTH,
            "ours: 128",
        )?;
        count_in("model.modes", self.modes, 1, MAX_MODES, "the paper's 6")?;
        count_in(
            "model.map_every",
            self.map_every,
            1,
            MAX_STEPS,
            "the paper's 10",
        )?;
        count_in(
            "model.polyline_points",
            self.polyline_points,
            2,
            MAX_POLYLINE_POINTS,
            "the paper's 10",
        )?;
        count_in(
            "model.max_polylines",
            self.max_polylines,
            1,
            MAX_POLYLINES,
            "ours: 128",
        )?;
        count_in(
            "model.max_agents",
            self.max_agents,
            1,
            MAX_AGENTS,
            "ours: 64",
        )?;
        count_in(
            "model.conv_kernel",
            self.conv_kernel,
            1,
            MAX_KERNEL,
            "ours: 3",
        )?;
        if self.conv_kernel.is_multiple_of(2) {
            return bad(
                "model.conv_kernel",
                format!(
                    "must be odd for same-length convolutions, got {}",
                    self.conv_kernel
                ),
            );
        }
        if let Err(e) = self.smoother.validate() {
            return bad("model.smoother", e.to_string());
        }
        positive_in(
            "model.discount_lambda_m",
            self.discount_lambda_m,
            1e4,
            "ours: 10 m",
        )?;
        range_in(
            "model.discount_beta",
            self.discount_beta,
            0.0,
            1e3,
            "ours: 2",
        )?;
        range_in(
            "model.discount_min_speed",
            self.discount_min_speed,
            0.0,
            1e3,
            "m/s; ours: 0.5",
        )?;
        positive_in("model.map_radius_m", self.map_radius_m, 1e3, "ours: 50 m")?;
        range_in(
            "model.map_lookahead_s",
            self.map_lookahead_s,
            0.0,
            10.0,
            "s; ours: 0, the disc on the anchor",
        )?;
        range_in(
            "model.polyline_spacing_m",
            self.polyline_spacing_m,
            0.1,
            100.0,
            "ours: 2 m",
        )?;
        range_in(
            "model.position_scale_m",
            self.position_scale_m,
            0.01,
            1e4,
            "ours: 20 m",
        )?;
        range_in(
            "model.velocity_scale",
            self.velocity_scale,
            0.01,
            1e4,
            "m/s; ours: 10",
        )?;
        positive_in("model.log_std_limit", self.log_std_limit, 20.0, "ours: 6")?;
        positive_in(
            "model.lane_projection.max_offset_m",
            self.lane_projection.max_offset_m,
            crate::lane_projection::LaneProjectionConfig::MAX_OFFSET_LIMIT_M,
            "ours: 2 m",
        )?;
        range_in(
            "model.lane_projection.offroad_offset_m",
            self.lane_projection.offroad_offset_m,
            0.0,
            crate::lane_projection::LaneProjectionConfig::MAX_OFFSET_LIMIT_M,
            "ours: 0 m, off",
        )?;
        let completion = &self.lane_completion;
        if completion.enabled && (completion.modes == 0 || completion.modes >= self.modes) {
            return bad(
                "model.lane_completion.modes",
                format!(
                    "must be 1 to {} (model.modes - 1: the most likely mode stays; ours: 2), got {}",
                    self.modes.saturating_sub(1),
                    completion.modes
                ),
            );
        }
        range_in(
            "model.lane_completion.min_separation_m",
            completion.min_separation_m,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_SEPARATION_M,
            "ours: 1 m",
        )?;
        range_in(
            "model.lane_completion.max_acceleration_mps2",
            completion.max_acceleration_mps2,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_ACCELERATION,
            "m/s²; ours: 0, off",
        )?;
        range_in(
            "model.lane_completion.max_deceleration_mps2",
            completion.max_deceleration_mps2,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_ACCELERATION,
            "m/s²; default 0, off",
        )?;
        range_in(
            "model.lane_completion.lane_change_s",
            completion.lane_change_s,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_LANE_CHANGE_S,
            "s; default 0, off",
        )?;
        range_in(
            "model.lane_completion.lane_change_drift_mps",
            completion.lane_change_drift_mps,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_DRIFT_MPS,
            "m/s; default 0, every neighbour",
        )?;
        range_in(
            "model.lane_completion.stop_deceleration_mps2",
            completion.stop_deceleration_mps2,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_ACCELERATION,
            "m/s²; default 0, off",
        )?;
        range_in(
            "model.lane_completion.road_speed_mps2",
            completion.road_speed_mps2,
            0.0,
            crate::lane_completion::LaneCompletionConfig::MAX_ACCELERATION,
            "m/s²; default 0, off",
        )?;
        use crate::mode_ranking::ModeRankingConfig as Ranking;
        let ranking = &self.mode_ranking;
        positive_in(
            "model.mode_ranking.spread_m",
            ranking.spread_m,
            Ranking::MAX_WIDTH_M,
            "ours: 1 m",
        )?;
        positive_in(
            "model.mode_ranking.lane_follow_m",
            ranking.lane_follow_m,
            Ranking::MAX_WIDTH_M,
            "ours: 0.5 m",
        )?;
        range_in(
            "model.mode_ranking.lane_follow_weight",
            ranking.lane_follow_weight,
            0.0,
            Ranking::MAX_WEIGHT,
            "ours: 1",
        )?;
        range_in(
            "model.mode_ranking.standing_weight",
            ranking.standing_weight,
            0.0,
            Ranking::MAX_WEIGHT,
            "default 1",
        )?;
        Ok(())
    }

    /// Size of the mixture parameters fed back into the TRC as `p`: per mode
    /// position mean (2), velocity mean (2), velocity and position log-stds (4), logit (1).
    pub fn p_dim(&self) -> usize {
        self.modes * 9
    }

    /// Network outputs per mode: velocity mean (2), velocity log-std (2), position log-std (2), logit (1).
    pub fn out_per_mode(&self) -> usize {
        7
    }
}
