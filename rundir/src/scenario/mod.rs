//! The run-directory format `trafficloop viz` reads and the runner writes,
//! so a recording can be rebuilt offline without re-simulating.
//!
//! Per scenario run, `<run-dir>/scenarios/<run_name>/` holds:
//!
//! | file               | content                                                    |
//! |--------------------|------------------------------------------------------------|
//! | `map.json`         | `sim::MapSpec` (serde_json)                                |
//! | `tracks.parquet`   | every track state ([`tracks`] has the schema)              |
//! | `modes.parquet`    | every forecast point with its score ([`modes`] has the schema) |
//! | `events.json`      | `Vec<sim::SimEvent>` (serde_json)                          |
//! | `scenario.json`    | [`ScenarioMeta`]: name, seed, dt, trail lengths, signal states, ego plans, extra metric series |
//!
//! [`write_scenario_dir`] writes all five from a [`ScenarioLog`];
//! [`read_scenario_dir`] reads them back exactly (f64 bit-exact), so
//! `read_scenario_dir(dir).as_log()` gives the recording the runner wrote.

pub mod columns;
pub mod modes;
pub mod track_stream;
pub mod tracks;

use crate::RunDirError;
use crate::layout;
use crate::log::{EgoPlan, MetricSeries, PredictorForecasts, ScenarioLog, SignalSample};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use trafficloop_core::{Map, MapSpec, SimEvent, Track};

pub use modes::{forecasts_schema, read_forecasts, write_forecasts};
pub use track_stream::TrackStream;
pub use tracks::{TracksWriter, read_tracks, read_tracks_in, tracks_schema, write_tracks};

/// `scenario.json`: what a scenario run needs besides map, tracks, forecasts and events.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioMeta {
    /// Scenario run name.
    pub name: String,
    /// Seed.
    pub seed: u64,
    /// Step length (s).
    pub dt: f64,
    /// History trail length drawn (steps).
    pub history_steps: usize,
    /// Ground-truth future drawn (steps).
    pub future_steps: usize,
    /// Signal states over time.
    #[serde(default)]
    pub signals: Vec<SignalSample>,
    /// Ego plans.
    #[serde(default)]
    pub ego_plans: Vec<EgoPlan>,
    /// Extra metric series.
    #[serde(default)]
    pub metric_series: Vec<MetricSeries>,
}

/// A scenario run read from its directory (owned; [`ScenarioData::as_log`] borrows it).
#[derive(Debug, Clone)]
pub struct ScenarioData {
    /// `scenario.json`.
    pub meta: ScenarioMeta,
    /// The map built from `map.json`.
    pub map: Map,
    /// `tracks.parquet`.
    pub tracks: Vec<Track>,
    /// `forecasts.parquet`.
    pub forecasts: Vec<PredictorForecasts>,
    /// `events.json`.
    pub events: Vec<SimEvent>,
}

impl ScenarioData {
    /// The log to draw.
    pub fn as_log(&self) -> ScenarioLog<'_> {
        ScenarioLog {
            name: &self.meta.name,
            seed: self.meta.seed,
            dt: self.meta.dt,
            history_steps: self.meta.history_steps,
            future_steps: self.meta.future_steps,
            map: &self.map,
            tracks: &self.tracks,
            signals: &self.meta.signals,
            forecasts: &self.forecasts,
            events: &self.events,
            ego_plans: &self.meta.ego_plans,
            metric_series: &self.meta.metric_series,
        }
    }
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), RunDirError> {
    let text = serde_json::to_string(value)
        .map_err(|e| RunDirError::bad_file(path, format!("encoding JSON: {e}")))?;
    std::fs::write(path, text).map_err(|e| RunDirError::io(path, e))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path, what: &str) -> Result<T, RunDirError> {
    let text = std::fs::read_to_string(path).map_err(|e| RunDirError::io(path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| RunDirError::bad_file(path, format!("not a valid {what}: {e}")))
}

/// Writes the five files of one scenario run into `dir` (created if missing).
pub fn write_scenario_dir(dir: &Path, log: &ScenarioLog<'_>) -> Result<(), RunDirError> {
    log.validate()?;
    std::fs::create_dir_all(dir).map_err(|e| RunDirError::io(dir, e))?;
    write_tracks(&dir.join(layout::TRACKS), log.name, log.tracks)?;
    write_forecasts(&dir.join(layout::MODES), log.name, log.forecasts)?;
    write_scenario_files(dir, log)
}

/// Writes `map.json`, `events.json` and `scenario.json` of `log` into
/// `dir`: the files besides the two tables, which a run writes as it goes
/// ([`TrackStream`], [`modes::ModesWriter`]) and which `log` need not hold.
pub fn write_scenario_files(dir: &Path, log: &ScenarioLog<'_>) -> Result<(), RunDirError> {
    write_json(&dir.join(layout::MAP), log.map.spec())?;
    write_json(&dir.join(layout::EVENTS), &log.events)?;
    let meta = ScenarioMeta {
        name: log.name.to_owned(),
        seed: log.seed,
        dt: log.dt,
        history_steps: log.history_steps,
        future_steps: log.future_steps,
        signals: log.signals.to_vec(),
        ego_plans: log.ego_plans.to_vec(),
        metric_series: log.metric_series.to_vec(),
    };
    write_json(&dir.join(layout::SCENARIO), &meta)
}

/// Reads one scenario run from `dir`.
pub fn read_scenario_dir(dir: &Path) -> Result<ScenarioData, RunDirError> {
    if !dir.is_dir() {
        return Err(RunDirError::bad_file(
            dir,
            "not a scenario directory (expected map.json, tracks.parquet, ...)",
        ));
    }
    let meta: ScenarioMeta =
        read_json(&dir.join(layout::SCENARIO), "scenario.json (ScenarioMeta)")?;
    let map_path = dir.join(layout::MAP);
    let spec: MapSpec = read_json(&map_path, "map.json (sim::MapSpec)")?;
    let map = Map::build(spec)
        .map_err(|e| RunDirError::bad_file(&map_path, format!("map does not build: {e}")))?;
    let tracks = read_tracks(&dir.join(layout::TRACKS))?;
    let forecasts = read_forecasts(&dir.join(layout::MODES))?;
    let events: Vec<SimEvent> = read_json(
        &dir.join(layout::EVENTS),
        "events.json (list of sim::SimEvent)",
    )?;
    let data = ScenarioData {
        meta,
        map,
        tracks,
        forecasts,
        events,
    };
    data.as_log().validate()?;
    Ok(data)
}

/// The scenario directories of a run directory (`<run-dir>/scenarios/*/`), sorted by name.
pub fn scenario_dirs(run_dir: &Path) -> Result<Vec<PathBuf>, RunDirError> {
    let root = run_dir.join(layout::SCENARIOS_DIR);
    let entries = std::fs::read_dir(&root).map_err(|e| {
        RunDirError::bad_file(
            &root,
            format!(
                "cannot list scenario runs ({e}); is this a `trafficloop run` output directory?"
            ),
        )
    })?;
    let mut dirs = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| RunDirError::io(&root, e))?.path();
        if path.is_dir() {
            dirs.push(path);
        }
    }
    dirs.sort();
    Ok(dirs)
}
