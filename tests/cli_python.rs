//! `python:` predictors through the real binary and a real Python
//! (`.venv-ref`, which scripts/bootstrap makes and installs python/ into):
//! the numpy constant-velocity example against the built-in `cv`, and every
//! way a user's predictor can go wrong.

mod common;

use common::{BIN, reference_python as python, root, summary};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use trafficloop_core::{Forecast, ForecastRequest, Scene};
use trafficloop_predictor::KalmanConfig;
use trafficloop_predictor::refinement::Refinements;

fn cv_example() -> String {
    format!(
        "python:{}:ConstantVelocity",
        root()
            .join("examples/python/constant_velocity.py")
            .display()
    )
}

fn run(suite: &Path, predictors: &str, out: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .args(["run"])
        .arg(suite)
        .args(["--predictor", predictors, "--quiet", "--jobs", "2", "--out"])
        .arg(out)
        .arg("--python")
        .arg(python())
        .args(extra)
        .output()
        .expect("the trafficloop binary runs")
}

/// Every number of `a` equals the one at the same place in `b` within `tol`
/// (same keys, same array lengths); returns how many numbers were compared.
fn assert_close(a: &Value, b: &Value, tol: f64, at: &str) -> usize {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let (mut kx, mut ky): (Vec<_>, Vec<_>) = (x.keys().collect(), y.keys().collect());
            kx.sort();
            ky.sort();
            assert_eq!(kx, ky, "{at}: different fields");
            x.iter()
                .filter(|(k, _)| k.as_str() != "latency_ms_per_scene" && k.as_str() != "wall_s")
                .map(|(k, v)| assert_close(v, &y[k], tol, &format!("{at}.{k}")))
                .sum()
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: different lengths");
            x.iter()
                .zip(y)
                .enumerate()
                .map(|(i, (u, v))| assert_close(u, v, tol, &format!("{at}[{i}]")))
                .sum()
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= tol, "{at}: {x} vs {y}");
            1
        }
        _ => {
            assert_eq!(a, b, "{at}");
            0
        }
    }
}

fn python_equals_cv(suite: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let spec = cv_example();
    let o = run(
        &root().join("scenarios/suites").join(suite),
        &format!("cv,{spec}"),
        &out,
        &[],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    let p = &s["predictors"];
    let (cv, py) = (&p["cv"], &p[spec.as_str()]);
    assert!(py.is_object(), "no `{spec}` in summary.json: {p}");
    let forecasts = cv["metrics"]["forecasts"].as_u64().unwrap();
    assert!(forecasts > 100, "{suite}: only {forecasts} forecasts");
    assert_eq!(py["metrics"]["forecasts"].as_u64(), Some(forecasts));
    let n = assert_close(&cv["metrics"], &py["metrics"], 1e-9, "metrics");
    assert!(n > 20, "compared only {n} metrics");
    assert_close(
        &cv["per_scenario"],
        &py["per_scenario"],
        1e-9,
        "per_scenario",
    );
    if suite == "smoke.toml" {
        // The smoke intersection has an ego that plans with the forecasts.
        let closed = &cv["closed_loop"];
        assert!(closed.is_object(), "smoke has no closed_loop block: {cv}");
        assert!(closed["progress_m"].as_f64().unwrap() > 10.0, "{closed}");
        assert_close(closed, &py["closed_loop"], 1e-9, "closed_loop");
    }
}

#[test]
fn numpy_constant_velocity_equals_builtin_cv_on_smoke() {
    python_equals_cv("smoke.toml");
}

#[test]
fn numpy_constant_velocity_equals_builtin_cv_on_urban() {
    python_equals_cv("urban.toml");
}

/// A suite of the smoke road and roundabout (no ego), in `dir`.
fn small_suite(dir: &Path) -> PathBuf {
    let scen = root().join("scenarios/scenarios");
    let text = format!(
        "name = \"py-errors\"\nscenario_files = [{:?}, {:?}]\n",
        scen.join("smoke_road.toml").display().to_string(),
        scen.join("smoke_roundabout.toml").display().to_string(),
    );
    let path = dir.join("suite.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Writes `body` as a predictor class `P` whose predict calls the CV
/// example and then `body` (which may change `pred`), and runs it.
fn run_bad(body: &str, extra: &[&str]) -> (Output, Option<Value>, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.py");
    let cv = root().join("examples/python");
    std::fs::write(
        &file,
        format!(
            "import os, sys, time\nimport numpy as np\nimport trafficloop\nsys.path.insert(0, {cv:?})\n\
             from constant_velocity import ConstantVelocity\n\n\
             class P(ConstantVelocity):\n    def predict(self, batch):\n        pred = super().predict(batch)\n{body}\n        return pred\n",
            cv = cv.display().to_string()
        ),
    )
    .unwrap();
    let spec = format!("python:{}:P", file.display());
    let out = dir.path().join("run");
    let o = run(&small_suite(dir.path()), &spec, &out, extra);
    let s = out.join("summary.json").is_file().then(|| summary(&out));
    (o, s, spec)
}

fn failed_errors(s: &Value) -> Vec<String> {
    s["failed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["error"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn an_exception_fails_its_run_with_the_traceback_and_the_suite_goes_on() {
    let body = "        if 'roundabout' in batch[0].id:\n            raise ValueError('model exploded on ' + batch[0].id)";
    let (o, s, spec) = run_bad(body, &[]);
    assert!(
        !o.status.success(),
        "a failed run makes the exit status non-zero"
    );
    let s = s.expect("the summary is written although a run failed");
    let failed = failed_errors(&s);
    assert_eq!(failed.len(), 1, "{failed:?}");
    let e = &failed[0];
    for needle in [
        "Traceback (most recent call last)",
        "bad.py",
        "ValueError: model exploded on smoke_roundabout",
        "predict raised",
    ] {
        assert!(e.contains(needle), "`{needle}` not in: {e}");
    }
    assert!(
        s["failed"][0]["run"]
            .as_str()
            .unwrap()
            .contains("roundabout")
    );
    // The road run finished and is scored.
    let m = &s["predictors"][spec.as_str()]["metrics"];
    assert!(m["forecasts"].as_u64().unwrap() > 50, "{m}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("ValueError: model exploded"),
        "traceback not on stderr: {stderr}"
    );
}

fn assert_every_run_fails_with(body: &str, extra: &[&str], needles: &[&str]) {
    let (o, s, spec) = run_bad(body, extra);
    assert!(!o.status.success());
    let s = s.expect("summary.json is written");
    let failed = failed_errors(&s);
    assert_eq!(failed.len(), 2, "{failed:?}");
    for e in &failed {
        assert!(e.contains(&spec), "the predictor is not named: {e}");
        for n in needles {
            assert!(e.contains(n), "`{n}` not in: {e}");
        }
    }
}

#[test]
fn one_forecast_too_many_names_the_array_and_the_expected_shape() {
    assert_every_run_fails_with(
        "        pred.modes = np.concatenate([pred.modes, pred.modes[:1]])\n        pred.probabilities = np.ones(pred.modes.shape[:2])",
        &[],
        &["bad prediction", "modes has", "rows for", "[N, K, T, 2]"],
    );
}

#[test]
fn a_wrong_horizon_is_refused() {
    assert_every_run_fails_with(
        "        pred.modes = pred.modes[:, :, :-1]",
        &[],
        &["modes has T = 29 steps", "horizon 30"],
    );
}

#[test]
fn nan_positions_are_refused() {
    assert_every_run_fails_with(
        "        pred.modes[0, 0, 3, 1] = float('nan')",
        &[],
        &["modes[0]", "NaN", "step 3", "finite"],
    );
}

#[test]
fn probabilities_that_do_not_sum_to_one_are_refused() {
    assert_every_run_fails_with(
        "        pred.modes = np.repeat(pred.modes, 2, axis=1)\n        pred.probabilities = np.full(pred.modes.shape[:2], 0.6)",
        &[],
        &["probabilities[0]", "sums to 1.2", "expected 1"],
    );
}

#[test]
fn a_malformed_prediction_object_is_an_error_from_the_package() {
    assert_every_run_fails_with(
        "        pred.modes = pred.modes[..., 0]",
        &[],
        &["Prediction.modes has shape", "expected [N, K, T, 2]"],
    );
}

#[test]
fn a_hang_is_stopped_by_the_timeout() {
    assert_every_run_fails_with(
        "        time.sleep(3600)",
        &["--python-timeout", "2"],
        &["no answer within 2 s", "--python-timeout", "stopped"],
    );
}

#[test]
fn an_early_exit_is_reported_with_its_status() {
    assert_every_run_fails_with(
        "        print('bye', file=sys.stderr)\n        os._exit(3)",
        &[],
        &["exited before answering", "exit status: 3", "bye"],
    );
}

#[test]
fn a_constructor_that_raises_fails_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.py");
    std::fs::write(
        &file,
        "import trafficloop\nclass M(trafficloop.Predictor):\n    def __init__(self, weights):\n        raise FileNotFoundError(weights)\n",
    )
    .unwrap();
    let out = dir.path().join("run");
    let spec = format!("python:{}:M?weights=/no/such.pt", file.display());
    let o = run(&small_suite(dir.path()), &spec, &out, &[]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    for n in [
        "constructor raised",
        "FileNotFoundError: /no/such.pt",
        "m.py",
    ] {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    assert!(
        !out.exists(),
        "nothing is written when a predictor cannot start"
    );
}

#[test]
fn a_python_without_the_package_gets_the_install_command() {
    let dir = tempfile::tempdir().unwrap();
    let venv = dir.path().join("bare");
    let made = Command::new(python())
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .unwrap();
    assert!(made.success());
    let out = dir.path().join("run");
    let o = Command::new(BIN)
        .args(["run"])
        .arg(small_suite(dir.path()))
        .args(["-p", &cv_example(), "--quiet", "--out"])
        .arg(&out)
        .env("TRAFFICLOOP_PYTHON", venv.join("bin/python"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("has no `trafficloop` package"), "{err}");
    assert!(
        err.contains("-m pip install") && err.contains("python"),
        "{err}"
    );
}

#[test]
fn bad_predictor_names_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    for (name, needle) in [
        ("python:/no/such/file.py:X", "does not exist"),
        ("python:just_a_module", "class after the last"),
    ] {
        let o = run(&small_suite(dir.path()), name, &dir.path().join("o"), &[]);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{name}: {err}");
    }
}

#[test]
fn in_eval_the_python_predictor_scores_as_cv_on_a_generated_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let suite = small_suite(dir.path());
    let g = Command::new(BIN)
        .args(["generate", "--suite"])
        .arg(&suite)
        .args(["--format", "av2", "--scenes", "40", "--quiet", "--out"])
        .arg(&data)
        .output()
        .unwrap();
    assert!(g.status.success(), "{}", String::from_utf8_lossy(&g.stderr));
    let json = dir.path().join("eval.json");
    let spec = cv_example();
    let o = Command::new(BIN)
        .args(["eval", "--data"])
        .arg(&data)
        .args([
            "--split",
            "train",
            "-p",
            &format!("cv,{spec}"),
            "--quiet",
            "--out",
        ])
        .arg(&json)
        .arg("--python")
        .arg(python())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let by_name = |n: &str| {
        doc["predictors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["predictor"] == n)
            .unwrap_or_else(|| panic!("no {n} in {doc}"))["metrics"]
            .clone()
    };
    let (cv, py) = (by_name("cv"), by_name(&spec));
    assert!(cv["forecasts"].as_u64().unwrap() > 20, "{cv}");
    // AV2 scenes: 60 future steps, several scenes per request.
    assert_eq!(
        doc["horizon"]["steps"].as_u64(),
        Some(60),
        "{}",
        doc["horizon"]
    );
    let n = assert_close(&cv, &py, 1e-9, "eval metrics");
    assert!(n > 20);
}

#[path = "../predictor/benches/common/town_scene.rs"]
#[allow(dead_code)]
mod town_scene;

/// Predictor options naming the test's interpreter.
fn python_options() -> trafficloop_predictor::PredictorOptions {
    trafficloop_predictor::PredictorOptions {
        python: Some(python()),
        ..Default::default()
    }
}

/// Every mode point of `got` within 1e-6 m of `want`'s.
fn assert_modes_close(got: &[Forecast], want: &[Forecast], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: forecasts");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.modes.len(), w.modes.len(), "{what}: modes of {}", g.agent);
        for (mg, mw) in g.modes.iter().zip(&w.modes) {
            for (a, b) in mg.iter().zip(mw) {
                assert!(
                    (a - b).norm() < 1e-6,
                    "{what}: agent {}: {a} against {b}",
                    g.agent
                );
            }
        }
    }
}

/// A run of the small suite with `spec` into `dir/out` fails, its error
/// naming every one of `needles` (`value` says which class it was).
fn assert_refused(dir: &Path, spec: &str, out: &str, value: &str, needles: &[&str]) {
    let o = run(&small_suite(dir), spec, &dir.join(out), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{value}: the run succeeded");
    assert!(needles.iter().all(|n| err.contains(n)), "{value}: {err}");
}

/// Writes `body` as the class `P`, a subclass of the CV example, to
/// `dir/file`; returns its predictor name.
fn cv_subclass(dir: &Path, file: &str, body: &str) -> String {
    let file = dir.join(file);
    let cv = root().join("examples/python");
    std::fs::write(
        &file,
        format!(
            "import sys\nimport numpy as np\nimport trafficloop\nsys.path.insert(0, {cv:?})\n\
             from constant_velocity import ConstantVelocity\n\nclass P(ConstantVelocity):\n{body}\n",
            cv = cv.display().to_string()
        ),
    )
    .unwrap();
    format!("python:{}:P", file.display())
}

/// Writes the CV example with the class attribute `lane_projection = value`
/// as `P` in `dir`; returns its predictor name.
fn projected_cv(dir: &Path, value: &str) -> String {
    cv_subclass(
        dir,
        "projected.py",
        &format!("    lane_projection = {value}"),
    )
}

/// A CV subclass with three modes (the CV path at half, a quarter of and
/// no speed; probabilities 0.5, 0.3, 0.2: lane-follow's constant speed
/// ends far from all three) and `lane_completion = value`.
fn three_speed_cv(dir: &Path, file: &str, value: &str) -> String {
    three_speed_cv_with(dir, file, &format!("lane_completion = {value}"))
}

/// [`three_speed_cv`] with the class attribute line `attribute`.
fn three_speed_cv_with(dir: &Path, file: &str, attribute: &str) -> String {
    let body = format!(
        "    {attribute}\n\
         \x20   def predict(self, batch):\n\
         \x20       one = super().predict(batch).modes[:, 0]\n\
         \x20       now = np.concatenate([s.smoothed_positions[s.targets, -1] for s in batch])[:, None]\n\
         \x20       modes = np.stack([now + (one - now) * f for f in (0.5, 0.25, 0.0)], axis=1)\n\
         \x20       p = np.tile([0.5, 0.3, 0.2], (len(modes), 1))\n\
         \x20       return trafficloop.Prediction(modes=modes, probabilities=p)"
    );
    cv_subclass(dir, file, &body)
}

/// The CV example moved 2.5 m to the right of each agent's motion (past
/// the road's edge from an outer lane) with `lane_projection = value`.
fn shifted_cv(dir: &Path, file: &str, value: &str) -> String {
    let body = format!(
        "    lane_projection = {value}\n\
         \x20   def predict(self, batch):\n\
         \x20       pred = super().predict(batch)\n\
         \x20       vel = np.concatenate([s.smoothed_velocities[s.targets, -1] for s in batch])\n\
         \x20       right = np.stack([vel[:, 1], -vel[:, 0]], -1) / np.maximum(np.linalg.norm(vel, axis=1), 1e-9)[:, None]\n\
         \x20       pred.modes[:] += 2.5 * right[:, None, None, :]\n\
         \x20       return pred"
    );
    cv_subclass(dir, file, &body)
}

/// Every scored agent of `scene` as targets, 30 steps, 6 modes.
fn every_target(scene: &Scene) -> ForecastRequest<'_> {
    ForecastRequest {
        scene,
        targets: &scene.scored,
        horizon: 30,
        modes: 6,
    }
}

/// `raw` after `refinements`, as trafficloop's Rust step makes them.
fn refined(raw: &[Forecast], scene: &Scene, refinements: Refinements) -> Vec<Forecast> {
    let mut out = raw.to_vec();
    refinements
        .apply(scene, &KalmanConfig::default(), &mut out)
        .unwrap();
    out
}

#[test]
fn a_class_that_asks_for_the_lane_projection_gets_its_modes_projected() {
    use trafficloop_predictor::by_name;
    use trafficloop_predictor::lane_projection::LaneProjectionConfig;

    let dir = tempfile::tempdir().unwrap();
    let options = python_options();
    let scene = town_scene::scene_with(40);
    let request = every_target(&scene);
    let mut plain = by_name(&shifted_cv(dir.path(), "plain.py", "None"), &options).unwrap();
    let raw = plain.forecast(&request).unwrap();
    // One distance, then a pair: modes off the road moved from farther too.
    let mut wants = Vec::new();
    for (k, (value, max, offroad)) in [
        ("3.0", 3.0, 0.0),
        ("(1.0, 10.0)", 1.0, 10.0),
        ("1.0", 1.0, 0.0),
    ]
    .into_iter()
    .enumerate()
    {
        let mut py = by_name(
            &shifted_cv(dir.path(), &format!("p{k}.py"), value),
            &options,
        )
        .unwrap();
        let got = py.forecast(&request).unwrap();
        let want = refined(
            &raw,
            &scene,
            Refinements {
                projection: LaneProjectionConfig {
                    enabled: true,
                    max_offset_m: max,
                    offroad_offset_m: offroad,
                },
                ..Refinements::default()
            },
        );
        let moved = raw
            .iter()
            .zip(&want)
            .filter(|(a, b)| a.modes != b.modes)
            .count();
        // 2.5 m off every lane: 1 m alone moves no mode.
        let expected = max > 1.0 || offroad > 0.0;
        assert_eq!(moved > 0, expected, "{value}: {moved} forecasts moved");
        assert_modes_close(&got, &want, value);
        wants.push(want);
    }
    // The pair moves what 1 m alone leaves off the road (above: nothing).
    let rescued = wants[1]
        .iter()
        .zip(&wants[2])
        .filter(|(a, b)| a.modes != b.modes)
        .count();
    assert!(rescued > 0, "no mode off the road was moved from farther");
}

#[test]
fn a_lane_projection_that_is_not_a_distance_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for value in [
        "'wide'",
        "-1.0",
        "float('nan')",
        "(2.0, 11.0)",
        "(2.0, 'far')",
    ] {
        let spec = projected_cv(dir.path(), value);
        let out = format!("run{}", value.len());
        assert_refused(
            dir.path(),
            &spec,
            &out,
            value,
            &["lane_projection = ", "(0, 10]"],
        );
    }
}

#[test]
fn a_class_that_asks_for_the_lane_completion_gets_lane_follow_modes_in() {
    use trafficloop_predictor::by_name;
    use trafficloop_predictor::lane_completion::LaneCompletionConfig;

    let dir = tempfile::tempdir().unwrap();
    let options = python_options();
    let mut plain = by_name(&three_speed_cv(dir.path(), "plain.py", "None"), &options).unwrap();
    let scene = town_scene::scene_with(150);
    let request = every_target(&scene);
    let raw = plain.forecast(&request).unwrap();
    // Three settings: the third number also offers speeding-up branches
    // (taken in after the constant-speed one, so two modes), the fifth to
    // seventh lane changes, stops before junctions and the road's speed.
    let mut wants = Vec::new();
    for (k, (value, accel, others)) in [
        ("(2, 1.5)", 0.0, 0.0),
        ("(2, 1.5, 2.0)", 2.0, 0.0),
        ("(2, 1.5, 0, 0, 3.0, 3.0, 3.0)", 0.0, 3.0),
    ]
    .into_iter()
    .enumerate()
    {
        let spec = three_speed_cv(dir.path(), &format!("completed{k}.py"), value);
        let got = by_name(&spec, &options)
            .unwrap()
            .forecast(&request)
            .unwrap();
        let want = refined(
            &raw,
            &scene,
            Refinements {
                completion: LaneCompletionConfig {
                    enabled: true,
                    modes: 2,
                    min_separation_m: 1.5,
                    max_acceleration_mps2: accel,
                    max_deceleration_mps2: 0.0,
                    lane_change_s: others,
                    lane_change_drift_mps: 0.0,
                    stop_deceleration_mps2: others,
                    road_speed_mps2: others,
                },
                ..Refinements::default()
            },
        );
        let changed = raw.iter().zip(&want).filter(|(a, b)| a != b).count();
        assert!(
            changed > 0,
            "{value}: the completion changed no forecast of the scene"
        );
        for (g, w) in got.iter().zip(&want) {
            assert_eq!((g.modes.len(), &g.probabilities), (3, &w.probabilities));
        }
        assert_modes_close(&got, &want, value);
        wants.push(want);
    }
    let sped = wants[0]
        .iter()
        .zip(&wants[1])
        .filter(|(a, b)| a != b)
        .count();
    assert!(sped > 0, "no speeding-up branch was taken in");
    let changed = wants[0]
        .iter()
        .zip(&wants[2])
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 0,
        "no lane change, stop or road speed was taken in"
    );
}

#[test]
fn a_lane_completion_that_is_not_modes_and_a_distance_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let values = [
        "'wide'",
        "(0, 1.0)",
        "(2, -1)",
        "(2,)",
        "(2, 1.0, -2.0)",
        "(2, 1.0, 2.0, 11)",
        "(2, 1.0, 2.0, 6.0, 21.0)",
        "(2, 1.0, 2.0, 6.0, 3.0, 11)",
        "(2, 1.0, 2.0, 6.0, 3.0, 3.0, 11.0)",
        "(2, 1.0, 2.0, 6.0, 3.0, 3.0, 1.0, 6.0)",
        "(2, 1.0, 2.0, 6.0, 3.0, 3.0, 1.0, 0.5, 1.0)",
    ];
    for (k, value) in values.iter().enumerate() {
        let spec = three_speed_cv(dir.path(), &format!("bad{k}.py"), value);
        let needles = ["lane_completion = (", "(modes, min_separation_m)"];
        assert_refused(dir.path(), &spec, &format!("run{k}"), value, &needles);
    }
}

#[test]
fn a_class_that_asks_for_the_mode_ranking_gets_its_probabilities_reweighed() {
    use trafficloop_predictor::by_name;
    use trafficloop_predictor::mode_ranking::ModeRankingConfig;

    let dir = tempfile::tempdir().unwrap();
    let options = python_options();
    let class = |file: &str, value: &str| {
        three_speed_cv_with(dir.path(), file, &format!("mode_ranking = {value}"))
    };
    let mut plain = by_name(&class("plain.py", "None"), &options).unwrap();
    // A 5 m kernel: the quarter-speed mode, between the other two, pools
    // their probability wherever the three end within a few metres.
    let mut ranked = by_name(&class("ranked.py", "(5.0, 0.5, 1.0, 20.0)"), &options).unwrap();
    let scene = town_scene::scene_with(40);
    let request = every_target(&scene);
    let got = ranked.forecast(&request).unwrap();
    let raw = plain.forecast(&request).unwrap();
    let want = refined(
        &raw,
        &scene,
        Refinements {
            ranking: ModeRankingConfig {
                enabled: true,
                spread_m: 5.0,
                lane_follow_m: 0.5,
                lane_follow_weight: 1.0,
                standing_weight: 20.0,
            },
            ..Refinements::default()
        },
    );
    let reordered = raw
        .iter()
        .zip(&want)
        .filter(|(a, b)| a.modes[0] != b.modes[0])
        .count();
    assert!(reordered > 0, "the ranking put no other mode on top");
    for ((g, w), r) in got.iter().zip(&want).zip(&raw) {
        assert_eq!(&g.probabilities, &w.probabilities);
        // The same three modes, in another order.
        assert!(r.modes.iter().all(|m| g.modes.contains(m)));
    }
    assert_modes_close(&got, &want, "(5.0, 0.5, 1.0, 20.0)");
}

#[test]
fn a_mode_ranking_that_is_not_two_widths_and_weights_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for (k, value) in [
        "'wide'",
        "(0.0, 0.5, 1.0)",
        "(1.0, 0.5, -1.0)",
        "(1.0, 0.5)",
        "(1.0, 0.5, 1.0, -3.0)",
        "(1.0, 0.5, 1.0, 3.0, 3.0)",
    ]
    .iter()
    .enumerate()
    {
        let spec = three_speed_cv_with(
            dir.path(),
            &format!("bad{k}.py"),
            &format!("mode_ranking = {value}"),
        );
        let needles = [
            "mode_ranking = (",
            "(spread_m, lane_follow_m, lane_follow_weight)",
        ];
        assert_refused(dir.path(), &spec, &format!("run{k}"), value, &needles);
    }
}
