//! Lane-to-lane multi-head self-attention over the polyline embeddings of a
//! scene, with linear fusion and skip (the map's own interaction layer).

use burn::prelude::*;

use super::attention::key_bias;
use super::ops::Ops;
use super::social::{InteractionBlock, InteractionBlockConfig};

/// Configuration of a [`LaneAttention`].
#[derive(Config, Debug)]
pub struct LaneAttentionConfig {
    /// Polyline embedding size.
    pub d_model: usize,
    /// Heads.
    pub heads: usize,
}

/// Self-attention among polylines.
#[derive(Module, Debug)]
pub struct LaneAttention {
    /// The attention block.
    pub block: InteractionBlock,
}

impl LaneAttentionConfig {
    /// Builds the layer.
    pub fn init(&self, device: &Device) -> LaneAttention {
        LaneAttention {
            block: InteractionBlockConfig::new(self.d_model, self.heads).init(device),
        }
    }
}

impl LaneAttention {
    /// `lanes`: `[B, P, M]`, `poly_mask`: `[B, P]` -> `[B, P, M]`.
    pub fn forward(&self, ops: &impl Ops, lanes: Tensor<3>, poly_mask: Tensor<2>) -> Tensor<3> {
        self.block.forward(ops, lanes, key_bias(poly_mask))
    }
}
