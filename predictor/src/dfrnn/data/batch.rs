//! Padding scenes into tensors: every scene of a batch gets the same number
//! of agents and polylines, with masks that say what is real.

use burn::tensor::{Device, Tensor, TensorData};

use super::features::{AGENT_FEATURES, LaneCoverage, POINT_FEATURES, SceneInputs, point_features};
use crate::dfrnn::config::ModelConfig;

/// Additive logit bias that masks padding: 0 where `mask` is 1, -1e9 where
/// it is 0 (`exp` of it is exactly 0 in f32, so padding contributes nothing).
pub const MASKED: f32 = -1e9;

/// CPU copies of what the decoder needs between steps (no gradient flows
/// through them): polyline geometry for the discount and present kinematics.
#[derive(Debug, Clone)]
pub struct BatchGeometry {
    /// `[scene][polyline]` points in metres (padding polylines are absent).
    pub polylines: Vec<Vec<Vec<[f32; 2]>>>,
    /// `[scene][polyline]` half the lane width (m) of drivable lanes, `None`
    /// for the others (sidewalks).
    pub half_widths: Vec<Vec<Option<f32>>>,
    /// `[scene]` where the polylines hold every lane of the map.
    pub coverage: Vec<LaneCoverage>,
    /// `[scene * agents + agent]`: the agent is real.
    pub agent_mask: Vec<bool>,
    /// `[scene * agents + agent]`: position at the present step (m).
    pub last_pos: Vec<[f32; 2]>,
    /// `[scene * agents + agent]`: smoothed velocity at the present step (m/s).
    pub last_vel: Vec<[f32; 2]>,
}

/// Ground truth of a batch, for the loss and validation metrics.
#[derive(Debug, Clone)]
pub struct Targets {
    /// `[B*A, T, 4]`: x, y, vx, vy (m, m/s); zero where unknown.
    pub z: Tensor<3>,
    /// `[B*A, T]`: 1 where the future step is known and the agent is real.
    pub step_mask: Tensor<2>,
    /// `[B*A, T]`: 1 at each agent's last known future step (where FDE is measured).
    pub final_step: Tensor<2>,
    /// `[B*A]`: the agent counts in the loss (real, some future known).
    pub agent_mask: Tensor<1>,
    /// CPU copy of `z` positions per agent: `Some([x, y])` where known.
    pub positions: Vec<Vec<Option<[f32; 2]>>>,
}

/// A padded batch of scenes on one device.
#[derive(Debug, Clone)]
pub struct Batch {
    /// Scenes B.
    pub scenes: usize,
    /// Agents per scene A (padded).
    pub agents: usize,
    /// Polylines per scene P (padded, >= 1).
    pub polylines: usize,
    /// `[B*A, T_obs, AGENT_FEATURES]`, positions and velocities scaled.
    pub history: Tensor<3>,
    /// `[B, A]`: 1 for real agents.
    pub agent_mask: Tensor<2>,
    /// `[B*A, 2]`: present position (m).
    pub last_pos: Tensor<2>,
    /// `[B*A, 2]`: present smoothed velocity (m/s).
    pub last_vel: Tensor<2>,
    /// `[B*P, L, POINT_FEATURES]`.
    pub points: Tensor<3>,
    /// `[B*P, L]`: 1 for real points.
    pub point_mask: Tensor<2>,
    /// `[B, P]`: 1 for real polylines.
    pub poly_mask: Tensor<2>,
    /// CPU-side geometry.
    pub geometry: BatchGeometry,
    /// Ground truth, when the scenes have futures.
    pub targets: Option<Targets>,
}

impl Batch {
    /// Pads `scenes` into one batch on `device`. `with_targets` adds the ground truth.
    pub fn collate(
        scenes: &[SceneInputs],
        cfg: &ModelConfig,
        device: &Device,
        with_targets: bool,
    ) -> Batch {
        let b = scenes.len();
        let a = scenes
            .iter()
            .map(|s| s.agents.len())
            .max()
            .unwrap_or(1)
            .max(1);
        let p = scenes
            .iter()
            .map(|s| s.polylines.len())
            .max()
            .unwrap_or(1)
            .max(1);
        let (t_obs, t_fut, l) = (cfg.obs_steps, cfg.fut_steps, cfg.polyline_points);
        let ps = cfg.position_scale_m as f32;
        let vs = cfg.velocity_scale as f32;

        let mut history = vec![0.0f32; b * a * t_obs * AGENT_FEATURES];
        let mut agent_mask = vec![0.0f32; b * a];
        let mut last_pos = vec![[0.0f32; 2]; b * a];
        let mut last_vel = vec![[0.0f32; 2]; b * a];
        let mut points = vec![0.0f32; b * p * l * POINT_FEATURES];
        let mut point_mask = vec![0.0f32; b * p * l];
        let mut poly_mask = vec![0.0f32; b * p];
        let mut z = vec![0.0f32; b * a * t_fut * 4];
        let mut step_mask = vec![0.0f32; b * a * t_fut];
        let mut final_step = vec![0.0f32; b * a * t_fut];
        let mut target_mask = vec![0.0f32; b * a];
        let mut positions = vec![vec![None; t_fut]; b * a];
        let mut geo_polys = Vec::with_capacity(b);
        let mut half_widths = Vec::with_capacity(b);

        for (si, s) in scenes.iter().enumerate() {
            for (ai, hist) in s.history.iter().enumerate() {
                let row = si * a + ai;
                agent_mask[row] = 1.0;
                for (k, f) in hist.iter().enumerate() {
                    let o = (row * t_obs + k) * AGENT_FEATURES;
                    let scaled = [
                        f[0] / ps,
                        f[1] / ps,
                        f[2] / vs,
                        f[3] / vs,
                        f[4] / vs,
                        f[5] / vs,
                        f[6],
                        f[7],
                    ];
                    history[o..o + AGENT_FEATURES].copy_from_slice(&scaled);
                }
                let present = hist[t_obs - 1];
                last_pos[row] = [present[0], present[1]];
                last_vel[row] = [present[2], present[3]];
                let fut = &s.future[ai];
                let mut last_known = None;
                for (k, zk) in fut.iter().enumerate() {
                    if let Some(v) = zk {
                        let o = (row * t_fut + k) * 4;
                        z[o..o + 4].copy_from_slice(v);
                        step_mask[row * t_fut + k] = 1.0;
                        positions[row][k] = Some([v[0], v[1]]);
                        last_known = Some(k);
                    }
                }
                if let Some(k) = last_known {
                    final_step[row * t_fut + k] = 1.0;
                    target_mask[row] = 1.0;
                }
            }
            for (pi, poly) in s.polylines.iter().enumerate() {
                let row = si * p + pi;
                poly_mask[row] = 1.0;
                for (k, f) in point_features(poly, ps).iter().enumerate() {
                    let o = (row * l + k) * POINT_FEATURES;
                    points[o..o + POINT_FEATURES].copy_from_slice(f);
                    point_mask[row * l + k] = 1.0;
                }
            }
            geo_polys.push(s.polylines.iter().map(|pl| pl.points.clone()).collect());
            half_widths.push(
                s.polylines
                    .iter()
                    .map(|pl| pl.kind.is_drivable().then_some(0.5 * pl.width))
                    .collect(),
            );
        }

        let t3 = |v: Vec<f32>, s: [usize; 3]| Tensor::<3>::from_data(TensorData::new(v, s), device);
        let t2 = |v: Vec<f32>, s: [usize; 2]| Tensor::<2>::from_data(TensorData::new(v, s), device);
        let flat = |v: &[[f32; 2]]| v.iter().flatten().copied().collect::<Vec<f32>>();
        let targets = with_targets.then(|| Targets {
            z: t3(z, [b * a, t_fut, 4]),
            step_mask: t2(step_mask, [b * a, t_fut]),
            final_step: t2(final_step, [b * a, t_fut]),
            agent_mask: Tensor::<1>::from_data(TensorData::new(target_mask, [b * a]), device),
            positions,
        });
        Batch {
            scenes: b,
            agents: a,
            polylines: p,
            history: t3(history, [b * a, t_obs, AGENT_FEATURES]),
            agent_mask: t2(agent_mask.clone(), [b, a]),
            last_pos: t2(flat(&last_pos), [b * a, 2]),
            last_vel: t2(flat(&last_vel), [b * a, 2]),
            points: t3(points, [b * p, l, POINT_FEATURES]),
            point_mask: t2(point_mask, [b * p, l]),
            poly_mask: t2(poly_mask, [b, p]),
            geometry: BatchGeometry {
                polylines: geo_polys,
                half_widths,
                coverage: scenes.iter().map(|s| s.coverage).collect(),
                agent_mask: agent_mask.iter().map(|m| *m > 0.0).collect(),
                last_pos,
                last_vel,
            },
            targets,
        }
    }
}
