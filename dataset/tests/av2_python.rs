//! The reference packages read our exports: the real `av2` 0.3.6 package
//! loads our scenarios and maps and sees the values we wrote, our parquet
//! schema is the one av2's own serializer writes, and pandas reads our
//! Argoverse 1 CSVs the way argoverse-api's forecasting loader does.
//! Needs `.venv-ref` (run `scripts/bootstrap`); fails, never skips, without it.

use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use trafficloop_core::{LaneKind, Scene};
use trafficloop_dataset::{Window, av1, av2, synthetic};

fn python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf();
    let py = root.join(".venv-ref/bin/python");
    assert!(
        py.exists(),
        "{} is missing: run scripts/bootstrap (it installs av2 0.3.6, pandas and pyarrow into .venv-ref)",
        py.display()
    );
    py
}

fn run_python(script: &str, args: &[&Path]) -> String {
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .expect("python runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "python check failed:\n{text}");
    text
}

fn pts(points: &[trafficloop_core::P2]) -> serde_json::Value {
    json!(points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>())
}

/// What the av2 package must read back, built from the scene itself (not
/// from the writer's output).
fn expected(scene: &Scene, folder: &Path) -> serde_json::Value {
    let tid = |id| {
        if scene.ego == Some(id) {
            "AV".to_string()
        } else {
            format!("{id}")
        }
    };
    let tracks: serde_json::Map<String, serde_json::Value> = scene
        .tracks
        .iter()
        .map(|t| {
            let cat = if t.id == scene.focal {
                3
            } else if scene.scored.contains(&t.id) {
                2
            } else if t.states[scene.obs_steps - 1].valid {
                1
            } else {
                0
            };
            let states: Vec<_> = t
                .states
                .iter()
                .enumerate()
                .filter(|(_, s)| s.valid)
                .map(|(k, s)| {
                    json!([
                        k,
                        k < scene.obs_steps,
                        s.position.x,
                        s.position.y,
                        s.heading,
                        s.velocity.x,
                        s.velocity.y
                    ])
                })
                .collect();
            (
                tid(t.id),
                json!({"type": t.kind.as_str(), "category": cat, "states": states}),
            )
        })
        .collect();
    let map = &scene.map;
    let lanes: serde_json::Map<String, serde_json::Value> = map
        .lanes()
        .iter()
        .filter(|l| l.kind != LaneKind::Sidewalk)
        .map(|l| {
            let (left, right) = l.boundaries();
            let ty = match l.kind {
                LaneKind::Bike => "BIKE",
                LaneKind::Bus => "BUS",
                _ => "VEHICLE",
            };
            (
                l.id.0.to_string(),
                json!({"left": pts(&left), "right": pts(&right), "type": ty, "is_intersection": l.is_intersection,
                       "left_neighbor": l.left.map(|x| x.0), "right_neighbor": l.right.map(|x| x.0),
                       "predecessors": l.predecessors.iter().map(|x| x.0).collect::<Vec<_>>(),
                       "successors": l.successors.iter().map(|x| x.0).collect::<Vec<_>>()}),
            )
        })
        .collect();
    let areas: Vec<_> = map.drivable_areas().iter().map(|a| pts(a)).collect();
    let crossings: Vec<_> = map
        .crosswalks()
        .iter()
        .map(|c| json!([pts(&c.edge1()), pts(&c.edge2())]))
        .collect();
    let n = scene.obs_steps + scene.fut_steps;
    let start = scene.tracks[0].start_step as i64 * 100_000_000;
    json!({
        "parquet": folder.join(av2::scenario_file(&scene.id)),
        "map": folder.join(av2::map_file(&scene.id)),
        "scenario_id": scene.id, "city": map.name(), "focal": tid(scene.focal),
        "start": start, "end": start + (n as i64 - 1) * 100_000_000, "num": n,
        "tracks": tracks, "lanes": lanes, "areas": areas, "crossings": crossings,
    })
}

const AV2_CHECK: &str = r#"
import json, sys, tempfile, pathlib
import numpy as np, pyarrow as pa, pyarrow.parquet as pq
from av2.datasets.motion_forecasting import scenario_serialization as ss
from av2.map.map_api import ArgoverseStaticMap
cases = json.load(open(sys.argv[1]))
checked = 0
for e in cases:
    sc = ss.load_argoverse_scenario_parquet(pathlib.Path(e["parquet"]))
    assert sc.scenario_id == e["scenario_id"], (sc.scenario_id, e["scenario_id"])
    assert sc.city_name == e["city"] and sc.focal_track_id == e["focal"]
    assert len(sc.timestamps_ns) == e["num"] and sc.timestamps_ns[0] == e["start"] and sc.timestamps_ns[-1] == e["end"]
    got = {t.track_id: t for t in sc.tracks}
    assert set(got) == set(e["tracks"]), (sorted(got), sorted(e["tracks"]))
    for tid, want in e["tracks"].items():
        t = got[tid]
        assert t.object_type.value == want["type"] and t.category.value == want["category"], tid
        states = [[s.timestep, bool(s.observed), s.position[0], s.position[1], s.heading, s.velocity[0], s.velocity[1]] for s in t.object_states]
        assert states == want["states"], f"track {tid}: av2 read other values than we wrote"
    # Our schema is the one av2's own serializer writes.
    with tempfile.TemporaryDirectory() as d:
        ref = pathlib.Path(d) / "ref.parquet"
        # Dataset files hold int64 timestamps; the loader interpolates floats.
        sc.timestamps_ns = np.asarray(sc.timestamps_ns).astype(np.int64)
        ss.serialize_argoverse_scenario_parquet(ref, sc)
        strings = {pa.string(), pa.large_string(), pa.string_view()}
        norm = lambda schema: [(f.name, "string" if f.type in strings else str(f.type)) for f in schema]
        ours, theirs = pq.read_schema(e["parquet"]), pq.read_schema(ref)
        assert norm(ours) == norm(theirs), f"schema differs:\nours:\n{ours}\nav2:\n{theirs}"
        assert all(f.type == pa.string() for f in ours if f.type in strings), "strings are plain utf8, as in the AV2 dataset files"
    m = ArgoverseStaticMap.from_json(pathlib.Path(e["map"]))
    assert m.log_id == e["scenario_id"]
    assert sorted(str(k) for k in m.vector_lane_segments) == sorted(e["lanes"]), "lane ids"
    for lid, want in e["lanes"].items():
        ls = m.vector_lane_segments[int(lid)]
        assert ls.left_lane_boundary.xyz[:, :2].tolist() == want["left"], f"lane {lid} left boundary"
        assert ls.right_lane_boundary.xyz[:, :2].tolist() == want["right"], f"lane {lid} right boundary"
        assert ls.lane_type.value == want["type"] and ls.is_intersection == want["is_intersection"]
        assert ls.left_neighbor_id == want["left_neighbor"] and ls.right_neighbor_id == want["right_neighbor"], lid
        assert ls.predecessors == want["predecessors"] and ls.successors == want["successors"], lid
        for other in ls.predecessors + ls.successors:
            assert other in m.vector_lane_segments, f"lane {lid} links to missing lane {other}"
        # av2's own queries work on our lanes.
        assert m.get_lane_segment_centerline(int(lid)).shape[1] == 3
    areas = [da.xyz[:-1, :2].tolist() for _, da in sorted(m.vector_drivable_areas.items())]
    assert areas == e["areas"], "drivable areas"
    cws = [[pc.edge1.xyz[:, :2].tolist(), pc.edge2.xyz[:, :2].tolist()] for _, pc in sorted(m.vector_pedestrian_crossings.items())]
    assert cws == e["crossings"], "pedestrian crossings"
    ids = list(m.vector_lane_segments) + list(m.vector_drivable_areas) + list(m.vector_pedestrian_crossings)
    assert len(ids) == len(set(ids)), "ids are unique across the map"
    checked += 1
print(f"av2 read {checked} scenarios and maps as written")
"#;

#[test]
fn av2_package_loads_our_scenarios_and_maps_with_the_values_we_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = synthetic::synthetic_scenes(3, Window::AV2);
    let cases: Vec<_> = scenes
        .iter()
        .map(|s| {
            let folder = av2::write_scene(dir.path(), s).unwrap();
            expected(s, &folder)
        })
        .collect();
    let spec = dir.path().join("expected.json");
    std::fs::write(&spec, serde_json::to_vec(&cases).unwrap()).unwrap();
    let out = run_python(AV2_CHECK, &[&spec]);
    assert!(out.contains("av2 read 3 scenarios"), "{out}");
}

const AV1_CHECK: &str = r#"
import json, sys
import numpy as np, pandas as pd
cases = json.load(open(sys.argv[1]))
for e in cases:
    df = pd.read_csv(e["csv"])
    assert list(df.columns) == ["TIMESTAMP", "TRACK_ID", "OBJECT_TYPE", "X", "Y", "CITY_NAME"], list(df.columns)
    assert df["TIMESTAMP"].dtype == np.float64 and df["X"].dtype == np.float64 and df["Y"].dtype == np.float64
    assert df["TIMESTAMP"].is_monotonic_increasing
    assert df["TIMESTAMP"].nunique() == e["steps"], df["TIMESTAMP"].nunique()
    assert set(df["OBJECT_TYPE"]) <= {"AV", "AGENT", "OTHERS"}
    assert df[df["OBJECT_TYPE"] == "AGENT"]["TRACK_ID"].nunique() == 1
    assert df["CITY_NAME"].nunique() == 1 and df["CITY_NAME"].values[0] == e["city"]
    # As argoverse-api's ArgoverseForecastingLoader.agent_traj does:
    agent_x = df[df["OBJECT_TYPE"] == "AGENT"]["X"]
    agent_y = df[df["OBJECT_TYPE"] == "AGENT"]["Y"]
    agent_traj = np.column_stack((agent_x, agent_y))
    assert agent_traj.tolist() == e["agent"], "agent trajectory"
    assert df[df["OBJECT_TYPE"] == "AV"]["TRACK_ID"].nunique() == 1, "one AV track"
    # As HiVT's and LaneGCN-style preprocessing index it:
    av = df[df["OBJECT_TYPE"] == "AV"].iloc[0]
    agent_id = df[df["OBJECT_TYPE"] == "AGENT"]["TRACK_ID"].values[0]
    assert av["TRACK_ID"] != agent_id, "the AV is not the AGENT"
    assert (df[df["OBJECT_TYPE"] == "AV"]["TIMESTAMP"].nunique()) == e["steps"], "the AV is at every timestamp"
    assert len(np.unique(df["TRACK_ID"].values)) == e["tracks"]
print(f"pandas read {len(cases)} AV1 files as Argoverse 1 expects")
"#;

#[test]
fn pandas_reads_our_av1_csv_as_argoverse_1_expects() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenes = synthetic::synthetic_scenes(2, Window::AV1);
    // The second scene without its ego: written with a stand-in AV.
    scenes[1].ego = None;
    for t in &mut scenes[1].tracks {
        t.states.iter_mut().for_each(|s| s.is_ego = false);
    }
    let cases: Vec<_> = scenes
        .iter()
        .map(|s| {
            let csv = av1::write_scene(dir.path(), s).unwrap();
            let focal = s.track(s.focal).unwrap();
            json!({
                "csv": csv, "steps": 50, "city": s.map.name(),
                "agent": focal.states.iter().map(|x| [x.position.x, x.position.y]).collect::<Vec<_>>(),
                "tracks": s.tracks.iter().filter(|t| t.states.iter().any(|x| x.valid)).count(),
            })
        })
        .collect();
    let spec = dir.path().join("expected.json");
    std::fs::write(&spec, serde_json::to_vec(&cases).unwrap()).unwrap();
    let out = run_python(AV1_CHECK, &[&spec]);
    assert!(out.contains("pandas read 2 AV1 files"), "{out}");
}
