//! `--resume` only reuses runs made by the same thing (the run
//! fingerprint), and scenario names cannot lead a run folder out of `--out`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_trafficloop");

fn road_scenario(dir: &Path, name: &str, duration: u32) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/scenarios/smoke_road.toml");
    let text = std::fs::read_to_string(base).unwrap();
    let text = text
        .replace(
            "name = \"smoke_road\"",
            &format!("name = \"{}\"", name.replace('\0', "\\u0000")),
        )
        .replace("duration_s = 40", &format!("duration_s = {duration}"));
    assert!(text.contains(&format!("duration_s = {duration}")));
    let path = dir.join("road.toml");
    std::fs::write(&path, text).unwrap();
    let suite = dir.join("suite.toml");
    std::fs::write(
        &suite,
        format!(
            "name = \"resume\"\nscenario_files = [{:?}]\n",
            path.display().to_string()
        ),
    )
    .unwrap();
    suite
}

fn run(suite: &Path, out: &Path, predictors: &str, extra: &[&str]) -> Output {
    Command::new(BIN)
        .arg("run")
        .arg(suite)
        .args(["-p", predictors, "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn resume_refuses_runs_made_by_another_suite_or_predictor_set() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let suite = road_scenario(dir.path(), "road", 20);
    let first = run(&suite, &out, "cv", &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let result = out.join("scenarios/road__seed0/result.json");
    let written = std::fs::read_to_string(&result).unwrap();
    assert!(written.contains("\"fingerprint\""), "{written}");

    let o = run(&suite, &out, "cv,lane-follow", &["--resume"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("--resume: run `road__seed0`")
            && e.contains("different scenario spec, seed, predictor set"),
        "{e}"
    );
    assert!(e.contains("--overwrite"), "{e}");

    road_scenario(dir.path(), "road", 10);
    let o = run(&suite, &out, "cv", &["--resume"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("fingerprint"), "{}", stderr(&o));
    // Refusing wrote nothing: the first run's summary is untouched.
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        summary
    );

    road_scenario(dir.path(), "road", 20);
    let o = run(&suite, &out, "cv", &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Resumed, not rerun: the run's result is the one written first.
    assert_eq!(std::fs::read_to_string(&result).unwrap(), written);

    // A run of a scenario the suite no longer has is refused too.
    road_scenario(dir.path(), "road2", 20);
    let o = run(&suite, &out, "cv", &["--resume"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("holds run `road__seed0`, which this suite"),
        "{e}"
    );
}

#[test]
fn scenario_names_must_be_one_safe_path_component() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (name, needle) in [
        ("../../escaped", "has '/'"),
        ("a/b", "has '/'"),
        (".hidden", "must not start with `.`"),
        ("with space", "has ' '"),
        ("nul\u{0}byte", "has '\\0'"),
        ("a__seed3", "contains `__`"),
        (&"x".repeat(400), "at most 100"),
    ] {
        let suite = road_scenario(dir.path(), name, 20);
        let o = run(&suite, &out, "cv", &[]);
        assert!(!o.status.success(), "{name:?} was accepted");
        let e = stderr(&o);
        assert!(
            e.contains("road.toml") && e.contains("name") && e.contains(needle),
            "{name:?}: {e}"
        );
        assert!(!e.contains("panicked"), "{e}");
        assert!(!out.exists(), "{name:?}: something was written");
    }
    assert!(!dir.path().parent().unwrap().join("escaped").exists());
}

#[test]
fn a_folder_as_a_scenario_file_and_a_nan_step_are_named_for_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("sub.toml")).unwrap();
    let suite = dir.path().join("suite.toml");
    std::fs::write(&suite, "name = \"s\"\nscenario_files = [\"sub.toml\"]\n").unwrap();
    let o = run(&suite, &dir.path().join("out"), "cv", &[]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("scenario_files[0]") && e.contains("is a folder"),
        "{e}"
    );

    let suite = road_scenario(dir.path(), "road", 20);
    let road = dir.path().join("road.toml");
    let text = std::fs::read_to_string(&road).unwrap();
    std::fs::write(&road, format!("dt = nan\n{text}")).unwrap();
    let o = run(&suite, &dir.path().join("out"), "cv", &[]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("road.toml") && e.contains("`dt`") && e.contains("must be 0.1"),
        "{e}"
    );
}
