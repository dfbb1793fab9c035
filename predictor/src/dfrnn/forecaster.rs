//! `DfRnn`: the trained network as a `sim::Forecaster`. The targets are
//! grouped by proximity ([`target_groups`]), each group is one input scene
//! centred on it; what the groups' input scenes share (every agent's
//! Kalman-smoothed window, every lane's resampled centerline) is computed
//! once per request ([`SharedFeatures`]); the groups run through the network
//! in padded batches of [`GROUPS_PER_PASS`], the batches in parallel on the
//! rayon pool, on a device without autodiff (no graph is recorded). Mode
//! probabilities are the softmax of the time-averaged mode logits;
//! trajectories are the mode means. [`Batching`] keeps the earlier ways
//! (all groups one batch; each group alone) for the equivalence test
//! (`tests/dfrnn_batched.rs`: the same forecasts to 1e-5 m).
//!
//! With `model.lane_projection` on, each mode that follows a lane is then
//! redrawn on the lane's centerline (`crate::lane_projection`), and with
//! `model.lane_completion` on the least likely modes give way to the lane
//! branches the others left out (`crate::lane_completion`); with
//! `model.mode_ranking` on, last, the probabilities are re-weighed by where
//! the modes end (`crate::mode_ranking`).
//!
//! A model forecasts at most the horizon it was trained for (its
//! `ModelConfig::fut_steps`); a longer one is refused (`BadInput`) rather
//! than extrapolated by a decoder never trained past it. Shorter horizons
//! are the first steps of the trained one.

use burn::module::Module;
use burn::tensor::Device;
use burn::tensor::activation::softmax;
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use trafficloop_core::{
    AgentId, Forecast, ForecastError, ForecastRequest, ForecastSetting, Forecaster, Scene,
    SettingField, SettingMismatch,
};

use super::checkpoint::{Checkpoint, CheckpointError};
use super::data::batch::Batch;
use super::data::features::{
    Frame, SceneInputs, SharedFeatures, scene_inputs_around, scene_inputs_shared,
};
use super::nn::model::{DfRnnModel, Net};
use crate::baselines::history::{Present, present_state};
use crate::refinement::Refinements;

/// Targets within this distance (m) of a group's anchor share its input
/// scene (its frame, its nearest agents and lane segments); farther ones get
/// their own. One input scene around the focal agent alone leaves targets
/// far from it with no lanes (the map is the 48 segments nearest the anchor).
pub const GROUP_RADIUS_M: f64 = 15.0;

/// The batched path runs the groups of a request in passes of at most this
/// many (each one padded batch), the passes in parallel on the rayon pool. A
/// fixed size, not one per thread: the batches, and so the forecasts' bits,
/// do not depend on the thread count.
pub const GROUPS_PER_PASS: usize = 8;

/// Groups `targets` greedily: the first ungrouped target (the scene's focal
/// agent first when it is a target) anchors a group with every ungrouped
/// target within `radius` of it at the present step. Targets without a
/// present state form their own group (feature building then names them).
pub fn target_groups(scene: &Scene, targets: &[AgentId], radius: f64) -> Vec<Vec<AgentId>> {
    let present = scene.obs_steps.saturating_sub(1);
    let position = |id: AgentId| {
        scene
            .track(id)
            .and_then(|t| t.states.get(present))
            .filter(|s| s.valid)
            .map(|s| s.position)
    };
    let mut left: Vec<AgentId> = Vec::with_capacity(targets.len());
    if targets.contains(&scene.focal) {
        left.push(scene.focal);
    }
    left.extend(targets.iter().copied().filter(|id| *id != scene.focal));
    let mut groups = Vec::new();
    while !left.is_empty() {
        let anchor = left[0];
        let at = position(anchor);
        let (members, rest): (Vec<AgentId>, Vec<AgentId>) =
            left.iter().partition(|&&id| match (at, position(id)) {
                _ if id == anchor => true,
                (Some(a), Some(b)) => (b - a).norm() <= radius,
                _ => false,
            });
        groups.push(members);
        left = rest;
    }
    groups
}

/// How [`DfRnn::predict_with`] runs the groups of a request through the network.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Batching {
    /// What [`DfRnn::predict`] does: the groups' input scenes built with
    /// what they share computed once per request ([`SharedFeatures`]: each
    /// agent's smoothed history, each lane's resampled centerline), then
    /// padded batches of [`GROUPS_PER_PASS`] groups of similar polyline and
    /// agent counts, one forward pass each, the passes in parallel.
    Batched,
    /// Every group's input scene built on its own, all of them one padded
    /// batch, one forward pass (the forecaster before the shared features).
    Collated,
    /// Every group's input scene built on its own and run through the
    /// network alone (the reference of the equivalence test).
    PerGroup,
}

/// DF-RNN forecaster.
#[derive(Debug)]
pub struct DfRnn {
    model: DfRnnModel,
    device: Device,
    /// The checkpoint it was loaded from, for messages.
    checkpoint: Option<PathBuf>,
}

impl DfRnn {
    /// Wraps a model for inference (moved to `device` without autodiff).
    pub fn new(model: DfRnnModel, device: &Device) -> Self {
        let device = device.clone().without_autodiff();
        Self {
            model: model.valid().fork(&device),
            device,
            checkpoint: None,
        }
    }

    /// Loads a checkpoint onto the Flex CPU device.
    pub fn from_checkpoint(path: &Path) -> Result<Self, CheckpointError> {
        let device = Device::flex();
        let ckpt = Checkpoint::load(path)?;
        Ok(Self {
            checkpoint: Some(path.to_path_buf()),
            ..Self::new(ckpt.model(&device, path)?, &device)
        })
    }

    /// The model.
    pub fn model(&self) -> &DfRnnModel {
        &self.model
    }

    /// The longest horizon (future steps) it forecasts: the one it was
    /// trained for.
    pub fn trained_horizon(&self) -> usize {
        self.model.cfg.fut_steps
    }

    /// Forecasts `targets` of `scene` (observed part only is read) for
    /// `horizon` steps (at most [`DfRnn::trained_horizon`]) with at most
    /// `modes` modes.
    pub fn predict(
        &self,
        scene: &Scene,
        targets: &[AgentId],
        horizon: usize,
        modes: usize,
    ) -> Result<Vec<Forecast>, ForecastError> {
        self.predict_with(scene, targets, horizon, modes, Batching::Batched)
    }

    /// [`DfRnn::predict`] on the given [`Batching`] (for the equivalence
    /// test; every path gives the same forecasts).
    #[doc(hidden)]
    pub fn predict_with(
        &self,
        scene: &Scene,
        targets: &[AgentId],
        horizon: usize,
        modes: usize,
        path: Batching,
    ) -> Result<Vec<Forecast>, ForecastError> {
        if modes == 0 || horizon == 0 {
            return Err(ForecastError::BadInput(format!(
                "dfrnn: asked for {modes} modes and {horizon} steps; both must be >= 1"
            )));
        }
        if horizon > self.model.cfg.fut_steps {
            return Err(ForecastError::BadInput(self.horizon_refusal(horizon)));
        }
        let cfg = &self.model.cfg;
        let bad = |e: super::data::features::FeatureError| ForecastError::BadInput(e.to_string());
        let failed = |e| ForecastError::Failed(format!("{e:?}"));
        // One input scene per group of nearby targets, centred on its first.
        let mut groups = target_groups(scene, targets, GROUP_RADIUS_M);
        let mut shared = SharedFeatures::default();
        let mut inputs = match path {
            Batching::Batched => groups
                .iter()
                .map(|g| scene_inputs_shared(scene, g[0], cfg, g, &mut shared))
                .collect::<Result<Vec<_>, _>>(),
            Batching::Collated | Batching::PerGroup => groups
                .iter()
                .map(|g| scene_inputs_around(scene, g[0], cfg, g))
                .collect::<Result<Vec<_>, _>>(),
        }
        .map_err(bad)?;
        if path == Batching::Batched {
            // Groups of similar size share a pass: less padding.
            let mut both: Vec<_> = groups.into_iter().zip(inputs).collect();
            both.sort_by_key(|(_, inp)| (inp.polylines.len(), inp.agents.len()));
            (groups, inputs) = both.into_iter().unzip();
        }
        let chunk = GROUPS_PER_PASS;
        // Per group: its outputs and its row block in them.
        let outputs: Vec<Outputs> = match path {
            Batching::PerGroup => inputs
                .iter()
                .map(|inp| self.run(std::slice::from_ref(inp), horizon))
                .collect::<Result<_, _>>()
                .map_err(failed)?,
            Batching::Collated => vec![self.run(&inputs, horizon).map_err(failed)?],
            Batching::Batched => inputs
                .par_chunks(chunk)
                .map(|c| self.run(c, horizon))
                .collect::<Result<_, _>>()
                .map_err(failed)?,
        };
        let block = |g: usize| match path {
            Batching::PerGroup => (&outputs[g], 0),
            Batching::Collated => (&outputs[0], g),
            Batching::Batched => (&outputs[g / chunk], g % chunk),
        };
        let i = cfg.modes;
        let keep = modes.min(i);
        // (input scene, agent row) of each target: a group's targets follow
        // its anchor in its input agent order.
        let slot: HashMap<AgentId, (usize, usize)> = groups
            .iter()
            .enumerate()
            .flat_map(|(g, members)| {
                let agents = &inputs[g].agents;
                members.iter().map(move |id| {
                    let row = agents.iter().position(|a| a == id);
                    (*id, (g, row.expect("a group's targets are in its inputs")))
                })
            })
            .collect();
        let mut out = Vec::with_capacity(targets.len());
        for id in targets {
            let (g, agent) = slot[id];
            let inp = &inputs[g];
            let frame = Frame {
                origin: inp.origin,
                rotation: inp.rotation,
            };
            let (o, scene_row) = block(g);
            let (probs, pos, std) = (&o.probs, &o.pos, &o.std);
            let row = scene_row * o.agents + agent;
            let p = &probs[row * i..(row + 1) * i];
            let mut order: Vec<usize> = (0..i).collect();
            order.sort_by(|a, b| p[*b].total_cmp(&p[*a]));
            order.truncate(keep);
            let total: f64 = order.iter().map(|k| p[*k] as f64).sum();
            let at = |t: usize, k: usize| ((row * horizon + t) * i + k) * 2;
            out.push(Forecast {
                agent: *id,
                modes: order
                    .iter()
                    .map(|&k| {
                        (0..horizon)
                            .map(|t| frame.to_world(pos[at(t, k)], pos[at(t, k) + 1]))
                            .collect()
                    })
                    .collect(),
                probabilities: order.iter().map(|k| p[*k] as f64 / total).collect(),
                std_devs: Some(
                    order
                        .iter()
                        .map(|&k| {
                            (0..horizon)
                                .map(|t| frame.std_to_world(std[at(t, k)], std[at(t, k) + 1]))
                                .collect()
                        })
                        .collect(),
                ),
            });
        }
        // The projection's present states: the features' smoothing where it
        // smoothed the same window (the scene observes the model's steps).
        let same_window = scene.obs_steps == cfg.obs_steps;
        let from_features = |id| {
            let sm = shared.smoothed(id).filter(|_| same_window)?;
            let track = scene.track(id)?;
            let last = Present::last_observed(track, scene.obs_steps)?;
            Some(Present::from_smoothed(track, last, sm))
        };
        let present =
            |id| from_features(id).map_or_else(|| present_state(scene, id, &cfg.smoother), Ok);
        let refinements = Refinements {
            projection: cfg.lane_projection,
            completion: cfg.lane_completion,
            ranking: cfg.mode_ranking,
        };
        refinements.apply_from(scene, &mut out, present)?;
        Ok(out)
    }

    /// One forward pass of the full net over `inputs` (padded into one batch).
    fn run(
        &self,
        inputs: &[SceneInputs],
        horizon: usize,
    ) -> Result<Outputs, burn::tensor::DataError> {
        let cfg = &self.model.cfg;
        let batch = Batch::collate(inputs, cfg, &self.device, false);
        let pred = self.model.forward(&batch, Net::Full, horizon);
        let i = cfg.modes;
        let rows = batch.scenes * batch.agents;
        Ok(Outputs {
            agents: batch.agents,
            probs: softmax(pred.logits.clone().mean_dim(1).reshape([rows, i]), 1)
                .into_data()
                .try_to_vec::<f32>()?,
            pos: pred.pos_mean.into_data().try_to_vec::<f32>()?,
            std: pred.pos_log_std.exp().into_data().try_to_vec::<f32>()?,
        })
    }
}

/// A forward pass's outputs on the host, row-major over `[scene * agents + agent]`.
struct Outputs {
    /// Agents per scene in the batch (padded).
    agents: usize,
    /// `[row, mode]` mode probabilities.
    probs: Vec<f32>,
    /// `[row, step, mode, 2]` position means (scene frame).
    pos: Vec<f32>,
    /// `[row, step, mode, 2]` position standard deviations.
    std: Vec<f32>,
}

impl DfRnn {
    /// How messages name the model.
    fn what(&self) -> String {
        match &self.checkpoint {
            Some(p) => format!("the checkpoint {}", p.display()),
            None => "this model".to_string(),
        }
    }

    /// Why `horizon` future steps cannot be forecast, and what to do.
    fn horizon_refusal(&self, horizon: usize) -> String {
        let cfg = &self.model.cfg;
        format!(
            "dfrnn: {} was trained to forecast {} future steps ({:.1} s), not the {horizon} steps ({:.1} s) asked: ask for at most {} steps (`trafficloop eval --horizon {}`; in a scenario file `forecasting.fut_steps`) or use a checkpoint trained on {horizon}-step futures (`trafficloop train` with `model.fut_steps = {horizon}` on data of that window, e.g. `trafficloop generate --window av2`)",
            self.what(),
            cfg.fut_steps,
            cfg.fut_steps as f64 * cfg.dt,
            horizon as f64 * cfg.dt,
            cfg.fut_steps,
            cfg.fut_steps
        )
    }
}

impl Forecaster for DfRnn {
    fn name(&self) -> &str {
        "dfrnn"
    }

    fn check_setting(&self, s: &ForecastSetting) -> Result<(), SettingMismatch> {
        let cfg = &self.model.cfg;
        let refuse = |field, message| Err(SettingMismatch { field, message });
        if s.obs_steps < cfg.obs_steps {
            return refuse(
                SettingField::ObsSteps,
                format!(
                    "dfrnn: {} reads {} observed steps (model.obs_steps), the scenes have {}: observe at least {} steps, or use a checkpoint trained with model.obs_steps <= {}",
                    self.what(),
                    cfg.obs_steps,
                    s.obs_steps,
                    cfg.obs_steps,
                    s.obs_steps
                ),
            );
        }
        if s.horizon > cfg.fut_steps {
            return refuse(SettingField::Horizon, self.horizon_refusal(s.horizon));
        }
        if (s.dt - cfg.dt).abs() > 1e-9 * cfg.dt.abs().max(1.0) {
            return refuse(
                SettingField::Dt,
                format!(
                    "dfrnn: {} was trained on {} s steps (model.dt), the scenes step {} s: its velocities and horizons would be off by {:.2}x; use scenes at {} s, or a checkpoint trained on data at {} s",
                    self.what(),
                    cfg.dt,
                    s.dt,
                    s.dt / cfg.dt,
                    cfg.dt,
                    s.dt
                ),
            );
        }
        Ok(())
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        self.predict(
            request.scene,
            request.targets,
            request.horizon,
            request.modes,
        )
    }
}
