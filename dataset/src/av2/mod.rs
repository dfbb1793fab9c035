//! Argoverse 2 motion-forecasting layout: one folder per scenario holding
//! `scenario_<id>.parquet` (the tracks) and `log_map_archive_<id>.json`
//! (the vector map), loadable by the `av2` Python package unchanged
//! (`scenario_serialization.load_argoverse_scenario_parquet`,
//! `ArgoverseStaticMap.from_json`).
//!
//! AV2 stores positions, headings, velocities, object types, track
//! categories and observed/future per step; what it cannot hold (sizes,
//! accelerations, lane ids, maneuver labels, lane speed limits, sidewalks,
//! stop lines, signals) the writer drops and the reader fills as documented
//! on [`read_scenario_dir`]. Use the native shards for lossless data.
//!
//! [`submission`] reads the challenge's submission parquet (forecasts of the
//! focal and scored tracks) for `trafficloop eval --submission`.

mod map_json;
mod scenario;
pub mod submission;

pub use map_json::{MAX_LANE_LENGTH_M, map_to_json, read_map, write_map};
pub use scenario::{
    CONTENT_CRC_KEY, MAX_ABS_POSITION_M, MAX_ABS_VELOCITY, MAX_DECODED_BYTES, MAX_STATES,
    MAX_TIMESTAMPS, STEP_NS_RANGE, ScenarioTracks, read_scenario, scenario_batch, write_scenario,
};
pub use submission::{
    MatchedSubmission, Submission, TrackSubmission, read_submission, track_id_of,
};

use crate::error::{DatasetError, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use trafficloop_core::Scene;

/// File name of a scenario's tracks.
pub fn scenario_file(id: &str) -> String {
    format!("scenario_{id}.parquet")
}

/// File name of a scenario's map.
pub fn map_file(id: &str) -> String {
    format!("log_map_archive_{id}.json")
}

/// Writes `scene` as `<root>/<id>/scenario_<id>.parquet` and
/// `<root>/<id>/log_map_archive_<id>.json`; returns the scenario folder.
pub fn write_scene(root: &Path, scene: &Scene) -> Result<PathBuf> {
    let dir = root.join(&scene.id);
    write_scenario(&dir.join(scenario_file(&scene.id)), scene)?;
    write_map(&dir.join(map_file(&scene.id)), &scene.map)?;
    Ok(dir)
}

/// Reads one scenario folder (the parquet file and the map beside it).
///
/// Filled in by the reader: agent sizes from `AgentKind::default_size`,
/// accelerations by finite differences of consecutive valid velocities,
/// lanes `None`, maneuvers `Straight`, the `AV` track as the ego; the map
/// as documented on [`read_map`]. Object types trafficloop has no kind for
/// (static, background, construction, riderless_bicycle, unknown) are left
/// out of the scene.
pub fn read_scenario_dir(dir: &Path) -> Result<Scene> {
    let parquet = find_one(dir, "scenario_", ".parquet")?;
    let tracks = read_scenario(&parquet)?;
    let id = tracks.scenario_id.clone();
    let map_path = dir.join(map_file(&id));
    let map_path = if map_path.exists() {
        map_path
    } else {
        find_one(dir, "log_map_archive_", ".json")?
    };
    let map = read_map(&map_path, &tracks.city)?;
    Ok(tracks.into_scene(Arc::new(map)))
}

fn find_one(dir: &Path, prefix: &str, suffix: &str) -> Result<PathBuf> {
    let entries = std::fs::read_dir(dir).map_err(|e| DatasetError::io(dir, e))?;
    let mut hits: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(prefix) && n.ends_with(suffix))
        })
        .collect();
    hits.sort();
    match hits.len() {
        1 => Ok(hits.remove(0)),
        0 => Err(DatasetError::format(
            dir,
            format!("no `{prefix}*{suffix}` file in this Argoverse 2 scenario folder"),
        )),
        n => Err(DatasetError::format(
            dir,
            format!("{n} `{prefix}*{suffix}` files in one scenario folder; expected one"),
        )),
    }
}
