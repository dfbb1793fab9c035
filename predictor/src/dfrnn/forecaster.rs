//! `DfRnn`: the trained network as a `sim::Forecaster`. One forward pass per
//! request: the targets are grouped by proximity ([`target_groups`]), each
//! group is one input scene centred on it, all groups one batch, on a device without
//! autodiff (no graph is recorded). Mode probabilities are the softmax of the
//! time-averaged mode logits; trajectories are the mode means.
//!
//! A model forecasts at most the horizon it was trained for (its
//! `ModelConfig::fut_steps`); a longer one is refused (`BadInput`) rather
//! than extrapolated by a decoder never trained past it. Shorter horizons
//! are the first steps of the trained one.

use burn::module::Module;
use burn::tensor::Device;
use burn::tensor::activation::softmax;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use trafficloop_sim::{AgentId, Forecast, ForecastError, ForecastRequest, Forecaster, Scene};

use super::batch::Batch;
use super::checkpoint::{Checkpoint, CheckpointError};
use super::features::{Frame, scene_inputs_around};
use super::model::{DfRnnModel, Net};

/// Targets within this distance (m) of a group's anchor share its input
/// scene (its frame, its nearest agents and lane segments); farther ones get
/// their own. One input scene around the focal agent alone leaves targets
/// far from it with no lanes (the map is the 48 segments nearest the anchor).
pub const GROUP_RADIUS_M: f64 = 15.0;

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
        if modes == 0 || horizon == 0 {
            return Err(ForecastError::BadInput(format!(
                "dfrnn: asked for {modes} modes and {horizon} steps; both must be >= 1"
            )));
        }
        let cfg = &self.model.cfg;
        if horizon > cfg.fut_steps {
            let model = match &self.checkpoint {
                Some(p) => format!("the checkpoint {}", p.display()),
                None => "this model".to_string(),
            };
            return Err(ForecastError::BadInput(format!(
                "dfrnn: {model} was trained to forecast {} future steps ({:.1} s), not the {horizon} steps ({:.1} s) asked: ask for at most {} steps (`trafficloop eval --horizon {}`; in a scenario file `forecasting.fut_steps`) or use a checkpoint trained on {horizon}-step futures (`trafficloop train` with `model.fut_steps = {horizon}` on data of that window, e.g. `trafficloop generate --window av2`)",
                cfg.fut_steps,
                cfg.fut_steps as f64 * cfg.dt,
                horizon as f64 * cfg.dt,
                cfg.fut_steps,
                cfg.fut_steps
            )));
        }
        let bad = |e: super::features::FeatureError| ForecastError::BadInput(e.to_string());
        // One input scene per group of nearby targets, centred on its first.
        let groups = target_groups(scene, targets, GROUP_RADIUS_M);
        let inputs = groups
            .iter()
            .map(|g| scene_inputs_around(scene, g[0], cfg, g))
            .collect::<Result<Vec<_>, _>>()
            .map_err(bad)?;
        let batch = Batch::collate(&inputs, cfg, &self.device, false);
        let pred = self.model.forward(&batch, Net::Full, horizon);
        let i = cfg.modes;
        let rows = batch.scenes * batch.agents;
        let probs: Vec<f32> = softmax(pred.logits.clone().mean_dim(1).reshape([rows, i]), 1)
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| ForecastError::Failed(format!("{e:?}")))?;
        let pos: Vec<f32> = pred
            .pos_mean
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| ForecastError::Failed(format!("{e:?}")))?;
        let std: Vec<f32> = pred
            .pos_log_std
            .exp()
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| ForecastError::Failed(format!("{e:?}")))?;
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
            let row = g * batch.agents + agent;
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
                                .map(|t| (std[at(t, k)] as f64, std[at(t, k) + 1] as f64))
                                .collect()
                        })
                        .collect(),
                ),
            });
        }
        Ok(out)
    }
}

impl Forecaster for DfRnn {
    fn name(&self) -> &str {
        "dfrnn"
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
