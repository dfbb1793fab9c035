//! Benchmark: Argoverse 2 scenes exported per second (parquet + map JSON),
//! on synthetic scenes of the AV2 window. Target >= 500 scenes/s.
//! Run: `cargo bench -p trafficloop-dataset --bench export_av2`.

use std::time::Instant;
use trafficloop_dataset::{Window, av2, synthetic};

fn main() {
    let scenes = synthetic::synthetic_scenes(400, Window::AV2);
    let agents: usize = scenes.iter().map(|s| s.tracks.len()).sum();
    let lanes: usize = scenes.iter().map(|s| s.map.lanes().len()).sum();
    let dir = tempfile::tempdir().expect("temp dir");
    // Warm-up (page cache, allocator).
    for s in scenes.iter().take(20) {
        av2::write_scene(dir.path(), s).expect("export");
    }
    let mut best = 0.0f64;
    for round in 0..3 {
        let t = Instant::now();
        for s in &scenes {
            av2::write_scene(dir.path(), s).expect("export");
        }
        let secs = t.elapsed().as_secs_f64();
        let rate = scenes.len() as f64 / secs;
        best = best.max(rate);
        println!(
            "round {round}: {} AV2 scenes in {secs:.3} s = {rate:.0} scenes/s ({:.2} ms/scene)",
            scenes.len(),
            secs * 1e3 / scenes.len() as f64
        );
    }
    println!(
        "export_av2: best {best:.0} scenes/s (target >= 500), {:.1} agents and {:.1} lanes per scene, 110 steps",
        agents as f64 / scenes.len() as f64,
        lanes as f64 / scenes.len() as f64
    );
}
