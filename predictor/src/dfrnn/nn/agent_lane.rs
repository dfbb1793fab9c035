//! Single-head agent-to-lane attention with a skip: each agent's hidden
//! state queries the scene's polylines; the logits carry the
//! direction-aware distance discount `-d/lambda - beta (1 - cos dpsi)`,
//! computed outside the graph (no gradient) from the current positions.
//! With `model.lane_relation` the attention-weighted relation of the agent
//! to the lanes ([`crate::dfrnn::data::features::lane_relation`]) is projected and
//! added to the context.

use burn::nn::{Initializer, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::softmax;

use super::ops::Ops;

use crate::dfrnn::data::features::RELATION_FEATURES;

/// Configuration of an [`AgentLaneAttention`].
#[derive(Config, Debug)]
pub struct AgentLaneAttentionConfig {
    /// Agent hidden size.
    pub hidden: usize,
    /// Polyline embedding size (projected to `hidden` here).
    pub map_hidden: usize,
    /// Add the projected agent-to-lane relation (`model.lane_relation`).
    #[config(default = false)]
    pub relation: bool,
}

/// Agent -> lane attention.
#[derive(Module, Debug)]
pub struct AgentLaneAttention {
    /// Query projection of the agent state.
    pub query: Linear,
    /// Key and value projections of the polylines (64 -> 2 x 128).
    pub key_value: Linear,
    /// Output projection added to the agent state.
    pub out: Linear,
    /// Projection of the attention-weighted relation features (zero at
    /// initialisation, so a model it is added to starts unchanged).
    pub relation: Option<Linear>,
}

/// Keys and values of a scene's polylines, computed once per forward pass.
#[derive(Debug, Clone)]
pub struct LaneKeys {
    /// `[B, P, H]`.
    pub keys: Tensor<3>,
    /// `[B, P, H]`.
    pub values: Tensor<3>,
    /// `[B, 1, 1]`: 1 where the scene has at least one polyline.
    pub has_lane: Tensor<3>,
}

impl AgentLaneAttentionConfig {
    /// Builds the layer.
    pub fn init(&self, device: &Device) -> AgentLaneAttention {
        AgentLaneAttention {
            query: LinearConfig::new(self.hidden, self.hidden).init(device),
            key_value: LinearConfig::new(self.map_hidden, 2 * self.hidden).init(device),
            out: LinearConfig::new(self.hidden, self.hidden).init(device),
            relation: self.relation.then(|| zero_relation(self.hidden, device)),
        }
    }
}

/// The relation projection, zero-initialised.
pub fn zero_relation(hidden: usize, device: &Device) -> Linear {
    LinearConfig::new(RELATION_FEATURES, hidden)
        .with_bias(false)
        .with_initializer(Initializer::Zeros)
        .init(device)
}

impl AgentLaneAttention {
    /// Projects the polylines `[B, P, M]` (mask `[B, P]`) to keys and values.
    pub fn keys(&self, ops: &impl Ops, lanes: Tensor<3>, poly_mask: Tensor<2>) -> LaneKeys {
        let mut kv = ops.linear(&self.key_value, lanes).chunk(2, 2);
        let values = kv.pop().expect("2 chunks");
        let keys = kv.pop().expect("2 chunks");
        let b = poly_mask.dims()[0];
        let has_lane = poly_mask.sum_dim(1).clamp_max(1.0).reshape([b, 1, 1]);
        LaneKeys {
            keys,
            values,
            has_lane,
        }
    }

    /// `h`: `[B, A, H]`; `bias`: `[B, A, P]` (discount, -1e9 on padding);
    /// `relation`: `[B, A, P, RELATION_FEATURES]` when the layer has a
    /// relation projection -> `h + out(attn)`.
    pub fn forward(
        &self,
        ops: &impl Ops,
        h: Tensor<3>,
        lanes: &LaneKeys,
        bias: Tensor<3>,
        relation: Option<Tensor<4>>,
    ) -> Tensor<3> {
        let [b, a, d] = h.dims();
        let q = ops.linear(&self.query, h.clone());
        let logits = q
            .matmul(lanes.keys.clone().swap_dims(1, 2))
            .mul_scalar(1.0 / (d as f64).sqrt())
            + bias;
        let weights = softmax(logits, 2);
        let mut ctx = weights.clone().matmul(lanes.values.clone());
        if let (Some(proj), Some(rel)) = (&self.relation, relation) {
            let p = rel.dims()[2];
            let weighted =
                (rel * weights.reshape([b, a, p, 1]))
                    .sum_dim(2)
                    .reshape([b, a, RELATION_FEATURES]);
            ctx = ctx + ops.linear(proj, weighted);
        }
        h + ops.linear(&self.out, ctx) * lanes.has_lane.clone()
    }
}
