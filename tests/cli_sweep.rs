//! Suite `[sweep]`s: expansion into scenario runs named by their values,
//! the sweep report in summary.json and summary.md, a grid point equal to a
//! plain scenario with the same values, and sweeps that are refused.

mod common;

use common::{fails, ok, one_scenario_suite, smoke_road, trafficloop};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The smoke road, 12 s scored, with `extra` appended to its file.
fn road(dir: &Path, name: &str, extra: &str) -> PathBuf {
    smoke_road(dir, name, 12, extra)
}

fn suite(dir: &Path, scenario: &Path, sweep: &str) -> PathBuf {
    one_scenario_suite(dir, "sweep", &[3], scenario, &format!("[sweep]\n{sweep}\n"))
}

fn run(suite: &Path, out: &Path) -> std::process::Output {
    trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "-p",
        "cv,lane-follow",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ])
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A run's scores without what may differ between two names of one run.
fn scores(result: &Value) -> Value {
    let mut v = result["predictors"].clone();
    for p in v.as_array_mut().unwrap() {
        p.as_object_mut().unwrap().remove("latency");
    }
    v
}

#[test]
fn a_grid_expands_into_named_runs_and_reports_each_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = road(dir.path(), "road", "");
    let suite = suite(
        dir.path(),
        &scenario,
        "drivers.time_headway = [1.0, 1.8]\n\"demand.default_per_hour\" = [300, 600]",
    );
    let out = dir.path().join("out");
    ok(&run(&suite, &out), "sweep run");
    let mut runs: Vec<String> = std::fs::read_dir(out.join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    runs.sort();
    assert_eq!(
        runs,
        [
            "road-default_per_hour_300-time_headway_1.0__seed3",
            "road-default_per_hour_300-time_headway_1.8__seed3",
            "road-default_per_hour_600-time_headway_1.0__seed3",
            "road-default_per_hour_600-time_headway_1.8__seed3",
        ]
    );
    let r =
        read(&out.join("scenarios/road-default_per_hour_300-time_headway_1.8__seed3/result.json"));
    // Parameters in the order of their paths.
    assert_eq!(r["sweep"][0]["parameter"], "demand.default_per_hour");
    assert_eq!(r["sweep"][0]["value"], "300");
    assert_eq!(r["sweep"][1]["value"], "1.8");
    let s = read(&out.join("summary.json"));
    let sweep = s["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 2);
    let demand = &sweep[0];
    assert_eq!(demand["parameter"], "demand.default_per_hour");
    let points = demand["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    assert_eq!(points[0]["value"], "300");
    assert_eq!(points[0]["runs"], 2);
    // The smoke road's own demand is 600 veh/h: the in-distribution point.
    assert_eq!(points[0]["in_distribution"], false);
    assert_eq!(points[1]["in_distribution"], true);
    // More demand, more scored forecasts.
    let n = |i: usize| points[i]["predictors"]["cv"]["forecasts"].as_u64().unwrap();
    assert!(
        n(1) > n(0),
        "{} forecasts at 600 veh/h, {} at 300",
        n(1),
        n(0)
    );
    // A point's value merges its runs exactly: with one run per point of
    // the other parameter, the time-headway point 1.0 holds two runs.
    assert_eq!(sweep[1]["parameter"], "drivers.time_headway");
    assert_eq!(sweep[1]["points"][0]["runs"], 2);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("## Sweep: `demand.default_per_hour`"), "{md}");
    assert!(md.contains("| 600 * | 2 |"), "{md}");
    // One plot per parameter, linked from summary.md.
    for p in ["demand_default_per_hour", "drivers_time_headway"] {
        let png = out.join(format!("sweep_{p}.png"));
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert_eq!(&bytes[1..4], b"PNG", "{}", png.display());
        assert!(md.contains(&format!("(sweep_{p}.png)")), "{md}");
    }
}

#[test]
fn a_grid_point_equals_the_plain_scenario_with_its_values() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = road(dir.path(), "road", "");
    let suite = suite(
        dir.path(),
        &scenario,
        "mode = \"list\"\ndrivers.time_headway = [1.2, 2.0]\ndrivers.min_gap = [1.5, 3.0]",
    );
    let out = dir.path().join("swept");
    ok(&run(&suite, &out), "sweep run");
    let plain_dir = dir.path().join("plain");
    std::fs::create_dir_all(&plain_dir).unwrap();
    let plain = road(
        &plain_dir,
        "plain",
        "[drivers]\ntime_headway = 2.0\nmin_gap = 3.0\n",
    );
    let plain_suite = one_scenario_suite(&plain_dir, "plain", &[3], &plain, "");
    let out_plain = dir.path().join("plain-out");
    ok(&run(&plain_suite, &out_plain), "plain run");
    let point = read(&out.join("scenarios/road-min_gap_3.0-time_headway_2.0__seed3/result.json"));
    let plain = read(&out_plain.join("scenarios/plain__seed3/result.json"));
    assert_eq!(scores(&point), scores(&plain));
    assert_eq!(point["agent_steps"], plain["agent_steps"]);
    // And the other point is different traffic.
    let other = read(&out.join("scenarios/road-min_gap_1.5-time_headway_1.2__seed3/result.json"));
    assert_ne!(scores(&other), scores(&plain));
}

#[test]
fn sweeps_that_cannot_run_are_refused_with_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = road(dir.path(), "road", "");
    for (sweep, expect) in [
        (
            "mode = \"list\"\ndrivers.time_headway = [1.0, 2.0]\ndrivers.min_gap = [1.0]",
            "field `sweep.drivers.time_headway`: has 2 values but sweep.drivers.min_gap has 1",
        ),
        ("seeds = [[1], [2]]", "field `sweep.seeds`: cannot be swept"),
        (
            "drivers.time_headway = 1.5",
            "a swept parameter lists its values",
        ),
        (
            "drivers.time_headway = [1.0, 1.0]",
            "value 1.0 is listed twice",
        ),
        (
            "drivers.time_headway = [-3.0]",
            "point road-time_headway_-3.0",
        ),
        ("drivers.no_such_field = [1.0]", "no_such_field"),
        (
            "mode = \"random\"\ndrivers.time_headway = [1.0]",
            "write \"grid\" or \"list\"",
        ),
    ] {
        let suite = suite(dir.path(), &scenario, sweep);
        let out = dir.path().join("refused");
        let e = fails(&run(&suite, &out), sweep);
        assert!(e.contains(expect), "{sweep}: `{expect}` not in: {e}");
        assert!(!out.join("scenarios").exists(), "{sweep}: wrote runs");
    }
}
