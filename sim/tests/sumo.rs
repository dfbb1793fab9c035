//! SUMO backend against SUMO itself: our tracks equal the `sumo` binary's
//! `--fcd-output` for the same run, our parsed map equals what libsumo
//! reports, signals follow the parsed programs, runs are deterministic, the
//! ego obeys commands, and a missing venv gives the one clear message.
//! Needs the project's `.venv` (`scripts/bootstrap`); without it every test
//! fails with that message.
#![cfg(feature = "sumo")]

use pyo3::prelude::*;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Mutex, MutexGuard};
use trafficloop_core::{AgentKind, AgentState, SimEvent, Simulator};
use trafficloop_sim::sumo::{NetGenerate, NetKind, RandomTrips, SumoConfig, SumoSim};

/// libsumo holds one simulation per process: the tests take turns.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn grid(dir: &Path, sidewalks: bool) -> SumoConfig {
    let net = NetGenerate {
        kind: NetKind::Grid,
        number: 3,
        length: 120.0,
        lanes: 2,
        traffic_lights: true,
        speed: 13.9,
        sidewalks,
    };
    let trips = RandomTrips {
        period_s: 1.5,
        fringe_factor: 5.0,
        min_distance: 150.0,
        begin_s: 0.0,
        end_s: 120.0,
        pedestrian_period_s: sidewalks.then_some(4.0),
    };
    SumoConfig {
        vtypes: None,
        work_dir: Some(dir.to_path_buf()),
        ..SumoConfig::generated(net, trips)
    }
}

fn new_sim(config: SumoConfig, seed: u64) -> SumoSim {
    SumoSim::new(config, seed).unwrap_or_else(|e| panic!("{e}"))
}

/// (x, y, angle, speed) per (time step, SUMO id) from an fcd file.
fn read_fcd(path: &Path) -> HashMap<(u64, String), (f64, f64, f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = HashMap::new();
    let mut step = 0u64;
    let attr = |line: &str, k: &str| -> Option<String> {
        let pat = format!(" {k}=\"");
        let i = line.find(&pat)? + pat.len();
        Some(line[i..i + line[i..].find('"')?].to_string())
    };
    for line in text.lines() {
        let l = line.trim_start();
        if l.starts_with("<timestep") {
            let t: f64 = attr(l, "time").unwrap().parse().unwrap();
            step = (t * 10.0).round() as u64;
        } else if l.starts_with("<vehicle") || l.starts_with("<person") {
            let f = |k| attr(l, k).unwrap().parse::<f64>().unwrap();
            out.insert(
                (step, attr(l, "id").unwrap()),
                (f("x"), f("y"), f("angle"), f("speed")),
            );
        }
    }
    out
}

fn front(s: &AgentState) -> (f64, f64) {
    (
        s.position.x + s.heading.cos() * s.length / 2.0,
        s.position.y + s.heading.sin() * s.length / 2.0,
    )
}

#[test]
fn tracks_equal_sumo_fcd_output() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let steps = 900u64;
    let mut sim = new_sim(grid(dir.path(), true), 11);
    let mut ours: HashMap<(u64, String), AgentState> = HashMap::new();
    let mut kinds = std::collections::BTreeSet::new();
    for k in 0..steps {
        if k > 0 {
            sim.step().unwrap();
        }
        assert_eq!(sim.step_index(), k);
        for a in sim.agents() {
            kinds.insert(a.kind);
            ours.insert((k, sim.sumo_id(a.id).unwrap().to_string()), *a);
        }
    }
    let fcd = dir.path().join("fcd.xml");
    let status = std::process::Command::new(sim.env().tool("sumo"))
        .args(sim.sumo_args())
        .arg("--fcd-output")
        .arg(&fcd)
        .args([
            "--precision",
            "10",
            "--end",
            &format!("{:.1}", steps as f64 / 10.0),
        ])
        .env("SUMO_HOME", &sim.env().sumo_home)
        .status()
        .unwrap();
    assert!(status.success());
    drop(sim);
    let mut theirs = read_fcd(&fcd);
    theirs.retain(|(step, _), _| *step < steps);
    assert!(
        kinds.contains(&AgentKind::Vehicle) && kinds.contains(&AgentKind::Pedestrian),
        "{kinds:?}"
    );
    assert!(
        theirs.len() > 20_000,
        "too little traffic to compare: {} rows",
        theirs.len()
    );
    let only_ours: Vec<_> = ours
        .keys()
        .filter(|k| !theirs.contains_key(*k))
        .take(5)
        .collect();
    assert!(
        only_ours.is_empty(),
        "agent-steps only in our tracks: {only_ours:?}"
    );
    // A vehicle enters our tracks once its centre is on the drivable area:
    // the fcd rows we lack are vehicles' steps before that, and few.
    let mut first_seen: HashMap<&str, u64> = HashMap::new();
    for (step, id) in ours.keys() {
        let f = first_seen.entry(id.as_str()).or_insert(*step);
        *f = (*f).min(*step);
    }
    let not_entered: Vec<_> = theirs.keys().filter(|k| !ours.contains_key(*k)).collect();
    for (step, id) in &not_entered {
        assert!(
            first_seen.get(id.as_str()).is_none_or(|f| step < f),
            "{id} at step {step}: in the fcd and missing from our tracks after it entered"
        );
    }
    assert!(
        not_entered.len() * 200 <= theirs.len(),
        "{} of {} fcd rows are vehicles not yet entered",
        not_entered.len(),
        theirs.len()
    );
    theirs.retain(|k, _| ours.contains_key(k));
    let mut worst = (0.0f64, 0.0f64);
    for (key, &(x, y, angle, speed)) in &theirs {
        let s = ours
            .get(key)
            .unwrap_or_else(|| panic!("{key:?} missing from our tracks"));
        let (fx, fy) = front(s);
        let dpos = (fx - x).abs().max((fy - y).abs());
        let dspeed = (s.speed() - speed).abs();
        let dh = trafficloop_core::geom::wrap_angle(s.heading - (90.0 - angle).to_radians()).abs();
        assert!(
            dpos <= 1e-6 && dspeed <= 1e-6 && dh <= 1e-6,
            "{key:?}: ours {s:?} vs fcd {x} {y} {angle} {speed}"
        );
        worst = (worst.0.max(dpos), worst.1.max(dspeed));
    }
    eprintln!(
        "compared {} agent-steps; worst position {:.2e} m, speed {:.2e} m/s",
        theirs.len(),
        worst.0,
        worst.1
    );
}

#[test]
fn parsed_map_agrees_with_libsumo() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let sim = new_sim(grid(dir.path(), true), 3);
    let map = sim.map().clone();
    let idx = sim.net_index().clone();
    Python::attach(|py| -> PyResult<()> {
        let lane = py.import("libsumo")?.getattr("lane")?;
        let all: Vec<String> = lane.call_method0("getIDList")?.extract()?;
        assert_eq!(
            all.len(),
            idx.lane_ids.len() + idx.dropped.len(),
            "every SUMO lane is ours or listed as dropped"
        );
        let mut worst_len: f64 = 0.0;
        for (i, sid) in idx.lane_ids.iter().enumerate() {
            let ours = &map.lanes()[i];
            let shape: Vec<(f64, f64)> = lane.call_method1("getShape", (sid,))?.extract()?;
            let mut pts: Vec<(f64, f64)> = Vec::new();
            for p in shape {
                if pts
                    .last()
                    .is_none_or(|q| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt() > 1e-9)
                {
                    pts.push(p);
                }
            }
            let cl = ours.centerline.points();
            assert_eq!(cl.len(), pts.len(), "lane {sid}: point count");
            for (a, b) in cl.iter().zip(&pts) {
                assert!(
                    (a.x - b.0).abs() < 1e-9 && (a.y - b.1).abs() < 1e-9,
                    "lane {sid}: {a:?} vs {b:?}"
                );
            }
            let len: f64 = lane.call_method1("getLength", (sid,))?.extract()?;
            assert!(
                (len - idx.sumo_lengths[i]).abs() < 1e-9,
                "lane {sid}: length attribute {} vs libsumo {len}",
                idx.sumo_lengths[i]
            );
            // Walking areas are polygons SUMO gives a nominal length.
            if !sid.starts_with(':') || !sid.contains("_w") {
                let d = (len - ours.length()).abs();
                if d > worst_len {
                    worst_len = d;
                    eprintln!("lane {sid}: length {len} vs centerline {}", ours.length());
                }
            }
            let width: f64 = lane.call_method1("getWidth", (sid,))?.extract()?;
            let speed: f64 = lane.call_method1("getMaxSpeed", (sid,))?.extract()?;
            assert!(
                (width - ours.width).abs() < 1e-9 && (speed - ours.speed_limit).abs() < 1e-9,
                "lane {sid}"
            );
            // Successors: libsumo's links go through the internal lane (`via`).
            let links: Vec<Bound<PyAny>> = lane.call_method1("getLinks", (sid,))?.extract()?;
            let mut want: Vec<String> = Vec::new();
            for l in links {
                let to: String = l.get_item(0)?.extract()?;
                let via: String = l.get_item(4)?.extract()?;
                want.push(if via.is_empty() { to } else { via });
            }
            if want.iter().all(|w| idx.lane(w).is_some()) {
                let mut got: Vec<String> = ours
                    .successors
                    .iter()
                    .map(|s| idx.lane_ids[s.index()].clone())
                    .collect();
                want.sort();
                want.dedup();
                got.sort();
                assert_eq!(got, want, "lane {sid}: successors");
            }
        }
        // Centerline lengths equal SUMO's up to the 2-decimal rounding of the file.
        assert!(
            worst_len < 0.02,
            "centerline length differs from libsumo's by up to {worst_len} m"
        );
        eprintln!(
            "{} lanes agree; worst length difference {worst_len:.4} m",
            idx.lane_ids.len()
        );
        Ok(())
    })
    .unwrap();
    assert!(
        !map.signal_heads().is_empty()
            && !map.crosswalks().is_empty()
            && !map.drivable_areas().is_empty()
    );
    assert!(
        map.lanes().iter().any(|l| l.is_intersection)
            && map.lanes().iter().any(|l| l.left.is_some())
    );
}

#[test]
fn signal_states_follow_the_parsed_programs() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let mut sim = new_sim(grid(dir.path(), false), 5);
    let map = sim.map().clone();
    assert!(map.signal_heads().len() >= 8);
    let mut changes = 0;
    for k in 0..1200u64 {
        if k > 0 {
            sim.step().unwrap();
        }
        let t = k as f64 / 10.0;
        for (id, state) in sim.signal_states() {
            let head = &map.signal_heads()[id.0 as usize];
            assert_eq!(state, map.signal_state(head, t), "head {id:?} at t = {t}");
        }
        changes += sim
            .events()
            .iter()
            .filter(|e| matches!(e, SimEvent::Signal { .. }))
            .count();
    }
    assert!(changes > 0);
}

fn run_all(sim: &mut SumoSim, steps: u64) -> Vec<(Vec<AgentState>, Vec<SimEvent>)> {
    (0..steps)
        .map(|k| {
            if k > 0 {
                sim.step().unwrap();
            }
            (sim.agents().to_vec(), sim.events().to_vec())
        })
        .collect()
}

#[test]
fn same_seed_same_run_and_a_second_sim_is_refused() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let mut sim = new_sim(grid(dir.path(), false), 21);
    let second = SumoSim::new(grid(dir.path(), false), 21);
    let msg = second
        .err()
        .expect("a second SumoSim in one process must fail")
        .to_string();
    assert!(
        msg.contains("one simulation per process") && msg.contains("separate processes"),
        "{msg}"
    );
    let a = run_all(&mut sim, 400);
    sim.reset(22).unwrap();
    let b = run_all(&mut sim, 400);
    sim.reset(21).unwrap();
    let c = run_all(&mut sim, 400);
    drop(sim);
    let d = run_all(&mut new_sim(grid(dir.path(), false), 21), 400);
    assert!(
        a == c && a == d,
        "the same seed must give identical states and events"
    );
    assert!(a != b, "another seed must give other demand");
    let spawns = a
        .iter()
        .flat_map(|s| &s.1)
        .filter(|e| matches!(e, SimEvent::Spawn { .. }))
        .count();
    let despawns = a
        .iter()
        .flat_map(|s| &s.1)
        .filter(|e| matches!(e, SimEvent::Despawn { .. }))
        .count();
    assert!(
        spawns > 10 && despawns > 0,
        "{spawns} spawns, {despawns} despawns"
    );
    for (states, _) in &a {
        assert!(
            states.windows(2).all(|w| w[0].id < w[1].id),
            "agents sorted by id"
        );
    }
}

#[test]
fn ego_follows_commands() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let mut config = grid(dir.path(), false);
    let probe = new_sim(config.clone(), 1);
    let map = probe.map().clone();
    drop(probe);
    // A route from the first road lane to the lane farthest along the lane graph.
    let start = map
        .lanes()
        .iter()
        .find(|l| !l.is_intersection && l.kind == trafficloop_core::LaneKind::Vehicle)
        .unwrap()
        .id;
    let route = map
        .lanes()
        .iter()
        .filter(|l| !l.is_intersection)
        .filter_map(|l| map.route(start, l.id).ok())
        .max_by_key(|r| r.len())
        .expect("routes from the first lane");
    config.ego = Some(trafficloop_core::traffic::EgoSpec {
        route,
        start_s: 5.0,
        start_time: 1.0,
        desired_speed: 12.0,
    });
    let mut sim = new_sim(config, 1);
    assert_eq!(sim.ego(), None, "the ego departs at 1 s");
    for _ in 0..15 {
        sim.step().unwrap();
    }
    let ego = sim.ego().expect("the ego is on the map");
    let mut prev = sim.agents().iter().find(|a| a.id == ego).unwrap().speed();
    for k in 0..60 {
        let a = if k < 40 { 1.0 } else { -2.0 };
        sim.set_ego_command(trafficloop_core::EgoCommand {
            acceleration: a,
            target_lane: None,
        })
        .unwrap();
        sim.step().unwrap();
        let now = sim
            .agents()
            .iter()
            .find(|s| s.is_ego)
            .expect("ego stays")
            .speed();
        let want = (prev + a * 0.1).max(0.0);
        assert!(
            (now - want).abs() < 1e-6,
            "step {k}: speed {now}, commanded {want}"
        );
        prev = now;
    }
    let err = sim.set_ego_command(trafficloop_core::EgoCommand {
        acceleration: f64::NAN,
        target_lane: None,
    });
    assert!(err.is_err());
}

#[test]
fn missing_venv_gives_one_clear_message() {
    let _g = serial();
    use trafficloop_sim::sumo::env::{find_venv_in, prepare_venv};
    let empty = tempfile::tempdir().unwrap();
    let msg = find_venv_in(None, &[empty.path().to_path_buf()])
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("no .venv found") && msg.contains("scripts/bootstrap"),
        "{msg}"
    );
    let msg = find_venv_in(Some(empty.path().join("nope")), &[])
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("TRAFFICLOOP_VENV") && msg.contains("scripts/bootstrap"),
        "{msg}"
    );
    // A venv without SUMO in it.
    let venv = empty.path().join(".venv");
    std::fs::create_dir_all(venv.join("lib/python3.11/site-packages")).unwrap();
    std::fs::write(venv.join("pyvenv.cfg"), "home = /usr/bin\n").unwrap();
    let msg = prepare_venv(venv).unwrap_err().to_string();
    assert!(
        msg.contains("`libsumo` is not installed") && msg.contains("scripts/bootstrap"),
        "{msg}"
    );
    // The whole constructor, through the environment variable.
    // SAFETY: every test of this binary holds SERIAL, so nothing reads the
    // environment concurrently.
    unsafe { std::env::set_var("TRAFFICLOOP_VENV", empty.path().join("nope")) };
    let r = SumoSim::new(grid(empty.path(), false), 0);
    unsafe { std::env::remove_var("TRAFFICLOOP_VENV") };
    let msg = r.err().expect("must fail without a venv").to_string();
    assert!(msg.contains("scripts/bootstrap"), "{msg}");
}

#[test]
fn cxx_reader_compiles_and_its_failures_are_clear() {
    let _g = serial();
    use trafficloop_sim::sumo::bulk::{BulkReader, compile, library_path};
    let env = trafficloop_sim::sumo::env::prepare().unwrap_or_else(|e| panic!("{e}"));
    // The cache name follows the source and the venv.
    let p = library_path(&env);
    assert!(
        p.starts_with(env.venv.join("trafficloop")),
        "{}",
        p.display()
    );
    let other = trafficloop_sim::sumo::SumoEnv {
        site_packages: env.site_packages.join("elsewhere"),
        ..env.clone()
    };
    assert_ne!(library_path(&other), p);
    let dir = tempfile::tempdir().unwrap();
    // A fresh compile loads, and the reader it gives reports a clear error
    // when asked to step with no simulation running.
    let out = dir.path().join("reader.so");
    compile(&env, "c++", &out).unwrap_or_else(|e| panic!("{e}"));
    let reader = BulkReader::load_from(&out).unwrap_or_else(|e| panic!("{e}"));
    let err = reader.step().err().expect("no simulation is running");
    assert!(!err.is_empty(), "an empty error message");
    // No compiler.
    let msg = compile(&env, "/nonexistent/c++", &dir.path().join("x.so"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("/nonexistent/c++")
            && msg.contains("install a C++ compiler")
            && msg.contains("CXX"),
        "{msg}"
    );
    // Headers missing: the compiler's own message comes through.
    let broken = trafficloop_sim::sumo::SumoEnv {
        sumo_home: dir.path().to_path_buf(),
        ..env.clone()
    };
    let msg = compile(&broken, "c++", &dir.path().join("y.so"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("compiling the libsumo C++ reader")
            && msg.contains("libsumo.h")
            && msg.contains("scripts/bootstrap"),
        "{msg}"
    );
    assert!(
        !dir.path().join("y.so").exists(),
        "a failed compile leaves no library"
    );
    // Not a library.
    std::fs::write(dir.path().join("z.so"), "not an ELF file").unwrap();
    let msg = BulkReader::load_from(&dir.path().join("z.so"))
        .err()
        .expect("not a library")
        .to_string();
    assert!(msg.contains("z.so") && msg.contains("delete it"), "{msg}");
}

#[test]
fn bad_network_file_names_file_and_line() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("bad.net.xml");
    std::fs::write(&net, "<net>\n<edge id=\"a\">\n<lane id=\"a_0\" index=\"0\" speed=\"x\" length=\"1\" shape=\"0,0 1,0\"/>\n</edge>\n</net>\n").unwrap();
    let routes = dir.path().join("r.rou.xml");
    std::fs::write(&routes, "<routes/>").unwrap();
    let msg = SumoSim::new(SumoConfig::from_files(&net, vec![routes]), 0)
        .err()
        .expect("bad net")
        .to_string();
    assert!(
        msg.contains("bad.net.xml:3") && msg.contains("speed=\"x\""),
        "{msg}"
    );
}

#[test]
fn background_reacts_to_a_stopping_ego_and_ego_changes_lanes() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let mut config = grid(dir.path(), false);
    let probe = new_sim(config.clone(), 1);
    let map = probe.map().clone();
    let idx = probe.net_index().clone();
    drop(probe);
    // The ego enters on a fringe edge (grids have approach roads), lane 0.
    let entry = map
        .entries()
        .first()
        .expect("grid fringe edges are map entries")
        .clone();
    let start = entry.lanes[0];
    let edge = idx.lane_edges[start.index()].clone();
    let next = map.lane(start).successors[0];
    let after = map.lane(next).successors[0];
    config.ego = Some(trafficloop_core::traffic::EgoSpec {
        route: vec![start, next, after],
        start_s: 30.0,
        start_time: 0.0,
        desired_speed: 10.0,
    });
    // Followers on the same lane, departing behind the ego.
    let routes = dir.path().join("followers.rou.xml");
    let succ_edge = &idx.lane_edges[after.index()];
    let vehicles: String = (0..3)
        .map(|i| {
            format!(
                "<vehicle id=\"follower{i}\" depart=\"{}\" departLane=\"0\" departPos=\"0\"><route edges=\"{edge} {succ_edge}\"/></vehicle>",
                2 + 2 * i
            )
        })
        .collect();
    std::fs::write(&routes, format!("<routes>{vehicles}</routes>")).unwrap();
    config.routes.push(routes);
    config.random_trips = None;
    let mut sim = new_sim(config, 1);
    let ego_id = sim.ego().expect("the ego departs at 0 s");
    let mut follower_stopped_behind = false;
    for k in 0..300 {
        // Stop the ego after 3 s and keep it standing.
        let a = if k < 30 { 1.0 } else { -3.0 };
        sim.set_ego_command(trafficloop_core::EgoCommand {
            acceleration: a,
            target_lane: None,
        })
        .unwrap();
        sim.step().unwrap();
        let ego = *sim
            .agents()
            .iter()
            .find(|s| s.id == ego_id)
            .expect("ego stays on the map");
        for s in sim
            .agents()
            .iter()
            .filter(|s| sim.sumo_id(s.id).unwrap().starts_with("follower"))
        {
            let gap = (ego.position - s.position).norm();
            if s.lane == ego.lane && s.speed() < 0.1 && gap < 30.0 {
                follower_stopped_behind = true;
            }
        }
        assert!(
            !sim.events()
                .iter()
                .any(|e| matches!(e, SimEvent::Collision { .. })),
            "followers must brake for the stopped ego"
        );
    }
    assert!(
        follower_stopped_behind,
        "a follower should queue behind the stopped ego"
    );
    // Now a lane change to the left neighbour on the same edge.
    let ego = *sim.agents().iter().find(|s| s.id == ego_id).unwrap();
    let left = map.lane(ego.lane.unwrap()).left.expect("two-lane road");
    let mut changed = false;
    for _ in 0..50 {
        sim.set_ego_command(trafficloop_core::EgoCommand {
            acceleration: 0.5,
            target_lane: Some(left),
        })
        .unwrap();
        sim.step().unwrap();
        let ego = sim.agents().iter().find(|s| s.id == ego_id).unwrap();
        if ego.lane == Some(left) {
            changed = true;
            break;
        }
    }
    assert!(changed, "the ego should change to lane {left}");
    let far = map
        .lanes()
        .iter()
        .find(|l| idx.lane_edges[l.id.index()] != idx.lane_edges[left.index()])
        .unwrap()
        .id;
    let e = sim.set_ego_command(trafficloop_core::EgoCommand {
        acceleration: 0.0,
        target_lane: Some(far),
    });
    assert!(
        e.unwrap_err()
            .to_string()
            .contains("not on the ego's current SUMO edge")
    );
}

/// Largest sideways move (m) of `agent` in one step over `states`, across
/// the heading it had, and its sideways travel from the first to the last;
/// `None` where it turned (more than 0.1 rad), so sideways means a lane.
fn sideways(states: &[Vec<AgentState>], agent: trafficloop_core::AgentId) -> Option<(f64, f64)> {
    let track: Vec<&AgentState> = states
        .iter()
        .filter_map(|s| s.iter().find(|a| a.id == agent))
        .collect();
    let (first, last) = (track.first()?, track.last()?);
    if trafficloop_core::geom::wrap_angle(last.heading - first.heading).abs() > 0.1 {
        return None;
    }
    let across = |a: &AgentState, b: &AgentState| {
        let d = b.position - a.position;
        -d.x * a.heading.sin() + d.y * a.heading.cos()
    };
    let step = track
        .windows(2)
        .map(|w| across(w[0], w[1]).abs())
        .fold(0.0, f64::max);
    Some((step, across(first, last).abs()))
}

/// SUMO's own lane change is a 3.2 m jump in one step; our runs set
/// `--lanechange.duration`, so a car drifts across over seconds, and a
/// run that sets 0 (a `.sumocfg` option) gets SUMO's jump back.
#[test]
fn lane_changes_drift_across_over_seconds_unless_the_sumocfg_says_otherwise() {
    let _g = serial();
    let dir = tempfile::tempdir().unwrap();
    let changes = |options: Vec<(String, String)>| {
        let config = SumoConfig {
            options,
            ..grid(dir.path(), false)
        };
        let mut sim = new_sim(config, 3);
        let steps = run_all(&mut sim, 1400);
        let states: Vec<Vec<AgentState>> = steps.iter().map(|s| s.0.clone()).collect();
        let mut out = Vec::new();
        for (k, (_, events)) in steps.iter().enumerate() {
            for e in events {
                if let SimEvent::LaneChange { agent, .. } = e
                    && k >= 20
                    && k + 20 < steps.len()
                {
                    out.extend(sideways(&states[k - 20..k + 20], *agent));
                }
            }
        }
        out
    };
    let smooth = changes(Vec::new());
    assert!(smooth.len() >= 5, "{} lane changes", smooth.len());
    for (step, total) in &smooth {
        assert!(*step < 0.2, "a sideways step of {step:.2} m");
        assert!(*total > 1.5, "{total:.2} m across in 4 s");
    }
    let jumps = changes(vec![("lanechange.duration".into(), "0".into())]);
    assert!(
        jumps.iter().any(|(step, _)| *step > 2.5),
        "with SUMO's default the change is one step: {jumps:?}"
    );
}
