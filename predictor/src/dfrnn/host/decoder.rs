//! The interactive decoder's loop on host buffers: the arithmetic of
//! `Decoder::run` (`nn::decoder`), step for step, with map fusion through
//! the decoder's burn layers (a closure the engine passes in).

use super::attention::{AttentionScratch, HostBlock};
use super::dense::{Dense, Layout};
use super::trc::HostTrc;
use super::{pairs, to_host, to_tensor};
use crate::dfrnn::config::ModelConfig;
use burn::prelude::*;

/// Host weights of the decoder layers a run uses: the TRC, the decoder
/// social attention (None when it does not run) and the head's three
/// linear layers.
pub struct Weights {
    /// The Triple Recurrent Cell.
    pub trc: HostTrc,
    /// The decoder social attention, if it runs.
    pub social: Option<HostBlock>,
    /// `fc1`, `fc2`, `fc3` of the mixture head.
    pub fc: [Dense; 3],
}

/// What the loop starts from (the tensors of a `DecoderStart`).
pub struct Start {
    /// Scenes and agents per scene.
    pub shape: (usize, usize),
    /// `[N, H]` initial hidden state.
    pub h: Tensor<2>,
    /// `[N, H]` initial cell state.
    pub c: Tensor<2>,
    /// `[N, H]` initial social input, if any.
    pub s: Option<Tensor<2>>,
    /// `[N, 2]` present position.
    pub last_pos: Tensor<2>,
    /// `[N, 2]` present velocity.
    pub last_vel: Tensor<2>,
}

/// Map fusion of `h` `[N, H]` for agents at host positions and velocities:
/// `Decoder::fuse_map_at` with the decoder's lanes.
pub type FuseMap<'a> = dyn FnMut(Tensor<2>, &[[f32; 2]], &[[f32; 2]]) -> Tensor<2> + 'a;

/// Row-major `[N, T, I, C]` outputs, filled step by step.
pub struct Outputs {
    horizon: usize,
    modes: usize,
    /// `[N, T, I, 2]` position means.
    pub pos: Vec<f32>,
    /// `[N, T, I, 2]` velocity means.
    pub vel: Vec<f32>,
    /// `[N, T, I, 2]` position log-stds.
    pub pos_log_std: Vec<f32>,
    /// `[N, T, I, 2]` velocity log-stds.
    pub vel_log_std: Vec<f32>,
    /// `[N, T, I]` mode logits.
    pub logits: Vec<f32>,
}

impl Outputs {
    fn new(n: usize, horizon: usize, modes: usize) -> Self {
        let pairs = vec![0.0; n * horizon * modes * 2];
        Self {
            horizon,
            modes,
            pos: pairs.clone(),
            vel: pairs.clone(),
            pos_log_std: pairs.clone(),
            vel_log_std: pairs,
            logits: vec![0.0; n * horizon * modes],
        }
    }

    /// Index of (row, step, mode) in the `[N, T, I]` layout.
    fn at(&self, row: usize, t: usize, k: usize) -> usize {
        (row * self.horizon + t) * self.modes + k
    }

    /// The outputs as tensors `(positions, velocities, position log-stds,
    /// velocity log-stds, logits)` on `device`, for `n` rows.
    pub fn into_tensors(
        self,
        n: usize,
        device: &Device,
    ) -> (Tensor<4>, Tensor<4>, Tensor<4>, Tensor<4>, Tensor<3>) {
        let (t, i) = (self.horizon, self.modes);
        (
            to_tensor(self.pos, [n, t, i, 2], device),
            to_tensor(self.vel, [n, t, i, 2], device),
            to_tensor(self.pos_log_std, [n, t, i, 2], device),
            to_tensor(self.vel_log_std, [n, t, i, 2], device),
            to_tensor(self.logits, [n, t, i], device),
        )
    }
}

/// Runs the decoder whose host weights are `w` from `start` for `horizon`
/// steps, as `Decoder::run` does: `agent_mask` `[B*A]` marks the real
/// agents (the social attention's keys), `fuse_map` fuses the map (None
/// when the decoder fuses none).
pub fn run(
    w: &Weights,
    start: Start,
    agent_mask: &[bool],
    mut fuse_map: Option<&mut FuseMap<'_>>,
    horizon: usize,
    cfg: &ModelConfig,
) -> Outputs {
    let (b, a) = start.shape;
    let (n, d, modes) = (b * a, start.h.dims()[1], cfg.modes);
    let device = start.h.device();
    let (ps, vs) = (cfg.position_scale_m as f32, cfg.velocity_scale as f32);
    let (dt, limit) = (cfg.dt as f32, cfg.log_std_limit as f32);
    let squash = |x: f32| (x / limit).tanh() * limit;
    let head_hidden = w.fc[0].d_out;
    let p_dim = w.trc.params();

    let mut h = to_host(start.h);
    let mut c = to_host(start.c);
    let mut s = start.s.map(to_host);
    let last_pos = to_host(start.last_pos);
    let last_vel = to_host(start.last_vel);
    // Per row: modes x (x, y) positions, and the mixture parameters p.
    let mut pos: Vec<f32> = (0..n * modes * 2)
        .map(|e| last_pos[(e / (2 * modes)) * 2 + e % 2])
        .collect();
    let mut p = vec![0.0f32; n * p_dim];
    for r in 0..n {
        let row = &mut p[r * p_dim..(r + 1) * p_dim];
        for k in 0..modes {
            for x in 0..2 {
                row[2 * k + x] = last_pos[2 * r + x] / ps;
                row[2 * modes + 2 * k + x] = last_vel[2 * r + x] / vs;
            }
        }
        row[8 * modes..9 * modes].fill(1.0 / modes as f32);
    }
    let (mut mean_pos, mut mean_vel) = (pairs(&last_pos), pairs(&last_vel));

    let mut out = Outputs::new(n, horizon, modes);
    let mut gates = Vec::new();
    let mut h_new = vec![0.0f32; n * d];
    let mut q = vec![0.0f32; n * d];
    let mut act = [vec![0.0f32; n * head_hidden], vec![0.0f32; n * head_hidden]];
    let mut head = vec![0.0f32; n * 7 * modes];
    let mut scratch = AttentionScratch::default();
    let mut weights = vec![0.0f32; modes];
    for t in 0..horizon {
        if let Some(fuse) = fuse_map.as_deref_mut()
            && t % cfg.map_every == 0
        {
            let fused = fuse(to_tensor(h, [n, d], &device), &mean_pos, &mean_vel);
            h = to_host(fused);
        }
        w.trc
            .step(&h, s.as_deref(), &p, &mut c, &mut gates, &mut h_new);
        std::mem::swap(&mut h, &mut h_new);
        // Decoder social attention: the head's input and the next `s`.
        let head_in: &[f32] = match &w.social {
            Some(blk) => {
                blk.forward(&h, a, agent_mask, &mut q, &mut scratch);
                let next = s.get_or_insert_with(|| vec![0.0; n * d]);
                next.copy_from_slice(&q);
                &q
            }
            None => &h,
        };
        let [a1, a2] = &mut act;
        w.fc[0].apply(head_in, a1, Layout::dense(n, head_hidden), false);
        a1.iter_mut().for_each(|x| *x = x.max(0.0));
        w.fc[1].apply(a1, a2, Layout::dense(n, head_hidden), false);
        a2.iter_mut().for_each(|x| *x = x.max(0.0));
        w.fc[2].apply(a2, &mut head, Layout::dense(n, 7 * modes), false);

        let fuse_next = fuse_map.is_some() && (t + 1) % cfg.map_every == 0 && t + 1 < horizon;
        for r in 0..n {
            let raw = &head[r * 7 * modes..(r + 1) * 7 * modes];
            let logits = |k: usize| raw[7 * k + 6];
            let max = (0..modes).map(logits).fold(f32::NEG_INFINITY, f32::max);
            let mut sum = 0.0;
            for (k, wk) in weights.iter_mut().enumerate() {
                *wk = (logits(k) - max).exp();
                sum += *wk;
            }
            weights.iter_mut().for_each(|wk| *wk /= sum);
            let (mut mp, mut mv) = ([0.0f32; 2], [0.0f32; 2]);
            let row = &mut p[r * p_dim..(r + 1) * p_dim];
            for k in 0..modes {
                let o = &raw[7 * k..7 * k + 7];
                let at = out.at(r, t, k);
                for x in 0..2 {
                    let vel = o[x] * vs;
                    let (vls, pls) = (squash(o[2 + x]), squash(o[4 + x]));
                    let pk = &mut pos[(r * modes + k) * 2 + x];
                    *pk += vel * dt;
                    mp[x] += *pk * weights[k];
                    mv[x] += vel * weights[k];
                    row[2 * k + x] = *pk / ps;
                    row[2 * modes + 2 * k + x] = vel / vs;
                    row[4 * modes + 2 * k + x] = vls;
                    row[6 * modes + 2 * k + x] = pls;
                    out.pos[2 * at + x] = *pk;
                    out.vel[2 * at + x] = vel;
                    out.vel_log_std[2 * at + x] = vls;
                    out.pos_log_std[2 * at + x] = pls;
                }
                row[8 * modes + k] = weights[k];
                out.logits[at] = logits(k);
            }
            if fuse_next {
                (mean_pos[r], mean_vel[r]) = (mp, mv);
            }
        }
    }
    out
}
