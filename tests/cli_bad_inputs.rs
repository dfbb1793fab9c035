//! The bad-input corpus (tests/data/bad/manifest.json) through the real
//! binary: every entry must exit non-zero (an error, not a signal), print no
//! panic and name its problem with the expected fragment in stderr.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use trafficloop_predictor::dfrnn::Checkpoint;

const BIN: &str = env!("CARGO_BIN_EXE_trafficloop");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// What a failed command left in its `--out {tmp}/out`: a summary or a
/// finished run (a refused input must not start writing results).
fn results_left(out: &Path) -> Option<String> {
    if out.join("summary.json").exists() {
        return Some("summary.json".into());
    }
    let runs = std::fs::read_dir(out.join("scenarios")).ok()?;
    let names: Vec<String> = runs
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    (!names.is_empty()).then(|| format!("scenarios/{}", names.join(", scenarios/")))
}

/// The shipped checkpoint with the given `table.field` values in its header
/// config and the checksum recomputed.
fn tampered_checkpoint(edits: &serde_json::Map<String, Value>, out: &Path) {
    let mut ckpt = Checkpoint::load(&root().join("models/dfrnn-h64r.dfrnn")).unwrap();
    let mut config = serde_json::to_value(&ckpt.header.config).unwrap();
    for (dotted, value) in edits {
        let (table, field) = dotted.split_once('.').unwrap();
        config[table][field] = value.clone();
    }
    ckpt.header.config = serde_json::from_value(config).unwrap();
    std::fs::write(out, ckpt.to_bytes()).unwrap();
}

#[test]
fn every_bad_input_of_the_corpus_is_a_clear_error() {
    let bad = root().join("tests/data/bad");
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(bad.join("manifest.json")).unwrap()).unwrap();
    let entries = manifest["entries"].as_array().unwrap();
    assert!(entries.len() >= 40, "{} entries", entries.len());
    let mut failures = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let tmp = tempfile::tempdir().unwrap();
        let input = if let Some(rel) = e["input"].as_str() {
            let p = bad.join(rel);
            assert!(p.exists(), "entry {i}: {} is missing", p.display());
            Some(p)
        } else if let Some(edits) = e["generate"]["checkpoint"].as_object() {
            let p = tmp.path().join("tampered.dfrnn");
            tampered_checkpoint(edits, &p);
            Some(p)
        } else {
            None
        };
        let args: Vec<String> = e["args"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                let mut a = a.as_str().unwrap().to_string();
                if let Some(p) = &input {
                    a = a.replace("{input}", p.to_str().unwrap());
                }
                a.replace("{tmp}", tmp.path().to_str().unwrap())
            })
            .collect();
        let expect = e["expect"].as_str().unwrap();
        let out = Command::new(BIN).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let what = format!("entry {i} ({}): trafficloop {}", e["why"], args.join(" "));
        if out.status.success() {
            failures.push(format!("{what}: exit 0\n{stderr}"));
        } else if out.status.code().is_none() {
            failures.push(format!(
                "{what}: killed by a signal ({})\n{stderr}",
                out.status
            ));
        } else if stderr.contains("panicked") {
            failures.push(format!("{what}: panicked\n{stderr}"));
        } else if !stderr.contains(expect) {
            failures.push(format!("{what}: `{expect}` not in stderr:\n{stderr}"));
        } else if let Some(left) = results_left(&tmp.path().join("out")) {
            failures.push(format!("{what}: failed but left {left}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad inputs failed:\n\n{}",
        failures.len(),
        entries.len(),
        failures.join("\n\n")
    );
}
