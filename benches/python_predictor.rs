//! The cost of the `python:` predictor protocol: per-scene latency of the
//! numpy constant-velocity example (examples/python/constant_velocity.py)
//! against the built-in `cv` on the same scenes, at about 20, 150 and 500
//! agents, measured side by side (calls alternate) in one run.
//!
//! `cargo bench --bench python_predictor`; the interpreter is
//! `$TRAFFICLOOP_PYTHON`, else `.venv-ref/bin/python` (scripts/bootstrap
//! makes it, with the python/ package installed).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use trafficloop_predictor::python::frame::{Frame, FrameMode};
use trafficloop_predictor::python::request::{FramedRequest, MapCache, encode_predict};
use trafficloop_predictor::registry::{PredictorOptions, by_name};
use trafficloop_scenarios::generators::{MapParams, town};
use trafficloop_sim::traffic::{AgentMix, Flow};
use trafficloop_sim::{
    ForecastRequest, LaneKind, Map, RapierSim, Scene, Simulator, TrackRecorder, TrafficConfig,
};

const OBS: usize = 20;
const FUT: usize = 30;
/// Forecast calls timed per predictor and case.
const CALLS: usize = 60;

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

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("TRAFFICLOOP_PYTHON")
        .map(Into::into)
        .unwrap_or_else(|| root.join(".venv-ref/bin/python"));
    let opts = PredictorOptions {
        python: Some(python),
        ..PredictorOptions::default()
    };
    let spec = format!(
        "python:{}:ConstantVelocity",
        root.join("examples/python/constant_velocity.py").display()
    );
    let mut builtin = by_name("cv", &opts).expect("cv");
    let mut py =
        by_name(&spec, &opts).expect("the python predictor starts (run scripts/bootstrap)");
    println!(
        "| agents | built-in cv (ms/scene) | python cv (ms/scene) | protocol cost (ms/scene) | ratio | request KiB (map sent once before) |"
    );
    println!("|---:|---:|---:|---:|---:|---:|");
    for target in [20, 150, 500] {
        let scene = scene_with(target);
        let req = ForecastRequest {
            scene: &scene,
            targets: &scene.scored,
            horizon: FUT,
            modes: 6,
        };
        // The first call sends the map; later ones reuse it, as in a run.
        py.forecast(&req).expect("python cv");
        let mut maps = MapCache::default();
        let framed = [FramedRequest {
            request: &req,
            frame: Frame::of_scene(&scene, FrameMode::Translate),
        }];
        encode_predict(&framed, &mut maps, &opts.kalman);
        let bytes = encode_predict(&framed, &mut maps, &opts.kalman)
            .encode()
            .unwrap()
            .len();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..CALLS {
            let t0 = Instant::now();
            let x = builtin.forecast(&req).expect("cv");
            a.push(t0.elapsed().as_secs_f64() * 1e3);
            let t0 = Instant::now();
            let y = py.forecast(&req).expect("python cv");
            b.push(t0.elapsed().as_secs_f64() * 1e3);
            assert_eq!(x.len(), y.len());
        }
        let (a, b) = (median(a), median(b));
        println!(
            "| {} | {a:.3} | {b:.3} | {:.3} | {:.2}x | {} |",
            scene.tracks.len(),
            b - a,
            b / a,
            bytes / 1024
        );
    }
}
