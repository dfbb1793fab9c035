//! The rapier background traffic is the ground truth every predictor is
//! asked to forecast, so it must not crash or leave the road: every shipped
//! rapier suite, with all its seeds, run through the binary, has 0
//! collisions among background agents and 0 off-road agent-steps. The ego
//! suites run with cv forecasting for the ego's planner, so the background
//! reacts to an ego as well. (Causes fixed: a bus steering from its front
//! axle cut 1.8 m inside roundabout turns; a car in a turn pocket clipped a
//! bus stopped on the lane it diverges from; a car changing lanes lost its
//! leader on a lane forking off, or past the end of, the lane it left; a
//! bus ended a lane change askew with its rear in the lane it left;
//! strips meeting at a kinked lane joint left a wedge off the road; a car
//! that passed onto the next lane made the change it had decided for the
//! lane before, towards a lane that was no neighbour, and stopped askew
//! across the through lane, unseen there.)

mod common;

use common::{root, summary, trafficloop};

#[test]
fn no_shipped_rapier_suite_has_background_collisions_or_off_road_steps() {
    let dir = tempfile::tempdir().unwrap();
    let mut suites: Vec<_> = std::fs::read_dir(root().join("scenarios/suites"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            !std::fs::read_to_string(p)
                .unwrap()
                .contains("backend = \"sumo\"")
        })
        .collect();
    suites.sort();
    assert!(suites.len() >= 7, "{suites:?}");
    let mut agent_steps = 0;
    for suite in &suites {
        let name = suite.file_stem().unwrap().to_string_lossy().to_string();
        let out = dir.path().join(&name);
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
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let s = summary(&out);
        assert_eq!(s["backend"], "rapier", "{name}");
        let t = &s["traffic"];
        assert_eq!(t["background_collisions"].as_u64(), Some(0), "{name}: {t}");
        assert_eq!(t["offroad_agent_steps"].as_u64(), Some(0), "{name}: {t}");
        agent_steps += t["agent_steps"].as_u64().unwrap();
        // One suite's outputs at a time: train-corpus alone writes a
        // corpus-sized run, and a small CI disk must hold only that.
        std::fs::remove_dir_all(&out).unwrap();
    }
    assert!(agent_steps > 5_000_000, "{agent_steps} agent-steps checked");
}

/// The ego run where the last collision happened (`intersection_signalised`
/// seed 18 with an oracle ego: a car decided, on the last metre of its
/// lane, to change left, passed onto the next lane before the change was
/// made, changed towards the ended lane's turn pocket two lanes over, and
/// stopped askew across the through lane, listed on no lane there).
#[test]
fn a_lane_change_decided_for_the_lane_before_is_not_made() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("suite.toml");
    let scenario = root().join("scenarios/scenarios/intersection_signalised.toml");
    std::fs::write(
        &suite,
        format!(
            "name = \"pocket\"\nscenario_files = [{:?}]\nseeds = [18]\n",
            scenario.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "-p",
        "oracle",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = &summary(&out)["traffic"];
    assert_eq!(t["background_collisions"].as_u64(), Some(0), "{t}");
    assert_eq!(t["offroad_agent_steps"].as_u64(), Some(0), "{t}");
}
