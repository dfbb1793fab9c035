//! The arithmetic of the layers whose implementation depends on the
//! inference engine (burn's ops, the fused ops, host loops): the layers
//! call it through these traits and never choose an engine themselves.
//! [`crate::dfrnn::engine::Engine`] implements them (with
//! [`super::trc::TrcOps`] and [`super::decoder::DecoderOps`]), chosen once
//! per forward pass.

use burn::nn::Linear;
use burn::nn::conv::Conv1d;
use burn::prelude::*;

/// The engine-dependent building blocks of every layer.
pub trait Ops {
    /// `layer.forward(x)`: `x W + b` over the last dimension of `x`.
    fn linear<const D: usize>(&self, layer: &Linear, x: Tensor<D>) -> Tensor<D>;

    /// `conv` over the time axis of `x` `[N, T, C_in]` -> `[N, T, C_out]`.
    fn conv1d(&self, conv: &Conv1d, x: Tensor<3>) -> Tensor<3>;

    /// The last hidden state `[N, H]` of the LSTM whose input projections
    /// of every step are `gates_x` `[N, T, 4H]` (with the gate biases) and
    /// whose recurrent projection is `recurrent` (`H -> 4H`, no bias), from
    /// zero states (the burn-op loop is [`super::encoder::lstm_burn`]).
    fn lstm(&self, gates_x: Tensor<3>, recurrent: &Linear, hidden: usize) -> Tensor<2>;
}
