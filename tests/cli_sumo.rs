//! `trafficloop run` on the SUMO backend through the real binary: the
//! sumo-smoke suite end to end with every predictor, parallel SUMO runs in
//! worker processes (libsumo holds one simulation per process) giving the
//! same results as one at a time, and a broken SUMO scenario failing alone
//! while the rest of the suite runs. Needs the project's .venv
//! (`scripts/bootstrap`, called by `scripts/test`).
#![cfg(feature = "sumo")]

mod common;

use common::{summary, without_timing};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_trafficloop");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn trafficloop(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(root())
        .output()
        .expect("the trafficloop binary runs")
}

fn all_predictors() -> Vec<String> {
    let o = trafficloop(&["run", "--list-predictors"]);
    assert!(o.status.success());
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn smoke_suite_runs_on_sumo_with_every_predictor() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let predictors = all_predictors().join(",");
    let suite = root().join("scenarios/suites/sumo-smoke.toml");
    let o = trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "-p",
        &predictors,
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["backend"], "sumo");
    assert_eq!(s["failed"].as_array().unwrap().len(), 0);
    assert!(
        s["agent_steps"].as_u64().unwrap() > 1000,
        "SUMO traffic ran: {s}"
    );
    let list = s["predictors"].as_object().unwrap();
    assert_eq!(list.len(), all_predictors().len());
    for (name, p) in list {
        let n = p["metrics"]["forecasts"].as_u64().unwrap();
        assert!(n > 50, "{name}: {n} forecasts");
    }
    assert_eq!(list["oracle"]["metrics"]["min_fde_k6"].as_f64(), Some(0.0));
    assert!(list["cv"]["metrics"]["min_fde_k6"].as_f64().unwrap() > 0.1);
    assert!(out.join("forecasts.parquet").is_file());
}

/// A suite of the SUMO smoke scenario over two seeds, plus `extra` TOML.
fn two_seed_suite(dir: &Path, extra: &str) -> PathBuf {
    let smoke = std::fs::read_to_string(root().join("scenarios/suites/sumo-smoke.toml")).unwrap();
    let body = smoke
        .replace("name = \"sumo-smoke\"", "name = \"sumo-two\"")
        .replace("seeds = [0]", "seeds = [0, 1]");
    let path = dir.join("suite.toml");
    std::fs::write(&path, format!("{body}\n{extra}")).unwrap();
    path
}

#[test]
fn parallel_sumo_runs_use_workers_and_match_serial_runs() {
    let dir = tempfile::tempdir().unwrap();
    let suite = two_seed_suite(dir.path(), "");
    let run = |jobs: &str| {
        let out = dir.path().join(format!("jobs{jobs}"));
        let o = trafficloop(&[
            "run",
            suite.to_str().unwrap(),
            "-p",
            "cv,lane-follow",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
            "-q",
        ]);
        assert!(
            o.status.success(),
            "--jobs {jobs}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        summary(&out)
    };
    let parallel = run("2");
    assert_eq!(parallel["scenarios"].as_u64(), Some(2), "{parallel}");
    assert_eq!(without_timing(parallel.clone()), without_timing(run("1")));
}

#[test]
fn a_broken_sumo_scenario_fails_alone() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("broken.net.xml"), "<net><edge id=\"e\"").unwrap();
    let broken = "[[scenarios]]\nname = \"sumo_broken\"\nbackend = \"sumo\"\nduration_s = 10\n\
warmup_s = 0\nseeds = [0]\n[scenarios.sumo]\nnet = \"broken.net.xml\"\n\
[scenarios.sumo.random_trips]\nperiod_s = 2.0\n";
    let suite = two_seed_suite(dir.path(), broken);
    let out = dir.path().join("run");
    let o = trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "-p",
        "cv",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(
        !o.status.success(),
        "a failed run makes the exit code non-zero"
    );
    let s = summary(&out);
    let failed = s["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 1, "{s}");
    assert_eq!(failed[0]["run"], "sumo_broken__seed0");
    let error = failed[0]["error"].as_str().unwrap();
    assert!(
        error.contains("broken.net.xml"),
        "the error names the file: {error}"
    );
    assert_eq!(
        s["scenarios"].as_u64(),
        Some(2),
        "both good runs finished: {s}"
    );
    assert!(
        out.join("scenarios/sumo_grid3_smoke__seed1/result.json")
            .is_file()
    );
}

/// `[drivers]` reaches SUMO's vehicle types, so a sweep over it changes
/// SUMO's traffic, and a sweep point equals the plain scenario with that
/// `[drivers]`.
#[test]
fn a_drivers_sweep_sets_sumo_vehicle_types() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &str| {
        let d = dir.path().join(name);
        std::fs::create_dir_all(&d).unwrap();
        let suite = two_seed_suite(&d, extra);
        let out = d.join("out");
        let o = trafficloop(&[
            "run",
            suite.to_str().unwrap(),
            "-p",
            "cv",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        out
    };
    let result = |out: &Path, run: &str| {
        let v: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("scenarios").join(run).join("result.json")).unwrap(),
        )
        .unwrap();
        (
            v["agent_steps"].clone(),
            v["predictors"][0]["accumulator"].clone(),
        )
    };
    let swept = run("swept", "[sweep]\ndrivers.time_headway = [0.5, 3.0]\n");
    let plain = run("plain", "[scenarios.drivers]\ntime_headway = 3.0\n");
    for seed in [0, 1] {
        let short = result(
            &swept,
            &format!("sumo_grid3_smoke-time_headway_0.5__seed{seed}"),
        );
        let long = result(
            &swept,
            &format!("sumo_grid3_smoke-time_headway_3.0__seed{seed}"),
        );
        assert_ne!(
            short, long,
            "seed {seed}: tau 0.5 s and 3.0 s gave the same traffic"
        );
        assert_eq!(
            long,
            result(&plain, &format!("sumo_grid3_smoke__seed{seed}")),
            "seed {seed}"
        );
    }
}
