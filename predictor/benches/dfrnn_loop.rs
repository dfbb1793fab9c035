//! DF-RNN in the loop: per-scene latency of the `dfrnn` forecaster (the
//! shipped checkpoint) against `lane-follow` on the same town-grid scenes
//! (a rapier simulation, every agent with a full window a target) at 20, 50,
//! 150 and 300 agents, in one run, calls alternating, median of the calls;
//! DF-RNN timed as it runs (its cells on AVX2 lanes where the CPU has them)
//! and with its cells forced onto SSE halves (`force_sse_lanes`, the same
//! forecasts, checked), and the ratios to lane-follow; and DF-RNN with its
//! lane completion and mode ranking off, for what those two cost (lane-
//! follow's forecast of every target, with speeding-up branches, and a few
//! end-point distances).
//!
//!
//! A second table puts each case's DF-RNN time next to the least it could
//! take with the same arithmetic: the multiply-adds its matrix products run
//! per forecast (counted), the rate they ran at, and the time they would
//! take at the best rate this machine's `gemm` reaches on the loop's
//! commonest product shape with every thread busy (measured here, in the
//! same run). That floor leaves out all but the products, so it is below
//! what any implementation of the unchanged model and groups could reach.
//!
//! `cargo bench -p trafficloop-predictor --bench dfrnn_loop`; environment:
//! `DFRNN_LOOP_CALLS` (default 11) calls per predictor and case,
//! `DFRNN_LOOP_AGENTS` (default `20,50,150,300`).

#[path = "common/town_scene.rs"]
mod town_scene;

use std::path::Path;
use std::time::Instant;
use town_scene::{FUT, median, scene_with};
use trafficloop_core::ForecastRequest;
use trafficloop_predictor::dfrnn::forecaster::{GROUP_RADIUS_M, target_groups};
use trafficloop_predictor::dfrnn::{Device, DfRnn};
use trafficloop_predictor::dfrnn::{
    Layout, count_multiply_adds, force_sse_lanes, matmul, multiply_adds,
};
use trafficloop_predictor::registry::{PredictorOptions, by_name};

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
    let mut weights = dfrnn.model().clone();
    weights.cfg.lane_completion.enabled = false;
    weights.cfg.mode_ranking.enabled = false;
    let uncompleted = DfRnn::new(weights, &Device::flex());
    let mut lane = by_name("lane-follow", &PredictorOptions::default()).expect("lane-follow");
    println!(
        "rayon threads: {}; median of {calls} calls per predictor and case",
        rayon::current_num_threads()
    );
    println!(
        "| agents | groups | lane-follow (ms/scene) | dfrnn (ms/scene) | dfrnn, SSE cells (ms/scene) | dfrnn, completion and ranking off (ms/scene) | dfrnn / lane-follow | SSE cells / lane-follow | SSE cells / dfrnn | completion and ranking off / lane-follow |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut floors = Vec::new();
    for target in sizes {
        let scene = scene_with(target);
        let req = ForecastRequest {
            scene: &scene,
            targets: &scene.scored,
            horizon: FUT,
            modes: 6,
        };
        let groups = target_groups(&scene, &scene.scored, GROUP_RADIUS_M).len();
        // Warm-up (allocations, the rayon pool), DF-RNN's counting its
        // products' multiply-adds (off while timed).
        lane.forecast(&req).expect("lane-follow");
        count_multiply_adds(true);
        let before = multiply_adds();
        dfrnn.predict(&scene, &scene.scored, FUT, 6).expect("dfrnn");
        let macs = multiply_adds() - before;
        count_multiply_adds(false);
        let (mut l, mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..calls {
            let t0 = Instant::now();
            let x = lane.forecast(&req).expect("lane-follow");
            l.push(ms(t0));
            let t0 = Instant::now();
            let y = dfrnn.predict(&scene, &scene.scored, FUT, 6).expect("dfrnn");
            a.push(ms(t0));
            force_sse_lanes(true);
            let t0 = Instant::now();
            let z = dfrnn.predict(&scene, &scene.scored, FUT, 6).expect("dfrnn");
            b.push(ms(t0));
            force_sse_lanes(false);
            let t0 = Instant::now();
            let w = uncompleted
                .predict(&scene, &scene.scored, FUT, 6)
                .expect("dfrnn");
            c.push(ms(t0));
            assert_eq!(w.len(), y.len());
            assert_eq!(y, z, "both lane widths give the same forecasts");
            assert_eq!(x.len(), y.len());
            assert_eq!(y.len(), z.len());
        }
        let (l, a, b, c) = (median(l), median(a), median(b), median(c));
        println!(
            "| {} | {groups} | {l:.2} | {a:.2} | {b:.2} | {c:.2} | {:.1}x | {:.1}x | {:.2}x | {:.1}x |",
            scene.tracks.len(),
            a / l,
            b / l,
            b / a,
            c / l
        );
        floors.push((scene.tracks.len(), macs, l, a));
    }
    let peak = product_peak_gflops();
    println!(
        "\nThe products' arithmetic: `gemm` on [{PEAK_M}x{PEAK_K}]x[{PEAK_K}x{PEAK_N}] (the loop's commonest product) on all {} threads reaches {peak:.1} GFLOP/s here",
        rayon::current_num_threads()
    );
    println!(
        "| agents | multiply-adds per forecast (G) | dfrnn (ms/scene) | its products' rate (GFLOP/s) | the products alone at {peak:.0} GFLOP/s (ms) | that / lane-follow |"
    );
    println!("|---:|---:|---:|---:|---:|---:|");
    for (agents, macs, l, a) in floors {
        let gflop = 2.0 * macs as f64 / 1e9;
        let floor_ms = gflop / peak * 1e3;
        println!(
            "| {agents} | {:.2} | {a:.1} | {:.1} | {floor_ms:.1} | {:.1}x |",
            macs as f64 / 1e9,
            gflop / (a / 1e3),
            floor_ms / l
        );
    }
}

/// The loop's commonest product shape at 150 agents: 8 groups of 16 agents
/// (128 rows) through a 64-wide hidden state into the decoder's 192 gate
/// columns.
const PEAK_M: usize = 128;
const PEAK_K: usize = 64;
const PEAK_N: usize = 192;

/// GFLOP/s of [`matmul`] on `[PEAK_M, PEAK_K] x [PEAK_K, PEAK_N]`, each
/// thread of the rayon pool multiplying into its own buffer for ~0.5 s:
/// the best these products run at on this machine.
fn product_peak_gflops() -> f64 {
    use rayon::prelude::*;
    let lhs = vec![0.5f32; PEAK_M * PEAK_K];
    let rhs = vec![0.25f32; PEAK_K * PEAK_N];
    let threads = rayon::current_num_threads();
    let reps = 20_000;
    let t0 = Instant::now();
    (0..threads).into_par_iter().for_each(|_| {
        let mut out = vec![0.0f32; PEAK_M * PEAK_N];
        for _ in 0..reps {
            matmul(
                (&lhs, Layout::dense(PEAK_M, PEAK_K)),
                (&rhs, Layout::dense(PEAK_K, PEAK_N)),
                (&mut out, Layout::dense(PEAK_M, PEAK_N)),
                false,
            );
        }
        std::hint::black_box(&out);
    });
    let flop = 2.0 * (PEAK_M * PEAK_K * PEAK_N * reps * threads) as f64;
    flop / t0.elapsed().as_secs_f64() / 1e9
}
