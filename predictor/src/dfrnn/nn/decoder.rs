//! The interactive decoder: per step, map fusion (every `map_every` steps,
//! agent-to-lane attention at the current mixture-mean position), the Triple
//! Recurrent Cell, decoder social attention (its output is the next step's
//! social input `s` and feeds the output head), velocity integration
//! `p_t = p_{t-1} + T v_t` per mode, and all mixture parameters fed back as `p`.
//! Inference on the Flex CPU device runs the same loop on host buffers
//! (`host::decoder`), as the engine chooses ([`DecoderOps::decode`]).

use burn::prelude::*;
use burn::tensor::TensorData;
use burn::tensor::activation::softmax;

use super::agent_lane::{AgentLaneAttention, LaneKeys};
use super::mixture::MixtureHead;
use super::ops::Ops;
use super::social::InteractionBlock;
use super::trc::{Trc, TrcOps};
use crate::dfrnn::config::ModelConfig;
use crate::dfrnn::data::batch::{BatchGeometry, MASKED};
use crate::dfrnn::data::features::{RELATION_FEATURES, discount, lane_relation};

/// Decoder layers.
#[derive(Module, Debug)]
pub struct Decoder {
    /// Triple Recurrent Cell.
    pub trc: Trc,
    /// Decoder social attention (None when the social ablation is off).
    pub social: Option<InteractionBlock>,
    /// Agent-to-lane attention (None when the map ablation is off).
    pub agent_lane: Option<AgentLaneAttention>,
    /// Output head.
    pub head: MixtureHead,
}

/// What the decoder starts from.
#[derive(Debug, Clone)]
pub struct DecoderStart {
    /// Scenes and agents per scene.
    pub shape: (usize, usize),
    /// `[N, H]` initial hidden state.
    pub h: Tensor<2>,
    /// `[N, H]` initial cell state (the encoder embedding).
    pub c: Tensor<2>,
    /// `[N, H]` initial social input, None when the net has no social layers.
    pub s: Option<Tensor<2>>,
    /// `[N, 2]` present position (m) and velocity (m/s).
    pub last_pos: Tensor<2>,
    /// `[N, 2]`.
    pub last_vel: Tensor<2>,
    /// `[B, 1, 1, A]` agent key mask.
    pub agent_bias: Tensor<4>,
    /// Polyline keys, None when the net fuses no map in the decoder.
    pub lanes: Option<LaneKeys>,
    /// Whether the decoder social attention runs.
    pub social: bool,
}

/// Stacked decoder outputs over the horizon.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// `[N, T, I, 2]` position means (m), integrated from the velocities.
    pub pos_mean: Tensor<4>,
    /// `[N, T, I, 2]` velocity means (m/s).
    pub vel_mean: Tensor<4>,
    /// `[N, T, I, 2]` position log-stds.
    pub pos_log_std: Tensor<4>,
    /// `[N, T, I, 2]` velocity log-stds.
    pub vel_log_std: Tensor<4>,
    /// `[N, T, I]` mode logits per step.
    pub logits: Tensor<3>,
}

/// How an engine runs the whole decoder (on top of the TRC and layer ops):
/// [`Decoder::run`] as tensor ops, or a loop of its own (the host loop).
pub trait DecoderOps: TrcOps {
    /// Runs `decoder` from `start` for `horizon` steps.
    fn decode(
        &self,
        decoder: &Decoder,
        start: DecoderStart,
        geo: &BatchGeometry,
        horizon: usize,
        cfg: &ModelConfig,
    ) -> Prediction;
}

/// The discount bias `[B, A, P]` for agents at `pos` moving with `vel`
/// (row-major `[B*A]` CPU vectors), -1e9 on padding polylines, and with
/// `relations` the relation features `[B, A, P, RELATION_FEATURES]` (zero
/// on padding).
pub fn discount_bias(
    pos: &[[f32; 2]],
    vel: &[[f32; 2]],
    geo: &BatchGeometry,
    agents: usize,
    polys: usize,
    cfg: &ModelConfig,
    relations: bool,
) -> (Vec<f32>, Option<Vec<f32>>) {
    let mut out = vec![MASKED; pos.len() * polys];
    let mut rel = relations.then(|| vec![0.0; pos.len() * polys * RELATION_FEATURES]);
    for (row, (p, v)) in pos.iter().zip(vel).enumerate() {
        let scene = &geo.polylines[row / agents];
        for (k, pl) in scene.iter().enumerate() {
            out[row * polys + k] = match &mut rel {
                Some(rel) => {
                    let r = lane_relation(*p, *v, pl, cfg);
                    let o = (row * polys + k) * RELATION_FEATURES;
                    rel[o..o + RELATION_FEATURES].copy_from_slice(&r.features);
                    r.discount
                }
                None => discount(*p, *v, pl, cfg),
            };
        }
    }
    (out, rel)
}

/// Row-major `[N, 2]` values as `N` pairs.
fn pairs(t: Tensor<2>) -> Vec<[f32; 2]> {
    let v = t
        .into_data()
        .try_into_vec::<f32>()
        .expect("DF-RNN runs in f32");
    v.chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}

impl Decoder {
    /// Fuses the map into `h` `[N, H]` for agents at `pos`/`vel` (detached).
    #[allow(clippy::too_many_arguments)]
    pub fn fuse_map(
        &self,
        ops: &impl Ops,
        h: Tensor<2>,
        pos: Tensor<2>,
        vel: Tensor<2>,
        lanes: &LaneKeys,
        geo: &BatchGeometry,
        shape: (usize, usize),
        cfg: &ModelConfig,
    ) -> Tensor<2> {
        let (pos, vel) = (pairs(pos.detach()), pairs(vel.detach()));
        self.fuse_map_at(ops, h, &pos, &vel, lanes, geo, shape, cfg)
    }

    /// [`Self::fuse_map`] for agents at host positions and velocities
    /// (`[B*A]`, row-major).
    #[allow(clippy::too_many_arguments)]
    pub fn fuse_map_at(
        &self,
        ops: &impl Ops,
        h: Tensor<2>,
        pos: &[[f32; 2]],
        vel: &[[f32; 2]],
        lanes: &LaneKeys,
        geo: &BatchGeometry,
        shape: (usize, usize),
        cfg: &ModelConfig,
    ) -> Tensor<2> {
        let attn = self
            .agent_lane
            .as_ref()
            .expect("map fusion needs the agent-to-lane layer");
        let (b, a) = shape;
        let [n, d] = h.dims();
        let p = lanes.keys.dims()[1];
        let (bias, rel) = discount_bias(pos, vel, geo, a, p, cfg, attn.relation.is_some());
        let device = h.device();
        let bias = Tensor::<3>::from_data(TensorData::new(bias, [b, a, p]), &device);
        let rel = rel.map(|r| {
            Tensor::<4>::from_data(TensorData::new(r, [b, a, p, RELATION_FEATURES]), &device)
        });
        attn.forward(ops, h.reshape([b, a, d]), lanes, bias, rel)
            .reshape([n, d])
    }

    /// Runs the decoder for `horizon` steps as tensor ops through `ops`
    /// (how [`DecoderOps::decode`] runs it unless the engine has a loop of
    /// its own).
    pub fn run(
        &self,
        ops: &impl TrcOps,
        start: DecoderStart,
        geo: &BatchGeometry,
        horizon: usize,
        cfg: &ModelConfig,
    ) -> Prediction {
        let (b, a) = start.shape;
        let modes = cfg.modes;
        let (ps, vs) = (cfg.position_scale_m, cfg.velocity_scale);
        let n = b * a;
        let d = start.h.dims()[1];
        let device = start.h.device();
        let (mut h, mut c, mut s) = (start.h, start.c, start.s);
        let mut pos = start
            .last_pos
            .clone()
            .reshape([n, 1, 2])
            .repeat_dim(1, modes);
        let vel0 = start
            .last_vel
            .clone()
            .reshape([n, 1, 2])
            .repeat_dim(1, modes);
        let zeros = Tensor::<3>::zeros([n, modes, 2], &device);
        let uniform = Tensor::<2>::full([n, modes], 1.0 / modes as f64, &device);
        let mut p = Tensor::cat(
            vec![
                pos.clone().reshape([n, 2 * modes]).div_scalar(ps),
                vel0.reshape([n, 2 * modes]).div_scalar(vs),
                zeros.clone().reshape([n, 2 * modes]),
                zeros.reshape([n, 2 * modes]),
                uniform,
            ],
            1,
        );
        let (mut mean_pos, mut mean_vel) = (start.last_pos, start.last_vel);
        let mut out = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for t in 0..horizon {
            if let Some(lanes) = &start.lanes
                && t % cfg.map_every == 0
            {
                h = self.fuse_map(
                    ops,
                    h,
                    mean_pos.clone(),
                    mean_vel.clone(),
                    lanes,
                    geo,
                    (b, a),
                    cfg,
                );
            }
            let (h_new, c_new) = self.trc.forward(ops, h, s.clone(), p, c);
            c = c_new;
            let q = match &self.social {
                Some(block) if start.social => {
                    let q = block
                        .forward(
                            ops,
                            h_new.clone().reshape([b, a, d]),
                            start.agent_bias.clone(),
                        )
                        .reshape([n, d]);
                    s = Some(q.clone());
                    q
                }
                _ => h_new.clone(),
            };
            h = h_new;
            let m = self.head.forward(ops, q, vs, cfg.log_std_limit);
            pos = pos + m.vel_mean.clone().mul_scalar(cfg.dt);
            let w = softmax(m.logits.clone(), 1);
            if start.lanes.is_some() && (t + 1) % cfg.map_every == 0 && t + 1 < horizon {
                let wk = w.clone().reshape([n, modes, 1]);
                mean_pos = (pos.clone() * wk.clone()).sum_dim(1).reshape([n, 2]);
                mean_vel = (m.vel_mean.clone() * wk).sum_dim(1).reshape([n, 2]);
            }
            p = Tensor::cat(
                vec![
                    pos.clone().reshape([n, 2 * modes]).div_scalar(ps),
                    m.vel_mean.clone().reshape([n, 2 * modes]).div_scalar(vs),
                    m.vel_log_std.clone().reshape([n, 2 * modes]),
                    m.pos_log_std.clone().reshape([n, 2 * modes]),
                    w,
                ],
                1,
            );
            out.0.push(pos.clone());
            out.1.push(m.vel_mean);
            out.2.push(m.pos_log_std);
            out.3.push(m.vel_log_std);
            out.4.push(m.logits);
        }
        Prediction {
            pos_mean: Tensor::stack(out.0, 1),
            vel_mean: Tensor::stack(out.1, 1),
            pos_log_std: Tensor::stack(out.2, 1),
            vel_log_std: Tensor::stack(out.3, 1),
            logits: Tensor::stack(out.4, 1),
        }
    }
}
