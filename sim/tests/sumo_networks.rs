//! Every network kind `netgenerate` makes for us (grid, spider, random)
//! loads into a valid map and runs, and SUMO's vehicles stay inside our
//! drivable area (lane strips + junction shapes) and on lanes we know.
//! Needs the project's `.venv` (`scripts/bootstrap`).
#![cfg(feature = "sumo")]

use std::sync::Mutex;
use trafficloop_core::{SimEvent, Simulator};
use trafficloop_sim::sumo::{NetGenerate, NetKind, RandomTrips, SumoConfig, SumoSim};

/// libsumo holds one simulation per process: the tests take turns.
static SERIAL: Mutex<()> = Mutex::new(());

fn run(kind: NetKind, lanes: usize, traffic_lights: bool) {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let net = NetGenerate {
        kind,
        number: 4,
        length: 120.0,
        lanes,
        traffic_lights,
        speed: 13.9,
        sidewalks: false,
    };
    let trips = RandomTrips {
        period_s: 1.0,
        end_s: 60.0,
        ..RandomTrips::default()
    };
    let config = SumoConfig {
        work_dir: Some(dir.path().to_path_buf()),
        ..SumoConfig::generated(net, trips)
    };
    let mut sim = SumoSim::new(config, 4).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    let map = sim.map().clone();
    assert!(
        map.lanes().len() > 20,
        "{kind:?}: {} lanes",
        map.lanes().len()
    );
    // netgenerate's --tls.guess signalises only junctions it deems big
    // enough: a grid's are, a random net's may not be.
    if !traffic_lights || kind == NetKind::Grid {
        assert_eq!(traffic_lights, !map.signal_heads().is_empty(), "{kind:?}");
    }
    let (mut agent_steps, mut outside, mut no_lane, mut offroad_events) =
        (0usize, 0usize, 0usize, 0usize);
    for _ in 0..600 {
        sim.step().unwrap();
        for a in sim.agents() {
            agent_steps += 1;
            outside += !map.in_drivable_area(&a.position) as usize;
            no_lane += a.lane.is_none() as usize;
        }
        offroad_events += sim
            .events()
            .iter()
            .filter(|e| matches!(e, SimEvent::OffRoad { .. }))
            .count();
    }
    eprintln!(
        "{kind:?}: {agent_steps} agent-steps, {outside} centres outside, {no_lane} without lane, {offroad_events} off-road events"
    );
    assert!(
        agent_steps > 2000,
        "{kind:?}: too little traffic ({agent_steps})"
    );
    assert_eq!(
        no_lane, 0,
        "{kind:?}: every vehicle is on a lane of our map"
    );
    assert!(
        outside * 1000 <= agent_steps,
        "{kind:?}: {outside} of {agent_steps} centres outside the drivable area"
    );
}

#[test]
fn grid_network_runs() {
    run(NetKind::Grid, 2, true);
}

#[test]
fn spider_network_runs() {
    run(NetKind::Spider, 1, false);
}

#[test]
fn random_network_runs() {
    run(NetKind::Rand, 1, true);
}

#[test]
fn teleported_vehicles_leave_and_come_back_under_new_ids() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    // Dense demand on one-lane roads and a 5 s teleport limit: SUMO teleports.
    let net = NetGenerate {
        kind: NetKind::Grid,
        number: 3,
        length: 80.0,
        lanes: 1,
        traffic_lights: true,
        speed: 13.9,
        sidewalks: false,
    };
    let trips = RandomTrips {
        period_s: 0.3,
        end_s: 120.0,
        min_distance: 100.0,
        ..RandomTrips::default()
    };
    let config = SumoConfig {
        work_dir: Some(dir.path().to_path_buf()),
        time_to_teleport_s: 5.0,
        ..SumoConfig::generated(net, trips)
    };
    let mut sim = SumoSim::new(config, 2).unwrap_or_else(|e| panic!("{e}"));
    let mut last: std::collections::HashMap<
        trafficloop_core::AgentId,
        (u64, trafficloop_core::P2),
    > = Default::default();
    let mut by_sumo: std::collections::HashMap<String, Vec<trafficloop_core::AgentId>> =
        Default::default();
    let mut despawned = std::collections::HashSet::new();
    for _ in 0..1500 {
        sim.step().unwrap();
        let k = sim.step_index();
        for e in sim.events() {
            if let SimEvent::Despawn { agent, .. } = e {
                despawned.insert(*agent);
            }
        }
        for a in sim.agents() {
            assert!(
                !despawned.contains(&a.id),
                "agent {} came back after its despawn",
                a.id
            );
            if let Some((step, p)) = last.get(&a.id) {
                assert_eq!(*step + 1, k, "agent {} has a gap", a.id);
                // At most 20 m/s for one 0.1 s step: no jumps across the map.
                assert!(
                    (a.position - p).norm() < 2.0,
                    "agent {} jumped {} m",
                    a.id,
                    (a.position - p).norm()
                );
            }
            last.insert(a.id, (k, a.position));
            let ids = by_sumo
                .entry(sim.sumo_id(a.id).unwrap().to_string())
                .or_default();
            if !ids.contains(&a.id) {
                ids.push(a.id);
            }
        }
    }
    let reissued = by_sumo.values().filter(|v| v.len() > 1).count();
    eprintln!(
        "{} SUMO vehicles, {reissued} came back from a teleport under a new id",
        by_sumo.len()
    );
    assert!(reissued > 0, "the scenario should make SUMO teleport");
}
