//! The encoder LSTM over all observed steps on host buffers, for training:
//! a forward pass that keeps every step's states and gate activations (the
//! tape) and backpropagation through time over it.
//!
//! As burn ops, each step's input gates are a slice of the `[N, T, 4H]`
//! projection of all steps, and the backward of each slice is a zeroed
//! `[N, T, 4H]` tensor with one step filled in, then added to the others:
//! T full-size fills and additions per encoder pass. Here the gradient of
//! the whole projection is written once, step by step, and the recurrent
//! weight's gradient accumulates in one `gemm` per step.

use super::train::{self, CellKind};
use crate::dfrnn::host::dense::{Layout, matmul_rows};

/// What the backward pass needs of a forward pass: `[T+1, N, H]` hidden and
/// cell states (the zero start first), `[T, N, 4H]` gate activations and
/// `[T, N, H]` `tanh c`.
#[derive(Debug)]
pub struct Tape {
    rows: usize,
    steps: usize,
    hidden: usize,
    hs: Vec<f32>,
    cs: Vec<f32>,
    acts: Vec<f32>,
    tanh_c: Vec<f32>,
}

impl Tape {
    /// The last hidden state `[N, H]`.
    pub fn last_hidden(&self) -> &[f32] {
        let size = self.rows * self.hidden;
        &self.hs[self.steps * size..]
    }
}

/// Runs the LSTM from zero states over `gates_x` `[N, T, 4H]` (the input
/// projections of every step, with the biases) with the recurrent weight
/// `w` `[H, 4H]` (`gates = gates_x[:, t] + h w`).
pub fn forward(gates_x: &[f32], [rows, steps, width]: [usize; 3], w: &[f32]) -> Tape {
    let hidden = width / 4;
    assert!(
        width == 4 * hidden && gates_x.len() == rows * steps * width && w.len() == hidden * width,
        "LSTM sequence: gates [{rows}, {steps}, {width}] or weight of {} elements do not fit",
        w.len()
    );
    let size = rows * hidden;
    let mut tape = Tape {
        rows,
        steps,
        hidden,
        hs: vec![0.0; (steps + 1) * size],
        cs: vec![0.0; (steps + 1) * size],
        acts: vec![0.0; steps * rows * width],
        tanh_c: vec![0.0; steps * size],
    };
    let mut gates = vec![0.0; rows * width];
    for k in 0..steps {
        for (r, row) in gates.chunks_exact_mut(width).enumerate() {
            row.copy_from_slice(&gates_x[(r * steps + k) * width..][..width]);
        }
        let (h_done, h_next) = tape.hs.split_at_mut((k + 1) * size);
        let h = &h_done[k * size..];
        matmul_rows(
            (h, Layout::dense(rows, hidden)),
            (w, Layout::dense(hidden, width)),
            &mut gates,
            true,
        );
        let (c_done, c_next) = tape.cs.split_at_mut((k + 1) * size);
        train::forward_rows(
            CellKind::Lstm,
            hidden,
            &gates,
            &c_done[k * size..],
            &mut h_next[..size],
            &mut c_next[..size],
            &mut tape.acts[k * rows * width..][..rows * width],
            &mut tape.tanh_c[k * size..][..size],
        );
    }
    tape
}

/// Backpropagation through time: from the gradient `d_last` `[N, H]` of
/// the last hidden state, the gradients of `gates_x` `[N, T, 4H]` and of
/// the recurrent weight `w` `[H, 4H]`.
pub fn backward(tape: &Tape, w: &[f32], d_last: &[f32]) -> (Vec<f32>, Vec<f32>) {
    let (rows, steps, hidden) = (tape.rows, tape.steps, tape.hidden);
    let (size, width) = (rows * hidden, 4 * hidden);
    assert_eq!(
        d_last.len(),
        size,
        "LSTM sequence: the output gradient is not [N, H]"
    );
    let mut d_gates_x = vec![0.0; rows * steps * width];
    let mut d_w = vec![0.0; hidden * width];
    let (mut dh, mut dc, mut dc_prev) = (d_last.to_vec(), vec![0.0; size], vec![0.0; size]);
    let mut d_gates = vec![0.0; rows * width];
    for k in (0..steps).rev() {
        train::backward_rows(
            CellKind::Lstm,
            hidden,
            (&dh, &dc),
            &tape.acts[k * rows * width..][..rows * width],
            &tape.cs[k * size..][..size],
            &tape.tanh_c[k * size..][..size],
            &mut d_gates,
            &mut dc_prev,
        );
        for (r, row) in d_gates.chunks_exact(width).enumerate() {
            d_gates_x[(r * steps + k) * width..][..width].copy_from_slice(row);
        }
        // h_0 is zero: the first step adds nothing to d_w and has no dh before it.
        if k > 0 {
            let h = &tape.hs[k * size..][..size];
            matmul_rows(
                (h, Layout::dense(rows, hidden).t()),
                (&d_gates, Layout::dense(rows, width)),
                &mut d_w,
                true,
            );
            matmul_rows(
                (&d_gates, Layout::dense(rows, width)),
                (w, Layout::dense(hidden, width).t()),
                &mut dh,
                false,
            );
        }
        std::mem::swap(&mut dc, &mut dc_prev);
    }
    (d_gates_x, d_w)
}
