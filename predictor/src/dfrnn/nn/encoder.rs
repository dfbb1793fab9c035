//! Agent history encoder: two temporal 1-D convolutions, then an LSTM
//! (hand-written cell: the input projection of all steps in one matmul, one
//! `H -> 4H` matmul per step), whose last hidden state is the embedding.
//! Inference on the Flex CPU device runs the recurrence on host buffers
//! (`host::lstm`); training there runs the whole recurrence as one fused,
//! differentiable op (`fused::op::lstm_sequence`): [`Ops::lstm`], as the
//! engine chooses.

use super::ops::Ops;
use burn::nn::conv::{Conv1d, Conv1dConfig};
use burn::nn::{Linear, LinearConfig, PaddingConfig1d};
use burn::prelude::*;
use burn::tensor::activation::{relu, sigmoid, tanh};

/// Configuration of an [`Encoder`].
#[derive(Config, Debug)]
pub struct EncoderConfig {
    /// Features per step.
    pub input: usize,
    /// Convolution channels.
    pub channels: usize,
    /// LSTM hidden size.
    pub hidden: usize,
    /// Convolution kernel (odd, same padding).
    pub kernel: usize,
}

/// Temporal convolutions + LSTM.
#[derive(Module, Debug)]
pub struct Encoder {
    /// First temporal convolution.
    pub conv1: Conv1d,
    /// Second temporal convolution.
    pub conv2: Conv1d,
    /// LSTM input projection to the 4 gates (i, f, g, o), with the gate biases.
    pub lstm_x: Linear,
    /// LSTM recurrent projection to the 4 gates.
    pub lstm_h: Linear,
    /// Hidden size.
    pub hidden: usize,
}

impl EncoderConfig {
    /// Builds the encoder.
    pub fn init(&self, device: &Device) -> Encoder {
        let conv = |i, o| {
            Conv1dConfig::new(i, o, self.kernel)
                .with_padding(PaddingConfig1d::Same)
                .init(device)
        };
        Encoder {
            conv1: conv(self.input, self.channels),
            conv2: conv(self.channels, self.channels),
            lstm_x: LinearConfig::new(self.channels, 4 * self.hidden).init(device),
            lstm_h: LinearConfig::new(self.hidden, 4 * self.hidden)
                .with_bias(false)
                .init(device),
            hidden: self.hidden,
        }
    }
}

impl Encoder {
    /// `history`: `[N, T, F]` -> embedding `[N, hidden]`.
    pub fn forward(&self, ops: &impl Ops, history: Tensor<3>) -> Tensor<2> {
        let x = relu(ops.conv1d(&self.conv1, history));
        let x = relu(ops.conv1d(&self.conv2, x));
        let gates_x = ops.linear(&self.lstm_x, x);
        ops.lstm(gates_x, &self.lstm_h, self.hidden)
    }
}

/// The LSTM recurrence of [`Encoder::forward`] as burn ops: the last hidden
/// state `[N, H]` from the input projections `gates_x` `[N, T, 4H]` and the
/// recurrent projection `recurrent`, from zero states (see [`Ops::lstm`]).
pub fn lstm_burn(gates_x: Tensor<3>, recurrent: &Linear, hidden: usize) -> Tensor<2> {
    let [n, t, _] = gates_x.dims();
    let device = gates_x.device();
    let mut h = Tensor::<2>::zeros([n, hidden], &device);
    let mut c = Tensor::<2>::zeros([n, hidden], &device);
    for k in 0..t {
        let g = gates_x.clone().narrow(1, k, 1).reshape([n, 4 * hidden]) + recurrent.forward(h);
        let mut g = g.chunk(4, 1);
        let o = sigmoid(g.pop().expect("4 gates"));
        let cand = tanh(g.pop().expect("4 gates"));
        let f = sigmoid(g.pop().expect("4 gates"));
        let i = sigmoid(g.pop().expect("4 gates"));
        c = f * c + i * cand;
        h = o * tanh(c.clone());
    }
    h
}
