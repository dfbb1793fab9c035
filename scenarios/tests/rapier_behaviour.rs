//! The rapier backend on every map generator (default parameters): 10
//! simulated minutes at moderate demand must show no background
//! collisions, vehicles in the drivable area, speeds within limit x desire,
//! throughput every minute, and the behaviours each map exists for (lane
//! changes, turns, stops at red, pedestrians across); heavy demand on a
//! lane drop must form a jam that dissolves once demand stops.

#[path = "../../sim/tests/common/mod.rs"]
mod common;

use common::{RunStats, run, traffic};
use std::sync::Arc;
use trafficloop_core::{Map, Simulator};
use trafficloop_scenarios::generators::MapParams;
use trafficloop_scenarios::generators::{junction, road, roundabout, taper, town};
use trafficloop_sim::RapierSim;

const MAX_DESIRE: f64 = 1.1;
const TEN_MINUTES: u64 = 6000;

fn build(params: MapParams) -> Arc<Map> {
    let generated = params.generate(1).expect("default parameters generate");
    Arc::new(Map::build(generated.spec).expect("generated map builds"))
}

fn moderate(name: &str, params: MapParams, per_hour: f64, peds: f64) -> RunStats {
    let map = build(params);
    let mut sim = RapierSim::new(map.clone(), traffic(&map, per_hour, peds), 42).unwrap();
    let st = run(&mut sim, TEN_MINUTES, MAX_DESIRE);
    println!(
        "{name}: max agents {}, agent-steps {}, lane changes {}, off-road {}/{}, per-minute exits {:?}, labels {:?}",
        st.max_agents,
        st.agent_steps,
        st.lane_changes,
        st.offroad_steps,
        st.vehicle_steps,
        st.despawns_per_window,
        st.maneuvers
    );
    assert!(
        st.collisions.is_empty(),
        "{name}: collisions {:?}",
        &st.collisions[..st.collisions.len().min(5)]
    );
    assert!(
        st.offroad_steps * 1000 <= st.vehicle_steps,
        "{name}: off-road {} of {}",
        st.offroad_steps,
        st.vehicle_steps
    );
    assert!(
        st.overspeed.is_empty(),
        "{name}: over the limit {:?}",
        &st.overspeed[..st.overspeed.len().min(5)]
    );
    assert!(
        st.despawns_per_window.iter().all(|&d| d > 0),
        "{name}: a minute without throughput {:?}",
        st.despawns_per_window
    );
    st
}

fn count(st: &RunStats, label: &str) -> u64 {
    st.maneuvers.get(label).copied().unwrap_or(0)
}

#[test]
fn road_changes_lanes() {
    let st = moderate(
        "road",
        MapParams::Road(road::RoadParams::default()),
        900.0,
        0.0,
    );
    assert!(st.lane_changes > 5, "only {} lane changes", st.lane_changes);
}

#[test]
fn s_curve() {
    moderate(
        "s_curve",
        MapParams::SCurve(road::SCurveParams::default()),
        700.0,
        0.0,
    );
}

#[test]
fn merge_changes_lanes() {
    let st = moderate(
        "merge",
        MapParams::Merge(taper::MergeParams::default()),
        600.0,
        0.0,
    );
    assert!(st.lane_changes > 5, "only {} lane changes", st.lane_changes);
}

#[test]
fn lane_drop_changes_lanes() {
    let st = moderate(
        "lane_drop",
        MapParams::LaneDrop(taper::LaneDropParams::default()),
        600.0,
        0.0,
    );
    assert!(st.lane_changes > 5, "only {} lane changes", st.lane_changes);
}

#[test]
fn intersection_turns_stops_and_lets_pedestrians_cross() {
    let st = moderate(
        "intersection",
        MapParams::Intersection(junction::IntersectionParams::default()),
        300.0,
        60.0,
    );
    assert!(
        count(&st, "left_turn") > 0 && count(&st, "right_turn") > 0,
        "no turns: {:?}",
        st.maneuvers
    );
    assert!(
        st.red_waits > 100,
        "vehicles did not wait at red: {}",
        st.red_waits
    );
    assert_eq!(st.red_runs, 0, "vehicles entered the junction on red");
    assert!(st.peds_across > 0, "no pedestrian got across a crosswalk");
}

#[test]
fn t_junction_turns_and_yields() {
    let st = moderate(
        "t_junction",
        MapParams::TJunction(junction::TJunctionParams::default()),
        300.0,
        60.0,
    );
    assert!(
        count(&st, "left_turn") > 0 && count(&st, "right_turn") > 0,
        "no turns: {:?}",
        st.maneuvers
    );
}

#[test]
fn roundabout_yields() {
    let st = moderate(
        "roundabout",
        MapParams::Roundabout(roundabout::RoundaboutParams::default()),
        300.0,
        0.0,
    );
    assert!(
        count(&st, "yielding") > 0,
        "nobody gave way: {:?}",
        st.maneuvers
    );
}

#[test]
fn town_grid() {
    let st = moderate(
        "town_grid",
        MapParams::TownGrid(town::TownGridParams::default()),
        150.0,
        30.0,
    );
    assert!(
        count(&st, "left_turn") > 0 && count(&st, "right_turn") > 0,
        "no turns: {:?}",
        st.maneuvers
    );
}

#[test]
fn heavy_demand_jams_and_recovers() {
    let map = build(MapParams::LaneDrop(taper::LaneDropParams::default()));
    let mut sim = RapierSim::new(map.clone(), traffic(&map, 2400.0, 0.0), 9).unwrap();
    let jam = run(&mut sim, 3000, MAX_DESIRE);
    let slow = jam.maneuvers.get("stationary").copied().unwrap_or(0)
        + jam.maneuvers.get("stopping").copied().unwrap_or(0);
    assert!(
        slow > 1000,
        "no jam formed at 2400 veh/h per lane: {:?}",
        jam.maneuvers
    );
    assert!(
        jam.collisions.is_empty(),
        "collisions in the jam: {:?}",
        &jam.collisions[..jam.collisions.len().min(5)]
    );
    // Demand stops: the queue must drain.
    let before = sim.agents().len();
    assert!(before > 20, "too few agents in the jam: {before}");
    sim.stop_demand();
    let drain = run(&mut sim, 3000, MAX_DESIRE);
    assert!(
        drain.collisions.is_empty(),
        "collisions while draining: {:?}",
        drain.collisions
    );
    assert!(
        sim.agents().len() < before / 4,
        "jam did not dissolve: {} of {before} left",
        sim.agents().len()
    );
}
