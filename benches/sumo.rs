//! Overhead of our SUMO backend over plain SUMO: the same network, routes,
//! seed and number of 0.1 s steps run (a) by the `sumo` binary with no
//! output and (b) by `SumoSim` (libsumo started from embedded CPython,
//! each step advanced and read back through libsumo's C++ API by our
//! reader, conversion to our agent states and events).
//! Also (c): the same steps through libsumo with nothing read back
//! (`SumoSim::advance_unread`), which separates what libsumo costs over the
//! `sumo` binary from what our reading and bookkeeping cost over libsumo.
//! Prints all three and their ratios; target: our overhead <= 15%. Run with
//! `cargo bench --features sumo --bench sumo` (needs `scripts/bootstrap`).
//!
//! Loading differs (we also parse the `.net.xml` in Rust), so the step
//! loops are compared: plain = run(`--end T`) - run(`--end 0`), ours = the
//! loop of `step()` calls. Both wall time and CPU time (user + system, from
//! `/proc/self/stat`, children included for `sumo`) are printed: on a
//! shared machine CPU time is the steadier of the two.

use std::path::Path;
use std::process::Command;
use std::time::Instant;
use trafficloop_core::Simulator;
use trafficloop_sim::sumo::{NetGenerate, NetKind, RandomTrips, SumoConfig, SumoSim};

/// Repetitions per measurement. The fastest of them is reported: on a
/// shared machine the disturbances only ever add time, and plain SUMO's
/// loop time is the difference of two whole runs, so medians of a few
/// runs still swing by +-30% here.
const REPEATS: usize = 5;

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

/// (wall, cpu) seconds.
#[derive(Clone, Copy)]
struct Time(f64, f64);

fn fastest(v: &[Time], f: impl Fn(&Time) -> f64) -> f64 {
    v.iter().map(f).fold(f64::INFINITY, f64::min)
}

/// CPU seconds of this process (`self_ = true`) or of its waited-for children.
fn cpu(self_: bool) -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<f64> = stat
        .rsplit_once(')')
        .map(|(_, rest)| {
            rest.split_whitespace()
                .filter_map(|f| f.parse().ok())
                .collect()
        })
        .unwrap_or_default();
    // After the command name: state is field 3; utime 14, stime 15, cutime 16, cstime 17.
    let at = |n: usize| fields.get(n - 4).copied().unwrap_or(f64::NAN);
    let ticks = if self_ {
        at(14) + at(15)
    } else {
        at(16) + at(17)
    };
    ticks / 100.0
}

fn plain(sumo: &Path, home: &Path, args: &[String], end_s: f64) -> Time {
    let (t, c) = (Instant::now(), cpu(false));
    let status = Command::new(sumo)
        .args(args)
        .args(["--end", &format!("{end_s:.1}")])
        .env("SUMO_HOME", home)
        .status()
        .expect("run sumo");
    assert!(status.success(), "sumo failed");
    Time(t.elapsed().as_secs_f64(), cpu(false) - c)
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
        // The measurements take turns, so a slow spell of the machine hits
        // all of them rather than one.
        let (mut ours, mut unread, mut load, mut full) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut agent_steps = 0u64;
        for _ in 0..REPEATS {
            let mut sim = SumoSim::new(files.clone(), 1).unwrap_or_else(|e| panic!("{e}"));
            let (t, c) = (Instant::now(), cpu(true));
            agent_steps = sim.agents().len() as u64;
            for _ in 1..case.steps {
                sim.step().expect("step");
                agent_steps += sim.agents().len() as u64;
            }
            ours.push(Time(t.elapsed().as_secs_f64(), cpu(true) - c));
            drop(sim);
            // libsumo alone: the same steps with nothing read back.
            let mut sim = SumoSim::new(files.clone(), 1).unwrap_or_else(|e| panic!("{e}"));
            let (t, c) = (Instant::now(), cpu(true));
            for _ in 1..case.steps {
                sim.advance_unread().expect("step");
            }
            unread.push(Time(t.elapsed().as_secs_f64(), cpu(true) - c));
            drop(sim);
            load.push(plain(&sumo, &home, &args, 0.0));
            full.push(plain(&sumo, &home, &args, end_s));
        }
        let loop_time = |f: fn(&Time) -> f64| {
            (
                fastest(&ours, f),
                fastest(&unread, f),
                fastest(&full, f) - fastest(&load, f),
            )
        };
        let (wall, cpu) = (loop_time(|t| t.0), loop_time(|t| t.1));
        println!(
            "sumo {:<28} {} steps, {agent_steps} agent-steps, CPU s: ours {:.3}, libsumo stepping alone {:.3}, \
             plain sumo {:.3}. Ours / plain {:.2} (wall {:.2}); libsumo alone / plain {:.2}; ours / libsumo alone \
             {:.2} (our reading and bookkeeping, target <= 1.15); ours {:.1} us CPU per agent-step",
            case.name,
            case.steps,
            cpu.0,
            cpu.1,
            cpu.2,
            cpu.0 / cpu.2,
            wall.0 / wall.2,
            cpu.1 / cpu.2,
            cpu.0 / cpu.1,
            cpu.0 * 1e6 / agent_steps as f64,
        );
    }
}
