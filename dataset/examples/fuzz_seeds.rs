//! Writes the seed corpora of the dataset fuzz targets (`fuzz/seeds/<target>/`)
//! with the crate's own writers, from the synthetic scenes:
//! `cargo run -p trafficloop-dataset --example fuzz_seeds -- fuzz/seeds`.
//! Small windows keep the seeds small (libFuzzer mutates small inputs faster).

use arrow::array::{ArrayRef, Float64Array, ListArray, RecordBatch, StringArray};
use arrow::datatypes::Float64Type;
use std::path::Path;
use std::sync::Arc;
use trafficloop_core::Scene;
use trafficloop_dataset::{Window, av1, av2, native, synthetic};

/// A valid submission for `scene`: two modes per scored track.
fn submission(path: &Path, scene: &Scene) {
    let (mut sid, mut tid, mut prob, mut xs, mut ys) = (vec![], vec![], vec![], vec![], vec![]);
    for &id in &scene.scored {
        let track = scene.track(id).expect("scored agents have tracks");
        let last = track.states[scene.obs_steps - 1].position;
        for (k, p) in [0.7, 0.3].into_iter().enumerate() {
            sid.push(scene.id.clone());
            tid.push(av2::track_id_of(scene, id));
            prob.push(p);
            let x: Vec<Option<f64>> = (0..scene.fut_steps)
                .map(|t| Some(last.x + 1.0 + (k + t) as f64))
                .collect();
            xs.push(Some(x));
            ys.push(Some(vec![Some(last.y); scene.fut_steps]));
        }
    }
    let columns: Vec<(&str, ArrayRef)> = vec![
        ("scenario_id", Arc::new(StringArray::from(sid))),
        ("track_id", Arc::new(StringArray::from(tid))),
        ("probability", Arc::new(Float64Array::from(prob))),
        (
            "predicted_trajectory_x",
            Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>(xs)),
        ),
        (
            "predicted_trajectory_y",
            Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>(ys)),
        ),
    ];
    let batch = RecordBatch::try_from_iter(columns).expect("a submission batch");
    let file = std::fs::File::create(path).expect("create the submission seed");
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).expect("writer");
    w.write(&batch).expect("write");
    w.close().expect("close");
}

/// As `trafficloop_fuzz::join2`: a u32 length, the first file, the second.
fn join2(a: &[u8], b: &[u8]) -> Vec<u8> {
    let mut out = (a.len() as u32).to_le_bytes().to_vec();
    out.extend_from_slice(a);
    out.extend_from_slice(b);
    out
}

fn main() {
    let root = std::env::args()
        .nth(1)
        .expect("usage: fuzz_seeds <fuzz/seeds>");
    let root = Path::new(&root);
    let dir = |t: &str| {
        let d = root.join(t);
        std::fs::create_dir_all(&d).expect("create the seed folder");
        d
    };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let small = Window {
        obs_steps: 3,
        fut_steps: 2,
    };
    let scenes = synthetic::synthetic_scenes(2, small);
    for (i, s) in scenes.iter().enumerate() {
        let pq = dir("av2_scenario").join(format!("synthetic_{i}.parquet"));
        av2::write_scenario(&pq, s).expect("scenario seed");
        let js = dir("av2_map").join(format!("synthetic_{i}.json"));
        av2::write_map(&js, &s.map).expect("map seed");
        let joined = join2(&std::fs::read(&pq).unwrap(), &std::fs::read(&js).unwrap());
        std::fs::write(
            dir("av2_scenario_dir").join(format!("synthetic_{i}.bin")),
            joined,
        )
        .unwrap();
        submission(
            &dir("av2_submission").join(format!("synthetic_{i}.parquet")),
            s,
        );
        av1::write_csv(&dir("av1_csv").join(format!("synthetic_{i}.csv")), s).expect("csv seed");
    }
    // Argoverse 1's own window: 20 observed steps, as the target reads.
    let av1_scene = &synthetic::synthetic_scenes(1, Window::AV1)[0];
    av1::write_csv(&dir("av1_csv").join("synthetic_av1.csv"), av1_scene).expect("csv seed");
    for (name, n) in [("one", 1), ("two", 2)] {
        let shard = tmp.path().join(format!("{name}.tlshard"));
        native::write_shard(&shard, &scenes[..n]).expect("shard seed");
        let bytes = std::fs::read(&shard).unwrap();
        std::fs::write(dir("native_shard").join(format!("{name}.tlshard")), &bytes).unwrap();
        // The payload target writes the 32-byte header itself.
        std::fs::write(
            dir("native_payload").join(format!("{name}.bin")),
            &bytes[32..],
        )
        .unwrap();
    }
}
