//! Argoverse 2 motion-forecasting submission files: the parquet that
//! `av2.datasets.motion_forecasting.eval.submission.ChallengeSubmission.to_parquet`
//! writes. One row per (scenario, track, mode) with the columns
//! `scenario_id` (string), `track_id` (string), `probability` (double) and
//! `predicted_trajectory_x` / `predicted_trajectory_y` (lists of doubles,
//! one per future step, in the scenario's world frame). The probabilities
//! of a track's modes sum to 1 (av2 checks it with `numpy.isclose`).
//!
//! [`read_submission`] reads and validates a file on its own (types, nulls,
//! finiteness, equal lengths, normalised probabilities); [`Submission::forecasts_for`]
//! matches it to the scenes of a dataset (every scenario and every focal and
//! scored track forecast, no unknown scenario, trajectories as long as each
//! scene's future). Every error names the submission file, and where it
//! applies the scenario_id, the track_id and the column.

use crate::error::{DatasetError, Result};
use arrow::array::{Array, Float64Array, ListArray, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use trafficloop_core::{Forecast, P2, Scene};

/// The columns av2 writes, in its order (`SUBMISSION_COL_NAMES`).
pub const SUBMISSION_COLUMNS: [&str; 5] = [
    "scenario_id",
    "track_id",
    "probability",
    "predicted_trajectory_x",
    "predicted_trajectory_y",
];

/// Relative tolerance of the probability sum: `numpy.isclose`'s default,
/// which `ChallengeSubmission` uses (`np.isclose(1, sum)`).
pub const PROBABILITY_RTOL: f64 = 1e-5;
/// Absolute tolerance of the probability sum (`numpy.isclose`'s default).
pub const PROBABILITY_ATOL: f64 = 1e-8;

/// Whether modes' probabilities summing to `sum` pass av2's check
/// `np.isclose(1, sum)`: `|1 - sum| <= atol + rtol * |sum|`.
pub fn probabilities_normalised(sum: f64) -> bool {
    (1.0 - sum).abs() <= PROBABILITY_ATOL + PROBABILITY_RTOL * sum.abs()
}

/// The submitted modes of one track, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSubmission {
    /// `modes[k][t]`: position of mode k at future step t + 1.
    pub modes: Vec<Vec<P2>>,
    /// One probability per mode (summing to 1).
    pub probabilities: Vec<f64>,
}

impl TrackSubmission {
    /// Future steps of every mode.
    pub fn steps(&self) -> usize {
        self.modes.first().map_or(0, Vec::len)
    }
}

/// A whole submission file, grouped by scenario and track.
#[derive(Debug, Clone)]
pub struct Submission {
    /// The file read.
    pub path: PathBuf,
    /// `scenarios[scenario_id][track_id]`.
    pub scenarios: BTreeMap<String, BTreeMap<String, TrackSubmission>>,
    /// Rows in the file.
    pub rows: usize,
}

/// The forecasts of a submission for a list of scenes.
#[derive(Debug, Clone)]
pub struct MatchedSubmission {
    /// Per scene (in the order given), the forecasts of its scored agents
    /// (`Scene::scored` order).
    pub forecasts: Vec<Vec<Forecast>>,
    /// Submitted tracks the scenes do not score (not focal or scored
    /// agents, or object types trafficloop leaves out), ignored.
    pub ignored_tracks: usize,
}

/// The Argoverse 2 `track_id` of an agent of `scene`, as trafficloop's
/// export writes it and its reader numbers it back: `AV` for the ego, else
/// the agent's number (Argoverse 2 track ids are numbers and `AV`).
pub fn track_id_of(scene: &Scene, id: trafficloop_core::AgentId) -> String {
    super::scenario::track_id_str(scene, id)
}

fn list_of_f64() -> DataType {
    DataType::List(Arc::new(Field::new_list_field(DataType::Float64, true)))
}

/// A column as `want`, for the types that mean the same (strings of any
/// width, floats of any width, lists of floats of any kind); anything else
/// is an error naming the column, its type and what av2 writes.
fn column<T: Array + Clone + 'static>(path: &Path, batch: &RecordBatch, name: &str) -> Result<T> {
    let col = batch.column_by_name(name).ok_or_else(|| {
        let have: Vec<String> = batch
            .schema()
            .fields()
            .iter()
            .map(|f| format!("`{}`", f.name()))
            .collect();
        DatasetError::format(
            path,
            format!(
                "missing column `{name}`: an Argoverse 2 submission has the columns {} (av2's ChallengeSubmission.to_parquet); this file has {}",
                SUBMISSION_COLUMNS.map(|c| format!("`{c}`")).join(", "),
                have.join(", ")
            ),
        )
    })?;
    let is_float =
        |t: &DataType| matches!(t, DataType::Float16 | DataType::Float32 | DataType::Float64);
    let is_string =
        |t: &DataType| matches!(t, DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View);
    let (ok, want, expected) = match name {
        "scenario_id" | "track_id" => (
            match col.data_type() {
                DataType::Dictionary(_, v) => is_string(v),
                t => is_string(t),
            },
            DataType::Utf8,
            "string",
        ),
        "probability" => (
            is_float(col.data_type()),
            DataType::Float64,
            "double (float64)",
        ),
        _ => (
            match col.data_type() {
                DataType::List(f)
                | DataType::LargeList(f)
                | DataType::ListView(f)
                | DataType::LargeListView(f)
                | DataType::FixedSizeList(f, _) => is_float(f.data_type()),
                _ => false,
            },
            list_of_f64(),
            "list<double>, one value per future step",
        ),
    };
    let wrong = |detail: String| {
        DatasetError::format(
            path,
            format!(
                "column `{name}` is {}; expected {expected}, as av2's ChallengeSubmission.to_parquet writes{detail}",
                col.data_type()
            ),
        )
    };
    if !ok {
        return Err(wrong(String::new()));
    }
    let cast = arrow::compute::cast(col, &want).map_err(|e| wrong(format!(" ({e})")))?;
    Ok(cast
        .as_any()
        .downcast_ref::<T>()
        .expect("cast gives the requested type")
        .clone())
}

/// Most rows a submission file may hold: one per (scenario, track, mode);
/// av2's test split is 24,984 scenarios of 6 modes.
pub const MAX_SUBMISSION_ROWS: u64 = 10_000_000;
/// Most bytes a submission's columns may decode to (2 GiB: 10^7 rows of
/// two 60-step lists are about 9.6 GB, a real one about 150 MB).
pub const MAX_SUBMISSION_BYTES: usize = 2 << 30;

fn read_batch(path: &Path) -> Result<RecordBatch> {
    let limits = crate::parquet_input::Limits {
        max_rows: MAX_SUBMISSION_ROWS,
        max_decoded_bytes: MAX_SUBMISSION_BYTES,
        row: "one row per (scenario, track, mode)",
    };
    let decoded = crate::parquet_input::read_bounded(
        path,
        &limits,
        "expected an Argoverse 2 submission written by av2's ChallengeSubmission.to_parquet",
    )?;
    Ok(decoded.batch)
}

/// Reads and validates a submission file on its own: the five columns with
/// their types, no nulls, finite coordinates and probabilities (>= 0),
/// `predicted_trajectory_x` and `_y` of equal length, every mode of a track
/// as long as the others, and each track's probabilities summing to 1 with
/// av2's tolerance ([`probabilities_normalised`]). Columns beyond the five
/// are ignored; a bad file is an error, never a panic.
pub fn read_submission(path: &Path) -> Result<Submission> {
    let batch = read_batch(path)?;
    let sid: StringArray = column(path, &batch, "scenario_id")?;
    let tid: StringArray = column(path, &batch, "track_id")?;
    let prob: Float64Array = column(path, &batch, "probability")?;
    let xs: ListArray = column(path, &batch, "predicted_trajectory_x")?;
    let ys: ListArray = column(path, &batch, "predicted_trajectory_y")?;
    let err = |reason: String| DatasetError::format(path, reason);
    let mut scenarios: BTreeMap<String, BTreeMap<String, TrackSubmission>> = BTreeMap::new();
    for r in 0..batch.num_rows() {
        if sid.is_null(r) {
            return Err(err(format!(
                "row {r}, column `scenario_id`: null; every row names its scenario"
            )));
        }
        let s = sid.value(r);
        if tid.is_null(r) {
            return Err(err(format!(
                "row {r} (scenario_id `{s}`), column `track_id`: null; every row names its track"
            )));
        }
        let t = tid.value(r);
        let at = |col: &str| format!("scenario_id `{s}`, track_id `{t}`, column `{col}` (row {r})");
        let p = if prob.is_null(r) {
            f64::NAN
        } else {
            prob.value(r)
        };
        if !(p.is_finite() && p >= 0.0) {
            return Err(err(format!(
                "{}: {}; expected a finite probability >= 0",
                at("probability"),
                if prob.is_null(r) {
                    "null".to_string()
                } else {
                    p.to_string()
                }
            )));
        }
        let coords = |list: &ListArray, col: &str| -> Result<Vec<f64>> {
            if list.is_null(r) {
                return Err(err(format!(
                    "{}: null; expected a list of one coordinate per future step",
                    at(col)
                )));
            }
            let v = list.value(r);
            let v = v
                .as_any()
                .downcast_ref::<Float64Array>()
                .expect("cast to list<double>");
            if v.is_empty() {
                return Err(err(format!(
                    "{}: an empty trajectory; expected one coordinate per future step",
                    at(col)
                )));
            }
            (0..v.len())
                .map(|i| {
                    let x = if v.is_null(i) { f64::NAN } else { v.value(i) };
                    if x.is_finite() {
                        Ok(x)
                    } else {
                        Err(err(format!(
                            "{}: element {i} (future step {}) is {}; every coordinate must be finite",
                            at(col),
                            i + 1,
                            if v.is_null(i) { "null (missing)".to_string() } else { x.to_string() }
                        )))
                    }
                })
                .collect()
        };
        let x = coords(&xs, "predicted_trajectory_x")?;
        let y = coords(&ys, "predicted_trajectory_y")?;
        if x.len() != y.len() {
            return Err(err(format!(
                "{}: {} steps, but `predicted_trajectory_x` has {}; both hold one coordinate per future step",
                at("predicted_trajectory_y"),
                y.len(),
                x.len()
            )));
        }
        let track = scenarios
            .entry(s.to_string())
            .or_default()
            .entry(t.to_string())
            .or_insert_with(|| TrackSubmission {
                modes: Vec::new(),
                probabilities: Vec::new(),
            });
        if let Some(first) = track.modes.first()
            && first.len() != x.len()
        {
            return Err(err(format!(
                "{}: mode {} has {} steps, but the track's first mode has {}; every mode of a track has the same horizon",
                at("predicted_trajectory_x"),
                track.modes.len(),
                x.len(),
                first.len()
            )));
        }
        track
            .modes
            .push(x.into_iter().zip(y).map(|(x, y)| P2::new(x, y)).collect());
        track.probabilities.push(p);
    }
    for (s, tracks) in &scenarios {
        for (t, track) in tracks {
            let sum: f64 = track.probabilities.iter().sum();
            if !probabilities_normalised(sum) {
                return Err(err(format!(
                    "scenario_id `{s}`, track_id `{t}`, column `probability`: the track's {} modes sum to {}; they must sum to 1 (within {PROBABILITY_ATOL} + {PROBABILITY_RTOL} x sum, numpy.isclose as av2's ChallengeSubmission checks)",
                    track.modes.len(),
                    short(sum)
                )));
            }
        }
    }
    Ok(Submission {
        path: path.to_path_buf(),
        scenarios,
        rows: batch.num_rows(),
    })
}

/// `x` to 9 decimals without trailing zeros (0.8999999999999999 -> 0.9).
fn short(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.into()
    }
}

/// At most `n` names, then how many more.
fn some_of<'a>(names: impl IntoIterator<Item = &'a str>, n: usize) -> String {
    let all: Vec<&str> = names.into_iter().collect();
    let mut s = all
        .iter()
        .take(n)
        .map(|x| format!("`{x}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if all.len() > n {
        s.push_str(&format!(" and {} more", all.len() - n));
    }
    s
}

impl Submission {
    /// Matches the submission to `scenes` (the whole dataset scored):
    /// every scene's scenario_id has rows, every scenario_id names a scene,
    /// every focal and scored track of a scene ([`Scene::scored`], av2's
    /// focal and `SCORED_TRACK` categories) is forecast, and every
    /// trajectory has as many steps as the scene's future. Submitted tracks
    /// the scenes do not score are ignored (counted in
    /// [`MatchedSubmission::ignored_tracks`]).
    pub fn forecasts_for(&self, scenes: &[Scene]) -> Result<MatchedSubmission> {
        let err = |reason: String| DatasetError::format(&self.path, reason);
        let ids: BTreeSet<&str> = scenes.iter().map(|s| s.id.as_str()).collect();
        let missing: Vec<&str> = scenes
            .iter()
            .map(|s| s.id.as_str())
            .filter(|id| !self.scenarios.contains_key(*id))
            .collect();
        if !missing.is_empty() {
            return Err(err(format!(
                "column `scenario_id`: no rows for {} of the dataset's {} scenarios ({}); the submission must forecast every scenario scored",
                missing.len(),
                scenes.len(),
                some_of(missing, 5)
            )));
        }
        let extra: Vec<&str> = self
            .scenarios
            .keys()
            .map(String::as_str)
            .filter(|id| !ids.contains(id))
            .collect();
        if !extra.is_empty() {
            return Err(err(format!(
                "column `scenario_id`: submitted scenarios not in the dataset ({}): {}; score the submission against the split it was made for",
                extra.len(),
                some_of(extra, 5)
            )));
        }
        let mut out = Vec::with_capacity(scenes.len());
        let mut used = 0;
        for scene in scenes {
            let tracks = &self.scenarios[&scene.id];
            let mut forecasts = Vec::with_capacity(scene.scored.len());
            for &agent in &scene.scored {
                let name = track_id_of(scene, agent);
                let role = if agent == scene.focal {
                    "the focal track"
                } else {
                    "a scored track"
                };
                let Some(t) = tracks.get(&name) else {
                    let scored: Vec<String> = scene
                        .scored
                        .iter()
                        .map(|&a| track_id_of(scene, a))
                        .collect();
                    return Err(err(format!(
                        "scenario_id `{}`, column `track_id`: no rows for track_id `{name}`, {role} of the scenario; the submission must forecast the focal and every scored track ({} here: {})",
                        scene.id,
                        scene.scored.len(),
                        some_of(scored.iter().map(String::as_str), 10)
                    )));
                };
                if t.steps() != scene.fut_steps {
                    return Err(err(format!(
                        "scenario_id `{}`, track_id `{name}`, column `predicted_trajectory_x`: {} steps; expected {} (the scenario's future: {} steps = {:.1} s at {} s per step)",
                        scene.id,
                        t.steps(),
                        scene.fut_steps,
                        scene.fut_steps,
                        scene.fut_steps as f64 * scene.dt,
                        scene.dt
                    )));
                }
                used += 1;
                forecasts.push(Forecast {
                    agent,
                    modes: t.modes.clone(),
                    probabilities: t.probabilities.clone(),
                    std_devs: None,
                });
            }
            out.push(forecasts);
        }
        let submitted: usize = self.scenarios.values().map(BTreeMap::len).sum();
        Ok(MatchedSubmission {
            forecasts: out,
            ignored_tracks: submitted - used,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probability_tolerance_is_numpy_isclose() {
        // np.isclose(1, s): |1 - s| <= 1e-8 + 1e-5 * |s|.
        assert!(probabilities_normalised(1.0));
        assert!(probabilities_normalised(1.0 + 1e-5));
        assert!(probabilities_normalised(1.0 - 0.99e-5));
        assert!(!probabilities_normalised(1.0 + 2e-5));
        assert!(!probabilities_normalised(0.9));
        assert!(!probabilities_normalised(f64::NAN));
        assert_eq!(short(0.8999999999999999), "0.9");
        assert_eq!(short(1.5), "1.5");
        assert_eq!(short(0.0), "0");
    }
}
