//! The choice of how DF-RNN's layers run, made once per forward pass:
//! [`DfRnnModel::forward`] picks an [`Engine`] for the batch's device and
//! runs the network through it ([`DfRnnModel::forward_with`]).
//!
//! - [`Engine::Host`]: inference (no autodiff) on the Flex CPU device, the
//!   recurrent loops on host buffers (`host`: the encoder LSTM, the
//!   interactive decoder) and the linear layers and temporal convolutions
//!   as the fused ops of `fused`; how DF-RNN forecasts.
//! - [`Engine::Fused`]: training (autodiff) on the Flex device, the
//!   recurrent cells, linear layers and convolutions as the fused
//!   differentiable ops of `fused`.
//! - [`Engine::Burn`]: burn's ops throughout (other devices, or with the
//!   switches below off).
//!
//! The layers (`nn`) know only the traits [`Ops`], [`TrcOps`] and
//! [`DecoderOps`]; `host` and `fused` know no layer. This module is the
//! one place that sees both: it implements the traits for [`Engine`] and
//! copies the layers' weights into the host loops.

use burn::nn::Linear;
use burn::nn::conv::Conv1d;
use burn::prelude::*;
use std::sync::LazyLock;
use std::sync::atomic::{AtomicBool, Ordering};

use super::config::ModelConfig;
use super::data::batch::{Batch, BatchGeometry};
use super::host::attention::HostBlock;
use super::host::dense::Dense;
use super::host::trc::HostTrc;
use super::host::{to_host, to_tensor};
use super::nn::decoder::{Decoder, DecoderOps, DecoderStart, Prediction};
use super::nn::encoder::lstm_burn;
use super::nn::model::{DfRnnModel, Net};
use super::nn::ops::Ops;
use super::nn::social::InteractionBlock;
use super::nn::trc::{Trc, TrcOps};
use super::{fused, host};

static ENABLED: AtomicBool = AtomicBool::new(true);

/// The device the fused path runs on, built once rather than per call.
static FLEX: LazyLock<Device> = LazyLock::new(Device::flex);

/// Whether training takes the fused cells of `fused::op`.
static TRAINING: AtomicBool = AtomicBool::new(true);

/// Turns the host inference path (fused cells and the host loops of
/// `host`) on (the default) or off for the whole process, so that
/// a benchmark can time it against burn's ops side by side in one run.
pub fn set_enabled(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// Turns the fused training ops (the cells of `fused::op`, the layers of
/// `fused::linear` and `fused::conv`) on (the default) or off for the whole process, for the same
/// side-by-side timing and for tests that check them against burn's
/// autodiff of burn's ops.
pub fn set_training_enabled(on: bool) {
    TRAINING.store(on, Ordering::Relaxed);
}

/// The lock of the switches in tests: a test that reads them holds it,
/// with the host inference path and the fused training ops set as asked.
#[cfg(test)]
pub(crate) fn switches(inference: bool, training: bool) -> std::sync::MutexGuard<'static, ()> {
    static SWITCHES: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let guard = SWITCHES.lock().unwrap_or_else(|e| e.into_inner());
    set_enabled(inference);
    set_training_enabled(training);
    guard
}

/// How a forward pass runs the layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// burn's ops throughout.
    Burn,
    /// Training on the Flex device: the fused differentiable ops.
    Fused,
    /// Inference on the Flex device: host loops and fused layers.
    Host,
}

impl Engine {
    /// The engine of a forward pass on `device`: [`Engine::Host`] when the
    /// host path is enabled and `device` is the Flex device without
    /// autodiff, [`Engine::Fused`] when the fused training ops are enabled
    /// and `device` is the Flex device with autodiff, else [`Engine::Burn`].
    pub fn for_device(device: &Device) -> Self {
        if device.is_autodiff() {
            if TRAINING.load(Ordering::Relaxed) && device.clone().inner() == *FLEX {
                return Engine::Fused;
            }
        } else if ENABLED.load(Ordering::Relaxed) && *device == *FLEX {
            return Engine::Host;
        }
        Engine::Burn
    }
}

impl DfRnnModel {
    /// Runs one net over a batch for `horizon` future steps, through the
    /// engine of the batch's device ([`Engine::for_device`]).
    pub fn forward(&self, batch: &Batch, net: Net, horizon: usize) -> Prediction {
        let engine = Engine::for_device(&batch.history.device());
        self.forward_with(&engine, batch, net, horizon)
    }
}

impl Ops for Engine {
    fn linear<const D: usize>(&self, layer: &Linear, x: Tensor<D>) -> Tensor<D> {
        match self {
            Engine::Burn => layer.forward(x),
            Engine::Fused | Engine::Host => fused::linear::forward(layer, x),
        }
    }

    fn conv1d(&self, conv: &Conv1d, x: Tensor<3>) -> Tensor<3> {
        match self {
            Engine::Burn => conv.forward(x.swap_dims(1, 2)).swap_dims(1, 2),
            Engine::Fused | Engine::Host => fused::conv::forward(conv, x),
        }
    }

    fn lstm(&self, gates_x: Tensor<3>, recurrent: &Linear, hidden: usize) -> Tensor<2> {
        match self {
            Engine::Host => host::lstm::last_hidden(gates_x, recurrent, hidden),
            Engine::Fused => fused::op::lstm_sequence(gates_x, recurrent.weight.val()),
            Engine::Burn => lstm_burn(gates_x, recurrent, hidden),
        }
    }
}

impl TrcOps for Engine {
    fn trc_step(
        &self,
        trc: &Trc,
        h: Tensor<2>,
        s: Option<Tensor<2>>,
        p: Tensor<2>,
        c_prev: Tensor<2>,
    ) -> (Tensor<2>, Tensor<2>) {
        match self {
            Engine::Host => {
                let n = trc.hidden;
                let device = h.device();
                let [rows, _] = c_prev.dims();
                let mut c = to_host(c_prev);
                let mut h_new = vec![0.0; rows * n];
                host_trc(trc).step(
                    &to_host(h),
                    s.map(to_host).as_deref(),
                    &to_host(p),
                    &mut c,
                    &mut Vec::new(),
                    &mut h_new,
                );
                (
                    to_tensor(h_new, [rows, n], &device),
                    to_tensor(c, [rows, n], &device),
                )
            }
            Engine::Fused => {
                let hh = self.linear(&trc.h_proj, h);
                let s = s.map(|s| self.linear(&trc.s_proj, s));
                fused::op::trc_step(hh, s, self.linear(&trc.p_proj, p), c_prev)
            }
            Engine::Burn => trc.step_ops(self, h, s, p, c_prev),
        }
    }
}

impl DecoderOps for Engine {
    fn decode(
        &self,
        decoder: &Decoder,
        start: DecoderStart,
        geo: &BatchGeometry,
        horizon: usize,
        cfg: &ModelConfig,
    ) -> Prediction {
        match self {
            Engine::Host => host_decode(decoder, start, geo, horizon, cfg),
            Engine::Fused | Engine::Burn => decoder.run(self, start, geo, horizon, cfg),
        }
    }
}

/// The host weights of a [`Trc`].
fn host_trc(trc: &Trc) -> HostTrc {
    HostTrc::new(&trc.h_proj, &trc.s_proj, &trc.p_proj, trc.hidden)
}

/// The host weights of an [`InteractionBlock`].
fn host_block(block: &InteractionBlock) -> HostBlock {
    HostBlock::new(&block.qkv, &block.fuse, block.heads)
}

/// [`Decoder::run`] on host buffers (`host::decoder`), the map fused
/// through the decoder's layers on [`Engine::Host`].
fn host_decode(
    decoder: &Decoder,
    start: DecoderStart,
    geo: &BatchGeometry,
    horizon: usize,
    cfg: &ModelConfig,
) -> Prediction {
    let weights = host::decoder::Weights {
        trc: host_trc(&decoder.trc),
        social: decoder
            .social
            .as_ref()
            .filter(|_| start.social)
            .map(host_block),
        fc: [
            Dense::from_linear(&decoder.head.fc1),
            Dense::from_linear(&decoder.head.fc2),
            Dense::from_linear(&decoder.head.fc3),
        ],
    };
    let (b, a) = start.shape;
    let device = start.h.device();
    let lanes = start.lanes;
    let mut fuse = lanes.as_ref().map(|lanes| {
        move |h: Tensor<2>, pos: &[[f32; 2]], vel: &[[f32; 2]]| {
            decoder.fuse_map_at(&Engine::Host, h, pos, vel, lanes, geo, (b, a), cfg)
        }
    });
    let start = host::decoder::Start {
        shape: start.shape,
        h: start.h,
        c: start.c,
        s: start.s,
        last_pos: start.last_pos,
        last_vel: start.last_vel,
    };
    let out = host::decoder::run(
        &weights,
        start,
        &geo.agent_mask,
        fuse.as_mut().map(|f| f as &mut host::decoder::FuseMap<'_>),
        horizon,
        cfg,
    );
    let (pos_mean, vel_mean, pos_log_std, vel_log_std, logits) = out.into_tensors(b * a, &device);
    Prediction {
        pos_mean,
        vel_mean,
        pos_log_std,
        vel_log_std,
        logits,
    }
}

#[cfg(test)]
mod tests;
