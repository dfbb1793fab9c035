//! Demand, ego routes, suite overrides and the SUMO section resolve as the
//! files say. Expected numbers are computed from the loaded files.

use std::path::{Path, PathBuf};
use trafficloop_core::{AgentKind, LaneKind};
use trafficloop_scenarios::sumo::SumoNet;
use trafficloop_scenarios::{Backend, load_scenario, load_suite};

fn fixture(dir: &str, name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(dir)
        .join(name)
}

fn rate_of(sc: &trafficloop_scenarios::Scenario, entry: &str, kind: LaneKind) -> f64 {
    let group = sc.map.entries().iter().find(|e| e.name == entry).unwrap();
    sc.traffic
        .flows
        .iter()
        .filter(|f| group.lanes.contains(&f.lane) && sc.map.lane(f.lane).kind == kind)
        .map(|f| f.per_hour)
        .sum()
}

#[test]
fn flows_split_over_lanes_and_cyclists_use_bike_lanes() {
    let spec = load_scenario(&fixture("good", "bike_demand.toml")).unwrap();
    let sc = spec.instantiate(3).unwrap();
    let share = spec.demand.cyclist_share;
    let east = spec
        .demand
        .flows
        .iter()
        .find(|(e, _)| e == "east")
        .unwrap()
        .1;
    let west = spec.demand.default_per_hour;
    for (entry, total) in [("east", east), ("west", west)] {
        let vehicles = rate_of(&sc, entry, LaneKind::Vehicle);
        let bikes = rate_of(&sc, entry, LaneKind::Bike);
        assert!(
            (vehicles - total * (1.0 - share)).abs() < 1e-9,
            "{entry}: {vehicles}"
        );
        assert!((bikes - total * share).abs() < 1e-9, "{entry}: {bikes}");
    }
    for f in &sc.traffic.flows {
        let bike_lane = sc.map.lane(f.lane).kind == LaneKind::Bike;
        let only_cyclists = f.mix.weights == vec![(AgentKind::Cyclist, 1.0)];
        assert_eq!(bike_lane, only_cyclists, "lane {}", f.lane);
    }
    // Vehicle flows of one entry are split evenly over its lanes.
    let group = sc.map.entries().iter().find(|e| e.name == "west").unwrap();
    let rates: Vec<f64> = sc
        .traffic
        .flows
        .iter()
        .filter(|f| group.lanes.contains(&f.lane) && sc.map.lane(f.lane).kind == LaneKind::Vehicle)
        .map(|f| f.per_hour)
        .collect();
    assert_eq!(rates.len(), 2);
    assert!((rates[0] - rates[1]).abs() < 1e-12);
}

#[test]
fn without_bike_lanes_cyclists_join_the_vehicle_mix() {
    let spec = load_scenario(&fixture("good", "cyclists_without_bike_lanes.toml")).unwrap();
    let sc = spec.instantiate(0).unwrap();
    let share = spec.demand.cyclist_share;
    for f in &sc.traffic.flows {
        let total: f64 = f.mix.weights.iter().map(|(_, w)| w).sum();
        let cyclists: f64 = f
            .mix
            .weights
            .iter()
            .filter(|(k, _)| *k == AgentKind::Cyclist)
            .map(|(_, w)| w)
            .sum();
        assert!((cyclists / total - share).abs() < 1e-12);
        let bus = f
            .mix
            .weights
            .iter()
            .find(|(k, _)| *k == AgentKind::Bus)
            .unwrap()
            .1;
        let car = f
            .mix
            .weights
            .iter()
            .find(|(k, _)| *k == AgentKind::Vehicle)
            .unwrap()
            .1;
        assert!((car / bus - 3.0).abs() < 1e-9, "relative weights kept");
        assert!((f.per_hour - spec.demand.default_per_hour).abs() < 1e-9);
    }
}

#[test]
fn ego_routes_resolve_by_name_and_by_lane_ids() {
    let spec = load_scenario(&fixture("good", "ego_lanes.toml")).unwrap();
    let ego = spec.instantiate(0).unwrap().traffic.ego.unwrap();
    assert_eq!(
        ego.route.iter().map(|l| l.0).collect::<Vec<_>>(),
        vec![0, 2, 3]
    );
    assert_eq!(ego.start_s, 5.0);

    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let spec = load_scenario(&root.join("scenarios/intersection_signalised.toml")).unwrap();
    let sc = spec.instantiate(0).unwrap();
    let ego = sc.traffic.ego.unwrap();
    let west = sc.map.entries().iter().find(|e| e.name == "west").unwrap();
    let north = sc.exits.iter().find(|e| e.name == "north").unwrap();
    assert!(west.lanes.contains(&ego.route[0]));
    assert!(north.lanes.contains(ego.route.last().unwrap()));
    assert!(
        ego.route
            .iter()
            .any(|l| sc.map.lane(*l).turn == trafficloop_core::map::TurnKind::Left)
    );
    assert_eq!(
        ego.desired_speed,
        sc.map.lane(ego.route[0]).speed_limit,
        "defaults to the speed limit"
    );
}

#[test]
fn ego_route_with_a_gap_is_an_error() {
    let p = fixture("bad", "ego_bad_route.toml");
    let e = load_scenario(&p).unwrap_err();
    assert_eq!(e.field, "ego.route[1]", "{e}");
    assert!(
        e.to_string()
            .contains("neither a successor nor a neighbour"),
        "{e}"
    );
}

#[test]
fn suite_overrides_apply_to_every_scenario() {
    let suite = load_suite(&fixture("good", "suite_overrides.toml")).unwrap();
    assert_eq!(suite.scenarios.len(), 2);
    for s in &suite.scenarios {
        assert_eq!(s.seeds, vec![4, 7]);
        assert_eq!(s.duration_s, 25.0);
    }
    let names: Vec<String> = suite
        .runs()
        .iter()
        .map(|r| r.run_id().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "smoke_road__seed4",
            "smoke_road__seed7",
            "inline_merge__seed4",
            "inline_merge__seed7"
        ]
    );
    let merge = suite.runs()[2].instantiate().unwrap();
    assert_eq!(merge.seed, 4);
    assert_eq!(merge.map.name(), "merge");
}

#[test]
fn sumo_section_is_parsed_and_checked() {
    let spec = load_scenario(&fixture("good", "sumo_netgenerate.toml")).unwrap();
    let Backend::Sumo(s) = &spec.backend else {
        panic!("backend should be sumo")
    };
    let SumoNet::Generate(g) = &s.net else {
        panic!("net should be generated")
    };
    assert_eq!(g.grid_number, 3);
    assert_eq!(s.random_trips.as_ref().unwrap().period_s, 1.5);
    assert!(spec.map.is_none());
    // The SUMO backend builds network and demand; the scenario only carries
    // the settings, an empty map and no rapier flows.
    let sc = spec.instantiate(0).unwrap();
    assert!(matches!(sc.backend, Backend::Sumo(_)));
    assert!(sc.map.lanes().is_empty() && sc.traffic.flows.is_empty());
    assert!(sc.total_steps() > 0);

    let p = fixture("bad", "sumo_missing_net.toml");
    let e = load_scenario(&p).unwrap_err();
    assert_eq!(e.field, "sumo.net", "{e}");
    let text = std::fs::read_to_string(&p).unwrap();
    let line = text.lines().position(|l| l.starts_with("net =")).unwrap() + 1;
    assert_eq!(e.line, Some(line), "{e}");
    assert!(e.to_string().contains("does not exist"), "{e}");
}

#[test]
fn custom_map_loads_with_its_entries_exits_and_neighbours() {
    let spec = load_scenario(&fixture("good", "custom_ok.toml")).unwrap();
    let sc = spec.instantiate(0).unwrap();
    assert_eq!(sc.map.name(), "two_lane_custom");
    assert_eq!(sc.map.lanes().len(), 4);
    assert_eq!(
        sc.map.lane(trafficloop_core::LaneId(0)).right,
        Some(trafficloop_core::LaneId(1))
    );
    assert_eq!(
        sc.map.lane(trafficloop_core::LaneId(3)).predecessors,
        vec![trafficloop_core::LaneId(1)]
    );
    let total: f64 = sc.traffic.flows.iter().map(|f| f.per_hour).sum();
    assert!((total - spec.demand.default_per_hour).abs() < 1e-9);
    let ego = sc.traffic.ego.unwrap();
    assert_eq!(
        ego.route.len(),
        2,
        "straight on: one lane, then its successor"
    );
    assert!(trafficloop_core::map::validate::check(&sc.map).is_empty());
}

#[test]
fn a_sumocfg_brings_its_files_options_and_the_start_of_its_demand() {
    let dir = tempfile::tempdir().unwrap();
    let morning = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/sumo/morning");
    let cfg = morning.join("morning.sumocfg");
    let write = |extra: &str| {
        let p = dir.path().join("s.toml");
        std::fs::write(
            &p,
            format!(
                "name = \"m\"\nbackend = \"sumo\"\nduration_s = 30\n[sumo]\nsumocfg = \"{}\"\n{extra}",
                cfg.display()
            ),
        )
        .unwrap();
        p
    };
    let spec = load_scenario(&write("")).unwrap();
    let Backend::Sumo(s) = &spec.backend else {
        panic!("backend should be sumo")
    };
    assert_eq!(s.net, SumoNet::File(morning.join("morning.net.xml")));
    assert_eq!(s.routes, vec![morning.join("morning.rou.xml")]);
    let c = s.sumocfg.as_ref().unwrap();
    assert_eq!(c.additional, vec![morning.join("morning.add.xml")]);
    assert_eq!(
        (c.begin_s, c.end_s, c.step_length_s),
        (21600.0, Some(28800.0), Some(0.5))
    );
    assert_eq!(
        s.start_s, 25200.5,
        "the demand starts at 7:00:00.5, an hour after begin"
    );
    assert_eq!(
        c.options,
        vec![
            ("time-to-teleport".to_string(), "120".to_string()),
            ("lanechange.duration".to_string(), "0".to_string())
        ]
    );
    assert_eq!(c.left_out, vec!["tripinfo-output", "seed", "verbose"]);
    let e = load_scenario(&write("net = \"x.net.xml\"\n")).unwrap_err();
    assert_eq!(e.field, "sumo.net", "{e}");
    assert!(e.message.contains("the .sumocfg names the network"), "{e}");
    let e = load_scenario(&write("[sumo.random_trips]\nperiod_s = 2.0\n")).unwrap();
    let Backend::Sumo(s) = &e.backend else {
        panic!()
    };
    assert_eq!(s.start_s, 21600.0, "random trips depart from the begin");
}
