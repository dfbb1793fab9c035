//! Multi-head self-attention among agents (the paper's social interaction,
//! H = 8), its output linearly fused and added to the input with a skip.
//! The same block type serves lane-to-lane attention.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

use super::attention::{attend, merge_heads, split_heads};
use super::ops::Ops;

/// Configuration of an [`InteractionBlock`].
#[derive(Config, Debug)]
pub struct InteractionBlockConfig {
    /// Feature size of every element.
    pub d_model: usize,
    /// Attention heads (must divide `d_model`).
    pub heads: usize,
}

/// `x + fuse(MHA(x))` over the elements of each scene.
#[derive(Module, Debug)]
pub struct InteractionBlock {
    /// Query, key and value projections in one matmul.
    pub qkv: Linear,
    /// The linear fusion of the concatenated heads.
    pub fuse: Linear,
    /// Heads.
    pub heads: usize,
}

impl InteractionBlockConfig {
    /// Builds the block.
    pub fn init(&self, device: &Device) -> InteractionBlock {
        InteractionBlock {
            qkv: LinearConfig::new(self.d_model, 3 * self.d_model).init(device),
            fuse: LinearConfig::new(self.d_model, self.d_model).init(device),
            heads: self.heads,
        }
    }
}

impl InteractionBlock {
    /// `x`: `[B, N, D]`; `bias`: `[B, 1, 1, N]` key mask from [`super::attention::key_bias`].
    pub fn forward(&self, ops: &impl Ops, x: Tensor<3>, bias: Tensor<4>) -> Tensor<3> {
        let mut qkv = ops.linear(&self.qkv, x.clone()).chunk(3, 2);
        let v = split_heads(qkv.pop().expect("3 chunks"), self.heads);
        let k = split_heads(qkv.pop().expect("3 chunks"), self.heads);
        let q = split_heads(qkv.pop().expect("3 chunks"), self.heads);
        x + ops.linear(&self.fuse, merge_heads(attend(q, k, v, bias)))
    }
}
