//! The fused recurrent cells as differentiable burn ops, for training on
//! the Flex CPU device: a burn backend extension (`#[backend_extension]`)
//! with Flex forwards and, for `Autodiff<Flex>`, handwritten backwards in
//! place of the dozen ops per step (and their recomputing backward steps)
//! the cells take as burn tensor ops.
//!
//! - [`trc_step`]: one TRC step ([`super::train`]). The op sums the gate
//!   pre-activations itself: `H h + k` `[N, 5H]` plus `S s` into its first
//!   3H columns and `P p` into its last 2H.
//! - [`lstm_sequence`]: the encoder LSTM over all observed steps
//!   ([`super::sequence`]), backpropagating through time in one backward
//!   step.

use super::flex::{contiguous, dims, tensor, values};
use super::sequence::{self, Tape};
use super::train::{self, CellKind};
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::{Autodiff, Backend, Dispatch, Flex, backend_extension, tensor::FloatTensor};
use burn::prelude::*;
use std::sync::Arc;

/// Bit of `parts` that says `lead` is a real input.
const LEAD: u32 = 1;
/// Bit of `parts` that says `tail` is a real input.
const TAIL: u32 = 2;

/// The fused recurrent cells as backend operations.
#[backend_extension(Flex, Autodiff)]
pub trait RecurrentCellOps: Backend {
    /// `h ; c` `[2, N, H]` of one TRC step from `c_prev` `[N, H]` and the
    /// pre-activations `base` `[N, 5H]`, plus `lead` in its first and
    /// `tail` in its last columns where `parts` has the [`LEAD`] / [`TAIL`]
    /// bit (otherwise they are ignored placeholders).
    fn trc_cell(
        base: FloatTensor<Self>,
        lead: FloatTensor<Self>,
        tail: FloatTensor<Self>,
        c_prev: FloatTensor<Self>,
        parts: u32,
    ) -> FloatTensor<Self>;

    /// The last hidden state `[N, H]` of the LSTM from zero states over
    /// `gates_x` `[N, T, 4H]` with the recurrent weight `weight` `[H, 4H]`.
    fn lstm_sequence(gates_x: FloatTensor<Self>, weight: FloatTensor<Self>) -> FloatTensor<Self>;
}

/// What the backward pass keeps of a step.
#[derive(Debug, Clone)]
struct Saved {
    acts: FlexTensor,
    c_prev: FlexTensor,
    tanh_c: FlexTensor,
    lead_width: usize,
    tail_width: usize,
}

/// The summed pre-activations `[N, G*H]`.
fn gates(base: &FlexTensor, lead: Option<&FlexTensor>, tail: Option<&FlexTensor>) -> Vec<f32> {
    let [rows, width] = dims::<2>(base);
    let mut g = values(&contiguous(base)).to_vec();
    for (part, at_end) in [(lead, false), (tail, true)] {
        let Some(part) = part else { continue };
        let [pr, pw] = dims::<2>(part);
        assert!(
            pr == rows && pw <= width,
            "cell part [{pr}, {pw}] does not fit [{rows}, {width}]"
        );
        let offset = if at_end { width - pw } else { 0 };
        let p = contiguous(part);
        for (row, src) in g
            .chunks_exact_mut(width)
            .zip(values(&p).chunks_exact(pw.max(1)))
        {
            for (d, s) in row[offset..offset + pw].iter_mut().zip(src) {
                *d += s;
            }
        }
    }
    g
}

/// The forward TRC step on Flex tensors: `h ; c` and what backward keeps.
fn step(
    base: FlexTensor,
    lead: Option<FlexTensor>,
    tail: Option<FlexTensor>,
    c_prev: FlexTensor,
) -> (FlexTensor, Saved) {
    let kind = CellKind::Trc;
    let [rows, hidden] = dims::<2>(&c_prev);
    let c_prev = contiguous(&c_prev);
    let gates = gates(&base, lead.as_ref(), tail.as_ref());
    let mut out = vec![0.0; rows * 2 * hidden];
    let mut acts = vec![0.0; gates.len()];
    let mut tanh_c = vec![0.0; rows * hidden];
    let (h, c) = out.split_at_mut(rows * hidden);
    train::forward_rows(
        kind,
        hidden,
        &gates,
        values(&c_prev),
        h,
        c,
        &mut acts,
        &mut tanh_c,
    );
    let width = |p: &Option<FlexTensor>| p.as_ref().map_or(0, |p| dims::<2>(p)[1]);
    let saved = Saved {
        acts: tensor(acts, [rows, kind.groups() * hidden]),
        c_prev,
        tanh_c: tensor(tanh_c, [rows, hidden]),
        lead_width: width(&lead),
        tail_width: width(&tail),
    };
    (tensor(out, [2, rows, hidden]), saved)
}

/// The LSTM sequence forward on Flex tensors.
fn run_sequence(gates_x: &FlexTensor, weight: &FlexTensor) -> Tape {
    let (gx, w) = (contiguous(gates_x), contiguous(weight));
    sequence::forward(values(&gx), dims(&gx), values(&w))
}

fn last_hidden(tape: &Tape, rows: usize) -> FlexTensor {
    let h = tape.last_hidden();
    tensor(h.to_vec(), [rows, h.len() / rows.max(1)])
}

fn present(t: FlexTensor, parts: u32, bit: u32) -> Option<FlexTensor> {
    (parts & bit != 0).then_some(t)
}

impl RecurrentCellOps for Flex {
    fn trc_cell(
        base: FlexTensor,
        lead: FlexTensor,
        tail: FlexTensor,
        c_prev: FlexTensor,
        parts: u32,
    ) -> FlexTensor {
        let lead = present(lead, parts, LEAD);
        let tail = present(tail, parts, TAIL);
        step(base, lead, tail, c_prev).0
    }

    fn lstm_sequence(gates_x: FlexTensor, weight: FlexTensor) -> FlexTensor {
        last_hidden(&run_sequence(&gates_x, &weight), dims::<3>(&gates_x)[0])
    }
}

/// The handwritten backward of a TRC step.
#[derive(Debug)]
struct TrcBackward;

/// Columns `[from, from + width)` of row-major `[rows, cols]` `v`.
fn columns(v: &[f32], cols: usize, from: usize, width: usize) -> Vec<f32> {
    v.chunks_exact(cols)
        .flat_map(|row| &row[from..from + width])
        .copied()
        .collect()
}

impl Backward<Flex, 4> for TrcBackward {
    type State = Saved;

    fn backward(self, ops: Ops<Saved, 4>, grads: &mut Gradients, _: &mut Checkpointer) {
        let s = ops.state;
        let grad = contiguous(&grads.consume::<Flex>(&ops.node));
        let [rows, hidden] = dims::<2>(&s.c_prev);
        let cols = CellKind::Trc.groups() * hidden;
        let mut d_gates = vec![0.0; rows * cols];
        let mut d_c_prev = vec![0.0; rows * hidden];
        train::backward_rows(
            CellKind::Trc,
            hidden,
            values(&grad).split_at(rows * hidden),
            values(&s.acts),
            values(&s.c_prev),
            values(&s.tanh_c),
            &mut d_gates,
            &mut d_c_prev,
        );
        let [base, lead, tail, c_prev] = &ops.parents;
        if let Some(p) = lead.as_ref().filter(|_| s.lead_width > 0) {
            let w = s.lead_width;
            grads.register::<Flex>(p.id, tensor(columns(&d_gates, cols, 0, w), [rows, w]));
        }
        if let Some(p) = tail.as_ref().filter(|_| s.tail_width > 0) {
            let w = s.tail_width;
            grads.register::<Flex>(
                p.id,
                tensor(columns(&d_gates, cols, cols - w, w), [rows, w]),
            );
        }
        if let Some(p) = c_prev {
            grads.register::<Flex>(p.id, tensor(d_c_prev, [rows, hidden]));
        }
        if let Some(p) = base {
            grads.register::<Flex>(p.id, tensor(d_gates, [rows, cols]));
        }
    }
}

/// The handwritten backward of the LSTM sequence: through time.
#[derive(Debug)]
struct SequenceBackward;

impl Backward<Flex, 2> for SequenceBackward {
    /// The tape, the weight and the `[N, T, 4H]` shape of the gates.
    type State = (Arc<Tape>, FlexTensor, [usize; 3]);

    fn backward(self, ops: Ops<Self::State, 2>, grads: &mut Gradients, _: &mut Checkpointer) {
        let (tape, weight, shape) = ops.state;
        let grad = contiguous(&grads.consume::<Flex>(&ops.node));
        let w = contiguous(&weight);
        let (d_gates_x, d_w) = sequence::backward(&tape, values(&w), values(&grad));
        let [gates_x, weight_node] = &ops.parents;
        if let Some(p) = gates_x {
            grads.register::<Flex>(p.id, tensor(d_gates_x, shape));
        }
        if let Some(p) = weight_node {
            grads.register::<Flex>(p.id, tensor(d_w, dims::<2>(&w)));
        }
    }
}

impl<C: CheckpointStrategy> RecurrentCellOps for Autodiff<Flex, C> {
    fn trc_cell(
        base: FloatTensor<Self>,
        lead: FloatTensor<Self>,
        tail: FloatTensor<Self>,
        c_prev: FloatTensor<Self>,
        parts: u32,
    ) -> FloatTensor<Self> {
        let (base, base_node) = base.into_parts();
        let (lead, lead_node) = lead.into_parts();
        let (tail, tail_node) = tail.into_parts();
        let (c_prev, c_node) = c_prev.into_parts();
        let lead = present(lead, parts, LEAD);
        let tail = present(tail, parts, TAIL);
        // A placeholder is a parent of the node too, but backward registers
        // no gradient for it (its saved width is 0).
        let nodes = [base_node, lead_node, tail_node, c_node];
        let prep = TrcBackward.prepare::<C>(nodes).compute_bound().stateful();
        let (out, saved) = step(base, lead, tail, c_prev);
        match prep {
            OpsKind::Tracked(prep) => prep.finish(saved, out),
            OpsKind::UnTracked(prep) => prep.finish(out),
        }
    }

    fn lstm_sequence(gates_x: FloatTensor<Self>, weight: FloatTensor<Self>) -> FloatTensor<Self> {
        let (gates_x, gx_node) = gates_x.into_parts();
        let (weight, w_node) = weight.into_parts();
        let prep = SequenceBackward
            .prepare::<C>([gx_node, w_node])
            .compute_bound()
            .stateful();
        let shape = dims::<3>(&gates_x);
        let tape = run_sequence(&gates_x, &weight);
        let out = last_hidden(&tape, shape[0]);
        match prep {
            OpsKind::Tracked(prep) => prep.finish((Arc::new(tape), weight, shape), out),
            OpsKind::UnTracked(prep) => prep.finish(out),
        }
    }
}

/// One TRC step from `H h + k` `[N, 5H]`, the social projection `S s`
/// `[N, 3H]` (None without a social input), the parameter projection `P p`
/// `[N, 2H]` and `c_prev` `[N, H]`: `(h, c)`.
pub fn trc_step(
    h_gates: Tensor<2>,
    s_gates: Option<Tensor<2>>,
    p_gates: Tensor<2>,
    c_prev: Tensor<2>,
) -> (Tensor<2>, Tensor<2>) {
    let [rows, hidden] = c_prev.dims();
    let parts = s_gates.as_ref().map_or(0, |_| LEAD) | TAIL;
    // An absent social part is a placeholder the op ignores.
    let lead = s_gates.unwrap_or_else(|| c_prev.clone());
    let out = Tensor::<3>::from_dispatch(Dispatch::trc_cell(
        h_gates.into_dispatch(),
        lead.into_dispatch(),
        p_gates.into_dispatch(),
        c_prev.into_dispatch(),
        parts,
    ));
    let half = |k| out.clone().narrow(0, k, 1).reshape([rows, hidden]);
    (half(0), half(1))
}

/// The last hidden state `[N, H]` of the LSTM from zero states over the
/// input projections of every step `gates_x` `[N, T, 4H]` (gates
/// `i | f | c~ | o`, with the biases) and the recurrent weight `weight`
/// `[H, 4H]` (a bias-free `Linear`'s).
pub fn lstm_sequence(gates_x: Tensor<3>, weight: Tensor<2>) -> Tensor<2> {
    Tensor::from_dispatch(Dispatch::lstm_sequence(
        gates_x.into_dispatch(),
        weight.into_dispatch(),
    ))
}
