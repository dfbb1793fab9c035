use super::*;
use trafficloop_core::agent::{AgentId, AgentKind, Maneuver};
use trafficloop_core::geom::V2;
use trafficloop_core::map::{LaneSpec, MapSpec};

/// Two parallel 300 m lanes heading +x; lane 0 right (y = 0), lane 1 left (y = 3.5).
fn two_lane_road() -> Map {
    let lane = |y: f64, left, right| LaneSpec {
        left,
        right,
        ..LaneSpec::vehicle(vec![P2::new(0.0, y), P2::new(300.0, y)])
    };
    Map::build(MapSpec {
        name: "road".into(),
        lanes: vec![
            lane(0.0, Some(LaneId(1)), None),
            lane(3.5, None, Some(LaneId(0))),
        ],
        ..Default::default()
    })
    .unwrap()
}

fn car(id: u32, x: f64, y: f64, speed: f64, lane: u32) -> AgentState {
    AgentState {
        id: AgentId(id),
        kind: AgentKind::Vehicle,
        position: P2::new(x, y),
        heading: 0.0,
        velocity: V2::new(speed, 0.0),
        acceleration: V2::zeros(),
        length: 4.6,
        width: 1.9,
        lane: Some(LaneId(lane)),
        valid: true,
        maneuver: Maneuver::Straight,
        is_ego: id == 0,
    }
}

fn stand_still(agent: &AgentState) -> Forecast {
    Forecast::single(agent.id, vec![agent.position; 30])
}

#[test]
fn free_road_accelerates_towards_the_desired_speed() {
    let map = two_lane_road();
    let ego = car(0, 10.0, 0.0, 5.0, 0);
    let mut planner = EgoPlanner::new(PlannerConfig::default(), vec![LaneId(0)], 12.0);
    let plan = planner.plan(&map, &ego, &[], &[], 0.0);
    assert!(plan.command.acceleration > 0.0, "{plan:?}");
    assert_eq!(plan.conflict, 0.0);
    assert_eq!(plan.command.target_lane, None);
}

#[test]
fn blocked_lane_means_brake_or_change_lanes() {
    let map = two_lane_road();
    let ego = car(0, 10.0, 0.0, 12.0, 0);
    let blocker = car(1, 40.0, 0.0, 0.0, 0);
    let f = stand_still(&blocker);
    let others = [PredictedAgent {
        state: &blocker,
        forecast: Some(&f),
        age_steps: 0,
    }];
    let mut planner = EgoPlanner::new(PlannerConfig::default(), vec![LaneId(0)], 12.0);
    let plan = planner.plan(&map, &ego, &others, &[], 0.0);
    assert!(
        plan.command.target_lane == Some(LaneId(1)) || plan.command.acceleration < 0.0,
        "the ego must avoid the stopped car: {plan:?}"
    );
    // With the left lane also blocked only braking is left.
    let blocker2 = car(2, 38.0, 3.5, 0.0, 1);
    let f2 = stand_still(&blocker2);
    let others = [
        PredictedAgent {
            state: &blocker,
            forecast: Some(&f),
            age_steps: 0,
        },
        PredictedAgent {
            state: &blocker2,
            forecast: Some(&f2),
            age_steps: 0,
        },
    ];
    let plan = planner.plan(&map, &ego, &others, &[], 0.0);
    assert!(plan.command.acceleration < -1.0, "{plan:?}");
}

#[test]
fn footprint_distance_is_zero_on_overlap_and_exact_apart() {
    let d = footprint_distance(
        (P2::new(0.0, 0.0), 0.0),
        (4.0, 2.0),
        (P2::new(10.0, 0.0), 0.0),
        (4.0, 2.0),
    );
    assert!((d - 6.0).abs() < 1e-5, "{d}");
    let d = footprint_distance(
        (P2::new(0.0, 0.0), 0.0),
        (4.0, 2.0),
        (P2::new(1.0, 0.5), 1.0),
        (4.0, 2.0),
    );
    assert_eq!(d, 0.0);
}
