//! Behaviour of the rapier backend on hand-built maps: determinism, car
//! following without collisions, lane changes, signals, turns, pedestrians.

mod common;

use common::{four_way, run, traffic, two_lane_road};
use trafficloop_sim::{RapierSim, SimEvent, Simulator};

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
                if a.lane != Some(h.lane) || state != trafficloop_sim::map::SignalState::Red {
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
