//! Recordings checked with the real rerun CLI (`.venv-ref/bin/rerun`, the
//! same version as the SDK): they verify, hold the documented entity paths
//! and counts, are byte-identical for the same data, and a recording rebuilt
//! from the run-directory files equals the one written from memory.

mod common;

use common::{FORECAST_STEPS, MODES, fixture, rrd};
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::OsStr;
use std::path::Path;
use trafficloop_rundir::scenario as rundata;
use trafficloop_viz::{APP_ID, encode_scenario, write_recording};

/// `rerun rrd print` chunk lines, summed per entity path: rows per entity.
fn rows_per_entity(path: &Path) -> BTreeMap<String, usize> {
    let (ok, text) = rrd(&[OsStr::new("print"), path.as_os_str()]);
    assert!(ok, "rerun rrd print failed:\n{text}");
    let mut rows = BTreeMap::new();
    for line in text.lines().filter(|l| l.starts_with("Chunk(")) {
        // Chunk(<id>) with <n> rows (<size>) - <entity path> - data columns: [...]
        let n: usize = line
            .split(" with ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|n| n.parse().ok())
            .expect(line);
        let entity = line.split(" - ").nth(1).expect(line).to_owned();
        *rows.entry(entity).or_insert(0) += n;
    }
    rows
}

#[test]
fn recording_verifies_and_holds_the_documented_layout() {
    let fx = fixture(0);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("recording.rrd");
    write_recording(&file, APP_ID, &[fx.log()]).unwrap();
    let (ok, text) = rrd(&[
        OsStr::new("verify"),
        OsStr::new("--check-footers"),
        OsStr::new("false"),
        file.as_os_str(),
    ]);
    assert!(ok, "rerun rrd verify failed:\n{text}");

    let rows = rows_per_entity(&file);
    for p in [
        "/map/lanes/centerlines",
        "/map/lanes/boundaries",
        "/map/drivable_area",
        "/map/crosswalks",
        "/map/stop_lines",
    ] {
        assert_eq!(
            rows.get(p),
            Some(&1),
            "static map entity {p} missing: {rows:#?}"
        );
    }
    // Every agent: one box row per valid step (+ a clear per gap/end on /agents/<id>).
    for t in &fx.tracks {
        let valid = t.states.iter().filter(|s| s.valid).count();
        for part in ["box", "heading", "history", "future"] {
            assert_eq!(
                rows.get(&format!("/agents/{}/{part}", t.id)),
                Some(&valid),
                "agent {} {part}",
                t.id
            );
        }
    }
    let agents: BTreeSet<&str> = rows
        .keys()
        .filter(|k| k.starts_with("/agents/") && k.ends_with("/box"))
        .map(|k| k.as_str())
        .collect();
    assert_eq!(agents.len(), fx.tracks.len());
    // Forecasts: /forecasts/<predictor>/<id>/mode_<k> for k < K of that predictor.
    for (predictor, k) in MODES {
        let modes: BTreeSet<&String> = rows
            .keys()
            .filter(|e| e.starts_with(&format!("/forecasts/{predictor}/")))
            .collect();
        let agents_forecast: BTreeSet<u32> = fx
            .forecasts
            .iter()
            .filter(|s| s.predictor == predictor)
            .flat_map(|s| s.forecasts.iter().map(|f| f.agent.0))
            .collect();
        assert_eq!(
            modes.len(),
            agents_forecast.len() * k,
            "{predictor}: {modes:#?}"
        );
        for a in &agents_forecast {
            for m in 0..k {
                let e = format!("/forecasts/{predictor}/{a}/mode_{m}");
                let sets = fx
                    .forecasts
                    .iter()
                    .filter(|s| {
                        s.predictor == predictor && s.forecasts.iter().any(|f| f.agent.0 == *a)
                    })
                    .count();
                // Logged once per set forecasting the agent, cleared once when a later set drops it.
                let dropped = usize::from(sets < FORECAST_STEPS.len());
                assert_eq!(rows.get(&e), Some(&(sets + dropped)), "{e}");
            }
        }
    }
    assert!(rows.contains_key("/ego/plan"));
    assert_eq!(rows.get("/events"), Some(&fx.events.len()));
    assert!(rows.contains_key("/metrics/cv/running/min_fde"));
    assert!(rows.contains_key("/metrics/cv/agents/1/min_ade"));
    assert!(rows.contains_key("/metrics/cv/series/dac_k6"));
    // Signal 0 flips green -> red once in the fixture: two rows, not one per step.
    assert_eq!(rows.get("/map/signals/0"), Some(&2));
}

#[test]
fn same_data_gives_identical_bytes() {
    let fx = fixture(0);
    let a = encode_scenario(APP_ID, &fx.log()).unwrap();
    let b = encode_scenario(APP_ID, &fixture(0).log()).unwrap();
    assert!(
        a == b,
        "two encodings of the same data differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
    let c = encode_scenario(APP_ID, &fixture(1).log()).unwrap();
    assert!(a != c, "different data gave the same bytes");
}

#[test]
fn recording_rebuilt_from_run_dir_matches_the_live_one() {
    let fx = fixture(0);
    let dir = tempfile::tempdir().unwrap();
    let live = dir.path().join("live.rrd");
    write_recording(&live, APP_ID, &[fx.log()]).unwrap();
    let scenario_dir = dir.path().join("run/scenarios").join(&fx.name);
    rundata::write_scenario_dir(&scenario_dir, &fx.log()).unwrap();
    let dirs = rundata::scenario_dirs(&dir.path().join("run")).unwrap();
    assert_eq!(dirs, vec![scenario_dir.clone()]);
    let data = rundata::read_scenario_dir(&scenario_dir).unwrap();
    let offline = dir.path().join("offline.rrd");
    write_recording(&offline, APP_ID, &[data.as_log()]).unwrap();
    let (ok, text) = rrd(&[OsStr::new("compare"), live.as_os_str(), offline.as_os_str()]);
    assert!(ok, "rerun rrd compare found differences:\n{text}");
    assert_eq!(
        std::fs::read(&live).unwrap(),
        std::fs::read(&offline).unwrap()
    );

    // The comparison can fail: a shifted agent is reported.
    let other = dir.path().join("other.rrd");
    write_recording(&other, APP_ID, &[fixture(1).log()]).unwrap();
    let (ok, _) = rrd(&[OsStr::new("compare"), live.as_os_str(), other.as_os_str()]);
    assert!(!ok, "rerun rrd compare missed a difference");
}

#[test]
fn several_scenarios_share_one_file_as_separate_recordings() {
    let (a, b) = (fixture(0), fixture(1));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("recording.rrd");
    write_recording(&file, APP_ID, &[a.log(), b.log()]).unwrap();
    let (ok, text) = rrd(&[
        OsStr::new("verify"),
        OsStr::new("--check-footers"),
        OsStr::new("false"),
        file.as_os_str(),
    ]);
    assert!(ok, "rerun rrd verify failed:\n{text}");
    let (ok, text) = rrd(&[OsStr::new("print"), file.as_os_str()]);
    assert!(ok, "{text}");
    for id in [
        trafficloop_viz::recording_id(&a.name, a.seed),
        trafficloop_viz::recording_id(&b.name, b.seed),
    ] {
        assert!(
            text.contains(&format!("\"{id}\"")),
            "recording {id} missing:\n{}",
            &text[..text.len().min(3000)]
        );
    }
}

#[test]
fn inconsistent_input_is_an_error_naming_the_item() {
    let mut fx = fixture(0);
    fx.forecasts[0].scores.pop();
    let err = encode_scenario(APP_ID, &fx.log()).unwrap_err().to_string();
    assert!(err.contains("scores for") && err.contains("cv"), "{err}");
}
