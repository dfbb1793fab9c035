//! Property tests: every generator, over many parameter values and seeds,
//! yields a map with zero `validate::check` issues (joints < 1 cm and < 5°,
//! reachability from entries and to exits, drivable area covering each
//! lane's full width, realistic widths and speeds), plus generator-specific
//! structure (arm counts, conflicts, signals bound to lanes, neighbours).

use proptest::prelude::*;
use trafficloop_core::map::{SignalState, TurnKind, validate};
use trafficloop_core::{LaneKind, Map};
use trafficloop_scenarios::generators::junction::{IntersectionParams, TJunctionParams};
use trafficloop_scenarios::generators::road::{RoadParams, SCurveParams};
use trafficloop_scenarios::generators::roundabout::RoundaboutParams;
use trafficloop_scenarios::generators::taper::{LaneDropParams, MergeParams, Side};
use trafficloop_scenarios::generators::town::{SignalPattern, TownGridParams};
use trafficloop_scenarios::generators::{GeneratedMap, MapParams};

/// Builds the map and checks what every generator guarantees.
fn build_checked(params: MapParams, seed: u64) -> (Map, GeneratedMap) {
    let generated = params
        .generate(seed)
        .unwrap_or_else(|e| panic!("{}: {e:?}", params.generator()));
    let again = params.generate(seed).unwrap();
    assert_eq!(
        format!("{:?}", generated.spec),
        format!("{:?}", again.spec),
        "same seed, same map"
    );
    let map = Map::build(generated.spec.clone()).unwrap();
    let issues = validate::check(&map);
    assert!(
        issues.is_empty(),
        "{} seed {seed}: {:?}",
        params.generator(),
        &issues[..issues.len().min(5)]
    );
    for l in map.lanes() {
        if l.kind == LaneKind::Vehicle && !l.is_intersection {
            assert!(
                (3.0..=3.7).contains(&l.width),
                "lane {} width {}",
                l.id,
                l.width
            );
        }
        if let Some(r) = l.right {
            assert_eq!(map.lane(r).left, Some(l.id), "neighbours must be mutual");
        }
        if let Some(left) = l.left {
            assert_eq!(
                map.lane(left).right,
                Some(l.id),
                "neighbours must be mutual"
            );
        }
    }
    assert!(!map.entries().is_empty() && !generated.exits.is_empty());
    for g in map.entries() {
        for l in &g.lanes {
            assert!(
                map.lane(*l).predecessors.is_empty(),
                "entry lane {l} of `{}` has predecessors",
                g.name
            );
        }
    }
    for g in &generated.exits {
        for l in &g.lanes {
            assert!(
                map.lane(*l).successors.is_empty(),
                "exit lane {l} of `{}` has successors",
                g.name
            );
        }
    }
    (map, generated)
}

fn count_conflicts(map: &Map, merge: bool) -> usize {
    map.lanes()
        .iter()
        .flat_map(|l| l.conflicts.iter())
        .filter(|c| c.merge == merge)
        .count()
}

/// Every entry group can reach some exit group through the lane graph.
fn entries_reach_exits(map: &Map, g: &GeneratedMap) {
    for e in map.entries() {
        let from = e
            .lanes
            .iter()
            .copied()
            .find(|l| map.lane(*l).kind == LaneKind::Vehicle)
            .unwrap();
        let ok = g
            .exits
            .iter()
            .flat_map(|x| x.lanes.iter())
            .any(|x| map.route(from, *x).is_ok());
        assert!(ok, "entry `{}` reaches no exit", e.name);
    }
}

/// Signal heads sit on lanes ending at a stop line, every controller cycles
/// green -> amber -> red for each group it uses.
fn signals_bound(map: &Map) {
    for h in map.signal_heads() {
        assert!(h.lane.index() < map.lanes().len());
        assert!(
            map.stop_lines().iter().any(|s| s.lane == h.lane),
            "head on lane {} without a stop line",
            h.lane
        );
        let c = &map.signal_controllers()[h.controller];
        let states: Vec<SignalState> = c.phases.iter().map(|p| p.states[h.group]).collect();
        assert!(states.contains(&SignalState::Green) && states.contains(&SignalState::Amber));
        assert!(states.contains(&SignalState::Red));
    }
    for c in map.signal_controllers() {
        // Never two crossing axes green at once.
        for p in &c.phases {
            let green: Vec<usize> = (0..p.states.len())
                .filter(|g| p.states[*g] == SignalState::Green)
                .collect();
            assert!(
                green.len() <= 1,
                "phase with several green groups: {green:?}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn road(length in 100.0..2000.0f64, lanes in 1usize..=4, two_way: bool, w in 3.0..3.7f64,
            speed in 8.0..36.0f64, curve in -1.0..1.0f64, bike: bool, walk: bool, seed: u64) {
        let max_deg = (length / 40.0).to_degrees().min(270.0);
        let p = RoadParams { length, lanes, two_way, lane_width: w, speed, curve_deg: curve * max_deg * 0.99,
                             bike_lanes: bike, sidewalks: walk };
        let (map, _) = build_checked(MapParams::Road(p), seed);
        let vehicle = map.lanes().iter().filter(|l| l.kind == LaneKind::Vehicle).count();
        prop_assert_eq!(vehicle, lanes * if two_way { 2 } else { 1 });
        if lanes > 1 {
            for l in map.lanes().iter().filter(|l| l.kind == LaneKind::Vehicle) {
                prop_assert!(l.left.is_some() || l.right.is_some(), "lane {} has no neighbour", l.id);
            }
        }
        prop_assert_eq!(map.lanes().iter().filter(|l| l.kind == LaneKind::Bike).count(),
                        if bike { if two_way { 2 } else { 1 } } else { 0 });
    }

    #[test]
    fn s_curve(lead in 20.0..300.0f64, radius in 40.0..400.0f64, angle in 10.0..120.0f64, lanes in 1usize..=3,
               two_way: bool, seed: u64) {
        let p = SCurveParams { lead_length: lead, radius, angle_deg: angle, lanes, two_way, ..Default::default() };
        let (map, _) = build_checked(MapParams::SCurve(p), seed);
        for l in map.lanes().iter().filter(|l| l.kind == LaneKind::Vehicle) {
            // The two bends cancel: each lane leaves with the heading it entered.
            let d = trafficloop_core::geom::wrap_angle(l.centerline.end_heading() - l.centerline.start_heading());
            prop_assert!(d.abs().to_degrees() < 1.0);
        }
    }

    #[test]
    fn merge(lanes in 1usize..=4, up in 100.0..600.0f64, ramp in 60.0..400.0f64, angle in 5.0..30.0f64,
             accel in 80.0..400.0f64, taper in 40.0..200.0f64, seed: u64) {
        let p = MergeParams { lanes, upstream_length: up, ramp_length: ramp, ramp_angle_deg: angle,
                              accel_length: accel, taper_length: taper, ..Default::default() };
        let (map, g) = build_checked(MapParams::Merge(p), seed);
        let names: Vec<&str> = map.entries().iter().map(|e| e.name.as_str()).collect();
        prop_assert_eq!(names, vec!["main", "ramp"]);
        prop_assert!(count_conflicts(&map, true) >= 2, "the taper and the main lane must merge");
        entries_reach_exits(&map, &g);
    }

    #[test]
    fn lane_drop(lanes in 2usize..=5, left: bool, up in 100.0..800.0f64, taper in 40.0..300.0f64, seed: u64) {
        let side = if left { Side::Left } else { Side::Right };
        let p = LaneDropParams { lanes, side, upstream_length: up, taper_length: taper, ..Default::default() };
        let (map, g) = build_checked(MapParams::LaneDrop(p), seed);
        prop_assert_eq!(map.entries()[0].lanes.len(), lanes);
        prop_assert_eq!(g.exits[0].lanes.len(), lanes - 1);
        prop_assert!(count_conflicts(&map, true) >= 2);
        entries_reach_exits(&map, &g);
    }

    #[test]
    fn intersection(arm in 60.0..250.0f64, ew in 1usize..=3, ns in 1usize..=3, signalised: bool, turn_lanes: bool,
                    crosswalks: bool, sidewalks: bool, bike: bool, w in 3.0..3.7f64, seed: u64) {
        let p = IntersectionParams { arm_length: arm, lanes_ew: ew, lanes_ns: ns, signalised, turn_lanes, crosswalks,
                                     sidewalks, bike_lanes: bike, lane_width: w, ..Default::default() };
        let (map, g) = build_checked(MapParams::Intersection(p), seed);
        let mut names: Vec<&str> = map.entries().iter().map(|e| e.name.as_str()).collect();
        names.sort();
        prop_assert_eq!(names, vec!["east", "north", "south", "west"]);
        prop_assert!(count_conflicts(&map, false) > 0, "crossing junction lanes must conflict");
        let turns = |t: TurnKind| map.lanes().iter().filter(|l| l.is_intersection && l.turn == t).count();
        prop_assert_eq!(turns(TurnKind::Left), 4);
        prop_assert_eq!(turns(TurnKind::Right), 4);
        let approaches = 2 * (ew + ns) + if turn_lanes { 4 } else { 0 };
        prop_assert_eq!(map.stop_lines().len(), approaches);
        if signalised {
            prop_assert_eq!(map.signal_heads().len(), approaches);
            prop_assert_eq!(map.signal_controllers().len(), 1);
            signals_bound(&map);
        } else {
            prop_assert!(map.signal_heads().is_empty());
        }
        prop_assert_eq!(map.crosswalks().len(), if crosswalks { 4 } else { 0 });
        for c in map.crosswalks() {
            prop_assert!(!c.crossing_lanes.is_empty(), "a crosswalk crosses turning traffic");
            prop_assert_eq!(map.lane(c.lane.unwrap()).kind, LaneKind::Sidewalk);
        }
        prop_assert_eq!(map.spec().junction_areas.len(), 1);
        entries_reach_exits(&map, &g);
    }

    #[test]
    fn t_junction(arm in 60.0..250.0f64, main in 1usize..=3, stem in 1usize..=2, angle in 60.0..120.0f64,
                  signalised: bool, turn_lanes: bool, crosswalks: bool, seed: u64) {
        let p = TJunctionParams { arm_length: arm, main_lanes: main, stem_lanes: stem, stem_angle_deg: angle,
                                  signalised, turn_lanes, crosswalks, ..Default::default() };
        let (map, g) = build_checked(MapParams::TJunction(p), seed);
        prop_assert_eq!(map.entries().len(), 3);
        prop_assert!(count_conflicts(&map, false) > 0);
        if signalised {
            signals_bound(&map);
            prop_assert_eq!(map.signal_heads().len(), map.stop_lines().len());
        }
        // Every arm reaches both other arms.
        for e in map.entries() {
            for x in g.exits.iter().filter(|x| x.name != e.name) {
                let ok = e.lanes.iter().any(|a| x.lanes.iter().any(|b| map.route(*a, *b).is_ok()));
                prop_assert!(ok, "{} cannot reach {}", e.name, x.name);
            }
        }
    }

    #[test]
    fn roundabout(arms in 3usize..=5, radius in 12.0..40.0f64, arm in 40.0..300.0f64, jitter in 0.0..15.0f64,
                  sidewalks: bool, seed: u64) {
        let p = RoundaboutParams { arms, radius, arm_length: arm, jitter_deg: jitter, sidewalks, ..Default::default() };
        let (map, g) = build_checked(MapParams::Roundabout(p), seed);
        prop_assert_eq!(map.entries().len(), arms);
        prop_assert_eq!(g.exits.len(), arms);
        prop_assert!(count_conflicts(&map, true) >= 2 * arms, "each entry merges into the ring");
        for e in map.entries() {
            for x in &g.exits {
                prop_assert!(map.route(e.lanes[0], x.lanes[0]).is_ok(), "{} cannot reach {}", e.name, x.name);
            }
        }
    }

    #[test]
    fn town_grid(rows in 1usize..=3, cols in 1usize..=3, block in 120.0..300.0f64, lanes in 1usize..=2,
                 pattern in 0u8..3, turn_lanes: bool, crosswalks: bool, seed: u64) {
        let signals_at = [SignalPattern::All, SignalPattern::None, SignalPattern::Alternate][pattern as usize];
        let p = TownGridParams { rows, cols, block_length: block, lanes, signals_at, turn_lanes, crosswalks,
                                 ..Default::default() };
        let (map, g) = build_checked(MapParams::TownGrid(p), seed);
        prop_assert_eq!(map.entries().len(), 2 * (rows + cols));
        let signalised = (0..rows * cols)
            .filter(|k| match signals_at {
                SignalPattern::All => true,
                SignalPattern::None => false,
                SignalPattern::Alternate => (k / cols + k % cols) % 2 == 0,
            })
            .count();
        prop_assert_eq!(map.signal_controllers().len(), signalised);
        prop_assert_eq!(map.spec().junction_areas.len(), rows * cols);
        signals_bound(&map);
        prop_assert!(count_conflicts(&map, false) > 0);
        entries_reach_exits(&map, &g);
    }
}

#[test]
fn too_short_blocks_are_a_parameter_error_not_a_panic() {
    let p = TownGridParams {
        block_length: 80.0,
        lanes: 2,
        turn_lanes: true,
        bike_lanes: true,
        ..Default::default()
    };
    let e = MapParams::TownGrid(p).generate(0).unwrap_err();
    assert_eq!(e.field, "block_length");
    assert!(e.message.contains("longer"), "{}", e.message);
}
