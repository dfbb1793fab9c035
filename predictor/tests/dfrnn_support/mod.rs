//! Synthetic scenes for the DF-RNN tests: a small hand-made map (two
//! parallel straight lanes and a curve) and analytic constant-velocity or
//! constant-turn-rate tracks, deterministic from a seed; and the tensor
//! comparisons the tests share.
#![allow(dead_code)]

use burn::tensor::Tensor;
use std::sync::Arc;
use trafficloop_core::map::LaneSpec;
use trafficloop_core::{
    AgentId, AgentKind, AgentState, LaneKind, Maneuver, Map, MapSpec, P2, Scene, Track, V2,
};
use trafficloop_predictor::dfrnn::{DfRnnConfig, ModelConfig};

/// The test map: lanes 0 and 1 run along +x at y = 0 and y = 3.5; lane 2 curves left from (100, 0).
pub fn map() -> Arc<Map> {
    map_rotated(0.0)
}

/// `p` turned by `theta` about the world origin.
pub fn rotate(p: P2, theta: f64) -> P2 {
    let (s, c) = theta.sin_cos();
    P2::new(c * p.x - s * p.y, s * p.x + c * p.y)
}

fn rotate_v(v: V2, theta: f64) -> V2 {
    let (s, c) = theta.sin_cos();
    V2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// [`map`] turned by `theta` about the world origin.
pub fn map_rotated(theta: f64) -> Arc<Map> {
    let straight = |y: f64| {
        (0..=20)
            .map(|i| P2::new(-100.0 + 10.0 * i as f64, y))
            .collect::<Vec<_>>()
    };
    let curve: Vec<P2> = (0..=12)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 / 12.0;
            P2::new(100.0 + 30.0 * a.sin(), 30.0 - 30.0 * a.cos())
        })
        .collect();
    let lane =
        |centerline: Vec<P2>, left, right, successors: Vec<u32>, predecessors: Vec<u32>| LaneSpec {
            centerline: centerline.into_iter().map(|p| rotate(p, theta)).collect(),
            width: 3.5,
            speed_limit: 14.0,
            kind: LaneKind::Vehicle,
            is_intersection: false,
            predecessors: predecessors
                .into_iter()
                .map(trafficloop_core::LaneId)
                .collect(),
            successors: successors
                .into_iter()
                .map(trafficloop_core::LaneId)
                .collect(),
            left,
            right,
        };
    let spec = MapSpec {
        name: "test".into(),
        lanes: vec![
            lane(
                straight(0.0),
                Some(trafficloop_core::LaneId(1)),
                None,
                vec![2],
                vec![],
            ),
            lane(
                straight(3.5),
                None,
                Some(trafficloop_core::LaneId(0)),
                vec![],
                vec![],
            ),
            lane(curve, None, None, vec![], vec![0]),
        ],
        ..Default::default()
    };
    Arc::new(Map::build(spec).expect("test map is valid"))
}

fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// A state on a constant-turn-rate path at time `t`.
fn state(id: u32, p0: P2, heading0: f64, speed: f64, yaw_rate: f64, t: f64) -> AgentState {
    let (pos, heading) = if yaw_rate.abs() < 1e-9 {
        (
            p0 + V2::new(heading0.cos(), heading0.sin()) * speed * t,
            heading0,
        )
    } else {
        let h = heading0 + yaw_rate * t;
        let r = speed / yaw_rate;
        (
            p0 + V2::new(
                r * (h.sin() - heading0.sin()),
                -r * (h.cos() - heading0.cos()),
            ),
            h,
        )
    };
    let velocity = V2::new(heading.cos(), heading.sin()) * speed;
    let acceleration = V2::new(-heading.sin(), heading.cos()) * speed * yaw_rate;
    AgentState {
        id: AgentId(id),
        kind: AgentKind::Vehicle,
        position: pos,
        heading,
        velocity,
        acceleration,
        length: 4.6,
        width: 1.9,
        lane: None,
        valid: true,
        maneuver: Maneuver::Straight,
        is_ego: false,
    }
}

/// A scene of `agents` vehicles (>= 1) on the test map, 20 observed + 30 future steps.
/// Agent 1 joins late (first 5 observed steps missing) when there are at least 3 agents.
pub fn scene(seed: u64, agents: usize) -> Scene {
    scene_rotated(seed, agents, 0.0)
}

/// [`scene`] with the world (map and tracks) turned by `theta` about the origin.
pub fn scene_rotated(seed: u64, agents: usize, theta: f64) -> Scene {
    let mut rng = seed.wrapping_add(17);
    let map = map_rotated(theta);
    let dt = 0.1;
    let steps = 50;
    let tracks = (0..agents)
        .map(|k| {
            let lane_y = if k % 2 == 0 { 0.0 } else { 3.5 };
            let x0 = -60.0 + 12.0 * k as f64 + 4.0 * lcg(&mut rng);
            let speed = 4.0 + 8.0 * lcg(&mut rng);
            let yaw = if k % 3 == 2 {
                0.05 * (lcg(&mut rng) - 0.5)
            } else {
                0.0
            };
            let p0 = P2::new(x0, lane_y + 0.3 * (lcg(&mut rng) - 0.5));
            let states = (0..steps)
                .map(|i| {
                    let mut s = state(k as u32, p0, 0.0, speed, yaw, i as f64 * dt);
                    s.position = rotate(s.position, theta);
                    s.velocity = rotate_v(s.velocity, theta);
                    s.acceleration = rotate_v(s.acceleration, theta);
                    s.heading += theta;
                    if k == 1 && agents >= 3 && i < 5 {
                        s.valid = false;
                    }
                    s
                })
                .collect();
            Track {
                id: AgentId(k as u32),
                kind: AgentKind::Vehicle,
                start_step: 0,
                states,
            }
        })
        .collect();
    Scene {
        id: format!("test-{seed}-{agents}"),
        map,
        dt,
        obs_steps: 20,
        fut_steps: 30,
        tracks,
        focal: AgentId(0),
        scored: (0..agents as u32).map(AgentId).collect(),
        ego: None,
    }
}

/// A small model for fast tests (hidden 16, 2 heads, 3 modes).
pub fn tiny_config() -> DfRnnConfig {
    let mut cfg = DfRnnConfig {
        model: ModelConfig {
            hidden: 16,
            enc_conv_channels: 8,
            social_heads: 2,
            map_hidden: 8,
            lane_heads: 2,
            modes: 3,
            head_hidden: 16,
            max_polylines: 24,
            ..ModelConfig::default()
        },
        ..DfRnnConfig::default()
    };
    cfg.train.batch_size = 4;
    cfg
}

/// The `f32` elements of `t`, row-major.
pub fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// Largest element-wise difference of two equally long slices.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max)
}

/// Training options for the tests: `epochs` on the Flex CPU device from
/// `seed`, checkpoints into `dir`.
pub fn train_options(
    dir: &std::path::Path,
    epochs: usize,
    seed: u64,
) -> trafficloop_predictor::dfrnn::train::TrainOptions {
    trafficloop_predictor::dfrnn::train::TrainOptions {
        seed,
        epochs: Some(epochs),
        out_dir: dir.to_path_buf(),
        resume: false,
        init: None,
        device: burn::tensor::Device::flex(),
    }
}
