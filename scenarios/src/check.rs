//! Range checks of a parsed scenario; each failure names the field and
//! what is allowed.

use crate::error::ScenarioError;
use crate::file::RouteFile;
use crate::spec::{Backend, ScenarioSpec};
use crate::sumo::SumoNet;
use trafficloop_core::Uniform;

fn within(v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), String> {
    if !v.is_finite() {
        Err(format!("must be a finite number, got {v}"))
    } else if v < lo {
        Err(format!("must be >= {lo}{unit}, got {v}"))
    } else if v > hi {
        Err(format!("must be <= {hi}{unit}, got {v}"))
    } else {
        Ok(())
    }
}

fn uniform(u: &Uniform, lo: f64, hi: f64) -> Result<(), String> {
    within(u.lo, lo, hi, "")?;
    within(u.hi, lo, hi, "")?;
    if u.lo > u.hi {
        return Err(format!("the range [{}, {}] must have lo <= hi", u.lo, u.hi));
    }
    Ok(())
}

/// Longest scenario name: run folders are named after it (plus the seed
/// and, for closed-loop runs, the predictor).
pub const MAX_NAME_LEN: usize = 100;

/// A scenario name becomes a folder name: one safe path component.
pub fn check_name(name: &str) -> Result<(), String> {
    let bad = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')));
    if name.is_empty() {
        Err("must not be empty".into())
    } else if let Some(c) = bad {
        Err(format!(
            "`{}` has {c:?}; a name may hold only letters, digits, `-`, `_` and `.` (it names the run folder)",
            name.escape_debug()
        ))
    } else if name.starts_with('.') {
        Err(format!(
            "`{name}` must not start with `.` (it names the run folder)"
        ))
    } else if name.len() > MAX_NAME_LEN {
        Err(format!(
            "is {} characters long; at most {MAX_NAME_LEN} (it names the run folder)",
            name.len()
        ))
    } else if name.contains("__") {
        Err(format!(
            "`{name}` contains `__`, which separates the scenario from the seed in run names"
        ))
    } else {
        Ok(())
    }
}

/// Checks every field range of `spec` (map parameters included).
pub(crate) fn check_spec(spec: &ScenarioSpec) -> Result<(), ScenarioError> {
    let at = |field: &str, r: Result<(), String>| r.map_err(|m| spec.error(field, m));
    at("name", check_name(&spec.name))?;
    at("duration_s", within(spec.duration_s, 0.1, 86_400.0, " s"))?;
    at("warmup_s", within(spec.warmup_s, 0.0, 3_600.0, " s"))?;
    if spec.dt.is_nan() || (spec.dt - 0.1).abs() > 1e-9 {
        return Err(spec.error(
            "dt",
            format!("must be 0.1 (trafficloop runs at 10 Hz), got {}", spec.dt),
        ));
    }
    if spec.seeds.is_empty() {
        return Err(spec.error("seeds", "must list at least one seed"));
    }
    for (i, s) in spec.seeds.iter().enumerate() {
        if spec.seeds[..i].contains(s) {
            return Err(spec.error(&format!("seeds[{i}]"), format!("seed {s} is listed twice")));
        }
    }
    let d = &spec.demand;
    at(
        "demand.default_per_hour",
        within(d.default_per_hour, 0.0, 20_000.0, " veh/h"),
    )?;
    for (i, (entry, per_hour)) in d.flows.iter().enumerate() {
        at(
            &format!("demand.flows[{i}].per_hour"),
            within(*per_hour, 0.0, 20_000.0, " veh/h"),
        )?;
        if d.flows[..i].iter().any(|(e, _)| e == entry) {
            return Err(spec.error(
                &format!("demand.flows[{i}].entry"),
                format!("entry `{entry}` is listed twice"),
            ));
        }
    }
    at(
        "demand.pedestrians_per_hour",
        within(d.pedestrians_per_hour, 0.0, 20_000.0, " /h"),
    )?;
    at(
        "demand.cyclist_share",
        within(d.cyclist_share, 0.0, 1.0, ""),
    )?;
    for (kind, w) in &spec.mix.weights {
        at(&format!("mix.{}", kind.as_str()), within(*w, 0.0, 1e6, ""))?;
    }
    if spec.mix.weights.iter().map(|(_, w)| w).sum::<f64>() <= 0.0 {
        return Err(spec.error(
            "mix",
            "at least one of vehicle, bus, motorcyclist must have a weight > 0",
        ));
    }
    let dr = &spec.drivers;
    at(
        "drivers.desire_factor",
        uniform(&dr.desire_factor, 0.3, 2.0),
    )?;
    at("drivers.time_headway", uniform(&dr.time_headway, 0.3, 5.0))?;
    at("drivers.max_accel", uniform(&dr.max_accel, 0.3, 6.0))?;
    at(
        "drivers.comfort_decel",
        uniform(&dr.comfort_decel, 0.5, 9.0),
    )?;
    at("drivers.min_gap", uniform(&dr.min_gap, 0.5, 10.0))?;
    at("drivers.delta", within(dr.delta, 1.0, 8.0, ""))?;
    at("drivers.politeness", uniform(&dr.politeness, 0.0, 1.0))?;
    at(
        "drivers.safe_decel",
        within(dr.safe_decel, 1.0, 9.0, " m/s^2"),
    )?;
    at(
        "drivers.lane_change_threshold",
        uniform(&dr.lane_change_threshold, 0.0, 2.0),
    )?;
    at(
        "drivers.lane_change_duration",
        uniform(&dr.lane_change_duration, 1.0, 10.0),
    )?;
    at(
        "drivers.gap_acceptance",
        uniform(&dr.gap_acceptance, 0.5, 15.0),
    )?;
    at("drivers.sigma", within(dr.sigma, 0.0, 1.0, ""))?;
    let f = &spec.forecasting;
    let count = |v: usize, lo: usize, hi: usize| within(v as f64, lo as f64, hi as f64, "");
    at("forecasting.obs_steps", count(f.obs_steps, 2, 200))?;
    at("forecasting.fut_steps", count(f.fut_steps, 1, 300))?;
    at("forecasting.every", count(f.every, 1, 10_000))?;
    at("forecasting.modes", count(f.modes, 1, 64))?;
    if let Some(e) = &spec.ego {
        at("ego.start_s", within(e.start_s, 0.0, 1e5, " m"))?;
        if let Some(v) = e.desired_speed {
            at("ego.desired_speed", within(v, 0.5, 42.0, " m/s"))?;
        }
        at(
            "ego.start_time",
            within(
                e.start_time,
                0.0,
                spec.warmup_s + spec.duration_s,
                " s (the run's length)",
            ),
        )?;
        if let RouteFile::Lanes(l) = &e.route
            && l.is_empty()
        {
            return Err(spec.error("ego.route", "must list at least one lane"));
        }
    }
    if let Some(m) = &spec.map {
        m.validate()
            .map_err(|p| spec.error(&format!("map.{}", p.field), p.message))?;
    }
    if let Backend::Sumo(s) = &spec.backend {
        if let SumoNet::Generate(g) = &s.net {
            at("sumo.netgenerate.grid_number", count(g.grid_number, 2, 20))?;
            at(
                "sumo.netgenerate.grid_length",
                within(g.grid_length, 20.0, 2000.0, " m"),
            )?;
            at("sumo.netgenerate.lanes", count(g.lanes, 1, 5))?;
            at("sumo.netgenerate.speed", within(g.speed, 2.0, 42.0, " m/s"))?;
        }
        if let Some(r) = &s.random_trips {
            at(
                "sumo.random_trips.period_s",
                within(r.period_s, 0.01, 3600.0, " s"),
            )?;
            at(
                "sumo.random_trips.fringe_factor",
                within(r.fringe_factor, 0.0, 1000.0, ""),
            )?;
            at(
                "sumo.random_trips.min_distance",
                within(r.min_distance, 0.0, 1e5, " m"),
            )?;
        }
    }
    Ok(())
}
