//! Behaviour of the rapier backend on hand-built maps: determinism, car
//! following without collisions, lane changes, signals, turns, pedestrians.

mod common;

use common::{four_way, run, traffic, two_lane_road};
use trafficloop_core::{SimEvent, Simulator};
use trafficloop_sim::RapierSim;

const MAX_DESIRE: f64 = 1.1;

#[test]
fn same_seed_same_tracks_different_seed_different_tracks() {
    let map = four_way(true);
    let tr = traffic(&map, 400.0, 0.0);
    let a = run(
        &mut RapierSim::new(map.clone(), tr.clone(), 7).unwrap(),
        1200,
        MAX_DESIRE,
    );
    let b = run(
        &mut RapierSim::new(map.clone(), tr.clone(), 7).unwrap(),
        1200,
        MAX_DESIRE,
    );
    let c = run(
        &mut RapierSim::new(map.clone(), tr.clone(), 8).unwrap(),
        1200,
        MAX_DESIRE,
    );
    assert!(
        a.agent_steps > 10_000,
        "too little traffic to compare: {}",
        a.agent_steps
    );
    assert_eq!(a.hash, b.hash, "same seed gave different tracks");
    assert_ne!(a.hash, c.hash, "different seeds gave identical tracks");
    // reset(seed) replays the same run.
    let mut sim = RapierSim::new(map.clone(), tr, 99).unwrap();
    let _ = run(&mut sim, 300, MAX_DESIRE);
    sim.reset(7).unwrap();
    assert_eq!(
        run(&mut sim, 1200, MAX_DESIRE).hash,
        a.hash,
        "reset(7) did not replay seed 7"
    );
}

#[test]
fn two_lane_road_changes_lanes_without_collisions_and_lets_pedestrians_cross() {
    let map = two_lane_road();
    let tr = traffic(&map, 1400.0, 120.0);
    let mut sim = RapierSim::new(map.clone(), tr, 3).unwrap();
    let st = run(&mut sim, 6000, MAX_DESIRE);
    assert!(
        st.collisions.is_empty(),
        "collisions: {:?}",
        &st.collisions[..st.collisions.len().min(5)]
    );
    assert!(
        st.lane_changes > 10,
        "only {} lane changes on a two-lane road",
        st.lane_changes
    );
    assert!(
        st.overspeed.is_empty(),
        "over the limit: {:?}",
        &st.overspeed[..st.overspeed.len().min(5)]
    );
    assert!(
        st.offroad_steps * 1000 <= st.vehicle_steps,
        "off-road {} of {}",
        st.offroad_steps,
        st.vehicle_steps
    );
    assert!(
        st.despawns_per_window.iter().all(|&d| d > 0),
        "a minute without throughput: {:?}",
        st.despawns_per_window
    );
    assert!(
        st.maneuvers.get("yielding").copied().unwrap_or(0) > 0,
        "nobody yielded at the crosswalk: {:?}",
        st.maneuvers
    );
    assert!(st.peds_across > 0, "no pedestrian got across the crosswalk");
    println!("{st:?}");
}

#[test]
fn signalised_junction_stops_at_red_and_turns() {
    let map = four_way(true);
    let tr = traffic(&map, 350.0, 0.0);
    let mut sim = RapierSim::new(map.clone(), tr, 11).unwrap();
    let mut stopped_at_red = 0;
    let mut ran_red = 0;
    let heads = map.signal_heads().to_vec();
    for _ in 0..3000 {
        sim.step().unwrap();
        for a in sim.agents() {
            for (h, (_, state)) in heads.iter().zip(sim.signal_states()) {
                if a.lane != Some(h.lane) || state != trafficloop_core::map::SignalState::Red {
                    continue;
                }
                let lane = map.lane(h.lane);
                let front = lane.position_of(&a.position).s + a.length / 2.0;
                if a.speed() < 0.1 && lane.length() - front < 30.0 {
                    stopped_at_red += 1;
                }
                // Past the line at speed while red (amber runners get 2 s of all-red).
                if front > lane.length() + 0.5 && a.speed() > 3.0 {
                    ran_red += 1;
                }
            }
        }
        let collisions: Vec<_> = sim
            .events()
            .iter()
            .filter(|e| matches!(e, SimEvent::Collision { .. }))
            .collect();
        assert!(
            collisions.is_empty(),
            "collision at step {}: {collisions:?}",
            sim.step_index()
        );
    }
    assert!(
        stopped_at_red > 100,
        "vehicles did not wait at red: {stopped_at_red}"
    );
    assert_eq!(ran_red, 0, "vehicles entered the junction on red");
    let st = run(&mut sim, 3000, MAX_DESIRE);
    assert!(st.collisions.is_empty(), "collisions: {:?}", st.collisions);
    assert!(
        st.maneuvers.get("left_turn").copied().unwrap_or(0) > 0,
        "{:?}",
        st.maneuvers
    );
    assert!(
        st.maneuvers.get("right_turn").copied().unwrap_or(0) > 0,
        "{:?}",
        st.maneuvers
    );
    assert!(
        st.overspeed.is_empty(),
        "over the limit: {:?}",
        &st.overspeed[..st.overspeed.len().min(5)]
    );
    assert!(
        st.offroad_steps * 1000 <= st.vehicle_steps,
        "off-road {} of {}",
        st.offroad_steps,
        st.vehicle_steps
    );
}

#[test]
fn unsignalised_junction_gives_way_without_collisions_or_gridlock() {
    let map = four_way(false);
    let tr = traffic(&map, 300.0, 0.0);
    let mut sim = RapierSim::new(map.clone(), tr, 5).unwrap();
    let st = run(&mut sim, 6000, MAX_DESIRE);
    assert!(
        st.collisions.is_empty(),
        "collisions: {:?}",
        &st.collisions[..st.collisions.len().min(5)]
    );
    assert!(
        st.despawns_per_window.iter().all(|&d| d > 0),
        "gridlock: {:?}",
        st.despawns_per_window
    );
    assert!(
        st.maneuvers.get("yielding").copied().unwrap_or(0) > 0,
        "{:?}",
        st.maneuvers
    );
    assert!(
        st.offroad_steps * 1000 <= st.vehicle_steps,
        "off-road {} of {}",
        st.offroad_steps,
        st.vehicle_steps
    );
}

#[test]
fn ego_follows_its_route_and_obeys_commands() {
    use trafficloop_core::traffic::EgoSpec;
    use trafficloop_core::{EgoCommand, LaneId, SimError};
    let map = four_way(false);
    // West approach (lane 4) -> junction lane to the east exit -> east exit (lane 1).
    let junction = map
        .lane(LaneId(4))
        .successors
        .iter()
        .copied()
        .find(|j| map.lane(*j).successors.contains(&LaneId(1)))
        .unwrap();
    let mut tr = traffic(&map, 0.0, 0.0);
    tr.ego = Some(EgoSpec {
        route: vec![LaneId(4), junction, LaneId(1)],
        start_s: 5.0,
        start_time: 1.0,
        desired_speed: 8.0,
    });
    let mut sim = RapierSim::new(map.clone(), tr.clone(), 1).unwrap();
    assert!(sim.ego().is_none(), "ego present before its start time");
    let mut lanes = Vec::new();
    for _ in 0..400 {
        sim.step().unwrap();
        if let Some(e) = sim.agents().iter().find(|a| a.is_ego) {
            if lanes.last() != e.lane.as_ref() {
                lanes.push(e.lane.unwrap());
            }
            assert!(
                e.speed() <= 8.0 + 1e-9,
                "ego above its desired speed: {}",
                e.speed()
            );
        }
    }
    assert_eq!(
        lanes,
        vec![LaneId(4), junction, LaneId(1)],
        "ego did not follow its route"
    );
    // Commands: braking is applied; an unreachable target lane is an error.
    let mut sim = RapierSim::new(map.clone(), tr, 1).unwrap();
    while sim.ego().is_none() {
        sim.step().unwrap();
    }
    for _ in 0..30 {
        sim.step().unwrap();
    }
    let v0 = sim.agents().iter().find(|a| a.is_ego).unwrap().speed();
    for _ in 0..10 {
        sim.set_ego_command(EgoCommand {
            acceleration: -3.0,
            target_lane: None,
        })
        .unwrap();
        sim.step().unwrap();
    }
    let v1 = sim.agents().iter().find(|a| a.is_ego).unwrap().speed();
    assert!(
        (v0 - v1 - 3.0).abs() < 0.05 || v1 == 0.0,
        "braking at 3 m/s^2 for 1 s took {v0} to {v1}"
    );
    let err = sim
        .set_ego_command(EgoCommand {
            acceleration: 0.0,
            target_lane: Some(LaneId(9)),
        })
        .unwrap_err();
    assert!(err.to_string().contains("not the current lane"), "{err}");
    // No ego configured.
    let mut plain = RapierSim::new(map.clone(), traffic(&map, 100.0, 0.0), 1).unwrap();
    assert!(matches!(
        plain.set_ego_command(EgoCommand {
            acceleration: 0.0,
            target_lane: None
        }),
        Err(SimError::NoEgo)
    ));
}

#[test]
fn bad_traffic_is_a_clear_setup_error() {
    use trafficloop_core::LaneId;
    let map = two_lane_road();
    let mut tr = traffic(&map, 100.0, 0.0);
    tr.flows[0].lane = LaneId(99);
    let err = RapierSim::new(map.clone(), tr, 1)
        .err()
        .expect("unknown lane accepted")
        .to_string();
    assert!(err.contains("flows[0].lane 99 does not exist"), "{err}");
    let mut tr = traffic(&map, 100.0, 0.0);
    tr.flows[0].lane = LaneId(2); // a sidewalk
    let err = RapierSim::new(map.clone(), tr, 1)
        .err()
        .expect("sidewalk flow accepted")
        .to_string();
    assert!(err.contains("is a sidewalk"), "{err}");
    let mut tr = traffic(&map, 100.0, 0.0);
    tr.flows[0].per_hour = f64::NAN;
    let err = RapierSim::new(map, tr, 1)
        .err()
        .expect("NaN demand accepted")
        .to_string();
    assert!(err.contains("flows[0].per_hour"), "{err}");
}

/// A plan is made on the state of the last step, so near a lane's end it
/// can name a neighbour of the lane the ego just left: that means the
/// neighbour continuing it, not an error that fails the run.
#[test]
fn an_ego_lane_change_planned_one_lane_behind_means_the_lane_ahead() {
    use std::sync::Arc;
    use trafficloop_core::geom::P2;
    use trafficloop_core::map::{LaneSpec, Map, MapSpec};
    use trafficloop_core::traffic::EgoSpec;
    use trafficloop_core::{EgoCommand, LaneId};
    let lane = |y: f64, x0: f64, x1: f64| LaneSpec {
        speed_limit: 14.0,
        ..LaneSpec::vehicle(vec![P2::new(x0, y), P2::new(x1, y)])
    };
    // 0, 1: first segment (right, left); 2, 3: the second; 4: a road
    // elsewhere.
    let mut spec = MapSpec {
        name: "two_segments".into(),
        lanes: vec![
            lane(0.0, 0.0, 60.0),
            lane(3.5, 0.0, 60.0),
            lane(0.0, 60.0, 300.0),
            lane(3.5, 60.0, 300.0),
            lane(50.0, 0.0, 300.0),
        ],
        ..Default::default()
    };
    for (a, b) in [(0u32, 2u32), (1, 3)] {
        spec.lanes[a as usize].successors.push(LaneId(b));
        spec.lanes[b as usize].predecessors.push(LaneId(a));
    }
    for (r, l) in [(0u32, 1u32), (2, 3)] {
        spec.lanes[r as usize].left = Some(LaneId(l));
        spec.lanes[l as usize].right = Some(LaneId(r));
    }
    let map = Arc::new(Map::build(spec).unwrap());
    let mut tr = traffic(&map, 0.0, 0.0);
    tr.ego = Some(EgoSpec {
        route: vec![LaneId(0), LaneId(2)],
        start_s: 40.0,
        start_time: 0.0,
        desired_speed: 10.0,
    });
    let mut sim = RapierSim::new(map.clone(), tr, 1).unwrap();
    let ego_lane = |sim: &RapierSim| sim.agents().iter().find(|a| a.is_ego).and_then(|a| a.lane);
    while ego_lane(&sim) != Some(LaneId(2)) {
        sim.step().unwrap();
        assert!(sim.step_index() < 200, "the ego never reached lane 2");
    }
    // Lane 1 is the left neighbour of lane 0, which the ego has left.
    sim.set_ego_command(EgoCommand {
        acceleration: 0.0,
        target_lane: Some(LaneId(1)),
    })
    .unwrap();
    for _ in 0..60 {
        sim.step().unwrap();
    }
    assert_eq!(
        ego_lane(&sim),
        Some(LaneId(3)),
        "the ego changed to lane 1's continuation"
    );
    // A lane nowhere near the ego is still an error.
    let err = sim
        .set_ego_command(EgoCommand {
            acceleration: 0.0,
            target_lane: Some(LaneId(4)),
        })
        .unwrap_err();
    assert!(err.to_string().contains("not the current lane"), "{err}");
}
