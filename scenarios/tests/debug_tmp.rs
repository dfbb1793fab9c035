#[path = "../../sim/tests/common/mod.rs"]
mod common;
use std::sync::Arc;
use trafficloop_scenarios::generators::{MapParams, road};
use trafficloop_sim::{Map, RapierSim, Simulator};
#[test]
fn dbg() {
    let g = MapParams::Road(road::RoadParams::default())
        .generate(1)
        .unwrap();
    for (i, l) in g.spec.lanes.iter().enumerate() {
        println!(
            "lane {i} {:?} {:?}..{:?} n={} w {} v {} pred {:?} succ {:?} L {:?} R {:?}",
            l.kind,
            l.centerline[0],
            l.centerline.last().unwrap(),
            l.centerline.len(),
            l.width,
            l.speed_limit,
            l.predecessors,
            l.successors,
            l.left,
            l.right
        );
    }
    let map = Arc::new(Map::build(g.spec).unwrap());
    let mut sim = RapierSim::new(map.clone(), common::traffic(&map, 900.0, 0.0), 42).unwrap();
    for _ in 0..340 {
        sim.step().unwrap();
        if sim.step_index() % 40 == 0 || sim.step_index() > 335 {
            for a in sim.agents().iter().take(4) {
                println!(
                    "{} {} lane {:?} ({:.1},{:.1}) h {:.2} v {:.2} {:?}",
                    sim.step_index(),
                    a.id,
                    a.lane,
                    a.position.x,
                    a.position.y,
                    a.heading,
                    a.speed(),
                    a.maneuver
                );
            }
        }
    }
}
