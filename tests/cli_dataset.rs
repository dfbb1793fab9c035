//! End-to-end tests of the dataset commands through the real binary:
//! `trafficloop generate` (native and Argoverse 2) split by seed,
//! `trafficloop eval` on the generated splits, and `trafficloop ablate`
//! with a tiny network (its resume and its errors).

mod common;

use common::{fails, ok, ok_stderr, one_scenario_suite, trafficloop};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use trafficloop_rundir::folder::link_tree;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/scenarios")
        .join(name)
}

/// A suite of the smoke road with seeds for each split (8 -> val, 9 -> test).
fn split_suite(dir: &Path) -> PathBuf {
    one_scenario_suite(
        dir,
        "split-test",
        &[0, 8, 9],
        &scenario("smoke_road.toml"),
        "",
    )
}

/// `trafficloop generate --suite SUITE --out OUT --quiet` with `extra` flags.
fn generate(suite: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "generate",
        "--suite",
        suite.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    trafficloop(&args)
}

/// One generated native dataset shared by the tests (the slow part).
fn native_dataset() -> &'static (tempfile::TempDir, PathBuf) {
    static DATA: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let suite = split_suite(dir.path());
        let out = dir.path().join("data");
        ok(&generate(&suite, &out, &[]), "generate");
        (dir, out)
    })
}

fn metrics_of<'a>(doc: &'a Value, predictor: &str) -> &'a Value {
    doc["predictors"]
        .as_array()
        .expect("a predictor list")
        .iter()
        .find(|p| p["predictor"] == predictor)
        .map(|p| &p["metrics"])
        .unwrap_or_else(|| panic!("no {predictor} in {doc}"))
}

#[test]
fn generate_splits_by_seed_and_reports() {
    let (_, data) = native_dataset();
    for split in ["train", "val", "test"] {
        let shards: Vec<_> = std::fs::read_dir(data.join(split))
            .unwrap_or_else(|e| panic!("{split}/ missing: {e}"))
            .collect();
        assert!(!shards.is_empty(), "{split}/ is empty");
    }
    let report = std::fs::read_to_string(data.join("summary.md")).unwrap();
    assert!(report.contains("val seeds: 8"), "{report}");
    assert!(report.contains("test seeds: 9"), "{report}");
    assert!(data.join("hist_speed.png").is_file());
}

#[test]
fn generate_focal_moving_draws_moving_agents_and_says_so() {
    let (dir, by_interest) = native_dataset();
    let suite = split_suite(dir.path());
    let by_draw = dir.path().join("data-moving");
    ok(
        &generate(&suite, &by_draw, &["--focal", "moving"]),
        "generate --focal moving",
    );
    let report = std::fs::read_to_string(by_draw.join("summary.md")).unwrap();
    assert!(report.contains("focal agents: `moving`"), "{report}");
    let default = std::fs::read_to_string(by_interest.join("summary.md")).unwrap();
    assert!(default.contains("focal agents: `interest`"), "{default}");
    let opts = trafficloop_dataset::load::LoadOptions::default();
    let scenes = |d: &Path| trafficloop_dataset::load::load(d, &opts).unwrap().scenes;
    let (a, b) = (scenes(by_interest), scenes(&by_draw));
    assert_eq!(a.len(), b.len(), "one scene per window either way");
    let mut differ = 0;
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.id, y.id);
        let focal = y.track(y.focal).unwrap();
        assert!(
            focal.states.iter().any(|s| s.speed() >= 0.5),
            "{}: focal agent {} never moves",
            y.id,
            y.focal
        );
        differ += (x.focal != y.focal) as usize;
    }
    assert!(
        differ > 0,
        "the draw picked the interest rule's agent in all {} scenes",
        b.len()
    );
    let e = fails(
        &generate(&suite, &dir.path().join("never"), &["--focal", "random"]),
        "an unknown focal rule",
    );
    assert!(e.contains("--focal") && e.contains("moving"), "{e}");
    assert!(!dir.path().join("never").exists(), "nothing written");
}

#[test]
fn eval_scores_the_test_split_like_run_does() {
    let (dir, data) = native_dataset();
    let json = dir.path().join("eval.json");
    let stdout = ok(
        &trafficloop(&[
            "eval",
            "--data",
            data.to_str().unwrap(),
            "-p",
            "oracle,cv,lane-follow",
            "--out",
            json.to_str().unwrap(),
            "--modes",
            "--by-scenario",
            "--quiet",
        ]),
        "eval",
    );
    assert!(
        stdout.contains("| scenario | predictor | minADE6 |")
            && stdout.contains("| smoke_road | cv |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| predictor | mode | forecasts | best share |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| predictor | modes tested | off-road | mean depth (m) |")
            && stdout.contains("| oracle | "),
        "{stdout}"
    );
    assert!(
        stdout.contains("| predictor | minADE6 | minFDE6 | MR6 | DAC6 |"),
        "{stdout}"
    );
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(doc["data"].as_str().unwrap().ends_with("test"), "{doc}");
    // Native data of the default (Argoverse 1) window: 3 s scored.
    assert_eq!(doc["horizon"]["steps"], 30, "{}", doc["horizon"]);
    assert!(stdout.contains("horizon 30 steps = 3.0 s"), "{stdout}");
    let oracle = metrics_of(&doc, "oracle");
    let cv = metrics_of(&doc, "cv");
    let n = oracle["forecasts"].as_u64().unwrap();
    assert!(n > 0, "no forecasts scored");
    assert_eq!(
        cv["forecasts"].as_u64(),
        Some(n),
        "same agents for every predictor"
    );
    assert_eq!(oracle["min_fde_k6"].as_f64(), Some(0.0));
    // One scenario in this dataset: its block is the overall one.
    let cv_all = doc["predictors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["predictor"] == "cv")
        .unwrap();
    let by = &cv_all["by_scenario"];
    assert_eq!(by.as_object().map(|o| o.len()), Some(1), "{by}");
    assert_eq!(by["smoke_road"]["forecasts"].as_u64(), Some(n), "{by}");
    assert_eq!(by["smoke_road"]["min_fde_k6"], cv["min_fde_k6"], "{by}");
    assert_eq!(oracle["miss_rate_k6"].as_f64(), Some(0.0));
    // Per-mode diagnostics: the oracle's one mode always wins, exactly.
    let modes = &doc["predictors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["predictor"] == "oracle")
        .unwrap()["modes"];
    assert_eq!(modes["forecasts"].as_u64(), Some(n), "{modes}");
    assert_eq!(
        modes["modes"][0]["best_share"].as_f64(),
        Some(1.0),
        "{modes}"
    );
    assert_eq!(modes["modes"][0]["mean_fde"].as_f64(), Some(0.0), "{modes}");
    assert_eq!(modes["misses"].as_u64(), Some(0), "{modes}");
    // The truth never leaves the road.
    assert_eq!(
        modes["excursions"]["offroad_modes"].as_u64(),
        Some(0),
        "{modes}"
    );
    assert!(
        modes["excursions"]["modes"].as_u64().unwrap() > 0,
        "{modes}"
    );
    // No off-road mode, so no depth at a first exit (the field is there, null).
    assert!(
        modes["excursions"]
            .get("mean_first_exit_depth_m")
            .is_some_and(|v| v.is_null()),
        "{modes}"
    );
    assert!(
        cv["min_fde_k6"].as_f64().unwrap() > 0.1,
        "cv cannot be exact"
    );
    // The test split is held out: scoring it differs from scoring val.
    let val = ok(
        &trafficloop(&[
            "eval",
            "--data",
            data.to_str().unwrap(),
            "--split",
            "val",
            "-p",
            "cv",
            "-q",
        ]),
        "eval val",
    );
    assert!(val.contains("/val"), "{val}");
}

#[test]
fn eval_of_a_missing_folder_is_a_clear_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("eval.json");
    let missing = dir.path().join("nothing-here");
    let err = fails(
        &trafficloop(&[
            "eval",
            "--data",
            missing.to_str().unwrap(),
            "-p",
            "cv",
            "--out",
            json.to_str().unwrap(),
        ]),
        "eval of a missing folder",
    );
    assert!(err.contains("nothing-here"), "{err}");
    assert!(!json.exists());
}

#[test]
fn av2_export_is_read_back_by_eval() {
    let dir = tempfile::tempdir().unwrap();
    let suite = split_suite(dir.path());
    let out = dir.path().join("av2");
    ok(
        &generate(&suite, &out, &["--format", "av2", "--scenes", "3"]),
        "generate av2",
    );
    let scenario_dirs: Vec<PathBuf> = ["train", "val", "test"]
        .iter()
        .filter_map(|s| std::fs::read_dir(out.join(s)).ok())
        .flatten()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(
        scenario_dirs.len(),
        3,
        "--scenes 3 gives three scenario folders"
    );
    for d in &scenario_dirs {
        let id = d.file_name().unwrap().to_str().unwrap();
        assert!(
            d.join(format!("scenario_{id}.parquet")).is_file(),
            "{}",
            d.display()
        );
        assert!(
            d.join(format!("log_map_archive_{id}.json")).is_file(),
            "{}",
            d.display()
        );
    }
    let json = dir.path().join("eval.json");
    ok(
        &trafficloop(&[
            "eval",
            "--data",
            out.join("train").to_str().unwrap(),
            "-p",
            "oracle",
            "--out",
            json.to_str().unwrap(),
            "-q",
        ]),
        "eval av2",
    );
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(metrics_of(&doc, "oracle")["min_fde_k6"].as_f64(), Some(0.0));
    // The av2 export's window (5 s + 6 s): the whole 6 s scored.
    assert_eq!(doc["horizon"]["steps"], 60, "{}", doc["horizon"]);
}

const TINY: &str = "[model]\nhidden = 16\nenc_conv_channels = 8\nsocial_heads = 2\nmap_hidden = 8\n\
lane_heads = 2\nmodes = 3\nhead_hidden = 16\nmax_polylines = 24\n[train]\nbatch_size = 4\n";

#[test]
fn ablate_trains_scores_and_resumes_rows() {
    let (dir, data) = native_dataset();
    let config = dir.path().join("tiny.toml");
    std::fs::write(&config, TINY).unwrap();
    let out = dir.path().join("ablation");
    let args = [
        "ablate",
        "--data",
        data.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--config",
        config.to_str().unwrap(),
        "--epochs",
        "1",
        "--train-scenes",
        "4",
        "--rows",
        "full,no-map",
        "-q",
    ];
    let first = ok(&trafficloop(&args), "ablate");
    assert!(first.contains("| DF-RNN (full) |"), "{first}");
    assert!(first.contains("| w/o map |"), "{first}");
    assert!(first.contains("1 epochs on 4 training scenes"), "{first}");
    for row in ["full", "no-map"] {
        assert!(
            out.join(row).join("last.dfrnn").is_file(),
            "{row} checkpoint"
        );
        assert!(
            out.join(row).join("training_curve.png").is_file(),
            "{row} training curve"
        );
        let r: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(row).join("result.json")).unwrap(),
        )
        .unwrap();
        assert!(
            r["metrics"]["forecasts"].as_u64().unwrap() > 0,
            "{row}: {r}"
        );
    }
    let table = std::fs::read_to_string(out.join("ablation.md")).unwrap();
    // A second run finds every row done and rebuilds the same table.
    let stderr = ok_stderr(&trafficloop(&args), "ablate again");
    assert!(stderr.contains("full: done before"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(out.join("ablation.md")).unwrap(),
        table
    );

    let err = fails(
        &trafficloop(&[
            "ablate",
            "--data",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--rows",
            "no-such-row",
        ]),
        "ablate with an unknown row",
    );
    assert!(err.contains("unknown row `no-such-row`"), "{err}");
}

#[test]
fn ablate_resumes_a_half_finished_row_to_the_uninterrupted_result() {
    let (dir, data) = native_dataset();
    let config = dir.path().join("tiny-resume.toml");
    std::fs::write(&config, TINY).unwrap();
    let ablate = |out: &Path| {
        ok(
            &trafficloop(&[
                "ablate",
                "--data",
                data.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--config",
                config.to_str().unwrap(),
                "--epochs",
                "2",
                "--train-scenes",
                "4",
                "--rows",
                "no-soft-wta",
                "-q",
            ]),
            "ablate",
        );
        out.join("no-soft-wta")
    };
    let whole = ablate(&dir.path().join("ablation-whole"));
    // The same row stopped after its first epoch, as a killed process
    // leaves it: that epoch's checkpoint as the last one, its log line, no
    // result.
    let half = dir.path().join("ablation-half").join("no-soft-wta");
    std::fs::create_dir_all(&half).unwrap();
    let first = whole.join("epoch_001.dfrnn");
    std::fs::copy(&first, half.join("epoch_001.dfrnn")).unwrap();
    std::fs::copy(&first, half.join("last.dfrnn")).unwrap();
    let log = std::fs::read_to_string(whole.join("metrics.jsonl")).unwrap();
    let first_line = log.lines().next().unwrap().to_string() + "\n";
    std::fs::write(half.join("metrics.jsonl"), first_line).unwrap();
    let resumed = ablate(&dir.path().join("ablation-half"));
    assert_eq!(
        std::fs::read(resumed.join("last.dfrnn")).unwrap(),
        std::fs::read(whole.join("last.dfrnn")).unwrap(),
        "the resumed row's final checkpoint has the uninterrupted one's bytes"
    );
    let metrics = |d: &Path| -> Value {
        let r: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("result.json")).unwrap()).unwrap();
        r["metrics"].clone()
    };
    assert!(metrics(&whole)["forecasts"].as_u64().unwrap() > 0);
    assert_eq!(metrics(&resumed), metrics(&whole));
    assert_eq!(
        std::fs::read_to_string(resumed.join("metrics.jsonl"))
            .unwrap()
            .lines()
            .count(),
        2,
        "the log holds both epochs once"
    );
}

#[test]
fn ablate_scores_every_seed_on_the_heldout_set_as_eval_does() {
    let (dir, data) = native_dataset();
    let config = dir.path().join("tiny-heldout.toml");
    std::fs::write(&config, TINY).unwrap();
    // A held-out root with one split: the dataset's test scenes.
    let heldout = dir.path().join("heldout-only-test");
    std::fs::create_dir_all(&heldout).unwrap();
    link_tree(&data.join("test"), &heldout.join("test")).unwrap();
    let out = dir.path().join("ablation-seeds");
    let ablate = |heldout: &Path| {
        trafficloop(&[
            "ablate",
            "--data",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--config",
            config.to_str().unwrap(),
            "--epochs",
            "1",
            "--train-scenes",
            "4",
            "--rows",
            "full,no-social",
            "--seed",
            "0,1",
            "--heldout",
            heldout.to_str().unwrap(),
            "-q",
        ])
    };
    let table = ok(&ablate(&heldout), "ablate --seed 0,1 --heldout");
    for row in ["full", "full-seed1", "no-social", "no-social-seed1"] {
        assert!(out.join(row).join("heldout.json").is_file(), "{row}");
    }
    assert!(table.contains("| DF-RNN (full), seed 1 |"), "{table}");
    assert!(table.contains("On the held-out set "), "{table}");
    assert!(
        table.contains("minFDE6 against the full model's seeds (test: mean "),
        "{table}"
    );
    assert!(
        table.contains("| w/o social interaction, seed 0 | "),
        "{table}"
    );
    // The row over both its seeds, with a verdict on each set.
    let over_seeds = table
        .lines()
        .find(|l| l.starts_with("| w/o social interaction | 0, 1 | "))
        .unwrap_or_else(|| panic!("no row over its seeds: {table}"));
    assert_eq!(
        over_seeds
            .matches(" worse |")
            .chain(over_seeds.matches(" better |"))
            .chain(over_seeds.matches(" no difference |"))
            .count(),
        2,
        "{over_seeds}"
    );
    // Two seeds give two different models.
    let ckpt = |row: &str| std::fs::read(out.join(row).join("last.dfrnn")).unwrap();
    assert_ne!(ckpt("full"), ckpt("full-seed1"));

    // The held-out scores are what `eval` gives for the same checkpoint.
    let json = dir.path().join("heldout-eval.json");
    ok(
        &trafficloop(&[
            "eval",
            "--data",
            heldout.to_str().unwrap(),
            "-p",
            "dfrnn",
            "--checkpoint",
            out.join("full-seed1").join("last.dfrnn").to_str().unwrap(),
            "--out",
            json.to_str().unwrap(),
            "-q",
        ]),
        "eval",
    );
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let saved: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("full-seed1").join("heldout.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(saved["scenes"], doc["predictors"][0]["scenes"]);
    assert_eq!(saved["scores"]["metrics"], *metrics_of(&doc, "dfrnn"));

    // A run that asks for one row still tables every finished row of the
    // folder.
    let one = ok(
        &trafficloop(&[
            "ablate",
            "--data",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--rows",
            "full",
            "-q",
        ]),
        "ablate --rows full",
    );
    assert!(one.contains("| w/o social interaction, seed 1 |"), "{one}");
    assert!(!one.contains("On the held-out set"), "{one}");

    // The same scenes in another folder (a copy, another checkout) are the
    // same held-out set: nothing is scored again.
    let moved = dir.path().join("heldout-moved");
    link_tree(&heldout, &moved).unwrap();
    let stderr = ok_stderr(&ablate(&moved), "ablate on a moved held-out set");
    assert!(!stderr.contains("scoring again"), "{stderr}");

    // Another held-out set is scored again; a row without its checkpoint
    // cannot be, and says which folder lacks it.
    let other = dir.path().join("heldout-all");
    link_tree(data, &other).unwrap();
    let stderr = ok_stderr(&ablate(&other), "ablate on another held-out set");
    assert!(stderr.contains("scoring again on"), "{stderr}");
    std::fs::remove_file(out.join("no-social").join("last.dfrnn")).unwrap();
    let err = fails(&ablate(&heldout), "ablate without a row's checkpoint");
    assert!(
        err.contains("no-social: no last.dfrnn to score on --heldout"),
        "{err}"
    );
    let err = fails(
        &ablate(&dir.path().join("no-such-heldout")),
        "a missing --heldout",
    );
    assert!(err.contains("no train/, val/ or test/ folder"), "{err}");
    // A saved held-out score that does not parse is named, with the fix.
    let saved = out.join("full-seed1").join("heldout.json");
    std::fs::write(&saved, "{ not json").unwrap();
    let err = fails(&ablate(&heldout), "ablate with a corrupt heldout.json");
    assert!(
        err.contains("full-seed1/heldout.json is not a held-out result of `trafficloop ablate`")
            && err.contains("delete it to score the row again"),
        "{err}"
    );
}

#[test]
fn eval_map_reliance_tells_map_users_from_extrapolators() {
    let (dir, data) = native_dataset();
    let json = dir.path().join("reliance.json");
    let stdout = ok(
        &trafficloop(&[
            "eval",
            "--data",
            data.to_str().unwrap(),
            "-p",
            "cv,lane-follow",
            "--map-reliance",
            "--out",
            json.to_str().unwrap(),
            "--quiet",
        ]),
        "eval --map-reliance",
    );
    assert!(
        stdout.contains("| predictor | top-mode final shift (m) |"),
        "{stdout}"
    );
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let of = |name: &str| {
        doc["predictors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["predictor"] == name)
            .unwrap()
            .clone()
    };
    // Constant velocity never looks at the map: nothing moves.
    let cv = of("cv");
    let r = &cv["map_reliance"];
    assert!(r["forecasts"].as_u64().unwrap() > 0, "{r}");
    assert_eq!(r["top_mode_final_shift_m"].as_f64(), Some(0.0), "{r}");
    assert_eq!(
        r["without_map"]["min_fde_k6"], cv["metrics"]["min_fde_k6"],
        "{r}"
    );
    // Lane following is built on the lanes: without them it forecasts otherwise.
    let lf = of("lane-follow");
    let shift = lf["map_reliance"]["top_mode_final_shift_m"]
        .as_f64()
        .unwrap();
    assert!(
        shift > 0.1,
        "lane-follow moved only {shift} m without the map"
    );
}

/// The `training on N scenes, validating on M` line of `train`'s stderr.
fn scene_counts(stderr: &str) -> (usize, usize) {
    let line = stderr
        .lines()
        .find(|l| l.starts_with("training on "))
        .unwrap_or_else(|| panic!("no scene count in {stderr}"));
    let numbers: Vec<usize> = line
        .split(' ')
        .filter_map(|w| w.trim_end_matches(',').parse().ok())
        .collect();
    (numbers[0], numbers[1])
}

#[test]
fn train_joins_the_scenes_of_every_data_folder() {
    let (dir, data) = native_dataset();
    let config = dir.path().join("tiny-join.toml");
    std::fs::write(&config, TINY).unwrap();
    let train = |folders: &[&Path], out: &str| {
        let mut args = vec!["train".to_string()];
        for f in folders {
            args.extend(["--data".into(), f.to_str().unwrap().to_string()]);
        }
        let out = dir.path().join(out);
        args.extend(
            [
                "--config",
                config.to_str().unwrap(),
                "--epochs",
                "1",
                "--out",
            ]
            .map(String::from),
        );
        args.push(out.to_str().unwrap().to_string());
        let o = trafficloop(&args.iter().map(String::as_str).collect::<Vec<_>>());
        let stderr = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{stderr}");
        assert!(out.join("last.dfrnn").is_file(), "{stderr}");
        scene_counts(&stderr)
    };
    let (t1, v1) = train(&[data], "one");
    assert!(t1 > 0 && v1 > 0, "{t1} {v1}");
    assert_eq!(train(&[data, data], "two"), (2 * t1, 2 * v1));
    // A folder that is not there is named, and nothing is trained.
    let missing = dir.path().join("no-such-corpus");
    let out = dir.path().join("three");
    let err = fails(
        &trafficloop(&[
            "train",
            "--data",
            data.to_str().unwrap(),
            "--data",
            missing.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]),
        "train with a missing second folder",
    );
    assert!(err.contains("no-such-corpus"), "{err}");
    assert!(!out.exists(), "nothing written before the error");
}

#[test]
fn train_names_the_config_and_the_scenarios_when_oversample_matches_none() {
    let (dir, data) = native_dataset();
    let config = dir.path().join("oversample-typo.toml");
    std::fs::write(&config, "[train.oversample]\nsmoke-road = 3\n").unwrap();
    let out = dir.path().join("train-typo");
    let err = fails(
        &trafficloop(&[
            "train",
            "--data",
            data.to_str().unwrap(),
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]),
        "train with an oversample typo",
    );
    assert!(
        err.contains("oversample-typo.toml")
            && err.contains("\"smoke-road\"")
            && err.contains("smoke_road"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written before the error");
}

#[test]
fn curve_draws_training_stages_end_to_end_and_rejects_a_bad_log() {
    let dir = tempfile::tempdir().unwrap();
    let record = |epoch: u32, fde: f64| {
        format!(
            "{{\"epoch\":{epoch},\"train_nll\":{},\"val\":{{\"nll\":0.5,\"min_fde_k6\":{fde},\"min_ade_k6\":0.4,\"min_fde_k1\":2.0}}}}\n",
            3.0 - epoch as f64 * 0.1
        )
    };
    let base = dir.path().join("base.jsonl");
    let stage = dir.path().join("stage.jsonl");
    std::fs::write(&base, record(1, 1.2) + &record(2, 1.1) + &record(3, 1.0)).unwrap();
    // Two stages of two epochs in one log, as `cat` of two runs gives.
    std::fs::write(
        &stage,
        record(1, 0.95) + &record(2, 0.9) + &record(1, 0.92) + &record(2, 0.88),
    )
    .unwrap();
    let png = dir.path().join("curve.png");
    let args = |logs: &[&Path], out: &Path| {
        let mut a: Vec<String> = vec!["curve".into()];
        a.extend(logs.iter().map(|p| p.to_str().unwrap().to_string()));
        a.extend(["--out".into(), out.to_str().unwrap().to_string()]);
        a
    };
    let run = |a: Vec<String>| trafficloop(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let stdout = ok(&run(args(&[&base, &stage], &png)), "curve");
    assert!(
        stdout.contains("7 epochs from 2 logs, to epoch 7"),
        "{stdout}"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "a PNG");
    // A line that is not an epoch record: the error names the file and the
    // line, and nothing is written.
    let bad = dir.path().join("bad.jsonl");
    std::fs::write(&bad, record(1, 1.0) + "{\"loss\": 1}\n").unwrap();
    let none = dir.path().join("none.png");
    let stderr = fails(&run(args(&[&base, &bad], &none)), "curve with a bad log");
    assert!(
        stderr.contains("bad.jsonl line 2") && stderr.contains("epoch"),
        "{stderr}"
    );
    assert!(!none.exists(), "no output on error");
}
