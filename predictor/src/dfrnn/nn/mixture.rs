//! Output head: three fully connected layers turn the decoder state into
//! the parameters of a diagonal-Gaussian mixture over velocity and position
//! (I modes): velocity means and log-stds, position log-stds, mode logits.
//! Position means come from integrating the velocities (see `decoder`).

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

use super::ops::Ops;

/// Configuration of a [`MixtureHead`].
#[derive(Config, Debug)]
pub struct MixtureHeadConfig {
    /// Input size (decoder state).
    pub input: usize,
    /// Hidden size of the first two layers.
    pub hidden: usize,
    /// Modes I.
    pub modes: usize,
}

/// FC -> ReLU -> FC -> ReLU -> FC.
#[derive(Module, Debug)]
pub struct MixtureHead {
    /// First layer.
    pub fc1: Linear,
    /// Second layer.
    pub fc2: Linear,
    /// Output layer, 7 values per mode.
    pub fc3: Linear,
    /// Modes.
    pub modes: usize,
}

/// Mixture parameters of one step, before position integration.
#[derive(Debug, Clone)]
pub struct StepMixture {
    /// `[N, I, 2]` velocity means (m/s).
    pub vel_mean: Tensor<3>,
    /// `[N, I, 2]` velocity log standard deviations.
    pub vel_log_std: Tensor<3>,
    /// `[N, I, 2]` position log standard deviations (predicted per step, not integrated).
    pub pos_log_std: Tensor<3>,
    /// `[N, I]` mode logits.
    pub logits: Tensor<2>,
}

impl MixtureHeadConfig {
    /// Builds the head.
    pub fn init(&self, device: &Device) -> MixtureHead {
        MixtureHead {
            fc1: LinearConfig::new(self.input, self.hidden).init(device),
            fc2: LinearConfig::new(self.hidden, self.hidden).init(device),
            fc3: LinearConfig::new(self.hidden, 7 * self.modes).init(device),
            modes: self.modes,
        }
    }
}

impl MixtureHead {
    /// `x`: `[N, D]`. Velocities are scaled by `velocity_scale`; log-stds are
    /// squashed smoothly into `(-limit, limit)` by `limit * tanh(x / limit)`.
    pub fn forward(
        &self,
        ops: &impl Ops,
        x: Tensor<2>,
        velocity_scale: f64,
        limit: f64,
    ) -> StepMixture {
        let n = x.dims()[0];
        let out = ops.linear(
            &self.fc3,
            relu(ops.linear(&self.fc2, relu(ops.linear(&self.fc1, x)))),
        );
        let out = out.reshape([n, self.modes, 7]);
        let squash = |t: Tensor<3>| t.div_scalar(limit).tanh().mul_scalar(limit);
        StepMixture {
            vel_mean: out.clone().narrow(2, 0, 2).mul_scalar(velocity_scale),
            vel_log_std: squash(out.clone().narrow(2, 2, 2)),
            pos_log_std: squash(out.clone().narrow(2, 4, 2)),
            logits: out.narrow(2, 6, 1).reshape([n, self.modes]),
        }
    }
}
