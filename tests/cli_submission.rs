//! `trafficloop eval --submission`: an Argoverse 2 submission written by
//! av2's own `ChallengeSubmission.to_parquet` (tests/reference/av2_submission.py,
//! in `.venv-ref`) for a dataset `trafficloop generate --format av2` wrote
//! is scored like av2's metric functions score it (to 1e-9, at the
//! dataset's 60-step window and at `--horizon 30`); missing tracks and
//! scenarios, unknown scenarios, wrong horizons, unnormalised
//! probabilities, NaN and wrong column types are errors naming the file,
//! the scenario, the track and the column; DF-RNN refuses a horizon longer
//! than the one it was trained for. Needs `.venv-ref` (scripts/bootstrap):
//! fails, never skips, without it.

mod common;

use common::{fails, ok, reference_python as python, root, trafficloop};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Runs tests/reference/av2_submission.py on the scenario folders of
/// `data`, writing into `out`; returns its expected.json.
fn write_submissions(data: &Path, out: &Path) -> Value {
    let o = Command::new(python())
        .arg(root().join("tests/reference/av2_submission.py"))
        .arg(data)
        .arg(out)
        .output()
        .expect("python runs");
    assert!(
        o.status.success(),
        "av2_submission.py failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("expected.json")).unwrap()).unwrap()
}

struct Fixture {
    _dir: tempfile::TempDir,
    /// The scenario folders (one split).
    data: PathBuf,
    /// Where the submissions are.
    subs: PathBuf,
    expected: Value,
}

/// A small Argoverse 2 dataset (two seeds of the smoke road, both in the
/// train split, 5 s + 6 s windows) and av2-written submissions for it.
fn fixture() -> &'static Fixture {
    static DATA: OnceLock<Fixture> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let suite = dir.path().join("suite.toml");
        let road = root().join("scenarios/scenarios/smoke_road.toml");
        std::fs::write(
            &suite,
            format!(
                "name = \"submission-test\"\nseeds = [0, 1]\nscenario_files = [{:?}]\n",
                road.to_str().unwrap()
            ),
        )
        .unwrap();
        let out = dir.path().join("av2");
        ok(
            &trafficloop(&[
                "generate",
                "--suite",
                suite.to_str().unwrap(),
                "--format",
                "av2",
                "--out",
                out.to_str().unwrap(),
                "--scenes",
                "6",
                "--quiet",
            ]),
            "generate av2",
        );
        let data = out.join("train");
        let subs = dir.path().join("subs");
        let expected = write_submissions(&data, &subs);
        Fixture {
            _dir: dir,
            data,
            subs,
            expected,
        }
    })
}

const FIELDS: [&str; 8] = [
    "min_ade_k1",
    "min_fde_k1",
    "miss_rate_k1",
    "brier_min_fde_k1",
    "min_ade_k6",
    "min_fde_k6",
    "miss_rate_k6",
    "brier_min_fde_k6",
];

/// The metrics of `predictor` in an eval JSON.
fn metrics_of<'a>(doc: &'a Value, predictor: &str) -> &'a Value {
    doc["predictors"]
        .as_array()
        .expect("a predictor list")
        .iter()
        .find(|p| p["predictor"] == predictor)
        .map(|p| &p["metrics"])
        .unwrap_or_else(|| panic!("no {predictor} in {doc}"))
}

/// Our complete and partial blocks against av2's numbers, to 1e-9.
fn assert_agrees(ours: &Value, av2: &Value, what: &str) {
    for (block, theirs) in [("complete", &av2["complete"]), ("partial", &av2["partial"])] {
        let mine = if block == "complete" {
            ours
        } else {
            &ours["partial"]
        };
        assert_eq!(
            mine["forecasts"], theirs["forecasts"],
            "{what} {block}: forecasts scored"
        );
        if theirs["forecasts"] == 0 {
            continue;
        }
        for f in FIELDS {
            let (a, b) = (mine[f].as_f64(), theirs[f].as_f64());
            let (Some(a), Some(b)) = (a, b) else {
                panic!("{what} {block} {f}: trafficloop {a:?}, av2 {b:?}");
            };
            assert!(
                (a - b).abs() <= 1e-9,
                "{what} {block} {f}: trafficloop {a} vs av2 {b}"
            );
        }
    }
}

fn eval_json(args: &[&str], json: &Path, what: &str) -> (String, Value) {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    all.extend(["--out", json.to_str().unwrap(), "-q"]);
    let stdout = ok(&trafficloop(&all), what);
    let doc = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    (stdout, doc)
}

#[test]
fn submission_scores_equal_av2_metric_functions() {
    let f = fixture();
    let preds = f.subs.join("preds.parquet");
    let json = f.subs.join("eval.json");
    let (stdout, doc) = eval_json(
        &[
            "--data",
            f.data.to_str().unwrap(),
            "--submission",
            preds.to_str().unwrap(),
        ],
        &json,
        "eval --submission",
    );
    let n = f.expected["60"]["complete"]["forecasts"].as_u64().unwrap();
    assert!(n >= 6, "only {n} complete tracks in the fixture");
    assert!(
        stdout.contains("horizon 60 steps = 6.0 s, the dataset's window)"),
        "{stdout}"
    );
    assert!(stdout.contains("| submission:preds.parquet | "), "{stdout}");
    assert_eq!(doc["horizon"]["steps"], 60, "{}", doc["horizon"]);
    assert_eq!(doc["horizon"]["from"], "dataset window");
    assert!(
        doc["submission"]
            .as_str()
            .unwrap()
            .ends_with("preds.parquet")
    );
    assert_eq!(
        doc["predictors"].as_array().unwrap().len(),
        1,
        "only the submission without -p"
    );
    let ours = metrics_of(&doc, "submission:preds.parquet");
    assert_agrees(ours, &f.expected["60"], "60 steps");
    // DAC is ours alone (av2 has no map metric): there, and a share.
    let dac = ours["dac_k6"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&dac), "{dac}");

    // --horizon 30: the first 30 steps of the same trajectories, scored
    // beside a built-in predictor on the same scenes.
    let (stdout, doc) = eval_json(
        &[
            "--data",
            f.data.to_str().unwrap(),
            "--submission",
            preds.to_str().unwrap(),
            "--horizon",
            "30",
            "-p",
            "cv",
        ],
        &json,
        "eval --submission --horizon 30",
    );
    assert!(
        stdout
            .contains("horizon 30 steps = 3.0 s, from --horizon; the dataset's future: 60 steps)"),
        "{stdout}"
    );
    assert_eq!(doc["horizon"]["steps"], 30);
    assert_eq!(doc["horizon"]["from"], "--horizon");
    assert_agrees(
        metrics_of(&doc, "submission:preds.parquet"),
        &f.expected["30"],
        "30 steps",
    );
    assert_eq!(
        metrics_of(&doc, "cv")["forecasts"],
        f.expected["30"]["complete"]["forecasts"],
        "cv scores the same tracks"
    );
}

/// Runs eval on a broken submission and returns its error.
fn broken(file: &str) -> String {
    let f = fixture();
    let path = f.subs.join(file);
    let json = f.subs.join(format!("{file}.json"));
    let err = fails(
        &trafficloop(&[
            "eval",
            "--data",
            f.data.to_str().unwrap(),
            "--submission",
            path.to_str().unwrap(),
            "--out",
            json.to_str().unwrap(),
            "-q",
        ]),
        file,
    );
    assert!(err.contains(file), "the error names the file: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!json.exists(), "nothing written on error");
    err
}

#[test]
fn a_missing_track_is_an_error_naming_it() {
    let b = &fixture().expected["broken"];
    let err = broken("missing_track.parquet");
    let (scenario, track) = (
        b["scenario"].as_str().unwrap(),
        b["missing_track"].as_str().unwrap(),
    );
    assert!(
        err.contains(&format!("scenario_id `{scenario}`"))
            && err.contains(&format!("no rows for track_id `{track}`"))
            && err.contains("column `track_id`"),
        "{err}"
    );
}

#[test]
fn a_wrong_horizon_is_an_error_naming_the_track_and_the_length() {
    let b = &fixture().expected["broken"];
    let err = broken("short_horizon.parquet");
    assert!(
        err.contains(&format!(
            "scenario_id `{}`, track_id `{}`, column `predicted_trajectory_x`: 59 steps; expected 60",
            b["scenario"].as_str().unwrap(),
            b["changed_track"].as_str().unwrap()
        )),
        "{err}"
    );
}

#[test]
fn unnormalised_probabilities_are_an_error_naming_the_track() {
    let b = &fixture().expected["broken"];
    let err = broken("unnormalised.parquet");
    assert!(
        err.contains(&format!(
            "scenario_id `{}`, track_id `{}`, column `probability`: the track's 6 modes sum to 0.9",
            b["scenario"].as_str().unwrap(),
            b["changed_track"].as_str().unwrap()
        )) && err.contains("must sum to 1"),
        "{err}"
    );
}

#[test]
fn nan_unknown_and_missing_scenarios_and_bad_types_are_errors() {
    let b = &fixture().expected["broken"];
    let scenario = b["scenario"].as_str().unwrap();
    let err = broken("nan.parquet");
    assert!(
        err.contains(&format!("scenario_id `{scenario}`"))
            && err.contains("column `predicted_trajectory_x`")
            && err.contains("element 7 (future step 8) is NaN"),
        "{err}"
    );
    let err = broken("null.parquet");
    assert!(
        err.contains(&format!("scenario_id `{scenario}`"))
            && err.contains("element 7 (future step 8) is null"),
        "{err}"
    );
    let err = broken("extra_scenario.parquet");
    assert!(
        err.contains("column `scenario_id`")
            && err.contains("`not-a-scenario`")
            && err.contains("not in the dataset"),
        "{err}"
    );
    let err = broken("missing_scenario.parquet");
    assert!(
        err.contains("column `scenario_id`")
            && err.contains(&format!("`{scenario}`"))
            && err.contains("no rows for 1 of the dataset's"),
        "{err}"
    );
    let err = broken("string_probability.parquet");
    assert!(
        err.contains("column `probability` is") && err.contains("expected double"),
        "{err}"
    );
    let text = fixture().subs.join("not-parquet.parquet");
    std::fs::write(&text, "scenario_id,track_id\n").unwrap();
    let err = broken("not-parquet.parquet");
    assert!(err.contains("not a readable parquet file"), "{err}");
}

#[test]
fn dfrnn_refuses_a_horizon_it_was_not_trained_for() {
    let f = fixture();
    let err = fails(
        &trafficloop(&[
            "eval",
            "--data",
            f.data.to_str().unwrap(),
            "-p",
            "dfrnn",
            "-q",
        ]),
        "dfrnn at 60 steps",
    );
    assert!(
        err.contains("trained to forecast 30 future steps (3.0 s), not the 60 steps (6.0 s) asked")
            && err.contains("dfrnn-h64r.dfrnn")
            && err.contains("--horizon 30"),
        "{err}"
    );
    // The fix it names works, and the report says which horizon it scored.
    let json = f.subs.join("dfrnn.json");
    let (stdout, doc) = eval_json(
        &[
            "--data",
            f.data.to_str().unwrap(),
            "-p",
            "dfrnn",
            "--horizon",
            "30",
        ],
        &json,
        "dfrnn at --horizon 30",
    );
    assert!(stdout.contains("horizon 30 steps = 3.0 s"), "{stdout}");
    assert!(
        metrics_of(&doc, "dfrnn")["forecasts"].as_u64().unwrap() > 0,
        "{doc}"
    );
}

#[test]
fn horizon_flag_bounds_are_errors() {
    let f = fixture();
    let data = f.data.to_str().unwrap();
    let err = fails(
        &trafficloop(&["eval", "--data", data, "-p", "cv", "--horizon", "61", "-q"]),
        "--horizon 61",
    );
    assert!(
        err.contains("--horizon 61") && err.contains("only 60 future steps"),
        "{err}"
    );
    let err = fails(
        &trafficloop(&["eval", "--data", data, "-p", "cv", "--horizon", "0", "-q"]),
        "--horizon 0",
    );
    assert!(err.contains("--horizon 0"), "{err}");
}

/// The real Argoverse 2 scenario of ../shared/data/av2-sample (not in the
/// repository: its licence forbids copying), when it is there.
fn real_sample() -> Option<PathBuf> {
    let p = root().join("../shared/data/av2-sample");
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!(
            "{} is absent: the real Argoverse 2 check is not run",
            p.display()
        );
        None
    }
}

#[test]
fn real_argoverse2_files_score_six_seconds_and_their_submission() {
    let Some(sample) = real_sample() else { return };
    let dir = tempfile::tempdir().unwrap();
    let expected = write_submissions(&sample, dir.path());
    let json = dir.path().join("eval.json");
    let preds = dir.path().join("preds.parquet");
    let (stdout, doc) = eval_json(
        &[
            "--data",
            sample.to_str().unwrap(),
            "--submission",
            preds.to_str().unwrap(),
            "-p",
            "cv",
        ],
        &json,
        "eval of the real sample",
    );
    assert!(
        stdout.contains("horizon 60 steps = 6.0 s, the dataset's window)"),
        "{stdout}"
    );
    assert_eq!(doc["horizon"]["steps"], 60);
    assert_agrees(
        metrics_of(&doc, "submission:preds.parquet"),
        &expected["60"],
        "real sample",
    );
    // cv is forecast (and scored) over the same 6 s.
    let cv = metrics_of(&doc, "cv");
    assert_eq!(cv["forecasts"], expected["60"]["complete"]["forecasts"]);
    assert!(cv["fde_3s_k6"].as_f64().unwrap() < cv["min_fde_k6"].as_f64().unwrap());
}
