//! Hand-built maps and a run harness for the rapier backend tests (the
//! `scenarios` generators are tested across the board in that crate).
#![allow(dead_code)]

use std::sync::Arc;
use trafficloop_core::geom::unit;
use trafficloop_core::map::{
    Crosswalk, LaneSpec, SignalController, SignalHead, SignalId, SignalPhase, SignalState,
};
use trafficloop_core::traffic::{AgentMix, Flow};
use trafficloop_core::{
    AgentKind, LaneId, LaneKind, Map, MapSpec, P2, SimEvent, Simulator, TrafficConfig, V2,
};

fn lane(points: Vec<P2>, kind: LaneKind, speed: f64, junction: bool) -> LaneSpec {
    LaneSpec {
        centerline: points,
        width: if kind == LaneKind::Sidewalk { 2.0 } else { 3.5 },
        speed_limit: speed,
        kind,
        is_intersection: junction,
        predecessors: vec![],
        successors: vec![],
        left: None,
        right: None,
    }
}

fn link(spec: &mut MapSpec, a: usize, b: usize) {
    spec.lanes[a].successors.push(LaneId(b as u32));
    spec.lanes[b].predecessors.push(LaneId(a as u32));
}

fn line(a: P2, b: P2, n: usize) -> Vec<P2> {
    (0..=n)
        .map(|i| a + (b - a) * (i as f64 / n as f64))
        .collect()
}

/// A straight two-lane one-way road (lane 0 right, lane 1 left, 400 m,
/// 25 m/s) with a mid-block crosswalk at x = 200 and sidewalks to reach it.
pub fn two_lane_road() -> Arc<Map> {
    let mut spec = MapSpec {
        name: "two_lane".into(),
        ..Default::default()
    };
    spec.lanes.push(lane(
        line(P2::new(0.0, 0.0), P2::new(400.0, 0.0), 8),
        LaneKind::Vehicle,
        25.0,
        false,
    ));
    spec.lanes.push(lane(
        line(P2::new(0.0, 3.5), P2::new(400.0, 3.5), 8),
        LaneKind::Vehicle,
        25.0,
        false,
    ));
    spec.lanes[0].left = Some(LaneId(1));
    spec.lanes[1].right = Some(LaneId(0));
    // Sidewalk (2), crosswalk (3), far sidewalk (4).
    spec.lanes.push(lane(
        line(P2::new(150.0, -3.5), P2::new(200.0, -3.5), 2),
        LaneKind::Sidewalk,
        1.5,
        false,
    ));
    spec.lanes.push(lane(
        line(P2::new(200.0, -3.5), P2::new(200.0, 7.0), 2),
        LaneKind::Sidewalk,
        1.5,
        false,
    ));
    spec.lanes.push(lane(
        line(P2::new(200.0, 7.0), P2::new(250.0, 7.0), 2),
        LaneKind::Sidewalk,
        1.5,
        false,
    ));
    link(&mut spec, 2, 3);
    link(&mut spec, 3, 4);
    spec.crosswalks.push(Crosswalk {
        polygon: vec![
            P2::new(198.0, -1.75),
            P2::new(198.0, 5.25),
            P2::new(202.0, 5.25),
            P2::new(202.0, -1.75),
        ],
        lane: Some(LaneId(3)),
        crossing_lanes: vec![LaneId(0), LaneId(1)],
    });
    Arc::new(Map::build(spec).expect("valid map"))
}

/// A signalised 4-way junction of single-lane two-way arms (150 m, 14 m/s),
/// with straight, left and right junction lanes from every approach. Lanes
/// `4 * arm` are the approaches, `4 * arm + 1` the exits.
pub fn four_way(signalised: bool) -> Arc<Map> {
    let mut spec = MapSpec {
        name: "four_way".into(),
        ..Default::default()
    };
    let (r0, r1, half) = (12.0, 160.0, 1.75);
    let mut ends = Vec::new();
    for arm in 0..4 {
        let th = arm as f64 * std::f64::consts::FRAC_PI_2;
        let u = unit(th);
        let n_in = V2::new(-th.sin(), th.cos()) * -1.0 * -1.0;
        let d_in = -u;
        let right_in = V2::new(d_in.y, -d_in.x);
        let right_out = V2::new(u.y, -u.x);
        let _ = n_in;
        let a_in = P2::from(u * r1 + right_in * half);
        let b_in = P2::from(u * r0 + right_in * half);
        let a_out = P2::from(u * r0 + right_out * half);
        let b_out = P2::from(u * r1 + right_out * half);
        let i = spec.lanes.len();
        spec.lanes
            .push(lane(line(a_in, b_in, 6), LaneKind::Vehicle, 14.0, false));
        spec.lanes
            .push(lane(line(a_out, b_out, 6), LaneKind::Vehicle, 14.0, false));
        ends.push((i, b_in, d_in, i + 1, a_out, u));
    }
    let mut heads = Vec::new();
    for (from, &(li, p0, d0, _, _, _)) in ends.iter().enumerate() {
        for (to, &(_, _, _, lo, p3, d3)) in ends.iter().enumerate() {
            if from == to {
                continue;
            }
            let k = (p3 - p0).norm() * 0.4;
            let (p1, p2) = (p0 + d0 * k, p3 - d3 * k);
            let pts: Vec<P2> = (0..=16)
                .map(|j| {
                    let t = j as f64 / 16.0;
                    let w = [
                        (1.0 - t).powi(3),
                        3.0 * t * (1.0 - t).powi(2),
                        3.0 * t * t * (1.0 - t),
                        t.powi(3),
                    ];
                    P2::from(
                        p0.coords * w[0] + p1.coords * w[1] + p2.coords * w[2] + p3.coords * w[3],
                    )
                })
                .collect();
            let j = spec.lanes.len();
            spec.lanes.push(lane(pts, LaneKind::Vehicle, 10.0, true));
            link(&mut spec, li, j);
            link(&mut spec, j, lo);
        }
        if signalised {
            heads.push(SignalHead {
                id: SignalId(from as u32),
                lane: LaneId(li as u32),
                position: p0,
                controller: 0,
                group: from % 2,
            });
        }
    }
    let s = 14.0;
    spec.junction_areas.push(vec![
        P2::new(-s, -s),
        P2::new(s, -s),
        P2::new(s, s),
        P2::new(-s, s),
    ]);
    if signalised {
        use SignalState::*;
        let ph = |d: f64, a: SignalState, b: SignalState| SignalPhase {
            duration: d,
            states: vec![a, b],
        };
        spec.signal_controllers.push(SignalController {
            phases: vec![
                ph(25.0, Green, Red),
                ph(3.0, Amber, Red),
                ph(2.0, Red, Red),
                ph(25.0, Red, Green),
                ph(3.0, Red, Amber),
                ph(2.0, Red, Red),
            ],
            offset: 0.0,
        });
        spec.signal_heads = heads;
    }
    Arc::new(Map::build(spec).expect("valid map"))
}

/// Flows of `per_hour` vehicles on every entry lane of `map` (no sidewalks).
pub fn traffic(map: &Map, per_hour: f64, peds: f64) -> TrafficConfig {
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

/// What a run produced.
#[derive(Debug, Default)]
pub struct RunStats {
    pub steps: u64,
    pub collisions: Vec<SimEvent>,
    pub vehicle_steps: u64,
    pub offroad_steps: u64,
    pub overspeed: Vec<(u32, f64, f64)>,
    pub lane_changes: usize,
    pub despawns_per_window: Vec<u32>,
    pub maneuvers: std::collections::BTreeMap<&'static str, u64>,
    pub max_agents: usize,
    pub agent_steps: u64,
    pub hash: u64,
    /// Pedestrians seen at the far end of a crosswalk.
    pub peds_across: usize,
    /// Vehicle-steps standing within 30 m of the end of a lane whose signal shows red.
    pub red_waits: u64,
    /// Vehicle-steps past the end of a red-signal lane at speed (running the red).
    pub red_runs: u64,
}

/// Runs `sim` for `steps` steps and gathers [`RunStats`]; `max_desire` is
/// the largest desire factor of the driver distributions.
pub fn run(sim: &mut dyn Simulator, steps: u64, max_desire: f64) -> RunStats {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let mut st = RunStats {
        steps,
        ..Default::default()
    };
    let window = (60.0 / sim.dt()).round() as u64;
    let map = sim.map().clone();
    let crosswalk_lanes: Vec<LaneId> = map.crosswalks().iter().filter_map(|c| c.lane).collect();
    let mut across = std::collections::BTreeSet::new();
    for k in 0..steps {
        sim.step().expect("step");
        if k % window == 0 {
            st.despawns_per_window.push(0);
        }
        for e in sim.events() {
            match e {
                SimEvent::Collision { .. } => st.collisions.push(e.clone()),
                SimEvent::LaneChange { .. } => st.lane_changes += 1,
                SimEvent::Despawn { .. } => *st.despawns_per_window.last_mut().unwrap() += 1,
                _ => {}
            }
        }
        st.max_agents = st.max_agents.max(sim.agents().len());
        for a in sim.agents() {
            st.agent_steps += 1;
            a.id.hash(&mut h);
            a.position.x.to_bits().hash(&mut h);
            a.position.y.to_bits().hash(&mut h);
            a.heading.to_bits().hash(&mut h);
            *st.maneuvers.entry(a.maneuver.as_str()).or_default() += 1;
            if a.kind == AgentKind::Pedestrian {
                if let Some(l) = a.lane.filter(|l| crosswalk_lanes.contains(l)) {
                    let lane = map.lane(l);
                    if lane.position_of(&a.position).s > lane.length() - 1.0 {
                        across.insert(a.id);
                    }
                }
                continue;
            }
            for (h, (_, state)) in map.signal_heads().iter().zip(sim.signal_states()) {
                if a.lane != Some(h.lane) || state != SignalState::Red {
                    continue;
                }
                let lane = map.lane(h.lane);
                let front = lane.position_of(&a.position).s + a.length / 2.0;
                if a.speed() < 0.1 && lane.length() - front < 30.0 {
                    st.red_waits += 1;
                }
                if front > lane.length() + 0.5 && a.speed() > 3.0 {
                    st.red_runs += 1;
                }
            }
            st.vehicle_steps += 1;
            if !map.in_drivable_area(&a.position) {
                st.offroad_steps += 1;
            }
            if let Some(l) = a.lane {
                let limit = map.lane(l).speed_limit * max_desire;
                if a.speed() > limit + 1e-6 {
                    st.overspeed.push((a.id.0, a.speed(), limit));
                }
            }
        }
    }
    st.hash = h.finish();
    st.peds_across = across.len();
    st
}
