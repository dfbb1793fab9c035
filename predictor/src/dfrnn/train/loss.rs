//! Training loss: the negative log-likelihood of z = [X, Y, vX, vY] under
//! each step's diagonal-Gaussian mixture, in log space, with the paper's
//! soft winner-takes-all weighting of the modes.
//!
//! Soft WTA multiplies each mode weight w_i by
//! `a_i = exp(m (1 - alpha) (d_hat - FDE_i))` (no gradient through a_i, no
//! renormalisation, ours: applied in log space as `log w_i + log a_i`);
//! alpha = 1 gives the plain mixture NLL, alpha is annealed 1 -> 0.
//!
//! Soft WTA (like the mixture NLL itself, whose responsibilities vanish for
//! far modes) gives a mode that is far from every ground truth no gradient,
//! so such modes are never trained and end up off the road. The optional
//! per-mode regression (ours; the relaxed WTA of Rupprecht et al., ICCV
//! 2017) adds a small Huber loss of every mode's mean path, which keeps
//! each mode near plausible futures.

use burn::prelude::*;
use burn::tensor::activation::log_softmax;

use crate::dfrnn::data::batch::Targets;
use crate::dfrnn::nn::model::Prediction;

/// Soft-WTA settings for one step of training.
#[derive(Debug, Clone, Copy)]
pub struct SoftWta {
    /// Sharpness m (paper: 20).
    pub m: f64,
    /// Distance threshold d_hat (m) (paper: 2).
    pub d_hat: f64,
    /// Annealing alpha in [0, 1] (1 = off).
    pub alpha: f64,
}

/// The loss of one net on one batch.
#[derive(Debug, Clone)]
pub struct Loss {
    /// What is minimised (soft-WTA weighted NLL, or the plain NLL when soft WTA is off).
    pub objective: Tensor<1>,
    /// The plain mixture NLL per known agent-step (logged alongside).
    pub nll: Tensor<1>,
}

/// `log sum_i exp(x_i)` along `dim` (kept), stable.
pub fn log_sum_exp<const D: usize>(x: Tensor<D>, dim: usize) -> Tensor<D> {
    let max = x.clone().detach().max_dim(dim);
    (x - max.clone()).exp().sum_dim(dim).log() + max
}

/// `[N, T, I]`: log w_{t,i} + log N(z_t | mode i) of the ground truth.
pub fn component_log_prob(pred: &Prediction, targets: &Targets) -> Tensor<3> {
    let [n, t, i, _] = pred.pos_mean.dims();
    let z = targets.z.clone().narrow(1, 0, t);
    let gt_pos = z.clone().narrow(2, 0, 2).reshape([n, t, 1, 2]);
    let gt_vel = z.narrow(2, 2, 2).reshape([n, t, 1, 2]);
    let half_log_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
    let gauss = |mean: Tensor<4>, log_std: Tensor<4>, x: Tensor<4>| {
        let r = (x - mean) * log_std.clone().neg().exp();
        (r.powi_scalar(2).mul_scalar(-0.5) - log_std)
            .sub_scalar(half_log_2pi)
            .sum_dim(3)
            .reshape([n, t, i])
    };
    let lp = gauss(pred.pos_mean.clone(), pred.pos_log_std.clone(), gt_pos)
        + gauss(pred.vel_mean.clone(), pred.vel_log_std.clone(), gt_vel);
    log_softmax(pred.logits.clone(), 2) + lp
}

/// `[N, I]`: FDE of each mode's mean at each agent's last known future step (no gradient).
pub fn mode_fde(pred: &Prediction, targets: &Targets) -> Tensor<2> {
    let [n, t, i, _] = pred.pos_mean.dims();
    let last = targets
        .final_step
        .clone()
        .narrow(1, 0, t)
        .reshape([n, t, 1, 1]);
    let gt = targets
        .z
        .clone()
        .narrow(1, 0, t)
        .narrow(2, 0, 2)
        .reshape([n, t, 1, 2]);
    let diff = ((pred.pos_mean.clone().detach() - gt) * last)
        .sum_dim(1)
        .reshape([n, i, 2]);
    diff.powi_scalar(2).sum_dim(2).reshape([n, i]).sqrt()
}

/// `[N, I]`: log a_i = m (1 - alpha) (d_hat - FDE_i), no gradient.
pub fn soft_wta_log_weights(pred: &Prediction, targets: &Targets, wta: SoftWta) -> Tensor<2> {
    mode_fde(pred, targets)
        .neg()
        .add_scalar(wta.d_hat)
        .mul_scalar(wta.m * (1.0 - wta.alpha))
        .detach()
}

/// Mean over known agent-steps of the (soft-WTA weighted) mixture NLL.
pub fn mixture_loss(pred: &Prediction, targets: &Targets, wta: Option<SoftWta>) -> Loss {
    let [n, t, i, _] = pred.pos_mean.dims();
    let lp = component_log_prob(pred, targets);
    let mask =
        targets.step_mask.clone().narrow(1, 0, t) * targets.agent_mask.clone().reshape([n, 1]);
    let count = mask.clone().sum().clamp_min(1.0);
    let mean =
        |per_step: Tensor<3>| (per_step.reshape([n, t]).neg() * mask.clone()).sum() / count.clone();
    let nll = mean(log_sum_exp(lp.clone(), 2));
    let objective = match wta {
        Some(w) => mean(log_sum_exp(
            lp + soft_wta_log_weights(pred, targets, w).reshape([n, 1, i]),
            2,
        )),
        None => nll.clone(),
    };
    Loss { objective, nll }
}

/// Huber transition (m) of [`mode_regression`].
pub const MODE_REGRESSION_HUBER_M: f64 = 1.0;

/// Mean over known agent-steps and over modes of the Huber loss (summed over
/// x and y) of each mode's mean position against the ground truth: the
/// relaxed-WTA term that reaches every mode, whatever the assignment.
pub fn mode_regression(pred: &Prediction, targets: &Targets) -> Tensor<1> {
    let [n, t, _, _] = pred.pos_mean.dims();
    let gt = targets
        .z
        .clone()
        .narrow(1, 0, t)
        .narrow(2, 0, 2)
        .reshape([n, t, 1, 2]);
    let a = (pred.pos_mean.clone() - gt).abs();
    let q = a.clone().clamp_max(MODE_REGRESSION_HUBER_M);
    let huber = (q.clone() * (a - q.mul_scalar(0.5)))
        .sum_dim(3)
        .mean_dim(2)
        .reshape([n, t]);
    let mask =
        targets.step_mask.clone().narrow(1, 0, t) * targets.agent_mask.clone().reshape([n, 1]);
    let count = mask.clone().sum().clamp_min(1.0);
    (huber * mask).sum() / count
}

/// The value of a one-element tensor.
pub fn scalar(t: Tensor<1>) -> f64 {
    t.into_data()
        .try_to_vec::<f32>()
        .map(|v| v[0] as f64)
        .unwrap_or(f64::NAN)
}
