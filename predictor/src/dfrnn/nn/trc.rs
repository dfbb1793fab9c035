//! The Triple Recurrent Cell, exactly as the paper writes it:
//!
//! ```text
//! i = sigmoid(H1 h + S1 s + ka)      c~ = tanh(H2 h + S2 s + kb)
//! f = sigmoid(H3 h + S3 s + kd)      c  = c_prev * f + i * c~
//! o = sigmoid(H4 h + P1 p + ki)      u  = tanh(H5 h + P2 p + kj)
//! h_new = tanh(c) * o + u
//! ```
//!
//! `h` is the agent's hidden state, `s` the social input (the previous
//! step's decoder social attention), `p` the previous step's mixture
//! parameters. H1..H5 (with the biases k) are one `H -> 5H` matmul, S1..S3
//! one `S -> 3H`, P1..P2 one `P -> 2H`. Without autodiff on the Flex
//! device the step runs on host buffers (`host::trc`, fused gates); with
//! autodiff there, as one fused differentiable op (`fused::op`): the
//! engine's [`TrcOps::trc_step`] chooses, [`Trc::step_ops`] is the step as
//! burn ops.

use super::ops::Ops;
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::{sigmoid, tanh};

/// Configuration of a [`Trc`].
#[derive(Config, Debug)]
pub struct TrcConfig {
    /// Hidden (and cell) size.
    pub hidden: usize,
    /// Size of the social input `s`.
    pub social: usize,
    /// Size of the mixture-parameter input `p`.
    pub params: usize,
}

/// Triple Recurrent Cell.
#[derive(Module, Debug)]
pub struct Trc {
    /// `[H1 H2 H3 H4 H5]` with biases `[ka kb kd ki kj]`.
    pub h_proj: Linear,
    /// `[S1 S2 S3]`, no bias.
    pub s_proj: Linear,
    /// `[P1 P2]`, no bias.
    pub p_proj: Linear,
    /// Hidden size.
    pub hidden: usize,
}

/// How an engine runs one TRC step (on top of the layer [`Ops`]).
pub trait TrcOps: Ops {
    /// One step of `trc`: `(h [N,H], s [N,S] or None, p [N,P], c_prev [N,H])`
    /// -> `(h_new, c)`.
    fn trc_step(
        &self,
        trc: &Trc,
        h: Tensor<2>,
        s: Option<Tensor<2>>,
        p: Tensor<2>,
        c_prev: Tensor<2>,
    ) -> (Tensor<2>, Tensor<2>);
}

impl TrcConfig {
    /// Builds the cell.
    pub fn init(&self, device: &Device) -> Trc {
        Trc {
            h_proj: LinearConfig::new(self.hidden, 5 * self.hidden).init(device),
            s_proj: LinearConfig::new(self.social, 3 * self.hidden)
                .with_bias(false)
                .init(device),
            p_proj: LinearConfig::new(self.params, 2 * self.hidden)
                .with_bias(false)
                .init(device),
            hidden: self.hidden,
        }
    }
}

impl Trc {
    /// One step: `(h [N,H], s [N,S] or None = no social input, p [N,P], c_prev [N,H])` -> `(h_new, c)`,
    /// as `ops` runs it.
    pub fn forward(
        &self,
        ops: &impl TrcOps,
        h: Tensor<2>,
        s: Option<Tensor<2>>,
        p: Tensor<2>,
        c_prev: Tensor<2>,
    ) -> (Tensor<2>, Tensor<2>) {
        ops.trc_step(self, h, s, p, c_prev)
    }

    /// [`Self::forward`] as burn tensor ops, the projections through `ops`.
    pub fn step_ops(
        &self,
        ops: &impl Ops,
        h: Tensor<2>,
        s: Option<Tensor<2>>,
        p: Tensor<2>,
        c_prev: Tensor<2>,
    ) -> (Tensor<2>, Tensor<2>) {
        let n = self.hidden;
        let hh = ops.linear(&self.h_proj, h);
        let mut cell_gates = hh.clone().narrow(1, 0, 3 * n);
        if let Some(s) = s {
            cell_gates = cell_gates + ops.linear(&self.s_proj, s);
        }
        let out_gates = hh.narrow(1, 3 * n, 2 * n) + ops.linear(&self.p_proj, p);
        let mut g = cell_gates.chunk(3, 1);
        let f = sigmoid(g.pop().expect("3 chunks"));
        let cand = tanh(g.pop().expect("3 chunks"));
        let i = sigmoid(g.pop().expect("3 chunks"));
        let mut og = out_gates.chunk(2, 1);
        let u = tanh(og.pop().expect("2 chunks"));
        let o = sigmoid(og.pop().expect("2 chunks"));
        let c = c_prev * f + i * cand;
        (tanh(c.clone()) * o + u, c)
    }
}
