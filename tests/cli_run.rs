//! End-to-end tests of `trafficloop run` through the real binary on the
//! smoke suite: outputs, metric sanity, determinism across --jobs, resume
//! after an interruption, and malformed input.

mod common;

use common::{BIN, trafficloop, without_timing};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const PREDICTORS: &str = "oracle,cv,lane-follow";

fn smoke() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/suites/smoke.toml")
}

fn run_smoke(out: &Path, jobs: &str, extra: &[&str]) -> Output {
    let suite = smoke();
    let mut args = vec![
        "run",
        suite.to_str().unwrap(),
        "--predictor",
        PREDICTORS,
        "--quiet",
        "--jobs",
        jobs,
    ];
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    args.extend_from_slice(extra);
    trafficloop(&args)
}

fn read_summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json exists");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// One shared run of the smoke suite with two jobs (the slow part).
fn reference_run() -> &'static (tempfile::TempDir, Value) {
    static RUN: OnceLock<(tempfile::TempDir, Value)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let o = run_smoke(&out, "2", &["--rrd"]);
        assert!(
            o.status.success(),
            "smoke run failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = read_summary(&out);
        (dir, summary)
    })
}

fn metric(v: &Value, predictor: &str, field: &str) -> f64 {
    v["predictors"][predictor]["metrics"][field]
        .as_f64()
        .unwrap_or_else(|| panic!("predictors.{predictor}.metrics.{field} is a number in {v:#}"))
}

#[test]
fn summary_has_every_field_with_sane_values() {
    let (_, s) = reference_run();
    assert_eq!(s["suite"], "smoke");
    assert_eq!(s["backend"], "rapier");
    assert!(s["scenarios"].as_u64().unwrap() >= 3);
    assert!(!s["seeds"].as_array().unwrap().is_empty());
    assert!(s["sim_steps"].as_u64().unwrap() > 0);
    assert!(s["agent_steps"].as_u64().unwrap() > s["sim_steps"].as_u64().unwrap());
    assert!(s["wall_s"].as_f64().unwrap() > 0.0);
    for p in PREDICTORS.split(',') {
        let b = &s["predictors"][p];
        assert!(
            b["metrics"]["forecasts"].as_u64().unwrap() > 50,
            "{p} made few forecasts: {b:#}"
        );
        for f in [
            "min_ade_k1",
            "min_fde_k1",
            "miss_rate_k1",
            "min_ade_k6",
            "min_fde_k6",
            "miss_rate_k6",
            "brier_min_fde_k6",
            "dac_k6",
        ] {
            let x = metric(s, p, f);
            assert!(x.is_finite() && x >= 0.0, "{p}.{f} = {x}");
        }
        for f in ["miss_rate_k1", "miss_rate_k6", "dac_k6"] {
            assert!(metric(s, p, f) <= 1.0);
        }
        // K = 6 can only help.
        assert!(metric(s, p, "min_fde_k6") <= metric(s, p, "min_fde_k1") + 1e-12);
        assert!(b["latency_ms_per_scene"].as_f64().unwrap() >= 0.0);
        assert!(b["closed_loop"].is_object());
        assert_eq!(
            b["per_scenario"].as_array().unwrap().len() as u64,
            s["scenarios"].as_u64().unwrap(),
            "{p}: one entry per scenario run"
        );
    }
    assert!(s["traffic"]["background_collisions"].is_u64());
    assert!(s["traffic"]["offroad_agent_steps"].is_u64());
}

#[test]
fn the_oracle_is_perfectly_stable_and_the_baselines_are_not() {
    let (_, s) = reference_run();
    let st = |p: &str, f: &str| s["predictors"][p]["stability"][f].clone();
    for p in ["oracle", "cv", "lane-follow"] {
        let pairs = st(p, "pairs").as_u64().unwrap();
        assert!(pairs > 100, "{p}: {pairs} pairs");
    }
    // The oracle forecasts the one future there is, whenever it is asked.
    assert_eq!(st("oracle", "top_mode_change_m").as_f64(), Some(0.0));
    assert_eq!(st("oracle", "best_match_change_m").as_f64(), Some(0.0));
    assert_eq!(st("oracle", "top_mode_switch_rate").as_f64(), Some(0.0));
    // Constant velocity follows each new velocity estimate; lane following
    // can re-rank its branches.
    let cv = st("cv", "top_mode_change_m").as_f64().unwrap();
    assert!(cv > 0.0 && cv < 5.0, "cv top-mode change {cv}");
    let lf = st("lane-follow", "best_match_change_m").as_f64().unwrap();
    let lf_top = st("lane-follow", "top_mode_change_m").as_f64().unwrap();
    assert!(lf <= lf_top, "best match {lf} <= top mode {lf_top}");
}

#[test]
fn oracle_is_perfect_and_baselines_behave() {
    let (_, s) = reference_run();
    assert_eq!(metric(s, "oracle", "min_ade_k6"), 0.0);
    assert_eq!(metric(s, "oracle", "min_fde_k6"), 0.0);
    assert_eq!(metric(s, "oracle", "min_fde_k1"), 0.0);
    assert_eq!(metric(s, "oracle", "miss_rate_k6"), 0.0);
    assert_eq!(metric(s, "oracle", "dac_k6"), 1.0);
    // Constant velocity misses turning agents.
    let turning_mr: Vec<f64> = ["left_turn", "right_turn"]
        .iter()
        .filter_map(|m| s["predictors"]["cv"]["metrics"]["by_maneuver"][m]["miss_rate_k1"].as_f64())
        .collect();
    assert!(!turning_mr.is_empty(), "the smoke suite has turning agents");
    assert!(
        turning_mr.iter().any(|&x| x > 0.0),
        "cv misses some turns: {turning_mr:?}"
    );
    // Lane following beats constant velocity where the map matters.
    let per = |p: &str| {
        s["predictors"][p]["per_scenario"]
            .as_array()
            .unwrap()
            .clone()
    };
    let (cv, lf) = (per("cv"), per("lane-follow"));
    let mut intersections = 0;
    for (c, l) in cv.iter().zip(&lf) {
        let name = c["name"].as_str().unwrap();
        if name.contains("intersection") {
            intersections += 1;
            let (fc, fl) = (
                c["metrics"]["min_fde_k6"].as_f64().unwrap(),
                l["metrics"]["min_fde_k6"].as_f64().unwrap(),
            );
            assert!(
                fl < fc,
                "{name}: lane-follow minFDE6 {fl} should beat cv {fc}"
            );
        }
    }
    assert!(
        intersections > 0,
        "the smoke suite has an intersection scenario"
    );
}

#[test]
fn outputs_are_written_and_consistent() {
    let (dir, s) = reference_run();
    let out = dir.path().join("run");
    for f in [
        "summary.json",
        "summary.md",
        "forecasts.parquet",
        "tracks.parquet",
    ] {
        assert!(out.join(f).is_file(), "{f} written");
    }
    let file = std::fs::File::open(out.join("forecasts.parquet")).unwrap();
    let rows = parquet::file::reader::SerializedFileReader::new(file).unwrap();
    use parquet::file::reader::FileReader;
    let total: i64 = rows.metadata().file_metadata().num_rows();
    let complete: u64 = PREDICTORS
        .split(',')
        .map(|p| s["predictors"][p]["metrics"]["forecasts"].as_u64().unwrap())
        .sum();
    let partial: u64 = PREDICTORS
        .split(',')
        .map(|p| {
            s["predictors"][p]["metrics"]["partial"]["forecasts"]
                .as_u64()
                .unwrap()
        })
        .sum();
    assert_eq!(
        total as u64,
        complete + partial,
        "one parquet row per scored forecast"
    );
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for p in PREDICTORS.split(',') {
        assert!(md.contains(p), "summary.md names {p}");
    }
    for section in [
        "## Overall",
        "## Per scenario",
        "## Per agent kind",
        "## Per maneuver",
        "## Per horizon",
    ] {
        assert!(md.contains(section), "summary.md has {section}");
    }
}

#[test]
fn jobs_do_not_change_results() {
    let (_, two) = reference_run();
    let dir = tempfile::tempdir().unwrap();
    let o = run_smoke(&dir.path().join("one"), "1", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        without_timing(read_summary(&dir.path().join("one"))),
        without_timing(two.clone())
    );
}

#[test]
fn interrupted_run_resumes_to_the_same_summary() {
    let (_, full) = reference_run();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("resumed");
    let mut child = Command::new(BIN)
        .args([
            "run",
            smoke().to_str().unwrap(),
            "--predictor",
            PREDICTORS,
            "--quiet",
            "--jobs",
            "1",
        ])
        .args(["--out", out.to_str().unwrap()])
        .spawn()
        .unwrap();
    // Interrupt once the first scenario run is saved.
    let scenarios = out.join("scenarios");
    let t0 = std::time::Instant::now();
    loop {
        let done = std::fs::read_dir(&scenarios)
            .map(|d| {
                d.flatten()
                    .filter(|e| e.path().join("result.json").is_file())
                    .count()
            })
            .unwrap_or(0);
        if done >= 1 || t0.elapsed().as_secs() > 600 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    let _ = Command::new("kill").args(["-INT", &pid]).status();
    let status = child.wait().unwrap();
    let finished_before = std::fs::read_dir(&scenarios)
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("result.json").is_file())
        .count();
    assert!(finished_before >= 1);
    if !status.success() {
        assert!(
            !out.join("summary.json").exists(),
            "an interrupted run writes no summary"
        );
    }
    // Without --resume the directory is refused, nothing is lost.
    let o = run_smoke(&out, "1", &[]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = run_smoke(&out, "1", &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        without_timing(read_summary(&out)),
        without_timing(full.clone())
    );
}

#[test]
fn malformed_suite_fails_with_location_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("broken.toml");
    std::fs::write(&suite, "name = \"broken\"\nscenarioz = []\n").unwrap();
    let out = dir.path().join("out");
    let o = trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("broken.toml"), "names the file: {err}");
    assert!(err.contains(":2"), "names the line: {err}");
    assert!(err.contains("scenarioz"), "names the field: {err}");
    assert!(!out.exists(), "writes nothing");
}

#[test]
fn unknown_predictor_is_refused_before_simulating() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run_smoke(&out, "1", &["--predictor", "nope"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("nope") && err.contains("lane-follow"),
        "lists the known names: {err}"
    );
}

#[test]
fn default_run_forecasts_with_the_shipped_dfrnn() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // No --predictor and no --checkpoint: DF-RNN from models/ and the
    // lane-following baseline, as a fresh clone runs it.
    let o = trafficloop(&["run", "--quiet", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_summary(&out);
    let mut names: Vec<&String> = s["predictors"].as_object().unwrap().keys().collect();
    names.sort();
    assert_eq!(names, ["dfrnn", "lane-follow"]);
    assert!(metric(&s, "dfrnn", "forecasts") > 100.0, "{s}");
    let fde = metric(&s, "dfrnn", "min_fde_k6");
    assert!(fde.is_finite() && fde > 0.0, "dfrnn minFDE6 {fde}");
}

fn rerun_cli() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv-ref/bin/rerun");
    assert!(
        p.is_file(),
        "the rerun CLI is missing: run scripts/bootstrap"
    );
    p
}

#[test]
fn live_recording_verifies_and_equals_the_offline_rebuild() {
    let (dir, s) = reference_run();
    let out = dir.path().join("run");
    let live = out.join("recording.rrd");
    assert!(live.is_file(), "--rrd writes recording.rrd");
    let v = Command::new(rerun_cli())
        .args([
            "rrd",
            "verify",
            "--check-footers",
            "false",
            live.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        v.status.success(),
        "rerun rrd verify: {}{}",
        String::from_utf8_lossy(&v.stdout),
        String::from_utf8_lossy(&v.stderr)
    );
    let offline = dir.path().join("offline.rrd");
    let o = trafficloop(&[
        "viz",
        out.to_str().unwrap(),
        "-o",
        offline.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "trafficloop viz: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    // `rerun rrd compare` takes one recording per file; the suite file holds
    // one per scenario run, so the whole files are compared byte for byte
    // (stronger), and the viz crate's tests run `rrd compare` per scenario.
    assert!(
        std::fs::read(&live).unwrap() == std::fs::read(&offline).unwrap(),
        "live and offline recordings differ"
    );
    // One recording per scenario run.
    let runs = std::fs::read_dir(out.join("scenarios"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("result.json").is_file())
        .count();
    assert!(runs as u64 >= s["scenarios"].as_u64().unwrap());
}
