//! The fused cell step as one differentiable burn op, for training on the
//! Flex CPU device: a burn backend extension (`#[backend_extension]`) with
//! a Flex forward ([`super::train::forward`]) and, for `Autodiff<Flex>`, a
//! handwritten backward ([`super::train::backward`]) in place of the
//! dozen ops (and their recomputing backward steps) the cell takes as
//! burn tensor ops.
//!
//! The op sums its gate pre-activations itself: `base` `[N, G*H]` plus
//! optional parts added into its first columns (`lead`) and its last ones
//! (`tail`). The LSTM step is `base = W_h h`, `lead = W_x x_t + b`; the
//! TRC step is `base = H h + k`, `lead = S s`, `tail = P p`. Its output is
//! `[N, 2H]`, `h | c`, split by [`lstm_step`] and [`trc_step`].

use super::train::{self, CellKind};
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::{Autodiff, Backend, Dispatch, Flex, backend_extension, tensor::FloatTensor};
use burn::prelude::*;
use burn::tensor::{DType, TensorData};

/// Bit of `parts` that says `lead` is a real input.
const LEAD: u32 = 1;
/// Bit of `parts` that says `tail` is a real input.
const TAIL: u32 = 2;

/// The fused recurrent cell step as a backend operation.
#[backend_extension(Flex, Autodiff)]
pub trait RecurrentCellOps: Backend {
    /// `h | c` `[N, 2H]` of one step of the cell `kind` ([`CellKind::code`])
    /// from `c_prev` `[N, H]` and the pre-activations `base` `[N, G*H]`,
    /// plus `lead` in its first and `tail` in its last columns where
    /// `parts` has the [`LEAD`] / [`TAIL`] bit (otherwise they are ignored
    /// placeholders).
    fn recurrent_cell(
        base: FloatTensor<Self>,
        lead: FloatTensor<Self>,
        tail: FloatTensor<Self>,
        c_prev: FloatTensor<Self>,
        kind: u32,
        parts: u32,
    ) -> FloatTensor<Self>;
}

/// Row-major `f32` elements of a Flex tensor, copied only when it is a view.
fn elements(t: &FlexTensor) -> FlexTensor {
    assert_eq!(t.dtype(), DType::F32, "the fused cells run in f32");
    t.to_contiguous()
}

fn slice(t: &FlexTensor) -> &[f32] {
    t.as_slice::<f32>().expect("contiguous f32 tensor")
}

fn dims2(t: &FlexTensor) -> [usize; 2] {
    let s = t.layout().shape();
    assert_eq!(s.num_dims(), 2, "the fused cells take [N, width] tensors");
    [s[0], s[1]]
}

fn flex(v: Vec<f32>, shape: [usize; 2]) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(v, shape))
}

/// What the backward pass keeps of a step.
#[derive(Debug, Clone)]
struct Saved {
    kind: CellKind,
    acts: FlexTensor,
    c_prev: FlexTensor,
    tanh_c: FlexTensor,
    lead_width: usize,
    tail_width: usize,
}

/// The summed pre-activations `[N, G*H]`.
fn gates(base: &FlexTensor, lead: Option<&FlexTensor>, tail: Option<&FlexTensor>) -> Vec<f32> {
    let [rows, width] = dims2(base);
    let mut g = slice(&elements(base)).to_vec();
    for (part, at_end) in [(lead, false), (tail, true)] {
        let Some(part) = part else { continue };
        let [pr, pw] = dims2(part);
        assert!(
            pr == rows && pw <= width,
            "cell part [{pr}, {pw}] does not fit [{rows}, {width}]"
        );
        let offset = if at_end { width - pw } else { 0 };
        let p = elements(part);
        for (row, src) in g
            .chunks_exact_mut(width)
            .zip(slice(&p).chunks_exact(pw.max(1)))
        {
            for (d, s) in row[offset..offset + pw].iter_mut().zip(src) {
                *d += s;
            }
        }
    }
    g
}

/// The forward step on Flex tensors: the output and what backward keeps.
fn step(
    base: FlexTensor,
    lead: Option<FlexTensor>,
    tail: Option<FlexTensor>,
    c_prev: FlexTensor,
    kind: CellKind,
) -> (FlexTensor, Saved) {
    let [rows, hidden] = dims2(&c_prev);
    let c_prev = elements(&c_prev);
    let gates = gates(&base, lead.as_ref(), tail.as_ref());
    let mut out = vec![0.0; rows * 2 * hidden];
    let mut acts = vec![0.0; gates.len()];
    let mut tanh_c = vec![0.0; rows * hidden];
    train::forward(
        kind,
        hidden,
        &gates,
        slice(&c_prev),
        &mut out,
        &mut acts,
        &mut tanh_c,
    );
    let width = |p: &Option<FlexTensor>| p.as_ref().map_or(0, |p| dims2(p)[1]);
    let saved = Saved {
        kind,
        acts: flex(acts, [rows, kind.groups() * hidden]),
        c_prev,
        tanh_c: flex(tanh_c, [rows, hidden]),
        lead_width: width(&lead),
        tail_width: width(&tail),
    };
    (flex(out, [rows, 2 * hidden]), saved)
}

fn present(t: FlexTensor, parts: u32, bit: u32) -> Option<FlexTensor> {
    (parts & bit != 0).then_some(t)
}

impl RecurrentCellOps for Flex {
    fn recurrent_cell(
        base: FlexTensor,
        lead: FlexTensor,
        tail: FlexTensor,
        c_prev: FlexTensor,
        kind: u32,
        parts: u32,
    ) -> FlexTensor {
        let lead = present(lead, parts, LEAD);
        let tail = present(tail, parts, TAIL);
        step(base, lead, tail, c_prev, CellKind::from_code(kind)).0
    }
}

/// The handwritten backward step.
#[derive(Debug)]
struct CellBackward;

/// Columns `[from, from + width)` of row-major `[rows, cols]` `v`.
fn columns(v: &[f32], cols: usize, from: usize, width: usize) -> Vec<f32> {
    v.chunks_exact(cols)
        .flat_map(|row| &row[from..from + width])
        .copied()
        .collect()
}

impl Backward<Flex, 4> for CellBackward {
    type State = Saved;

    fn backward(self, ops: Ops<Saved, 4>, grads: &mut Gradients, _: &mut Checkpointer) {
        let s = ops.state;
        let grad = elements(&grads.consume::<Flex>(&ops.node));
        let [rows, hidden] = dims2(&s.c_prev);
        let cols = s.kind.groups() * hidden;
        let mut d_gates = vec![0.0; rows * cols];
        let mut d_c_prev = vec![0.0; rows * hidden];
        train::backward(
            s.kind,
            hidden,
            slice(&grad),
            slice(&s.acts),
            slice(&s.c_prev),
            slice(&s.tanh_c),
            &mut d_gates,
            &mut d_c_prev,
        );
        let [base, lead, tail, c_prev] = &ops.parents;
        if let Some(p) = lead.as_ref().filter(|_| s.lead_width > 0) {
            let w = s.lead_width;
            grads.register::<Flex>(p.id, flex(columns(&d_gates, cols, 0, w), [rows, w]));
        }
        if let Some(p) = tail.as_ref().filter(|_| s.tail_width > 0) {
            let w = s.tail_width;
            grads.register::<Flex>(p.id, flex(columns(&d_gates, cols, cols - w, w), [rows, w]));
        }
        if let Some(p) = c_prev {
            grads.register::<Flex>(p.id, flex(d_c_prev, [rows, hidden]));
        }
        if let Some(p) = base {
            grads.register::<Flex>(p.id, flex(d_gates, [rows, cols]));
        }
    }
}

impl<C: CheckpointStrategy> RecurrentCellOps for Autodiff<Flex, C> {
    fn recurrent_cell(
        base: FloatTensor<Self>,
        lead: FloatTensor<Self>,
        tail: FloatTensor<Self>,
        c_prev: FloatTensor<Self>,
        kind: u32,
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
        let prep = CellBackward.prepare::<C>(nodes).compute_bound().stateful();
        let (out, saved) = step(base, lead, tail, c_prev, CellKind::from_code(kind));
        match prep {
            OpsKind::Tracked(prep) => prep.finish(saved, out),
            OpsKind::UnTracked(prep) => prep.finish(out),
        }
    }
}

/// One fused step of `kind` through the op: `(h, c)`, each `[N, H]`.
fn cell(
    kind: CellKind,
    base: Tensor<2>,
    lead: Option<Tensor<2>>,
    tail: Option<Tensor<2>>,
    c_prev: Tensor<2>,
) -> (Tensor<2>, Tensor<2>) {
    let hidden = c_prev.dims()[1];
    let parts = lead.as_ref().map_or(0, |_| LEAD) | tail.as_ref().map_or(0, |_| TAIL);
    // Absent parts are placeholders the op ignores.
    let placeholder = || c_prev.clone().into_dispatch();
    let lead = lead.map_or_else(placeholder, Tensor::into_dispatch);
    let tail = tail.map_or_else(placeholder, Tensor::into_dispatch);
    let out = Tensor::<2>::from_dispatch(Dispatch::recurrent_cell(
        base.into_dispatch(),
        lead,
        tail,
        c_prev.into_dispatch(),
        kind.code(),
        parts,
    ));
    (
        out.clone().narrow(1, 0, hidden),
        out.narrow(1, hidden, hidden),
    )
}

/// One LSTM step (gates `i | f | c~ | o`) from the recurrent projection
/// `h_gates` `[N, 4H]`, the input projection `x_gates` `[N, 4H]` (with the
/// biases) and `c_prev` `[N, H]`: `(h, c)`.
pub fn lstm_step(
    x_gates: Tensor<2>,
    h_gates: Tensor<2>,
    c_prev: Tensor<2>,
) -> (Tensor<2>, Tensor<2>) {
    cell(CellKind::Lstm, h_gates, Some(x_gates), None, c_prev)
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
    cell(CellKind::Trc, h_gates, s_gates, Some(p_gates), c_prev)
}
