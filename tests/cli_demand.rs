//! Demand requested against admitted: the counts in `result.json` equal the
//! agents pandas finds in `tracks.parquet`, the summary reports each
//! scenario's rates, and a saturated entry is named in `summary.md`.

mod common;

use common::{ok, one_scenario_suite, reference_python, smoke_road, trafficloop};
use serde_json::Value;
use std::path::Path;

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Agents entering per run and kind group, as pandas counts them in
/// `tracks.parquet`: `{run: [vehicles, pedestrians]}`, the ego left out.
fn agents_in_tracks(tracks: &Path) -> Value {
    let script = r#"
import json, sys
import pandas as pd
df = pd.read_parquet(sys.argv[1])
df = df[~df.groupby(["scenario", "agent_id"])["is_ego"].transform("any")]
first = df.groupby(["scenario", "agent_id"])["kind"].first().reset_index()
out = {}
for run, g in first.groupby("scenario"):
    out[run] = [int((g["kind"] != "pedestrian").sum()), int((g["kind"] == "pedestrian").sum())]
print(json.dumps(out))
"#;
    let o = std::process::Command::new(reference_python())
        .args(["-c", script, tracks.to_str().unwrap()])
        .output()
        .unwrap();
    serde_json::from_str(&ok(&o, "pandas on tracks.parquet")).unwrap()
}

#[test]
fn admitted_demand_is_counted_and_a_saturated_entry_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = smoke_road(dir.path(), "road", 60, "");
    let suite = one_scenario_suite(
        dir.path(),
        "demand",
        &[1],
        &scenario,
        "[sweep]\n\"demand.default_per_hour\" = [900, 20000]\n",
    );
    let out = dir.path().join("out");
    ok(
        &trafficloop(&[
            "run",
            suite.to_str().unwrap(),
            "-p",
            "cv",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ]),
        "the demand sweep",
    );
    let counted = agents_in_tracks(&out.join("tracks.parquet"));
    let summary = read(&out.join("summary.json"));
    let demand = summary["demand"].as_array().unwrap();
    assert_eq!(demand.len(), 2, "{summary:#}");
    let mut shares = Vec::new();
    for (d, per_entry) in demand.iter().zip([900.0, 20000.0]) {
        let run = format!("{}__seed1", d["scenario"].as_str().unwrap());
        let result = read(&out.join("scenarios").join(&run).join("result.json"));
        let r = &result["demand"];
        assert_eq!(
            [&r["admitted_vehicles"], &r["admitted_pedestrians"]],
            [&counted[&run][0], &counted[&run][1]],
            "{run}: result.json counts the agents in tracks.parquet"
        );
        // The road has two entries (one per direction) and no sidewalks.
        let requested = d["requested_vehicles_per_hour"].as_f64().unwrap();
        assert_eq!(requested, 2.0 * per_entry, "{d}");
        assert_eq!(
            d["requested_pedestrians_per_hour"].as_f64(),
            Some(0.0),
            "{d}"
        );
        assert_eq!(
            r["simulated_s"].as_f64().unwrap(),
            70.0,
            "10 s warm-up + 60 s"
        );
        let admitted = d["admitted_vehicles_per_hour"].as_f64().unwrap();
        let from_counts = r["admitted_vehicles"].as_f64().unwrap() * 3600.0 / 70.0;
        assert!((admitted - from_counts).abs() < 1e-9, "{d}");
        shares.push(admitted / requested);
    }
    // 1,800 veh/h over 70 s: ~35 arrivals, all admitted (Poisson spread
    // aside); 40,000 veh/h cannot fit through two entries.
    assert!(shares[0] > 0.6, "{shares:?}");
    assert!(shares[1] < 0.2, "{shares:?}");
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("## Demand"), "{md}");
    let saturated = md
        .lines()
        .find(|l| l.starts_with("Admitted below 90% of the requested vehicles"))
        .expect("the saturated scenario is named");
    assert!(saturated.contains("default_per_hour_20000"), "{saturated}");
    assert!(!saturated.contains("default_per_hour_900"), "{saturated}");
}
