//! The cost of the `python:` predictor protocol: per-scene latency of the
//! numpy constant-velocity example (examples/python/constant_velocity.py)
//! against the built-in `cv` on the same scenes, at about 20, 150 and 500
//! agents, measured side by side (calls alternate) in one run.
//!
//! `cargo bench -p trafficloop-predictor --bench python_predictor`; the interpreter is
//! `$TRAFFICLOOP_PYTHON`, else `.venv-ref/bin/python` (scripts/bootstrap
//! makes it, with the python/ package installed).

#[path = "common/town_scene.rs"]
mod town_scene;

use std::path::Path;
use std::time::Instant;
use town_scene::{FUT, median, scene_with};
use trafficloop_core::ForecastRequest;
use trafficloop_predictor::python::frame::{Frame, FrameMode};
use trafficloop_predictor::python::request::{FramedRequest, MapCache, encode_predict};
use trafficloop_predictor::registry::{PredictorOptions, by_name};

/// Forecast calls timed per predictor and case.
const CALLS: usize = 60;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the predictor crate sits in the repository");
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
