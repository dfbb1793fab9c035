//! DF-RNN in the loop: per-scene latency of the `dfrnn` forecaster (the
//! shipped checkpoint) against `lane-follow` on the same town-grid scenes
//! (a rapier simulation, every agent with a full window a target) at 20, 50,
//! 150 and 300 agents, in one run, calls alternating, median of the calls;
//! DF-RNN timed on the batched path (shared features, one forward pass) and
//! on the previous path (every group's input scene built on its own, then
//! one padded batch), and the ratios to lane-follow.
//!
//! `cargo bench -p trafficloop-predictor --bench dfrnn_loop`; environment:
//! `DFRNN_LOOP_CALLS` (default 11) calls per predictor and case,
//! `DFRNN_LOOP_AGENTS` (default `20,50,150,300`).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use trafficloop_predictor::dfrnn::DfRnn;
use trafficloop_predictor::dfrnn::forecaster::{Batching as DfPath, GROUP_RADIUS_M, target_groups};
use trafficloop_predictor::registry::{PredictorOptions, by_name};
use trafficloop_scenarios::generators::{MapParams, town};
use trafficloop_sim::traffic::{AgentMix, Flow};
use trafficloop_sim::{
    ForecastRequest, LaneKind, Map, RapierSim, Scene, Simulator, TrackRecorder, TrafficConfig,
};

const OBS: usize = 20;
const FUT: usize = 30;

fn scene_with(target: usize) -> Scene {
    let mut p = town::TownGridParams::default();
    p.rows = p.rows.max(4);
    p.cols = p.cols.max(4);
    let map = Arc::new(
        Map::build(MapParams::TownGrid(p).generate(1).expect("generate").spec).expect("build"),
    );
    let traffic = TrafficConfig {
        flows: map
            .entry_lanes()
            .filter(|l| l.kind != LaneKind::Sidewalk)
            .map(|l| Flow {
                lane: l.id,
                per_hour: 1800.0,
                mix: AgentMix::default(),
            })
            .collect(),
        pedestrians_per_hour: 600.0,
        ..Default::default()
    };
    let mut sim = RapierSim::new(map.clone(), traffic, 1).expect("setup");
    let mut rec = TrackRecorder::new();
    let mut step = 0u64;
    rec.record(step, sim.agents());
    let covered = |rec: &TrackRecorder, step: u64| {
        let start = (step + 1).saturating_sub(OBS as u64);
        rec.tracks()
            .values()
            .filter(|t| t.covers(start, OBS))
            .count()
    };
    while (step < OBS as u64 || (step % 10 != 0 || covered(&rec, step) < target)) && step < 30_000 {
        sim.step().expect("step");
        step += 1;
        rec.record(step, sim.agents());
    }
    let start = step + 1 - OBS as u64;
    let mut tracks: Vec<_> = rec
        .tracks()
        .values()
        .filter(|t| t.covers(start, OBS))
        .map(|t| t.window(start, OBS + FUT))
        .collect();
    tracks.truncate(target);
    let scored: Vec<_> = tracks.iter().map(|t| t.id).collect();
    Scene {
        id: format!("bench__seed1__step{step}"),
        map,
        dt: sim.dt(),
        obs_steps: OBS,
        fut_steps: FUT,
        focal: scored[0],
        scored,
        tracks,
        ego: None,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let calls: usize = std::env::var("DFRNN_LOOP_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(11);
    let sizes: Vec<usize> = std::env::var("DFRNN_LOOP_AGENTS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![20, 50, 150, 300]);
    let ckpt = root.join("models/dfrnn-h64r.dfrnn");
    let dfrnn = DfRnn::from_checkpoint(&ckpt).expect("the shipped checkpoint loads");
    let mut lane = by_name("lane-follow", &PredictorOptions::default()).expect("lane-follow");
    println!(
        "rayon threads: {}; median of {calls} calls per predictor and case",
        rayon::current_num_threads()
    );
    println!(
        "| agents | groups | lane-follow (ms/scene) | dfrnn batched (ms/scene) | dfrnn before (ms/scene) | batched / lane-follow | before / lane-follow | before / batched |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for target in sizes {
        let scene = scene_with(target);
        let req = ForecastRequest {
            scene: &scene,
            targets: &scene.scored,
            horizon: FUT,
            modes: 6,
        };
        let groups = target_groups(&scene, &scene.scored, GROUP_RADIUS_M).len();
        // Warm-up (allocations, the rayon pool).
        lane.forecast(&req).expect("lane-follow");
        dfrnn
            .predict_with(&scene, &scene.scored, FUT, 6, DfPath::Batched)
            .expect("dfrnn");
        let (mut l, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..calls {
            let t0 = Instant::now();
            let x = lane.forecast(&req).expect("lane-follow");
            l.push(ms(t0));
            let t0 = Instant::now();
            let y = dfrnn
                .predict_with(&scene, &scene.scored, FUT, 6, DfPath::Batched)
                .expect("dfrnn");
            a.push(ms(t0));
            let t0 = Instant::now();
            let z = dfrnn
                .predict_with(&scene, &scene.scored, FUT, 6, DfPath::Collated)
                .expect("dfrnn");
            b.push(ms(t0));
            assert_eq!(x.len(), y.len());
            assert_eq!(y.len(), z.len());
        }
        let (l, a, b) = (median(l), median(a), median(b));
        println!(
            "| {} | {groups} | {l:.2} | {a:.2} | {b:.2} | {:.1}x | {:.1}x | {:.2}x |",
            scene.tracks.len(),
            a / l,
            b / l,
            b / a
        );
    }
}
