//! What a `.sumocfg` brings, as the SUMO backend runs it, checked against
//! what SUMO itself reports through libsumo: a run that starts at a time of
//! day, additional files (vehicle types, a traffic-light program, a
//! detector whose output must stay in the work folder), a bus lane, and the
//! `.sumocfg`'s own options. The fixture is `tests/data/sumo/morning/`.
//! Needs the project's `.venv` (`scripts/bootstrap`).
#![cfg(feature = "sumo")]

use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use trafficloop_core::map::LaneKind;
use trafficloop_core::{AgentKind, Simulator};
use trafficloop_sim::sumo::{SumoConfig, SumoSim};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/sumo/morning")
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_morning_scenario_runs_as_sumo_reports_it() {
    let dir = fixture();
    let before = listing(&dir);
    let work = tempfile::tempdir().unwrap();
    let config = SumoConfig {
        additional: vec![dir.join("morning.add.xml")],
        start_s: 25200.5,
        options: vec![
            ("time-to-teleport".into(), "120".into()),
            ("lanechange.duration".into(), "0".into()),
        ],
        work_dir: Some(work.path().to_path_buf()),
        ..SumoConfig::from_files(
            dir.join("morning.net.xml"),
            vec![dir.join("morning.rou.xml")],
        )
    };
    let mut sim = SumoSim::new(config, 3).unwrap_or_else(|e| panic!("{e}"));
    let args = sim.sumo_args();
    let pair = |k: &str| {
        let i = args
            .iter()
            .position(|a| a == k)
            .unwrap_or_else(|| panic!("{k} in {args:?}"));
        args[i + 1].clone()
    };
    assert_eq!(pair("--begin"), "25200.5");
    assert_eq!(
        pair("--time-to-teleport"),
        "120",
        "the .sumocfg's option replaces our default"
    );
    assert_eq!(
        args.iter().filter(|a| *a == "--time-to-teleport").count(),
        1
    );
    // What libsumo reports: the time of step 0, the step, the additional
    // file's types and program.
    let (time, delta, tau, bus_len, program, phase_s) = sim
        .with_libsumo(|ls| {
            let simulation = ls.getattr("simulation")?;
            let vt = ls.getattr("vehicletype")?;
            let tl = ls.getattr("trafficlight")?;
            Ok((
                simulation.call_method0("getTime")?.extract::<f64>()?,
                simulation.call_method0("getDeltaT")?.extract::<f64>()?,
                vt.call_method1("getTau", ("commuter",))?.extract::<f64>()?,
                vt.call_method1("getLength", ("citybus",))?
                    .extract::<f64>()?,
                tl.call_method1("getProgram", ("C",))?.extract::<String>()?,
                tl.call_method1("getPhaseDuration", ("C",))?
                    .extract::<f64>()?,
            ))
        })
        .unwrap();
    assert!(
        (time - (25200.5 + 0.1)).abs() < 1e-9,
        "libsumo's time after step 0: {time}"
    );
    assert_eq!(delta, 0.1);
    assert_eq!((tau, bus_len), (2.5, 12.0));
    assert_eq!((program.as_str(), phase_s), ("morning", 20.0));
    let map = sim.map().clone();
    let (mut on_bus_lane, mut agent_steps, mut first_agents) = (0usize, 0usize, None);
    for _ in 0..600 {
        sim.step().unwrap();
        first_agents.get_or_insert(sim.agents().len());
        for a in sim.agents() {
            agent_steps += 1;
            assert!(
                map.in_drivable_area(&a.position),
                "{a:?} off the drivable area"
            );
            let lane = a
                .lane
                .unwrap_or_else(|| panic!("{a:?} on no lane of our map"));
            if a.kind == AgentKind::Bus {
                assert_eq!(a.length, 12.0);
                if map.lane(lane).kind == LaneKind::Bus {
                    on_bus_lane += 1;
                    let sumo_lane = &sim.net_index().lane_ids[lane.index()];
                    let allowed = sim
                        .with_libsumo(|ls| {
                            ls.getattr("lane")?
                                .call_method1("getAllowed", (sumo_lane.as_str(),))?
                                .extract::<Vec<String>>()
                        })
                        .unwrap();
                    assert_eq!(allowed, vec!["bus".to_string()], "{sumo_lane}");
                }
            }
        }
    }
    assert!(
        first_agents.unwrap() <= 3,
        "the run starts with the demand, not hours before it"
    );
    assert!(agent_steps > 3000, "{agent_steps} agent-steps");
    assert!(on_bus_lane > 50, "{on_bus_lane} bus steps on the bus lane");
    let outputs = work.path().join("outputs");
    drop(sim);
    assert!(
        outputs.join("0_1_loop.out.xml").is_file(),
        "the detector writes into the work folder: {:?}",
        listing(&outputs)
    );
    assert_eq!(
        listing(&dir),
        before,
        "nothing is written beside the .sumocfg's files"
    );
}
