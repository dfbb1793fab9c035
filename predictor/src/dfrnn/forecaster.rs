//! `DfRnn`: the trained network as a `sim::Forecaster`. One forward pass per
//! request, batched over every agent of the scene, on a device without
//! autodiff (no graph is recorded). Mode probabilities are the softmax of the
//! time-averaged mode logits; trajectories are the mode means.

use burn::module::Module;
use burn::tensor::Device;
use burn::tensor::activation::softmax;
use std::path::Path;
use trafficloop_sim::{AgentId, Forecast, ForecastError, ForecastRequest, Forecaster, Scene};

use super::batch::Batch;
use super::checkpoint::{Checkpoint, CheckpointError};
use super::features::{Frame, scene_inputs};
use super::model::{DfRnnModel, Net};

/// DF-RNN forecaster.
#[derive(Debug)]
pub struct DfRnn {
    model: DfRnnModel,
    device: Device,
}

impl DfRnn {
    /// Wraps a model for inference (moved to `device` without autodiff).
    pub fn new(model: DfRnnModel, device: &Device) -> Self {
        let device = device.clone().without_autodiff();
        Self {
            model: model.valid().fork(&device),
            device,
        }
    }

    /// Loads a checkpoint onto the Flex CPU device.
    pub fn from_checkpoint(path: &Path) -> Result<Self, CheckpointError> {
        let device = Device::flex();
        let ckpt = Checkpoint::load(path)?;
        Ok(Self::new(ckpt.model(&device, path)?, &device))
    }

    /// The model.
    pub fn model(&self) -> &DfRnnModel {
        &self.model
    }

    /// Forecasts `targets` of `scene` (observed part only is read) for
    /// `horizon` steps with at most `modes` modes.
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
        let inputs = scene_inputs(scene, cfg, targets)
            .map_err(|e| ForecastError::BadInput(e.to_string()))?;
        let frame = Frame {
            origin: inputs.origin,
            rotation: inputs.rotation,
        };
        let batch = Batch::collate(std::slice::from_ref(&inputs), cfg, &self.device, false);
        let pred = self.model.forward(&batch, Net::Full, horizon);
        let i = cfg.modes;
        let probs: Vec<f32> = softmax(
            pred.logits.clone().mean_dim(1).reshape([batch.agents, i]),
            1,
        )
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
        let mut out = Vec::with_capacity(targets.len());
        for id in targets {
            let row = inputs
                .agents
                .iter()
                .position(|a| a == id)
                .expect("targets are always included");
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
