//! Overhead of our SUMO backend over plain SUMO: the same network, routes,
//! seed and number of 0.1 s steps run (a) by the `sumo` binary with no
//! output and (b) by `SumoSim` (libsumo in embedded CPython, one bulk
//! subscription read per step, conversion to our agent states and events).
//! Prints both and their ratio; target: ours <= 1.15 x plain. Run with
//! `cargo bench --features sumo --bench sumo` (needs `scripts/bootstrap`).
//!
//! Loading differs (we also parse the `.net.xml` in Rust), so the step
//! loops are compared: plain = time(`--end T`) - time(`--end 0`), ours =
//! the timed loop of `step()` calls. Totals with loading are printed too.

use std::path::Path;
use std::process::Command;
use std::time::Instant;
use trafficloop_sim::Simulator;
use trafficloop_sim::sumo::{NetGenerate, NetKind, RandomTrips, SumoConfig, SumoSim};

/// Repetitions per measurement (the median is reported).
const REPEATS: usize = 3;

struct Case {
    name: &'static str,
    grid: usize,
    lanes: usize,
    period_s: f64,
    steps: u64,
}

const CASES: [Case; 2] = [
    Case {
        name: "grid 4x4, 1 lane, 1 veh/s",
        grid: 4,
        lanes: 1,
        period_s: 1.0,
        steps: 3000,
    },
    Case {
        name: "grid 6x6, 2 lanes, 4 veh/s",
        grid: 6,
        lanes: 2,
        period_s: 0.25,
        steps: 3000,
    },
];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn plain(sumo: &Path, home: &Path, args: &[String], end_s: f64) -> f64 {
    let t = Instant::now();
    let status = Command::new(sumo)
        .args(args)
        .args(["--end", &format!("{end_s:.1}")])
        .env("SUMO_HOME", home)
        .status()
        .expect("run sumo");
    assert!(status.success(), "sumo failed");
    t.elapsed().as_secs_f64()
}

fn main() {
    for case in &CASES {
        let dir = tempfile::tempdir().expect("temp dir");
        let net = NetGenerate {
            kind: NetKind::Grid,
            number: case.grid,
            length: 150.0,
            lanes: case.lanes,
            traffic_lights: true,
            speed: 13.9,
            sidewalks: false,
        };
        let end_s = case.steps as f64 / 10.0;
        let trips = RandomTrips {
            period_s: case.period_s,
            end_s,
            ..RandomTrips::default()
        };
        let config = SumoConfig {
            work_dir: Some(dir.path().to_path_buf()),
            ..SumoConfig::generated(net, trips)
        };
        // Generate once, then run every repetition on the same files.
        let (files, args, sumo, home) = {
            let sim = SumoSim::new(config, 1).unwrap_or_else(|e| panic!("{e}"));
            let files = SumoConfig {
                work_dir: Some(dir.path().to_path_buf()),
                ..SumoConfig::from_files(sim.net_path(), sim.route_paths().to_vec())
            };
            (
                files,
                sim.sumo_args(),
                sim.env().tool("sumo"),
                sim.env().sumo_home.clone(),
            )
        };
        let mut ours_loop = Vec::new();
        let mut ours_total = Vec::new();
        let mut agent_steps = 0u64;
        for _ in 0..REPEATS {
            let t0 = Instant::now();
            let mut sim = SumoSim::new(files.clone(), 1).unwrap_or_else(|e| panic!("{e}"));
            let t1 = Instant::now();
            agent_steps = sim.agents().len() as u64;
            for _ in 1..case.steps {
                sim.step().expect("step");
                agent_steps += sim.agents().len() as u64;
            }
            ours_loop.push(t1.elapsed().as_secs_f64());
            ours_total.push(t0.elapsed().as_secs_f64());
        }
        let load: Vec<f64> = (0..REPEATS)
            .map(|_| plain(&sumo, &home, &args, 0.0))
            .collect();
        let full: Vec<f64> = (0..REPEATS)
            .map(|_| plain(&sumo, &home, &args, end_s))
            .collect();
        let (ours_loop, ours_total) = (median(ours_loop), median(ours_total));
        let (load, full) = (median(load), median(full));
        let plain_loop = full - load;
        println!(
            "sumo {:<28} {} steps, {} agent-steps: plain sumo {:.3} s ({:.3} s with load), ours {:.3} s ({:.3} s with load); \
             ratio steps {:.3}, total {:.3}; ours {:.1} us/agent-step",
            case.name,
            case.steps,
            agent_steps,
            plain_loop,
            full,
            ours_loop,
            ours_total,
            ours_loop / plain_loop,
            ours_total / full,
            ours_loop * 1e6 / agent_steps as f64,
        );
    }
}
