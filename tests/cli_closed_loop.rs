//! Closed loop end to end: the ego plans with each predictor's forecasts on
//! the closed-loop suite. With the oracle it drives collision-free; with a
//! predictor that believes everyone stands still it drives worse
//! (collisions, TTC violations and jerk); the same seed gives the same
//! results.

mod common;

use common::{summary, without_timing};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_trafficloop");

fn suite() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/suites/closed-loop.toml")
}

fn run(out: &Path) -> Value {
    let o = Command::new(BIN)
        .args([
            "run",
            suite().to_str().unwrap(),
            "--predictor",
            "oracle,stationary",
            "--quiet",
            "--jobs",
            "2",
        ])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "closed-loop run failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    summary(out)
}

#[test]
fn oracle_drives_safely_stationary_belief_does_not_and_runs_repeat() {
    let dir = tempfile::tempdir().unwrap();
    let first = run(&dir.path().join("a"));
    let oracle = &first["predictors"]["oracle"]["closed_loop"];
    let stationary = &first["predictors"]["stationary"]["closed_loop"];
    let episodes = oracle["episodes"].as_u64().unwrap();
    assert!(
        episodes >= 5,
        "every scenario of the suite has an ego: {oracle:#}"
    );
    assert!(
        oracle["distance_km"].as_f64().unwrap() > 0.1,
        "the ego drives: {oracle:#}"
    );
    assert_eq!(
        oracle["collisions"].as_u64().unwrap(),
        0,
        "oracle collisions: {oracle:#}"
    );
    // Believing everyone stands still, the ego brakes hard for leaders that
    // are driving away: more collisions, TTC violations and jerk than with
    // the oracle. (Its one collision here used to be a bus side-swiping it,
    // the bus's fault; the background no longer does that.)
    let trouble = |c: &Value| {
        ["collisions", "ttc_violations", "lon_jerk_violations"]
            .iter()
            .map(|k| c[k].as_u64().unwrap())
            .sum::<u64>()
    };
    assert!(
        trouble(stationary) > trouble(oracle),
        "a predictor that believes everyone stands still must drive worse: {stationary:#} vs the oracle's {oracle:#}"
    );
    // Both predictors were also scored as predictors on their own traffic.
    assert_eq!(
        first["predictors"]["oracle"]["metrics"]["min_fde_k6"].as_f64(),
        Some(0.0)
    );
    let second = run(&dir.path().join("b"));
    assert_eq!(without_timing(first), without_timing(second));
}
