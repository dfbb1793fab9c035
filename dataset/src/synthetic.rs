//! A small hand-made map and deterministic synthetic tracks, so tests,
//! benchmarks and examples of the formats need no simulator.
//!
//! Map ("synthetic_town"): a 200 m two-lane eastbound road (lanes 0 right,
//! 1 left), one westbound lane (2), a junction at x = 200 m with a straight
//! (3) and a right-turn (4) connector from lane 0, a sidewalk (5), a
//! crosswalk across the road at x = 100 m and a junction area polygon.
//! Tracks: vehicles following lanes at different speeds, one turning right,
//! one changing lanes, one braking to a stop, one with a gap in its track,
//! a pedestrian on the sidewalk, and the ego.

use crate::extract::{ExtractConfig, extract_scenes};
use std::sync::Arc;
use trafficloop_core::Window;
use trafficloop_core::geom::{Polyline, unit};
use trafficloop_core::map::{Crosswalk, LaneSpec};
use trafficloop_core::{
    AgentId, AgentKind, AgentState, LaneId, LaneKind, Maneuver, Map, MapSpec, P2, Scene, Track,
};

const ROAD: f64 = 200.0;

fn line(a: (f64, f64), b: (f64, f64), step: f64) -> Vec<P2> {
    let n = ((b.0 - a.0).hypot(b.1 - a.1) / step).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            P2::new(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
        })
        .collect()
}

fn right_turn() -> Vec<P2> {
    // Quarter circle of radius 15 m from (200, 0) heading east to (215, -15) heading south.
    (0..=9)
        .map(|i| {
            let th = std::f64::consts::FRAC_PI_2 * (1.0 - i as f64 / 9.0);
            P2::new(ROAD + 15.0 * th.cos(), -15.0 + 15.0 * th.sin())
        })
        .collect()
}

fn lane(centerline: Vec<P2>, width: f64, kind: LaneKind) -> LaneSpec {
    LaneSpec {
        centerline,
        width,
        speed_limit: if kind == LaneKind::Sidewalk {
            1.5
        } else {
            13.9
        },
        kind,
        is_intersection: false,
        predecessors: vec![],
        successors: vec![],
        left: None,
        right: None,
    }
}

/// The map spec of the synthetic town (see the module doc).
pub fn synthetic_map_spec() -> MapSpec {
    let mut l0 = lane(line((0.0, 0.0), (ROAD, 0.0), 10.0), 3.5, LaneKind::Vehicle);
    l0.left = Some(LaneId(1));
    l0.successors = vec![LaneId(3), LaneId(4)];
    let mut l1 = lane(line((0.0, 3.5), (ROAD, 3.5), 10.0), 3.5, LaneKind::Vehicle);
    l1.right = Some(LaneId(0));
    let l2 = lane(line((ROAD, 7.5), (0.0, 7.5), 10.0), 3.5, LaneKind::Vehicle);
    let mut l3 = lane(
        line((ROAD, 0.0), (ROAD + 30.0, 0.0), 10.0),
        3.5,
        LaneKind::Vehicle,
    );
    l3.is_intersection = true;
    l3.predecessors = vec![LaneId(0)];
    let mut l4 = lane(right_turn(), 3.5, LaneKind::Vehicle);
    l4.is_intersection = true;
    l4.predecessors = vec![LaneId(0)];
    let l5 = lane(
        line((0.0, -3.0), (ROAD, -3.0), 10.0),
        2.0,
        LaneKind::Sidewalk,
    );
    MapSpec {
        name: "synthetic_town".into(),
        lanes: vec![l0, l1, l2, l3, l4, l5],
        junction_areas: vec![vec![
            P2::new(ROAD, -20.0),
            P2::new(ROAD + 30.0, -20.0),
            P2::new(ROAD + 30.0, 2.0),
            P2::new(ROAD, 2.0),
        ]],
        crosswalks: vec![Crosswalk {
            polygon: vec![
                P2::new(100.0, -2.0),
                P2::new(100.0, 9.5),
                P2::new(104.0, 9.5),
                P2::new(104.0, -2.0),
            ],
            lane: None,
            crossing_lanes: vec![LaneId(0), LaneId(1), LaneId(2)],
        }],
        ..Default::default()
    }
}

/// The synthetic town as a built map.
pub fn synthetic_map() -> Map {
    Map::build(synthetic_map_spec()).expect("the synthetic map is valid")
}

/// One scripted agent: a path, where it starts on it, a speed profile and
/// the labels along it.
struct Script {
    id: u32,
    kind: AgentKind,
    path: Vec<P2>,
    s0: f64,
    v0: f64,
    accel: f64,
    start: u64,
    end: u64,
    is_ego: bool,
    /// (from arc length, label, lane) along the path; the last entry at or before s applies.
    labels: Vec<(f64, Maneuver, Option<u32>)>,
    gap: Option<(u64, u64)>,
}

fn scripts() -> Vec<Script> {
    use Maneuver::*;
    let road0 = line((0.0, 0.0), (ROAD, 0.0), 10.0);
    let mut turn_path = road0.clone();
    turn_path.extend(right_turn().into_iter().skip(1));
    let change = vec![
        P2::new(0.0, 3.5),
        P2::new(60.0, 3.5),
        P2::new(100.0, 0.0),
        P2::new(ROAD, 0.0),
    ];
    let base = |id, kind, path: Vec<P2>, s0, v0, start, end| Script {
        id,
        kind,
        path,
        s0,
        v0,
        accel: 0.0,
        start,
        end,
        is_ego: false,
        labels: vec![(0.0, Straight, None)],
        gap: None,
    };
    let mut v = Vec::new();
    let mut turner = base(1, AgentKind::Vehicle, turn_path, 60.0, 9.0, 0, 400);
    turner.labels = vec![
        (0.0, Straight, Some(0)),
        (ROAD - 10.0, RightTurn, Some(0)),
        (ROAD, RightTurn, Some(4)),
    ];
    v.push(turner);
    let mut changer = base(2, AgentKind::Vehicle, change, 0.0, 10.0, 20, 400);
    changer.labels = vec![
        (0.0, Straight, Some(1)),
        (60.0, LaneChangeRight, Some(1)),
        (80.0, LaneChangeRight, Some(0)),
        (100.0, Straight, Some(0)),
    ];
    v.push(changer);
    let mut braker = base(3, AgentKind::Bus, road0.clone(), 20.0, 8.0, 0, 400);
    braker.accel = -0.5;
    braker.labels = vec![(0.0, Stopping, Some(0))];
    v.push(braker);
    let mut follower = base(
        4,
        AgentKind::Vehicle,
        line((0.0, 3.5), (ROAD, 3.5), 10.0),
        30.0,
        7.0,
        0,
        400,
    );
    follower.labels = vec![(0.0, Straight, Some(1))];
    follower.gap = Some((40, 44));
    v.push(follower);
    let mut oncoming = base(
        5,
        AgentKind::Vehicle,
        line((ROAD, 7.5), (0.0, 7.5), 10.0),
        0.0,
        11.0,
        5,
        400,
    );
    oncoming.labels = vec![(0.0, Straight, Some(2))];
    v.push(oncoming);
    let mut walker = base(
        6,
        AgentKind::Pedestrian,
        line((0.0, -3.0), (ROAD, -3.0), 10.0),
        70.0,
        1.4,
        0,
        400,
    );
    walker.labels = vec![(0.0, Straight, Some(5))];
    v.push(walker);
    let mut cyclist = base(7, AgentKind::Cyclist, road0.clone(), 40.0, 4.5, 10, 150);
    cyclist.labels = vec![(0.0, Straight, Some(0))];
    v.push(cyclist);
    let mut ego = base(
        9,
        AgentKind::Vehicle,
        line((0.0, 3.5), (ROAD, 3.5), 10.0),
        50.0,
        8.5,
        0,
        400,
    );
    ego.is_ego = true;
    ego.labels = vec![(0.0, Straight, Some(1))];
    v.push(ego);
    v
}

/// Tracks of the scripted agents over steps `0..steps` at `dt` (an agent's
/// track ends where its path ends or at its scripted end).
pub fn synthetic_tracks(steps: u64, dt: f64) -> Vec<Track> {
    let mut out = Vec::new();
    for sc in scripts() {
        let path = Polyline::new(sc.path.clone()).expect("scripted paths are valid");
        let (length, width) = sc.kind.default_size();
        let mut states = Vec::new();
        for step in sc.start..steps.min(sc.end) {
            let t = (step - sc.start) as f64 * dt;
            let stop_t = if sc.accel < 0.0 {
                sc.v0 / -sc.accel
            } else {
                f64::INFINITY
            };
            let tt = t.min(stop_t);
            let v = sc.v0 + sc.accel * tt;
            let s = sc.s0 + sc.v0 * tt + 0.5 * sc.accel * tt * tt;
            if s > path.length() {
                break;
            }
            let (p, h) = path.at(s);
            let (_, label, lane) = *sc
                .labels
                .iter()
                .rev()
                .find(|(from, _, _)| *from <= s)
                .unwrap_or(&sc.labels[0]);
            let label = if v < 0.1 { Maneuver::Stationary } else { label };
            let a = if t < stop_t { sc.accel } else { 0.0 };
            let valid = !sc.gap.is_some_and(|(g0, g1)| (g0..g1).contains(&step));
            let mut st = AgentState {
                id: AgentId(sc.id),
                kind: sc.kind,
                position: p,
                heading: h,
                velocity: unit(h) * v,
                acceleration: unit(h) * a,
                length,
                width,
                lane: lane.map(LaneId),
                valid,
                maneuver: label,
                is_ego: sc.is_ego,
            };
            if !valid {
                st = AgentState::invalid(st.id, st.kind);
            }
            states.push(st);
        }
        if !states.is_empty() {
            out.push(Track {
                id: AgentId(sc.id),
                kind: sc.kind,
                start_step: sc.start,
                states,
            });
        }
    }
    out
}

/// `n` scenes of `window` cut from the synthetic tracks (300 steps), cycling
/// through the windows the extractor finds and suffixing ids to keep them unique.
pub fn synthetic_scenes(n: usize, window: Window) -> Vec<Scene> {
    let map = Arc::new(synthetic_map());
    let tracks = synthetic_tracks(300, 0.1);
    let mut cfg = ExtractConfig::new(window);
    cfg.stride = 10;
    let base = extract_scenes("synthetic", &map, &tracks, 0.1, &cfg);
    assert!(
        !base.is_empty(),
        "the synthetic tracks hold at least one window"
    );
    (0..n)
        .map(|i| {
            let mut s = base[i % base.len()].clone();
            if i >= base.len() {
                s.id = format!("{}_{}", s.id, i / base.len());
            }
            s
        })
        .collect()
}
