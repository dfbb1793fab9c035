//! Scene -> network inputs: smoothed agent histories, future targets and
//! lane polylines in a frame centred on the anchor, before batching.
//!
//! Everything here is plain `f32` data (no tensors), so it is cheap to build,
//! augment and test; [`super::batch`] pads scenes into tensors.

use crate::kalman::{Smoothed, smooth_states};
use sim::geom::{heading_of, wrap_angle};
use sim::{AgentId, LaneKind, P2, Scene, V2};
use std::collections::HashMap;
use trafficloop_core as sim;

use crate::dfrnn::config::ModelConfig;

/// Features per agent per observed step: x, y, vx, vy, ax, ay, time-step value (s, 0 = present), validity.
pub const AGENT_FEATURES: usize = 8;
/// Features per polyline point: x, y, direction x, direction y, is_intersection, road / bike / sidewalk one-hot, validity.
pub const POINT_FEATURES: usize = 9;

/// One lane-centerline segment of at most `polyline_points` points, in the scene frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PolylineInput {
    /// Points (m), in driving direction.
    pub points: Vec<[f32; 2]>,
    /// Lane inside a junction.
    pub is_intersection: bool,
    /// Lane kind.
    pub kind: LaneKind,
    /// Lane width (m); not a network input: the off-road loss measures
    /// the lane strip with it.
    pub width: f32,
}

/// One scene's network inputs in its frame (metres, m/s, unscaled).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneInputs {
    /// Scene id.
    pub id: String,
    /// World position of the frame origin (the anchor's last observed position).
    pub origin: P2,
    /// Frame rotation (rad): world = R(rotation) * local + origin.
    pub rotation: f64,
    /// Agents in input order (the anchor first).
    pub agents: Vec<AgentId>,
    /// Per agent, the first observed step of the window (earlier steps are zero padding).
    pub first_observed: Vec<usize>,
    /// `[agent][step][AGENT_FEATURES]` over the observed steps.
    pub history: Vec<Vec<[f32; AGENT_FEATURES]>>,
    /// `[agent][future step]`: `Some([x, y, vx, vy])` where the future is known.
    pub future: Vec<Vec<Option<[f32; 4]>>>,
    /// Lane segments, nearest to the map window's centre first.
    pub polylines: Vec<PolylineInput>,
    /// Where `polylines` hold every lane of the map.
    pub coverage: LaneCoverage,
}

/// The disc (scene frame) inside which the input holds every lane segment of
/// the map: `model.map_radius_m` around the anchor, or less where
/// `model.max_polylines` cut the nearest-first list. Off it, a point's
/// distance to the input's lanes says nothing about the road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneCoverage {
    /// Centre (m): the map window's, the anchor's present position unless
    /// `model.map_lookahead_s` puts it ahead.
    pub center: [f32; 2],
    /// Radius (m).
    pub radius_m: f32,
}

/// Why a scene cannot be turned into inputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureError {
    /// The scene's observation window is shorter than the model's.
    #[error("scene {scene}: {have} observed steps, the model needs {need} (model.obs_steps)")]
    TooFewObserved {
        /// Scene id.
        scene: String,
        /// Steps the scene has.
        have: usize,
        /// Steps the model reads.
        need: usize,
    },
    /// The anchor (focal agent) has no state at the present step.
    #[error("scene {scene}: anchor agent {agent} is missing or not observed at the present step")]
    AnchorMissing {
        /// Scene id.
        scene: String,
        /// Agent id.
        agent: AgentId,
    },
    /// A requested agent has no state at the present step.
    #[error(
        "scene {scene}: agent {agent} is not observed at the present step, so it cannot be forecast"
    )]
    TargetMissing {
        /// Scene id.
        scene: String,
        /// Agent id.
        agent: AgentId,
    },
    /// The Kalman smoother rejected a track.
    #[error("scene {scene}, agent {agent}: {message}")]
    Smoothing {
        /// Scene id.
        scene: String,
        /// Agent id.
        agent: AgentId,
        /// Smoother message.
        message: String,
    },
}

/// Builds the inputs of a scene. `must_include` agents are kept even beyond
/// `max_agents` (the forecaster's targets); the rest are the agents observed
/// at the present step, nearest to the anchor first.
pub fn scene_inputs(
    scene: &Scene,
    cfg: &ModelConfig,
    must_include: &[AgentId],
) -> Result<SceneInputs, FeatureError> {
    scene_inputs_around(scene, scene.focal, cfg, must_include)
}

/// [`scene_inputs`] with `anchor_id` in place of the scene's focal agent:
/// the frame, the agent order and the polylines are centred on it.
pub fn scene_inputs_around(
    scene: &Scene,
    anchor_id: AgentId,
    cfg: &ModelConfig,
    must_include: &[AgentId],
) -> Result<SceneInputs, FeatureError> {
    scene_inputs_shared(
        scene,
        anchor_id,
        cfg,
        must_include,
        &mut SharedFeatures::default(),
    )
}

/// What the input scenes of one scene around different anchors share, each
/// computed once ([`scene_inputs_shared`]): every agent's Kalman-smoothed
/// window (in world coordinates, before the frame) and every lane's
/// resampled centerline. The inputs are the same, bit for bit, as
/// [`scene_inputs_around`]'s. Valid for one scene and one model config.
#[derive(Debug, Default)]
pub struct SharedFeatures {
    smoothed: HashMap<AgentId, Smoothed>,
    centerlines: HashMap<sim::LaneId, Vec<P2>>,
}

impl SharedFeatures {
    /// The smoothed window of `id` (the model's observed steps up to the
    /// present), if an input scene has read the agent.
    pub fn smoothed(&self, id: AgentId) -> Option<&Smoothed> {
        self.smoothed.get(&id)
    }
}

/// [`scene_inputs_around`], reusing (and filling) `shared` for the same
/// `scene` and `cfg`.
pub fn scene_inputs_shared(
    scene: &Scene,
    anchor_id: AgentId,
    cfg: &ModelConfig,
    must_include: &[AgentId],
    shared: &mut SharedFeatures,
) -> Result<SceneInputs, FeatureError> {
    if scene.obs_steps < cfg.obs_steps {
        return Err(FeatureError::TooFewObserved {
            scene: scene.id.clone(),
            have: scene.obs_steps,
            need: cfg.obs_steps,
        });
    }
    let present = scene.obs_steps - 1;
    let first = scene.obs_steps - cfg.obs_steps;
    let present_state = |id: AgentId| {
        scene
            .track(id)
            .and_then(|t| t.states.get(present))
            .filter(|s| s.valid)
    };
    let anchor = present_state(anchor_id).ok_or_else(|| FeatureError::AnchorMissing {
        scene: scene.id.clone(),
        agent: anchor_id,
    })?;
    for &id in must_include {
        if present_state(id).is_none() {
            return Err(FeatureError::TargetMissing {
                scene: scene.id.clone(),
                agent: id,
            });
        }
    }
    let origin = anchor.position;

    // Agent order: anchor, requested agents, then the nearest others.
    let mut others: Vec<(f64, AgentId)> = scene
        .tracks
        .iter()
        .filter(|t| t.id != anchor_id && !must_include.contains(&t.id))
        .filter_map(|t| {
            t.states
                .get(present)
                .filter(|s| s.valid)
                .map(|s| ((s.position - origin).norm(), t.id))
        })
        .collect();
    others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut agents = vec![anchor_id];
    agents.extend(must_include.iter().copied().filter(|id| *id != anchor_id));
    let room = cfg.max_agents.saturating_sub(agents.len());
    agents.extend(others.into_iter().take(room).map(|(_, id)| id));

    for &id in &agents {
        if shared.smoothed.contains_key(&id) {
            continue;
        }
        let track = scene
            .track(id)
            .expect("agents come from the scene's tracks");
        let window = &track.states[first..=present];
        let s = smooth_states(window, scene.dt, &cfg.smoother).map_err(|e| {
            FeatureError::Smoothing {
                scene: scene.id.clone(),
                agent: id,
                message: e.to_string(),
            }
        })?;
        shared.smoothed.insert(id, s);
    }
    let smoothed: Vec<&Smoothed> = agents.iter().map(|id| &shared.smoothed[id]).collect();
    let smoothed_present_velocity = smoothed[0].velocity[cfg.obs_steps - 1];
    let rotation = if cfg.rotate_to_anchor {
        let v = smoothed_present_velocity;
        if v.norm() > cfg.discount_min_speed {
            heading_of(&v)
        } else {
            anchor.heading
        }
    } else {
        0.0
    };
    let frame = Frame { origin, rotation };

    let mut history = Vec::with_capacity(agents.len());
    let mut first_observed = Vec::with_capacity(agents.len());
    for s in smoothed {
        let first_obs = s.observed.iter().position(|o| *o).unwrap_or(0);
        first_observed.push(first_obs);
        let steps = (0..cfg.obs_steps)
            .map(|k| {
                if k < first_obs {
                    return [0.0; AGENT_FEATURES];
                }
                let p = frame.point(&s.position[k]);
                let v = frame.vector(&s.velocity[k]);
                let a = frame.vector(&s.acceleration[k]);
                let t = (k as f64 - (cfg.obs_steps - 1) as f64) * scene.dt;
                [
                    p[0],
                    p[1],
                    v[0],
                    v[1],
                    a[0],
                    a[1],
                    t as f32,
                    if s.observed[k] { 1.0 } else { 0.0 },
                ]
            })
            .collect();
        history.push(steps);
    }

    let window = MapWindow::ahead_of(origin, smoothed_present_velocity, cfg);
    let (polylines, coverage) = polylines(scene, cfg, &frame, window, &mut shared.centerlines);
    let future = agents
        .iter()
        .map(|&id| {
            let track = scene
                .track(id)
                .expect("agents come from the scene's tracks");
            (0..cfg.fut_steps)
                .map(|k| {
                    track
                        .states
                        .get(scene.obs_steps + k)
                        .filter(|st| st.valid && k < scene.fut_steps)
                        .map(|st| {
                            let p = frame.point(&st.position);
                            let v = frame.vector(&st.velocity);
                            [p[0], p[1], v[0], v[1]]
                        })
                })
                .collect()
        })
        .collect();

    Ok(SceneInputs {
        id: scene.id.clone(),
        origin,
        rotation,
        agents,
        first_observed,
        history,
        future,
        polylines,
        coverage,
    })
}

/// Drops the future (the supervision) of every agent farther than `radius`
/// from the anchor (agent 0) at the present step; their histories stay as
/// social context. The anchor keeps its future.
pub fn supervise_within(inputs: &mut SceneInputs, radius: f64) {
    let present = |agent: &[[f32; AGENT_FEATURES]]| {
        let f = agent.last().copied().unwrap_or([0.0; AGENT_FEATURES]);
        [f[0] as f64, f[1] as f64]
    };
    let Some(anchor) = inputs.history.first().map(|h| present(h)) else {
        return;
    };
    for (hist, fut) in inputs.history.iter().zip(&mut inputs.future).skip(1) {
        let p = present(hist);
        if (p[0] - anchor[0]).hypot(p[1] - anchor[1]) > radius {
            fut.iter_mut().for_each(|z| *z = None);
        }
    }
}

/// The scene frame: world = R(rotation) * local + origin.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// World position of the local origin.
    pub origin: P2,
    /// Rotation of the local axes (rad).
    pub rotation: f64,
}

impl Frame {
    /// World point -> local `[x, y]`.
    pub fn point(&self, p: &P2) -> [f32; 2] {
        self.vector(&(p - self.origin))
    }

    /// World vector -> local `[x, y]`.
    pub fn vector(&self, v: &V2) -> [f32; 2] {
        let (s, c) = self.rotation.sin_cos();
        [(c * v.x + s * v.y) as f32, (-s * v.x + c * v.y) as f32]
    }

    /// Local point -> world.
    pub fn to_world(&self, x: f32, y: f32) -> P2 {
        let (s, c) = self.rotation.sin_cos();
        let (x, y) = (x as f64, y as f64);
        self.origin + V2::new(c * x - s * y, s * x + c * y)
    }

    /// Standard deviations along the local axes -> the world axes'
    /// marginals (exact for the model's diagonal covariance).
    pub fn std_to_world(&self, sx: f32, sy: f32) -> (f64, f64) {
        let (s, c) = self.rotation.sin_cos();
        let (vx, vy) = ((sx as f64).powi(2), (sy as f64).powi(2));
        (
            (c * c * vx + s * s * vy).sqrt(),
            (s * s * vx + c * c * vy).sqrt(),
        )
    }
}

/// The world disc whose lanes become an input's polylines: `map_radius_m`
/// around the point `map_lookahead_s` ahead of the anchor at its present
/// (smoothed) velocity.
#[derive(Debug, Clone, Copy)]
struct MapWindow {
    center: P2,
    radius: f64,
}

impl MapWindow {
    fn ahead_of(anchor: P2, velocity: V2, cfg: &ModelConfig) -> Self {
        let center = if cfg.map_lookahead_s > 0.0 {
            anchor + velocity * cfg.map_lookahead_s
        } else {
            anchor
        };
        Self {
            center,
            radius: cfg.map_radius_m,
        }
    }
}

/// Lane centerlines in the map window, resampled and split into segments of
/// at most `polyline_points` points (consecutive segments share an end
/// point), nearest to the window's centre first, and the disc they cover
/// completely.
fn polylines(
    scene: &Scene,
    cfg: &ModelConfig,
    frame: &Frame,
    window: MapWindow,
    centerlines: &mut HashMap<sim::LaneId, Vec<P2>>,
) -> (Vec<PolylineInput>, LaneCoverage) {
    let mut found: Vec<(f64, u32, usize, PolylineInput)> = Vec::new();
    let MapWindow { center, radius } = window;
    for (lane_id, _) in scene.map.lanes_within(&center, radius) {
        let lane = scene.map.lane(lane_id);
        let pts = centerlines
            .entry(lane_id)
            .or_insert_with(|| lane.centerline.resampled(cfg.polyline_spacing_m));
        let stride = cfg.polyline_points - 1;
        let mut start = 0;
        let mut chunk = 0;
        while start + 1 < pts.len() {
            let end = (start + cfg.polyline_points).min(pts.len());
            let seg = &pts[start..end];
            let near = seg
                .iter()
                .map(|p| (p - center).norm())
                .fold(f64::INFINITY, f64::min);
            if near <= radius {
                found.push((
                    near,
                    lane_id.0,
                    chunk,
                    PolylineInput {
                        points: seg.iter().map(|p| frame.point(p)).collect(),
                        is_intersection: lane.is_intersection,
                        kind: lane.kind,
                        width: lane.width as f32,
                    },
                ));
            }
            start += stride;
            chunk += 1;
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    // Every segment that comes nearer than the first one left out is in.
    let radius = found.get(cfg.max_polylines).map_or(radius, |f| f.0);
    found.truncate(cfg.max_polylines);
    let coverage = LaneCoverage {
        center: frame.point(&center),
        radius_m: radius as f32,
    };
    (found.into_iter().map(|f| f.3).collect(), coverage)
}

/// Point features of a polyline, `POINT_FEATURES` per point, positions divided by `pos_scale`.
pub fn point_features(poly: &PolylineInput, pos_scale: f32) -> Vec<[f32; POINT_FEATURES]> {
    let n = poly.points.len();
    let kind = match poly.kind {
        LaneKind::Vehicle | LaneKind::Bus => [1.0, 0.0, 0.0],
        LaneKind::Bike => [0.0, 1.0, 0.0],
        LaneKind::Sidewalk => [0.0, 0.0, 1.0],
    };
    (0..n)
        .map(|i| {
            let (a, b) = if i + 1 < n { (i, i + 1) } else { (i - 1, i) };
            let d = [
                poly.points[b][0] - poly.points[a][0],
                poly.points[b][1] - poly.points[a][1],
            ];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-6);
            let p = poly.points[i];
            [
                p[0] / pos_scale,
                p[1] / pos_scale,
                d[0] / len,
                d[1] / len,
                if poly.is_intersection { 1.0 } else { 0.0 },
                kind[0],
                kind[1],
                kind[2],
                1.0,
            ]
        })
        .collect()
}

/// Features of [`LaneRelation::features`].
pub const RELATION_FEATURES: usize = 6;

/// How one polyline lies relative to one agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneRelation {
    /// The direction-aware discount `-d/lambda - beta (1 - cos dpsi)`
    /// (d: distance to the polyline, dpsi: heading difference to its
    /// closest segment; without the heading term below `min_speed`).
    pub discount: f32,
    /// In the agent's heading frame (the scene frame when it is slower than
    /// `discount_min_speed`): the offset to the closest point along and
    /// across (divided by `position_scale_m`), cos and sin of the closest
    /// segment's heading and of the last segment's heading.
    pub features: [f32; RELATION_FEATURES],
}

/// The point of a polyline closest to an agent.
struct Closest {
    /// Distance (m).
    distance: f64,
    /// Heading of the segment it lies on (rad).
    heading: f64,
    /// The point.
    point: [f64; 2],
}

fn closest(p: [f64; 2], points: &[[f32; 2]]) -> Closest {
    // Squared distances while searching; the root and the heading of the
    // winner only (this runs for every agent, polyline and segment at each
    // map fusion).
    let (mut best_d2, mut point, mut dir) = (f64::INFINITY, p, None);
    for w in points.windows(2) {
        let (ax, ay) = (w[0][0] as f64, w[0][1] as f64);
        let (dx, dy) = (w[1][0] as f64 - ax, w[1][1] as f64 - ay);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((p[0] - ax) * dx + (p[1] - ay) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (cx, cy) = (ax + t * dx, ay + t * dy);
        let d2 = (cx - p[0]) * (cx - p[0]) + (cy - p[1]) * (cy - p[1]);
        if d2 < best_d2 {
            (best_d2, point, dir) = (d2, [cx, cy], Some((dx, dy)));
        }
    }
    Closest {
        distance: best_d2.sqrt(),
        heading: dir.map_or(0.0, |(dx, dy)| dy.atan2(dx)),
        point,
    }
}

/// The agent's heading from `vel`, `None` below `discount_min_speed`.
fn moving_heading(vel: [f32; 2], cfg: &ModelConfig) -> Option<f64> {
    let (vx, vy) = (vel[0] as f64, vel[1] as f64);
    (vx.hypot(vy) > cfg.discount_min_speed).then(|| vy.atan2(vx))
}

fn discount_of(near: &Closest, heading: Option<f64>, cfg: &ModelConfig) -> f32 {
    let heading_term = heading.map_or(0.0, |h| {
        cfg.discount_beta * (1.0 - wrap_angle(near.heading - h).cos())
    });
    (-near.distance / cfg.discount_lambda_m - heading_term) as f32
}

/// The discount of [`LaneRelation::discount`] alone (what the attention
/// needs without `model.lane_relation`).
pub fn discount(pos: [f32; 2], vel: [f32; 2], points: &[[f32; 2]], cfg: &ModelConfig) -> f32 {
    let near = closest([pos[0] as f64, pos[1] as f64], points);
    discount_of(&near, moving_heading(vel, cfg), cfg)
}

/// The relation of the agent at `pos` moving with `vel` to the polyline `points`.
pub fn lane_relation(
    pos: [f32; 2],
    vel: [f32; 2],
    points: &[[f32; 2]],
    cfg: &ModelConfig,
) -> LaneRelation {
    let p = [pos[0] as f64, pos[1] as f64];
    let near = closest(p, points);
    let moving = moving_heading(vel, cfg);
    let heading = moving.unwrap_or(0.0);
    let last_heading = match points {
        [.., a, b] => (b[1] as f64 - a[1] as f64).atan2(b[0] as f64 - a[0] as f64),
        _ => 0.0,
    };
    let (s, c) = heading.sin_cos();
    let (ox, oy) = (near.point[0] - p[0], near.point[1] - p[1]);
    let scale = cfg.position_scale_m;
    let (along, end) = (near.heading - heading, last_heading - heading);
    LaneRelation {
        discount: discount_of(&near, moving, cfg),
        features: [
            ((c * ox + s * oy) / scale) as f32,
            ((-s * ox + c * oy) / scale) as f32,
            along.cos() as f32,
            along.sin() as f32,
            end.cos() as f32,
            end.sin() as f32,
        ],
    }
}

/// Rotates every input by `angle` and then shifts positions by `shift`
/// (the random-transformation augmentation; the net must be invariant to both).
pub fn transform(inputs: &mut SceneInputs, angle: f64, shift: [f32; 2]) {
    let (s, c) = (angle.sin() as f32, angle.cos() as f32);
    let rot = |x: f32, y: f32| [c * x - s * y, s * x + c * y];
    for (agent, first) in inputs.history.iter_mut().zip(&inputs.first_observed) {
        for f in agent.iter_mut().skip(*first) {
            let p = rot(f[0], f[1]);
            let v = rot(f[2], f[3]);
            let a = rot(f[4], f[5]);
            f[..6].copy_from_slice(&[p[0] + shift[0], p[1] + shift[1], v[0], v[1], a[0], a[1]]);
        }
    }
    for agent in &mut inputs.future {
        for z in agent.iter_mut().flatten() {
            let p = rot(z[0], z[1]);
            let v = rot(z[2], z[3]);
            *z = [p[0] + shift[0], p[1] + shift[1], v[0], v[1]];
        }
    }
    for poly in &mut inputs.polylines {
        for p in &mut poly.points {
            let q = rot(p[0], p[1]);
            *p = [q[0] + shift[0], q[1] + shift[1]];
        }
    }
    let c = rot(inputs.coverage.center[0], inputs.coverage.center[1]);
    inputs.coverage.center = [c[0] + shift[0], c[1] + shift[1]];
}

#[cfg(test)]
mod frame_tests {
    use super::*;

    #[test]
    fn std_devs_turn_with_the_frame() {
        let quarter = Frame {
            origin: P2::new(5.0, -2.0),
            rotation: std::f64::consts::FRAC_PI_2,
        };
        // 3 m along the local x axis is 3 m along the world y axis.
        let (sx, sy) = quarter.std_to_world(3.0, 0.5);
        assert!(
            (sx - 0.5).abs() < 1e-6 && (sy - 3.0).abs() < 1e-6,
            "{sx} {sy}"
        );
        let same = Frame {
            origin: P2::origin(),
            rotation: 0.0,
        };
        assert_eq!(same.std_to_world(3.0, 0.5), (3.0, 0.5));
        // Marginal variances add up to the trace, whatever the angle.
        let any = Frame {
            origin: P2::origin(),
            rotation: 0.7,
        };
        let (a, b) = any.std_to_world(3.0, 0.5);
        assert!((a * a + b * b - 9.25).abs() < 1e-9);
    }
}
