//! Real SUMO scenarios as SUMO users have them, run through the binary:
//! every `.sumocfg` SUMO ships with its own real-world networks
//! (Braunschweig, Ingolstadt, the A10 motorway, ...) loads, maps and scores,
//! with the ground truth on our drivable area; a `.sumocfg` that begins
//! hours before its demand starts at the demand; nothing is written outside
//! `--out`; a broken `.sumocfg` is an error naming it, the option and the
//! file. Needs the project's .venv (`scripts/bootstrap`).
#![cfg(feature = "sumo")]

mod common;

use std::path::{Path, PathBuf};

use common::{root, summary, trafficloop};

/// SUMO's bundled scenarios: `<site-packages>/sumo/tools/game`.
fn sumo_game_dir() -> PathBuf {
    let lib = root().join(".venv/lib");
    let python = std::fs::read_dir(&lib)
        .unwrap_or_else(|e| panic!("{}: {e} (run scripts/bootstrap)", lib.display()))
        .map(|e| e.unwrap().path())
        .find(|p| p.join("site-packages/sumo/tools/game").is_dir())
        .expect("the venv has the eclipse-sumo package");
    python.join("site-packages/sumo/tools/game")
}

/// Every file under `dir`, at any depth, whose name ends with one of
/// `endings`, sorted.
fn files_ending(dir: &Path, endings: &[&str]) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(files_ending(&p, endings));
        } else if endings.iter().any(|x| p.to_string_lossy().ends_with(x)) {
            v.push(p);
        }
    }
    v.sort();
    v
}

fn sumocfgs(dir: &Path) -> Vec<PathBuf> {
    files_ending(dir, &[".sumocfg"])
}

fn scenario(name: &str, sumocfg: &Path, duration_s: u32) -> String {
    format!(
        "[[scenarios]]\nname = \"{name}\"\nbackend = \"sumo\"\nduration_s = {duration_s}\nwarmup_s = 5\nseeds = [0]\n\
         [scenarios.sumo]\nsumocfg = \"{}\"\n",
        sumocfg.display()
    )
}

fn run_suite(
    dir: &Path,
    name: &str,
    body: &str,
    predictors: &str,
) -> (std::process::Output, PathBuf) {
    let suite = dir.join(format!("{name}.toml"));
    std::fs::write(&suite, format!("name = \"{name}\"\n{body}")).unwrap();
    let out = dir.join(name);
    let o = trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "-p",
        predictors,
        "-j",
        "2",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    (o, out)
}

/// Trains: a 72 m train is one rigid box at SUMO's front pose, so on a
/// curved track its centre lies off the rails (README, "SUMO scenarios").
fn is_rail(cfg: &Path) -> bool {
    cfg.to_string_lossy().contains("rail") || cfg.ends_with("rail/test.sumocfg")
}

#[test]
fn every_real_world_sumocfg_sumo_ships_loads_maps_and_scores() {
    let dir = tempfile::tempdir().unwrap();
    let cfgs = sumocfgs(&sumo_game_dir());
    assert!(cfgs.len() >= 15, "{cfgs:?}");
    let name = |p: &Path| {
        let stem = p
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .replace(['-', ' '], "_");
        let parent = p
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_string();
        format!("{parent}_{stem}")
    };
    let (road, rail): (Vec<_>, Vec<_>) = cfgs.iter().partition(|p| !is_rail(p));
    let body = |cfgs: &[&PathBuf]| {
        cfgs.iter()
            .map(|p| scenario(&name(p), p, 30))
            .collect::<String>()
    };
    let (o, out) = run_suite(dir.path(), "road", &body(&road), "oracle,lane-follow,cv");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["failed"].as_array().unwrap().len(), 0, "{}", s["failed"]);
    assert_eq!(s["scenarios"].as_u64(), Some(road.len() as u64));
    let oracle = &s["predictors"]["oracle"]["metrics"];
    let forecasts = oracle["forecasts"].as_u64().unwrap();
    assert!(forecasts > 2000, "{forecasts} forecasts");
    assert_eq!(
        oracle["dac_k6"].as_f64(),
        Some(1.0),
        "the ground truth stays on the drivable area"
    );
    assert_eq!(
        s["traffic"]["offroad_agent_steps"].as_u64(),
        Some(0),
        "{}",
        s["traffic"]
    );
    assert!(
        s["predictors"]["cv"]["metrics"]["min_fde_k6"]
            .as_f64()
            .unwrap()
            > 0.1
    );
    for p in &road {
        let events = out.join(format!("scenarios/{}__seed0/events.json", name(p)));
        let text = std::fs::read_to_string(&events).unwrap();
        assert!(
            !text.contains("\"off_road\""),
            "{}: off-road ground truth",
            p.display()
        );
    }
    let (o, out) = run_suite(dir.path(), "rail", &body(&rail), "oracle,cv");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&out)["scenarios"].as_u64(), Some(rail.len() as u64));
}

/// The road networks SUMO ships (its game scenarios and sumolib's
/// real-world RiLSA junctions), each file once.
fn sumo_road_networks() -> Vec<PathBuf> {
    let tools = sumo_game_dir().parent().unwrap().to_path_buf();
    let nets = [".net.xml", ".net.xml.gz"];
    let mut v = files_ending(&tools.join("game"), &nets);
    v.extend(files_ending(
        &tools.join("sumolib/scenario/scenarios"),
        &nets,
    ));
    v.sort();
    // Rail networks carry no road traffic; the racing ring has no edge
    // where random trips can start (randomTrips.py refuses it).
    v.retain(|p| !is_rail(p) && !p.to_string_lossy().contains("racing"));
    v
}

/// Random trips on every road network SUMO ships, denser and longer than
/// their own demand: cars change lanes between lanes that old nets space
/// 3.3 m apart at 3.2 m widths (`bs3d`) and turn around on hairpins
/// tighter than half a lane (`A10KW`); the ground truth stays on our
/// drivable area throughout (12 off-road agent-steps before seams and
/// folded strips were drawn).
#[test]
fn random_traffic_on_every_road_network_sumo_ships_stays_on_the_drivable_area() {
    let dir = tempfile::tempdir().unwrap();
    let nets = sumo_road_networks();
    assert!(nets.len() >= 20, "{nets:?}");
    let body: String = nets
        .iter()
        .enumerate()
        .map(|(i, net)| {
            format!(
                "[[scenarios]]\nname = \"net{i}\"\ndescription = \"{}\"\nbackend = \"sumo\"\n\
                 duration_s = 240\nwarmup_s = 20\nseeds = [0]\n[scenarios.sumo]\nnet = \"{}\"\n\
                 [scenarios.sumo.random_trips]\nperiod_s = 1.0\nfringe_factor = 1.0\nmin_distance = 20.0\n",
                net.display(),
                net.display()
            )
        })
        .collect();
    let (o, out) = run_suite(dir.path(), "random", &body, "oracle");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["failed"].as_array().unwrap().len(), 0, "{}", s["failed"]);
    assert!(s["agent_steps"].as_u64().unwrap() > 1_000_000, "{s}");
    for (i, net) in nets.iter().enumerate() {
        let events = out.join(format!("scenarios/net{i}__seed0/events.json"));
        let text = std::fs::read_to_string(&events).unwrap();
        assert!(
            !text.contains("\"off_road\""),
            "{}: off-road ground truth",
            net.display()
        );
    }
    assert_eq!(
        s["traffic"]["offroad_agent_steps"].as_u64(),
        Some(0),
        "{}",
        s["traffic"]
    );
    assert_eq!(
        s["predictors"]["oracle"]["metrics"]["dac_k6"].as_f64(),
        Some(1.0)
    );
}

fn morning() -> PathBuf {
    root().join("tests/data/sumo/morning")
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_sumocfg_run_starts_at_its_demand_and_writes_only_into_out() {
    let dir = tempfile::tempdir().unwrap();
    let before = listing(&morning());
    let body = scenario("morning", &morning().join("morning.sumocfg"), 40);
    let (o, out) = run_suite(dir.path(), "morning", &body, "oracle,cv");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    // 45 s of traffic from 7:00, not from the .sumocfg's begin at 6:00.
    assert_eq!(s["sim_steps"].as_u64(), Some(450), "{s}");
    assert!(s["agent_steps"].as_u64().unwrap() > 2000, "{s}");
    assert_eq!(s["traffic"]["offroad_agent_steps"].as_u64(), Some(0));
    assert!(
        s["predictors"]["oracle"]["metrics"]["forecasts"]
            .as_u64()
            .unwrap()
            > 100,
        "{s}"
    );
    assert_eq!(
        listing(&morning()),
        before,
        "nothing written beside the .sumocfg"
    );
}

#[test]
fn a_broken_sumocfg_names_itself_the_option_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let src = morning();
    let cfg = dir.path().join("broken.sumocfg");
    let text = std::fs::read_to_string(src.join("morning.sumocfg"))
        .unwrap()
        .replace(
            "morning.net.xml",
            &src.join("morning.net.xml").display().to_string(),
        )
        .replace(
            "morning.add.xml",
            &src.join("morning.add.xml").display().to_string(),
        )
        .replace("morning.rou.xml", "evening.rou.xml");
    std::fs::write(&cfg, text).unwrap();
    let (o, out) = run_suite(dir.path(), "broken", &scenario("broken", &cfg, 10), "cv");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "broken.sumocfg",
        "input.route-files",
        "evening.rou.xml",
        "sumo.sumocfg",
    ] {
        assert!(err.contains(needle), "`{needle}` in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.join("summary.json").exists(), "nothing run");
}
