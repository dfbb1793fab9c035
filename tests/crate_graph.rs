//! The crate graph is the pipeline and runs one way: the world model at the
//! bottom depends on no physics engine, and nothing that only reads the
//! world (metrics, viz, dataset, predictor, scenarios, planner, rundir)
//! pulls in a simulation backend. Checked on the resolved graph (`cargo tree`).

mod common;

use common::root;
use std::process::Command;

/// The crates `package` depends on at run time (not dev or build), by name.
fn dependencies(package: &str) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = Command::new(cargo)
        .current_dir(root())
        .args([
            "tree",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
            "-p",
            package,
        ])
        .arg("--all-features")
        .output()
        .expect("cargo tree runs");
    assert!(
        o.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect()
}

#[test]
fn readers_of_the_world_do_not_compile_a_physics_engine() {
    for package in [
        "trafficloop-core",
        "trafficloop-metrics",
        "trafficloop-viz",
        "trafficloop-dataset",
        "trafficloop-predictor",
        "trafficloop-scenarios",
        "trafficloop-planner",
        "trafficloop-rundir",
    ] {
        let deps = dependencies(package);
        assert!(
            deps.len() > 1,
            "{package} has its own dependencies: {deps:?}"
        );
        for engine in ["rapier2d", "trafficloop-sim", "pyo3"] {
            assert!(
                !deps.iter().any(|d| d == engine),
                "{package} depends on {engine}"
            );
        }
    }
}

#[test]
fn the_world_model_depends_on_no_other_trafficloop_crate() {
    let deps = dependencies("trafficloop-core");
    let ours: Vec<_> = deps
        .iter()
        .filter(|d| d.starts_with("trafficloop") && *d != "trafficloop-core")
        .collect();
    assert!(ours.is_empty(), "trafficloop-core depends on {ours:?}");
}

#[test]
fn the_backends_sit_on_the_world_model() {
    let deps = dependencies("trafficloop-sim");
    for needed in ["trafficloop-core", "rapier2d"] {
        assert!(
            deps.iter().any(|d| d == needed),
            "trafficloop-sim lacks {needed}"
        );
    }
}
