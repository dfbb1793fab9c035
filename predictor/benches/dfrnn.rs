//! DF-RNN benchmarks (harness = false): inference latency per scene (32
//! agents, up to 128 polylines, K = 6, 30 steps) and training throughput
//! (scenes/s, batch 32, the three explicit-training nets + backward + Adam),
//! with one rayon thread and with all threads. Inference is timed on the
//! host inference path (the host engine of `dfrnn::engine`: the recurrent loops on host buffers
//! with fused cells) and, in turns, with burn's ops in its place; training
//! with the fused differentiable ops (the fused engine of `dfrnn::engine`: the recurrent cells,
//! linear layers and temporal convolutions) and, in turns, with burn's ops
//! throughout; the ratios are printed. Prints a table and one
//! `RESULT {json}` line per measurement for `benches/reference/bench.sh`.
//!
//! `cargo bench -p trafficloop-predictor --bench dfrnn`; environment:
//! `DFRNN_BENCH_INFER_ITERS` (default 30), `DFRNN_BENCH_TRAIN_ITERS` (default 5).

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::Device;
use std::sync::Arc;
use std::time::Instant;
use trafficloop_core::map::LaneSpec;
use trafficloop_core::{
    AgentId, AgentKind, AgentState, LaneKind, Maneuver, Map, MapSpec, P2, Scene, Track, V2,
};
use trafficloop_predictor::dfrnn::data::batch::Batch;
use trafficloop_predictor::dfrnn::data::features::scene_inputs;
use trafficloop_predictor::dfrnn::train::loss::scalar;
use trafficloop_predictor::dfrnn::train::{clip_global_norm, init_model, training_loss};
use trafficloop_predictor::dfrnn::{self, DfRnn, DfRnnConfig, Net};

const AGENTS: usize = 32;

/// 24 parallel 140 m lanes, alternating direction, 3.5 m apart: > 128 segments near the anchor.
fn bench_map() -> Arc<Map> {
    let lanes = (0..24)
        .map(|k| {
            let y = -40.0 + 3.5 * k as f64;
            let mut pts: Vec<P2> = (0..=14)
                .map(|i| P2::new(-70.0 + 10.0 * i as f64, y))
                .collect();
            if k % 2 == 1 {
                pts.reverse();
            }
            LaneSpec {
                centerline: pts,
                width: 3.5,
                speed_limit: 14.0,
                kind: LaneKind::Vehicle,
                is_intersection: false,
                predecessors: vec![],
                successors: vec![],
                left: None,
                right: None,
            }
        })
        .collect();
    Arc::new(
        Map::build(MapSpec {
            name: "bench".into(),
            lanes,
            ..Default::default()
        })
        .expect("valid map"),
    )
}

fn bench_scene(seed: u64, map: &Arc<Map>) -> Scene {
    let tracks = (0..AGENTS)
        .map(|k| {
            let lane = (k * 7 + seed as usize) % 24;
            let y = -40.0 + 3.5 * lane as f64;
            let dir = if lane % 2 == 1 { -1.0 } else { 1.0 };
            let speed = 3.0 + ((k as u64 * 2654435761 + seed) % 100) as f64 / 10.0;
            let x0 = -30.0 + ((k * 13) % 40) as f64;
            let states = (0..50)
                .map(|i| {
                    let t = i as f64 * 0.1;
                    AgentState {
                        id: AgentId(k as u32),
                        kind: AgentKind::Vehicle,
                        position: P2::new(x0 + dir * speed * t, y),
                        heading: if dir > 0.0 { 0.0 } else { std::f64::consts::PI },
                        velocity: V2::new(dir * speed, 0.0),
                        acceleration: V2::zeros(),
                        length: 4.6,
                        width: 1.9,
                        lane: None,
                        valid: true,
                        maneuver: Maneuver::Straight,
                        is_ego: false,
                    }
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
        id: format!("bench-{seed}"),
        map: map.clone(),
        dt: 0.1,
        obs_steps: 20,
        fut_steps: 30,
        tracks,
        focal: AgentId(0),
        scored: vec![],
        ego: None,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn run(threads: usize, label: &str) {
    let cfg = DfRnnConfig::default();
    let map = bench_map();
    let device = Device::flex();
    let scene = bench_scene(0, &map).without_future();
    let targets: Vec<AgentId> = (0..AGENTS as u32).map(AgentId).collect();
    let model = DfRnn::new(init_model(&cfg.model, &device, 0), &device);
    let inputs = scene_inputs(&scene, &cfg.model, &targets).expect("bench scene is valid");
    let polylines = inputs.polylines.len();
    let infer_iters = env("DFRNN_BENCH_INFER_ITERS", 30);

    // Model only: a prepared one-scene batch, forward of the full net, on
    // the host inference path (the default) and, in turns, as burn ops.
    let batch = Batch::collate(std::slice::from_ref(&inputs), &cfg.model, &device, false);
    let (mut forward_ms, mut burn_ops_ms) = (Vec::new(), Vec::new());
    for i in 0..infer_iters + 3 {
        for (fused, times) in [(true, &mut forward_ms), (false, &mut burn_ops_ms)] {
            dfrnn::engine::set_enabled(fused);
            let t0 = Instant::now();
            let p = model.model().forward(&batch, Net::Full, 30);
            let _ = p.pos_mean.into_data();
            if i >= 3 {
                times.push(t0.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    dfrnn::engine::set_enabled(true);
    // End to end: features (Kalman, polylines) + forward + forecasts.
    let mut predict_ms = Vec::new();
    for i in 0..infer_iters + 3 {
        let t0 = Instant::now();
        let f = model
            .predict(&scene, &targets, 30, 6)
            .expect("bench predict");
        assert_eq!(f.len(), AGENTS);
        if i >= 3 {
            predict_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }

    // Training: batch of 32 scenes, the three nets, backward, clip, Adam
    // step; with the fused training ops (the default) and, in turns, with
    // burn's ops throughout.
    let train_iters = env("DFRNN_BENCH_TRAIN_ITERS", 5);
    let ad = device.clone().autodiff();
    let scenes: Vec<_> = (0..32)
        .map(|s| scene_inputs(&bench_scene(s, &map), &cfg.model, &[]).expect("valid"))
        .collect();
    let mut tmodel = init_model(&cfg.model, &ad, 0);
    let mut optim = AdamConfig::new().init();
    let (mut step_s, mut step_ops_s) = (Vec::new(), Vec::new());
    for i in 0..train_iters + 1 {
        for (fused, times) in [(true, &mut step_s), (false, &mut step_ops_s)] {
            dfrnn::engine::set_training_enabled(fused);
            let t0 = Instant::now();
            let batch = Batch::collate(&scenes, &cfg.model, &ad, true);
            let (loss, _) = training_loss(&tmodel, &batch, &cfg, 0.5);
            let mut grads = GradientsParams::from_grads(loss.backward(), &tmodel);
            let (m, _) = clip_global_norm(tmodel, &mut grads, cfg.train.grad_clip_norm);
            tmodel = optim.step(1e-3, m, grads);
            let l = scalar(loss);
            assert!(l.is_finite());
            if i >= 1 {
                times.push(t0.elapsed().as_secs_f64());
            }
        }
    }
    dfrnn::engine::set_training_enabled(true);
    let fwd = median(forward_ms);
    let burn_ops = median(burn_ops_ms);
    let pred = median(predict_ms);
    let step = median(step_s);
    let step_ops = median(step_ops_s);
    println!(
        "burn-flex {label:>11} ({threads} thr): forward {fwd:8.2} ms/scene (all burn ops: {burn_ops:.2} ms, {:.2}x) | predict (features+forward) {pred:8.2} ms/scene | train step {:8.1} ms/batch32 = {:7.1} scenes/s (burn ops throughout: {:.1} scenes/s, {:.2}x)  [A={AGENTS}, P={polylines}, K=6, T=30]",
        burn_ops / fwd,
        step * 1e3,
        32.0 / step,
        32.0 / step_ops,
        step_ops / step
    );
    println!(
        "RESULT {{\"impl\":\"burn-flex\",\"threads\":{threads},\"forward_ms\":{fwd:.4},\"forward_burn_ops_ms\":{burn_ops:.4},\"predict_ms\":{pred:.4},\"train_step_ms\":{:.4},\"train_scenes_per_s\":{:.4},\"train_burn_ops_scenes_per_s\":{:.4},\"agents\":{AGENTS},\"polylines\":{polylines}}}",
        step * 1e3,
        32.0 / step,
        32.0 / step_ops
    );
}

fn main() {
    // `cargo bench` passes `--bench`; anything else (e.g. a filter) is ignored.
    let all = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    for (threads, label) in [(1, "one thread"), (all, "all threads")] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        pool.install(|| run(threads, label));
    }
}
