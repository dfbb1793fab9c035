//! Baseline predictors on hand-built scenes: constant velocity, sampled
//! constant velocity, lane following on a Y-junction, the oracle, the
//! stationary predictor, and the registry.

use std::sync::Arc;
use trafficloop_core::geom::{heading_of, unit};
use trafficloop_core::map::LaneSpec;
use trafficloop_core::{
    AgentId, AgentKind, AgentState, Forecast, ForecastError, ForecastRequest, Forecaster, LaneId,
    Map, MapSpec, P2, Polyline, Scene, Track, V2,
};
use trafficloop_predictor::KalmanConfig;
use trafficloop_predictor::baselines::{
    ConstantVelocity, CvSamples, LaneFollow, Oracle, Stationary,
};
use trafficloop_predictor::registry::{PredictorOptions, RegistryError, by_name, names};

const DT: f64 = 0.1;
const OBS: usize = 20;
const FUT: usize = 30;

fn lane(points: Vec<P2>, predecessors: Vec<u32>, successors: Vec<u32>) -> LaneSpec {
    LaneSpec {
        predecessors: predecessors.into_iter().map(LaneId).collect(),
        successors: successors.into_iter().map(LaneId).collect(),
        ..LaneSpec::vehicle(points)
    }
}

/// Centerline of a branch leaving (50, 0) eastwards: an arc of radius 40 m
/// turning `sign` * 30 degrees, then 40 m straight.
fn branch(sign: f64) -> Vec<P2> {
    let r = 40.0;
    let centre = P2::new(50.0, sign * r);
    let mut pts: Vec<P2> = (0..=12)
        .map(|i| {
            let a = 30f64.to_radians() * i as f64 / 12.0;
            centre + V2::new(a.sin(), -sign * a.cos()) * r
        })
        .collect();
    let end = *pts.last().unwrap();
    pts.push(end + unit(sign * 30f64.to_radians()) * 40.0);
    pts
}

/// A Y-junction: lane 0 from (0, 0) to (50, 0), splitting into lane 1
/// (bending left) and lane 2 (bending right).
fn y_junction() -> Arc<Map> {
    let spec = MapSpec {
        name: "y".into(),
        lanes: vec![
            lane(
                vec![P2::new(0.0, 0.0), P2::new(25.0, 0.0), P2::new(50.0, 0.0)],
                vec![],
                vec![1, 2],
            ),
            lane(branch(1.0), vec![0], vec![]),
            lane(branch(-1.0), vec![0], vec![]),
        ],
        ..MapSpec::default()
    };
    Arc::new(Map::build(spec).unwrap())
}

/// A track through `positions` (one per step), velocity and heading from differences.
fn track(id: u32, kind: AgentKind, positions: &[P2]) -> Track {
    let states = positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (a, b) = if i == 0 { (0, 1) } else { (i - 1, i) };
            let v = (positions[b] - positions[a]) / DT;
            let mut s = AgentState::invalid(AgentId(id), kind);
            s.position = *p;
            s.velocity = v;
            s.heading = if v.norm() > 1e-9 { heading_of(&v) } else { 0.0 };
            s.valid = true;
            s
        })
        .collect();
    Track {
        id: AgentId(id),
        kind,
        start_step: 100,
        states,
    }
}

fn scene(map: Arc<Map>, tracks: Vec<Track>) -> Scene {
    let ids: Vec<AgentId> = tracks.iter().map(|t| t.id).collect();
    Scene {
        id: "test".into(),
        map,
        dt: DT,
        obs_steps: OBS,
        fut_steps: FUT,
        tracks,
        focal: ids[0],
        scored: ids,
        ego: None,
    }
}

/// Positions at steps 0..OBS+FUT moving at `velocity`, present (step OBS-1) at `present`.
fn straight(present: P2, velocity: V2) -> Vec<P2> {
    (0..OBS + FUT)
        .map(|i| present + velocity * ((i as f64 - (OBS - 1) as f64) * DT))
        .collect()
}

fn run(
    f: &mut dyn Forecaster,
    scene: &Scene,
    targets: &[AgentId],
    horizon: usize,
    modes: usize,
) -> Vec<Forecast> {
    let visible = if f.needs_future() {
        scene.clone()
    } else {
        scene.without_future()
    };
    f.forecast(&ForecastRequest {
        scene: &visible,
        targets,
        horizon,
        modes,
    })
    .unwrap()
}

#[test]
fn cv_extrapolates_a_straight_constant_speed_track_exactly() {
    let v = V2::new(7.2, -9.6); // 12 m/s
    let pos = straight(P2::new(30.0, 20.0), v);
    let s = scene(y_junction(), vec![track(1, AgentKind::Vehicle, &pos)]);
    let out = run(&mut ConstantVelocity::default(), &s, &[AgentId(1)], FUT, 6);
    assert_eq!(out.len(), 1);
    let f = &out[0];
    assert_eq!(
        (f.agent, f.num_modes(), f.horizon(), f.probabilities.clone()),
        (AgentId(1), 1, FUT, vec![1.0])
    );
    for (t, p) in f.modes[0].iter().enumerate() {
        let err = (p - pos[OBS + t]).norm();
        assert!(err < 1e-3, "step {}: {err} m off", t + 1);
    }
}

#[test]
fn lane_follow_gives_one_mode_per_branch_along_each_centerline() {
    let map = y_junction();
    let pos = straight(P2::new(30.0, 0.0), V2::new(10.0, 0.0));
    let s = scene(map.clone(), vec![track(1, AgentKind::Vehicle, &pos)]);
    let out = run(
        &mut LaneFollow::new(KalmanConfig::default(), 6),
        &s,
        &[AgentId(1)],
        FUT,
        6,
    );
    let f = &out[0];
    assert_eq!(f.num_modes(), 2, "one mode per branch");
    assert_eq!(f.horizon(), FUT);
    // The agent drives straight at the split: no branch is favoured.
    assert!(
        (f.probabilities[0] - 0.5).abs() < 1e-9 && (f.probabilities[1] - 0.5).abs() < 1e-9,
        "{:?}",
        f.probabilities
    );
    let mut ends_left = Vec::new();
    for mode in &f.modes {
        let end = *mode.last().unwrap();
        let branch = if end.y > 0.0 { 1 } else { 2 };
        ends_left.push(branch == 1);
        // Constant speed: 30 steps of 1 m along the path from x = 30.
        let path = Polyline::new(
            [
                vec![P2::new(30.0, 0.0)],
                map.lane(LaneId(branch)).centerline.points().to_vec(),
            ]
            .concat(),
        )
        .unwrap();
        for (t, p) in mode.iter().enumerate() {
            let on = path.project(p);
            assert!(
                on.distance < 1e-4,
                "mode into lane {branch}, step {}: {} m off the centerline",
                t + 1,
                on.distance
            );
            assert!(
                (on.arc_length - (t + 1) as f64).abs() < 1e-3,
                "step {}: arc length {}",
                t + 1,
                on.arc_length
            );
        }
    }
    ends_left.sort();
    assert_eq!(ends_left, vec![false, true], "one mode into each branch");
}

#[test]
fn lane_follow_prefers_the_branch_the_agent_is_turning_into() {
    // On the stem at x = 47, already yawing left at 0.3 rad/s (a 33 m circle).
    let (r, speed, h0): (f64, f64, f64) = (100.0 / 3.0, 10.0, 0.1);
    let p0 = P2::new(47.0, 0.0);
    let centre = p0 + V2::new(-h0.sin(), h0.cos()) * r;
    let pos: Vec<P2> = (0..OBS + FUT)
        .map(|i| {
            let h = h0 + speed / r * (i as f64 - (OBS - 1) as f64) * DT;
            centre + V2::new(h.sin(), -h.cos()) * r
        })
        .collect();
    let s = scene(y_junction(), vec![track(1, AgentKind::Vehicle, &pos)]);
    let f = &run(
        &mut LaneFollow::new(KalmanConfig::default(), 6),
        &s,
        &[AgentId(1)],
        FUT,
        6,
    )[0];
    assert_eq!(f.num_modes(), 2);
    let left = f
        .modes
        .iter()
        .position(|m| m.last().unwrap().y > 0.0)
        .unwrap();
    assert_eq!(left, 0, "the more probable mode comes first and turns left");
    assert!(f.probabilities[left] > 0.7, "{:?}", f.probabilities);
}

#[test]
fn lane_follow_decays_a_lateral_offset_and_caps_the_modes() {
    let pos = straight(P2::new(20.0, 1.0), V2::new(10.0, 0.0));
    let s = scene(y_junction(), vec![track(1, AgentKind::Vehicle, &pos)]);
    let f = &run(
        &mut LaneFollow::new(KalmanConfig::default(), 6),
        &s,
        &[AgentId(1)],
        FUT,
        1,
    )[0];
    assert_eq!((f.num_modes(), f.probabilities.clone()), (1, vec![1.0]));
    let first = f.modes[0][0].y;
    let mid = f.modes[0][9].y; // 1 s ahead, still on the stem
    assert!(first > 0.9 && first < 1.0, "offset after one step {first}");
    assert!(
        mid < 0.6 && mid > 0.4,
        "offset after 1 s {mid} (1.5 s time constant: 0.51)"
    );
}

#[test]
fn lane_follow_falls_back_to_cv_without_a_lane() {
    // A pedestrian (no sidewalks on this map) and a car driving against the lane.
    let ped = straight(P2::new(20.0, 10.0), V2::new(1.0, 1.0));
    let wrong_way = straight(P2::new(20.0, 0.0), V2::new(-10.0, 0.0));
    let s = scene(
        y_junction(),
        vec![
            track(1, AgentKind::Pedestrian, &ped),
            track(2, AgentKind::Vehicle, &wrong_way),
        ],
    );
    let ids = [AgentId(1), AgentId(2)];
    let lf = run(
        &mut LaneFollow::new(KalmanConfig::default(), 6),
        &s,
        &ids,
        FUT,
        6,
    );
    let cv = run(&mut ConstantVelocity::default(), &s, &ids, FUT, 6);
    assert_eq!(lf, cv);
}

#[test]
fn cv_samples_spread_deterministically_around_cv() {
    let pos = straight(P2::new(10.0, 0.0), V2::new(10.0, 0.0));
    let s = scene(y_junction(), vec![track(1, AgentKind::Vehicle, &pos)]);
    let mut f = CvSamples::new(KalmanConfig::default(), 6);
    let a = run(&mut f, &s, &[AgentId(1)], FUT, 6);
    assert_eq!(a, run(&mut f, &s, &[AgentId(1)], FUT, 6), "deterministic");
    let cv = run(&mut ConstantVelocity::default(), &s, &[AgentId(1)], FUT, 6);
    let a = &a[0];
    assert_eq!(a.num_modes(), 6);
    assert_eq!(
        a.modes[0], cv[0].modes[0],
        "mode 0 is plain constant velocity"
    );
    assert!(
        a.probabilities[1..].iter().all(|p| *p < a.probabilities[0]),
        "{:?}",
        a.probabilities
    );
    let ends: Vec<P2> = a.modes.iter().map(|m| *m.last().unwrap()).collect();
    for i in 0..6 {
        for j in i + 1..6 {
            assert!(
                (ends[i] - ends[j]).norm() > 1.0,
                "modes {i} and {j} end at the same place"
            );
        }
    }
    // Left and right heading offsets come in mirror pairs about the x axis.
    let mut ys: Vec<f64> = ends.iter().map(|e| e.y).collect();
    ys.sort_by(f64::total_cmp);
    for (lo, hi) in ys.iter().zip(ys.iter().rev()) {
        assert!((lo + hi).abs() < 1e-3, "{ys:?}");
    }
}

#[test]
fn oracle_returns_the_future_and_holds_where_it_is_partial() {
    let pos: Vec<P2> = (0..OBS + FUT)
        .map(|i| P2::new(i as f64, (i as f64 * 0.3).sin() * 4.0))
        .collect();
    let mut partial = track(2, AgentKind::Cyclist, &pos);
    for st in &mut partial.states[OBS + 12..] {
        st.valid = false;
    }
    let s = scene(
        y_junction(),
        vec![track(1, AgentKind::Vehicle, &pos), partial],
    );
    let mut oracle = Oracle;
    assert!(oracle.needs_future());
    let out = run(&mut oracle, &s, &[AgentId(1), AgentId(2)], FUT, 6);
    assert_eq!(out[0].modes, vec![pos[OBS..].to_vec()]);
    let held: Vec<P2> = (0..FUT).map(|t| pos[OBS + t.min(11)]).collect();
    assert_eq!(out[1].modes, vec![held]);
    assert_eq!(out[1].probabilities, vec![1.0]);
}

#[test]
fn stationary_holds_the_last_observed_position() {
    let pos = straight(P2::new(10.0, 3.0), V2::new(10.0, 0.0));
    let s = scene(y_junction(), vec![track(1, AgentKind::Vehicle, &pos)]);
    let f = &run(&mut Stationary, &s, &[AgentId(1)], 17, 6)[0];
    assert_eq!(f.modes, vec![vec![P2::new(10.0, 3.0); 17]]);
}

#[test]
fn every_predictor_honours_horizon_modes_order_and_probabilities() {
    let map = y_junction();
    let tracks = vec![
        track(
            4,
            AgentKind::Vehicle,
            &straight(P2::new(30.0, 0.0), V2::new(10.0, 0.0)),
        ),
        track(
            2,
            AgentKind::Pedestrian,
            &straight(P2::new(5.0, 8.0), V2::new(0.0, 1.2)),
        ),
        track(
            9,
            AgentKind::Cyclist,
            &straight(P2::new(40.0, -0.5), V2::new(0.1, 0.0)),
        ),
        track(
            3,
            AgentKind::Bus,
            &straight(P2::new(48.0, 0.2), V2::new(0.0, 0.0)),
        ),
    ];
    let s = scene(map, tracks);
    let targets = [AgentId(9), AgentId(4), AgentId(3), AgentId(2)];
    // Learned predictors need a checkpoint; their own tests cover them.
    for name in names().iter().filter(|n| **n != "dfrnn") {
        for (horizon, modes) in [(FUT, 6), (7, 2), (45, 1)] {
            let mut f = by_name(name, &PredictorOptions::default()).unwrap();
            assert_eq!(f.name(), *name);
            let out = run(f.as_mut(), &s, &targets, horizon, modes);
            assert_eq!(
                out.iter().map(|f| f.agent).collect::<Vec<_>>(),
                targets,
                "{name}: order of targets"
            );
            for fc in &out {
                let ctx = format!("{name}, agent {}, horizon {horizon}, K {modes}", fc.agent);
                assert!(
                    fc.num_modes() >= 1 && fc.num_modes() <= modes,
                    "{ctx}: {} modes",
                    fc.num_modes()
                );
                assert_eq!(fc.probabilities.len(), fc.num_modes(), "{ctx}");
                assert!(
                    fc.modes.iter().all(|m| m.len() == horizon),
                    "{ctx}: horizon"
                );
                let sum: f64 = fc.probabilities.iter().sum();
                assert!(
                    (sum - 1.0).abs() < 1e-9,
                    "{ctx}: probabilities sum to {sum}"
                );
                assert!(
                    fc.probabilities.iter().all(|p| *p > 0.0 && *p <= 1.0),
                    "{ctx}"
                );
                assert!(
                    fc.modes
                        .iter()
                        .flatten()
                        .all(|p| p.x.is_finite() && p.y.is_finite()),
                    "{ctx}"
                );
            }
        }
    }
}

#[test]
fn bad_requests_are_clear_errors() {
    let s = scene(
        y_junction(),
        vec![track(
            1,
            AgentKind::Vehicle,
            &straight(P2::new(0.0, 0.0), V2::new(1.0, 0.0)),
        )],
    );
    for name in names().iter().filter(|n| **n != "dfrnn") {
        let mut f = by_name(name, &PredictorOptions::default()).unwrap();
        let err = f
            .forecast(&ForecastRequest {
                scene: &s,
                targets: &[AgentId(77)],
                horizon: 30,
                modes: 6,
            })
            .unwrap_err();
        assert!(
            matches!(&err, ForecastError::BadInput(m) if m.contains("agent 77")),
            "{name}: {err}"
        );
        let err = f
            .forecast(&ForecastRequest {
                scene: &s,
                targets: &[AgentId(1)],
                horizon: 0,
                modes: 6,
            })
            .unwrap_err();
        assert!(err.to_string().contains("horizon"), "{name}: {err}");
    }
}

#[test]
fn registry_rejects_unknown_names_listing_the_known_ones() {
    let err = match by_name("kalman-magic", &PredictorOptions::default()) {
        Err(e) => e,
        Ok(_) => panic!("an unknown name gave a predictor"),
    };
    assert!(matches!(err, RegistryError::Unknown(_)));
    let msg = err.to_string();
    assert!(msg.contains("kalman-magic"), "{msg}");
    for name in ["cv", "cv-samples", "lane-follow", "oracle", "stationary"] {
        assert!(names().contains(&name), "{name} is not registered");
        assert!(msg.contains(name), "the error does not list {name}: {msg}");
    }
    let zero = PredictorOptions {
        modes: 0,
        ..PredictorOptions::default()
    };
    assert!(matches!(
        by_name("lane-follow", &zero),
        Err(RegistryError::Build { name, .. }) if name == "lane-follow"
    ));
}
