//! Agent-steps per second of the rapier backend, single-threaded, on an
//! urban map (town grid) and a highway (two-way multi-lane road) at about
//! 50, 200 and 1000 agents. Prints one line per case; run with
//! `cargo bench --bench traffic`.

use std::sync::Arc;
use std::time::Instant;
use trafficloop_core::traffic::{AgentMix, Flow};
use trafficloop_core::{LaneKind, Map, Simulator, TrafficConfig};
use trafficloop_scenarios::generators::{MapParams, road, town};
use trafficloop_sim::RapierSim;

/// Steps timed per case after warm-up.
const MEASURED_STEPS: u64 = 1000;

fn urban(scale: usize) -> MapParams {
    let mut p = town::TownGridParams::default();
    p.rows = p.rows.max(scale);
    p.cols = p.cols.max(scale);
    MapParams::TownGrid(p)
}

fn highway(length: f64, lanes: usize, speed: f64) -> MapParams {
    MapParams::Road(road::RoadParams {
        lanes,
        length,
        speed,
        ..Default::default()
    })
}

fn demand(map: &Map, per_hour: f64, peds: f64) -> TrafficConfig {
    TrafficConfig {
        flows: map
            .entry_lanes()
            .filter(|l| l.kind != LaneKind::Sidewalk)
            .map(|l| Flow {
                lane: l.id,
                per_hour,
                mix: AgentMix::default(),
            })
            .collect(),
        pedestrians_per_hour: peds,
        ..Default::default()
    }
}

/// Warms up until `target` agents are present (or 20 simulated minutes
/// pass), then times [`MEASURED_STEPS`] steps.
fn case(name: &str, params: MapParams, per_hour: f64, peds: f64, target: usize) {
    let map = Arc::new(Map::build(params.generate(1).expect("generate").spec).expect("build"));
    let mut sim = RapierSim::new(map.clone(), demand(&map, per_hour, peds), 1).expect("setup");
    let mut warm = 0;
    while sim.agents().len() < target && warm < 12_000 {
        sim.step().expect("step");
        warm += 1;
    }
    let mut agent_steps = 0u64;
    let t0 = Instant::now();
    for _ in 0..MEASURED_STEPS {
        sim.step().expect("step");
        agent_steps += sim.agents().len() as u64;
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "{name:<8} target {target:>5} agents: mean {:>7.1} agents, {:>9.3} ms/step, {:>12.0} agent-steps/s ({warm} warm-up steps)",
        agent_steps as f64 / MEASURED_STEPS as f64,
        wall * 1e3 / MEASURED_STEPS as f64,
        agent_steps as f64 / wall
    );
}

fn main() {
    case("urban", urban(2), 250.0, 60.0, 50);
    case("urban", urban(3), 500.0, 120.0, 200);
    case("urban", urban(5), 1200.0, 300.0, 1000);
    case("highway", highway(1000.0, 3, 30.0), 800.0, 0.0, 50);
    case("highway", highway(2000.0, 3, 25.0), 1800.0, 0.0, 200);
    case("highway", highway(3000.0, 4, 15.0), 2400.0, 0.0, 1000);
}
