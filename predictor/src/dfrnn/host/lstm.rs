//! The encoder LSTM's recurrence on host buffers.

use super::cell::lstm_cell;
use super::dense::{Dense, Layout};
use super::{to_host, to_tensor};
use burn::nn::Linear;
use burn::prelude::*;

/// The last hidden state `[N, H]` of the LSTM whose input projections of
/// every step are `gates_x` `[N, T, 4H]` (with the gate biases) and whose
/// recurrent projection is `recurrent` (`H -> 4H`, no bias), from zero
/// states: the arithmetic of `Encoder::forward` (`nn::encoder`).
pub fn last_hidden(gates_x: Tensor<3>, recurrent: &Linear, hidden: usize) -> Tensor<2> {
    let device = gates_x.device();
    let [n, t, g] = gates_x.dims();
    let gx = to_host(gates_x);
    let wh = Dense::from_linear(recurrent);
    let (mut h, mut h_next, mut c) = (
        vec![0.0f32; n * hidden],
        vec![0.0f32; n * hidden],
        vec![0.0f32; n * hidden],
    );
    let mut gates = vec![0.0f32; n * g];
    for k in 0..t {
        for r in 0..n {
            gates[r * g..(r + 1) * g].copy_from_slice(&gx[(r * t + k) * g..][..g]);
        }
        wh.apply(&h, &mut gates, Layout::dense(n, g), true);
        lstm_cell(hidden, &gates, &mut c, &mut h_next);
        std::mem::swap(&mut h, &mut h_next);
    }
    to_tensor(h, [n, hidden], &device)
}
