//! Files made at load: the network (`netgenerate`) and random demand
//! (`randomTrips.py`, routed by `duarouter`), both drawn from the run's seed,
//! written into the work folder. Every tool failure is a setup error with
//! the command and the tool's own message.

use super::config::{NetGenerate, NetKind, RandomTrips};
use super::env::SumoEnv;
use std::path::{Path, PathBuf};
use std::process::Command;
use trafficloop_core::simulator::SimError;

/// SUMO seeds are C ints: our u64 seed folded into 0..2^31.
pub fn sumo_seed(seed: u64) -> u64 {
    seed % (1 << 31)
}

fn setup(msg: String) -> SimError {
    SimError::Setup(msg)
}

/// Runs a tool of the venv; a failure reports the command line and stderr.
fn run(env: &SumoEnv, mut cmd: Command) -> Result<(), SimError> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut paths = vec![env.bin.clone()];
    paths.extend(std::env::split_paths(&path));
    cmd.env("SUMO_HOME", &env.sumo_home).env(
        "PATH",
        std::env::join_paths(paths).map_err(|e| setup(format!("PATH: {e}")))?,
    );
    let line = format!("{cmd:?}");
    let out = cmd
        .output()
        .map_err(|e| setup(format!("cannot run {line}: {e}")))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: String = err
            .lines()
            .rev()
            .take(8)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n");
        return Err(setup(format!("{line} failed ({}):\n{tail}", out.status)));
    }
    Ok(())
}

fn check(ok: bool, field: &str, what: String) -> Result<(), SimError> {
    if ok {
        Ok(())
    } else {
        Err(setup(format!("sumo {field}: {what}")))
    }
}

/// Checks the netgenerate settings (each problem names its field).
pub fn validate_net(g: &NetGenerate) -> Result<(), SimError> {
    let min = if g.kind == NetKind::Spider { 3 } else { 2 };
    check(
        g.number >= min && g.number <= 50,
        "netgenerate.number",
        format!("must be {min}..=50, got {}", g.number),
    )?;
    check(
        g.length.is_finite() && g.length >= 20.0,
        "netgenerate.length",
        format!("must be >= 20 m, got {}", g.length),
    )?;
    check(
        (1..=6).contains(&g.lanes),
        "netgenerate.lanes",
        format!("must be 1..=6, got {}", g.lanes),
    )?;
    check(
        g.speed.is_finite() && g.speed > 0.0,
        "netgenerate.speed",
        format!("must be > 0 m/s, got {}", g.speed),
    )
}

/// Checks the randomTrips settings.
pub fn validate_trips(t: &RandomTrips) -> Result<(), SimError> {
    check(
        t.period_s.is_finite() && t.period_s > 0.0,
        "random_trips.period_s",
        format!("must be > 0 s, got {}", t.period_s),
    )?;
    check(
        t.fringe_factor.is_finite() && t.fringe_factor >= 0.0,
        "random_trips.fringe_factor",
        format!("must be >= 0, got {}", t.fringe_factor),
    )?;
    check(
        t.min_distance.is_finite() && t.min_distance >= 0.0,
        "random_trips.min_distance",
        format!("must be >= 0 m, got {}", t.min_distance),
    )?;
    check(
        t.end_s.is_finite() && t.end_s > 0.0,
        "random_trips.end_s",
        format!("must be > 0 s, got {}", t.end_s),
    )?;
    if let Some(p) = t.pedestrian_period_s {
        check(
            p.is_finite() && p > 0.0,
            "random_trips.pedestrian_period_s",
            format!("must be > 0 s, got {p}"),
        )?;
    }
    Ok(())
}

/// Builds the network into `dir`; returns its path.
pub fn netgenerate(
    env: &SumoEnv,
    g: &NetGenerate,
    seed: u64,
    dir: &Path,
) -> Result<PathBuf, SimError> {
    validate_net(g)?;
    let out = dir.join(format!("generated-{}.net.xml", sumo_seed(seed)));
    let mut c = Command::new(env.tool("netgenerate"));
    let n = g.number.to_string();
    let l = g.length.to_string();
    match g.kind {
        // Approach roads of one block length at the border: fringe edges
        // where trips enter and leave (randomTrips' fringe factor, map entries).
        NetKind::Grid => c.args([
            "--grid",
            "--grid.number",
            &n,
            "--grid.length",
            &l,
            "--grid.attach-length",
            &l,
        ]),
        NetKind::Spider => c.args([
            "--spider",
            "--spider.arm-number",
            &n,
            "--spider.circle-number",
            &(g.number / 2).max(1).to_string(),
            "--spider.space-radius",
            &l,
        ]),
        NetKind::Rand => c.args([
            "--rand",
            "--rand.iterations",
            &(g.number * g.number).to_string(),
            "--rand.min-distance",
            &(0.5 * g.length).to_string(),
            "--rand.max-distance",
            &(1.5 * g.length).to_string(),
        ]),
    };
    c.args([
        "--default.lanenumber",
        &g.lanes.to_string(),
        "--default.speed",
        &g.speed.to_string(),
    ]);
    c.args(["--seed", &sumo_seed(seed).to_string()]);
    if g.traffic_lights {
        c.args(["--tls.guess", "true"]);
    }
    if g.sidewalks {
        // SUMO guesses sidewalks only up to 13.89 m/s by default: on every edge here.
        c.args([
            "--sidewalks.guess",
            "true",
            "--crossings.guess",
            "true",
            "--sidewalks.guess.min-speed",
            "0",
        ]);
        c.args(["--sidewalks.guess.max-speed", &(g.speed + 1.0).to_string()]);
    }
    c.arg("--output-file").arg(&out);
    run(env, c)?;
    Ok(out)
}

/// Draws demand for `net` into `dir`; returns the route files.
pub fn random_trips(
    env: &SumoEnv,
    t: &RandomTrips,
    net: &Path,
    seed: u64,
    dir: &Path,
) -> Result<Vec<PathBuf>, SimError> {
    validate_trips(t)?;
    let s = sumo_seed(seed);
    let routes = dir.join(format!("trips-{s}.rou.xml"));
    let mut c = Command::new(env.tool("python"));
    c.arg(env.random_trips_script()).arg("-n").arg(net);
    c.arg("-o")
        .arg(dir.join(format!("trips-{s}.trips.xml")))
        .arg("-r")
        .arg(&routes);
    c.args([
        "--period",
        &t.period_s.to_string(),
        "--fringe-factor",
        &t.fringe_factor.to_string(),
    ]);
    c.args([
        "--min-distance",
        &t.min_distance.to_string(),
        "--seed",
        &s.to_string(),
    ]);
    c.args([
        "--begin",
        &t.begin_s.to_string(),
        "--end",
        &t.end_s.to_string(),
    ]);
    run(env, c)?;
    let mut out = vec![routes];
    if let Some(p) = t.pedestrian_period_s {
        let walks = dir.join(format!("walks-{s}.rou.xml"));
        let mut c = Command::new(env.tool("python"));
        // randomTrips writes routes.rou.xml into the current folder unless
        // told where: route the walks into the work folder.
        c.arg(env.random_trips_script()).arg("-n").arg(net);
        c.arg("-o")
            .arg(dir.join(format!("walks-{s}.trips.xml")))
            .arg("-r")
            .arg(&walks);
        c.args([
            "--pedestrians",
            "--prefix",
            "ped",
            "--period",
            &p.to_string(),
        ]);
        c.args([
            "--seed",
            &(s ^ 1).to_string(),
            "--begin",
            &t.begin_s.to_string(),
            "--end",
            &t.end_s.to_string(),
        ]);
        run(env, c)?;
        out.push(walks);
    }
    Ok(out)
}
