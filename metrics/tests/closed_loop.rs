//! Closed-loop metrics on a scripted run whose answers follow from
//! kinematics: an ego closing on a slower leader at 5 m/s until it rear-ends
//! it, a background rear-end, an off-road background car and a pedestrian.

use std::sync::Arc;
use trafficloop_core::map::LaneSpec;
use trafficloop_core::{
    AgentId, AgentKind, AgentState, LaneId, LaneKind, Map, MapSpec, P2, SimEvent, V2,
};
use trafficloop_metrics::MetricsError;
use trafficloop_metrics::closed_loop::{
    ClosedLoopConfig, ClosedLoopRecorder, ClosedLoopStats, CollisionType,
};

/// Two parallel 200 m lanes along +x: lane 0 at y = 0, lane 1 (its left
/// neighbour) at y = 3.5, both 3.5 m wide.
fn two_lane_map() -> Arc<Map> {
    let lane = |y: f64, left: Option<LaneId>, right: Option<LaneId>| LaneSpec {
        centerline: vec![P2::new(0.0, y), P2::new(200.0, y)],
        width: 3.5,
        speed_limit: 13.9,
        kind: LaneKind::Vehicle,
        is_intersection: false,
        predecessors: vec![],
        successors: vec![],
        left,
        right,
    };
    let spec = MapSpec {
        name: "two_lane".into(),
        lanes: vec![
            lane(0.0, Some(LaneId(1)), None),
            lane(3.5, None, Some(LaneId(0))),
        ],
        ..Default::default()
    };
    Arc::new(Map::build(spec).unwrap())
}

fn agent(id: u32, kind: AgentKind, x: f64, y: f64, speed: f64) -> AgentState {
    let mut s = AgentState::invalid(AgentId(id), kind);
    s.valid = true;
    s.position = P2::new(x, y);
    s.velocity = V2::new(speed, 0.0);
    s
}

/// States at `step`: ego 1 at 10 m/s from x = 10, leader 2 at 5 m/s from
/// x = 40, background cars 3 and 4 on lane 1, car 5 off the road,
/// pedestrian 6 on the verge. At step 30 the ego's acceleration spikes.
fn agents_at(step: u64) -> Vec<AgentState> {
    let s = step as f64;
    let mut ego = agent(1, AgentKind::Vehicle, 10.0 + s, 0.0, 10.0);
    ego.is_ego = true;
    if step == 30 {
        ego.acceleration = V2::new(5.0, 0.0);
    }
    vec![
        ego,
        agent(2, AgentKind::Vehicle, 40.0 + 0.5 * s, 0.0, 5.0),
        agent(3, AgentKind::Vehicle, 100.0 + 0.2 * s, 3.5, 2.0),
        agent(4, AgentKind::Bus, 110.3 + 0.1 * s, 3.5, 1.0),
        agent(5, AgentKind::Vehicle, 50.0, 20.0, 0.0),
        agent(6, AgentKind::Pedestrian, 30.0, -10.0, 0.0),
    ]
}

fn events_at(step: u64) -> Vec<SimEvent> {
    let collision = |a: u32, b: u32, kinds| SimEvent::Collision {
        step,
        a: AgentId(a),
        b: AgentId(b),
        kinds,
        relative_speed: 1.0,
    };
    match step {
        0 => vec![SimEvent::OffRoad {
            step,
            agent: AgentId(5),
        }],
        20 => vec![collision(4, 3, (AgentKind::Bus, AgentKind::Vehicle))],
        // 30 m apart, 4.6 m cars, closing at 0.5 m/step: contact at step 51.
        51 => vec![collision(2, 1, (AgentKind::Vehicle, AgentKind::Vehicle))],
        _ => vec![],
    }
}

fn run(
    steps: std::ops::RangeInclusive<u64>,
) -> (
    ClosedLoopStats,
    Vec<trafficloop_metrics::closed_loop::CollisionRecord>,
) {
    let mut rec = ClosedLoopRecorder::new(
        two_lane_map(),
        Some(&[LaneId(0)]),
        ClosedLoopConfig::default(),
    )
    .unwrap();
    for step in steps {
        rec.observe(step, &agents_at(step), &events_at(step))
            .unwrap();
    }
    let collisions = rec.collisions().to_vec();
    (rec.finish(), collisions)
}

#[test]
fn scripted_run_gives_the_kinematic_answers() {
    let (stats, collisions) = run(0..=55);
    let (ego, traffic) = stats.summary();
    assert_eq!(ego.episodes, 1);
    assert_eq!(ego.ego_steps, 56);
    assert!((ego.distance_km - 0.055).abs() < 1e-12);
    assert_eq!((ego.collisions, ego.at_fault_collisions), (1, 1));
    assert_eq!(ego.collisions_by_partner.get("vehicle"), Some(&1));
    assert_eq!(ego.collisions_by_type.get("rear_end"), Some(&1));
    assert!((ego.collision_rate_per_km.unwrap() - 1.0 / 0.055).abs() < 1e-9);
    // TTC = gap / 5 m/s with gap = 25.4 - 0.5 step: below 0.95 s from step 42.
    assert_eq!(ego.ttc_violations, 55 - 42 + 1);
    assert_eq!(
        ego.min_ttc_s,
        Some(0.0),
        "overlapping boxes after the contact"
    );
    assert!((ego.progress_m.unwrap() - 55.0).abs() < 1e-6);
    assert!((ego.route_completion.unwrap() - 55.0 / 190.0).abs() < 1e-6);
    assert_eq!(ego.offroad_rate, Some(0.0));
    // The acceleration spike: a_lon out of range at 30, jerk +-50 at 30 and 31.
    assert_eq!(
        (
            ego.lon_accel_violations,
            ego.lon_jerk_violations,
            ego.lat_accel_violations
        ),
        (1, 2, 0)
    );
    assert!((ego.max_abs_lon_jerk - 50.0).abs() < 1e-9);
    assert!((ego.comfortable_rate.unwrap() - 53.0 / 55.0).abs() < 1e-12);

    assert_eq!(traffic.background_collisions, 1);
    assert_eq!(traffic.collisions_by_kinds.get("bus-vehicle"), Some(&1));
    assert_eq!(traffic.agent_steps, 5 * 56);
    assert_eq!(
        traffic.offroad_agent_steps, 56,
        "car 5 only; the pedestrian is not scored"
    );
    let bg = collisions.iter().find(|c| c.step == 20).unwrap();
    assert_eq!(
        (bg.collision_type, bg.at_fault),
        (CollisionType::RearEnd, Some(AgentId(3)))
    );
    assert_eq!(stats.traffic.offroad_events, 1);
}

#[test]
fn merged_runs_are_order_independent_and_serialise_with_design_names() {
    let (a, _) = run(0..=25);
    let (b, _) = run(0..=55);
    let mut ab = a.clone();
    ab.merge(&b);
    let mut ba = b.clone();
    ba.merge(&a);
    assert_eq!(ab, ba);
    assert_eq!(ab.ego.episodes, 2);
    let (ego, traffic) = ab.summary();
    let ego = serde_json::to_value(ego).unwrap();
    for key in [
        "collisions",
        "collision_rate_per_km",
        "offroad_rate",
        "progress_m",
        "ttc_violations",
        "at_fault_collisions",
    ] {
        assert!(ego.get(key).is_some(), "closed_loop lacks `{key}`");
    }
    assert!((ego["progress_m"].as_f64().unwrap() - (25.0 + 55.0) / 2.0).abs() < 1e-6);
    let traffic = serde_json::to_value(traffic).unwrap();
    assert_eq!(traffic["background_collisions"], 2);
    assert_eq!(traffic["offroad_agent_steps"], 26 + 56);
    let back: ClosedLoopStats = serde_json::from_str(&serde_json::to_string(&ab).unwrap()).unwrap();
    assert_eq!(back, ab);
}

#[test]
fn bad_states_and_step_order_are_errors() {
    let mut rec =
        ClosedLoopRecorder::new(two_lane_map(), None, ClosedLoopConfig::default()).unwrap();
    let mut agents = agents_at(0);
    agents[1].velocity.x = f64::NAN;
    let err = rec.observe(3, &agents, &[]).unwrap_err();
    assert_eq!(
        err,
        MetricsError::NonFinite {
            agent: AgentId(2),
            what: "velocity".into(),
            step: 3
        }
    );
    rec.observe(4, &agents_at(4), &[]).unwrap();
    assert_eq!(
        rec.observe(4, &agents_at(4), &[]).unwrap_err(),
        MetricsError::StepOrder {
            step: 4,
            previous: 4
        }
    );
    let bad_route = ClosedLoopRecorder::new(
        two_lane_map(),
        Some(&[LaneId(0), LaneId(7)]),
        ClosedLoopConfig::default(),
    );
    assert!(matches!(
        bad_route,
        Err(MetricsError::Route { index: 1, .. })
    ));
    let cfg = ClosedLoopConfig {
        ttc_threshold_s: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        ClosedLoopRecorder::new(two_lane_map(), None, cfg),
        Err(MetricsError::Config {
            field: "ttc_threshold_s",
            ..
        })
    ));
}
