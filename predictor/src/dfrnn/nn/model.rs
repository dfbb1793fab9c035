//! The DF-RNN network: encoder (temporal conv + LSTM, social attention),
//! map encoder (polylines, lane-to-lane attention) and the interactive
//! decoder, and the three nets of explicit training that share its weights.

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;

use super::agent_lane::AgentLaneAttentionConfig;
use super::attention::key_bias;
use super::decoder::{Decoder, DecoderOps, DecoderStart};
use super::encoder::{Encoder, EncoderConfig};
use super::lane_attn::{LaneAttention, LaneAttentionConfig};
use super::mixture::MixtureHeadConfig;
use super::polyline::{PolylineEncoder, PolylineEncoderConfig};
use super::social::{InteractionBlock, InteractionBlockConfig};
use super::trc::TrcConfig;
use crate::dfrnn::config::ModelConfig;
use crate::dfrnn::data::batch::Batch;
use crate::dfrnn::data::features::{AGENT_FEATURES, POINT_FEATURES};

pub use super::decoder::Prediction;

/// Which of the explicit-training nets runs (all share the weights).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Net {
    /// Everything the ablation switches leave on (the net used for inference).
    Full,
    /// No agent-to-lane attention and no map encoder.
    SocialOnly,
    /// No encoder and no interaction layers; `h0 = FC(last observed position)`.
    MapOnly,
}

impl Net {
    /// The three nets of explicit training.
    pub const ALL: [Net; 3] = [Net::Full, Net::SocialOnly, Net::MapOnly];

    /// The net reads the lanes under `cfg` (the full and map-only nets, unless the map is ablated).
    pub fn sees_map(self, cfg: &ModelConfig) -> bool {
        self != Net::SocialOnly && cfg.ablation.map
    }
}

/// The DF-RNN weights and their configuration.
#[derive(Module, Debug)]
pub struct DfRnnModel {
    /// Agent history encoder.
    pub encoder: Encoder,
    /// Encoder social attention.
    pub enc_social: Option<InteractionBlock>,
    /// Polyline encoder.
    pub polyline: Option<PolylineEncoder>,
    /// Lane-to-lane attention.
    pub lane_attn: Option<LaneAttention>,
    /// `h0` of the map-only net: FC of the last observed position.
    pub init_fc: Linear,
    /// Interactive decoder.
    pub decoder: Decoder,
    /// The configuration the weights were built for.
    #[module(skip)]
    pub cfg: ModelConfig,
}

impl ModelConfig {
    /// Builds a freshly initialised model on `device`.
    pub fn init(&self, device: &Device) -> DfRnnModel {
        let h = self.hidden;
        let ab = self.ablation;
        DfRnnModel {
            encoder: EncoderConfig::new(
                AGENT_FEATURES,
                self.enc_conv_channels,
                h,
                self.conv_kernel,
            )
            .init(device),
            enc_social: ab
                .social
                .then(|| InteractionBlockConfig::new(h, self.social_heads).init(device)),
            polyline: ab.map.then(|| {
                PolylineEncoderConfig::new(POINT_FEATURES, self.map_hidden, self.conv_kernel)
                    .init(device)
            }),
            lane_attn: ab
                .map
                .then(|| LaneAttentionConfig::new(self.map_hidden, self.lane_heads).init(device)),
            init_fc: LinearConfig::new(2, h).init(device),
            decoder: Decoder {
                trc: TrcConfig::new(h, h, self.p_dim()).init(device),
                social: ab
                    .social
                    .then(|| InteractionBlockConfig::new(h, self.social_heads).init(device)),
                agent_lane: ab.map.then(|| {
                    AgentLaneAttentionConfig::new(h, self.map_hidden)
                        .with_relation(self.lane_relation)
                        .init(device)
                }),
                head: MixtureHeadConfig::new(h, self.head_hidden, self.modes).init(device),
            },
            cfg: self.clone(),
        }
    }
}

impl DfRnnModel {
    /// Runs one net over a batch for `horizon` future steps through `ops`.
    /// `DfRnnModel::forward` (in [`crate::dfrnn::engine`]) picks the engine
    /// for the batch's device and calls this.
    pub fn forward_with(
        &self,
        ops: &impl DecoderOps,
        batch: &Batch,
        net: Net,
        horizon: usize,
    ) -> Prediction {
        let cfg = &self.cfg;
        let (b, a, p) = (batch.scenes, batch.agents, batch.polylines);
        let (n, d) = (b * a, cfg.hidden);
        let social = cfg.ablation.social && net != Net::MapOnly;
        let map = cfg.ablation.map && net != Net::SocialOnly;
        let agent_bias = key_bias(batch.agent_mask.clone());

        let (mut h0, s0) = if net == Net::MapOnly {
            (
                ops.linear(
                    &self.init_fc,
                    batch.last_pos.clone().div_scalar(cfg.position_scale_m),
                ),
                None,
            )
        } else {
            let e = self.encoder.forward(ops, batch.history.clone());
            match &self.enc_social {
                Some(block) if social => {
                    let e = block
                        .forward(ops, e.reshape([b, a, d]), agent_bias.clone())
                        .reshape([n, d]);
                    (e.clone(), Some(e))
                }
                _ => (e, None),
            }
        };

        let lanes = match (&self.polyline, &self.lane_attn, &self.decoder.agent_lane) {
            (Some(poly), Some(lane_attn), Some(agent_lane)) if map => {
                let m = poly
                    .forward(ops, batch.points.clone(), batch.point_mask.clone())
                    .reshape([b, p, cfg.map_hidden]);
                let m = lane_attn.forward(ops, m, batch.poly_mask.clone());
                Some(agent_lane.keys(ops, m, batch.poly_mask.clone()))
            }
            _ => None,
        };
        // Map in the encoder (Table II ablation): fuse once at the present state.
        let lanes = match lanes {
            Some(l) if !cfg.ablation.decoder_map => {
                h0 = self.decoder.fuse_map(
                    ops,
                    h0,
                    batch.last_pos.clone(),
                    batch.last_vel.clone(),
                    &l,
                    &batch.geometry,
                    (b, a),
                    cfg,
                );
                None
            }
            other => other,
        };
        let start = DecoderStart {
            shape: (b, a),
            c: h0.clone(),
            h: h0,
            s: s0,
            last_pos: batch.last_pos.clone(),
            last_vel: batch.last_vel.clone(),
            agent_bias,
            lanes,
            social,
        };
        ops.decode(&self.decoder, start, &batch.geometry, horizon, cfg)
    }
}
