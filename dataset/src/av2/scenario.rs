//! `scenario_<id>.parquet`: the tracks of one Argoverse 2 scenario, with
//! the columns and dtypes `av2.datasets.motion_forecasting` writes and reads:
//! observed (bool), track_id (string), object_type (string),
//! object_category (int64: 0 fragment, 1 unscored, 2 scored, 3 focal),
//! timestep (int64), position_x/position_y/heading/velocity_x/velocity_y
//! (double), scenario_id (string), start_timestamp/end_timestamp (int64 ns),
//! num_timestamps (int64), focal_track_id (string), city (string).
//! One row per valid state; `observed` marks the history steps.

use crate::atomic::write_atomic;
use crate::error::{DatasetError, Result};
use arrow::array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
};
use arrow::datatypes::{DataType, Field, Schema};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use trafficloop_sim::{AgentId, AgentKind, AgentState, Map, P2, Scene, Track, V2};

/// Track id the AV2 format gives the ego vehicle.
pub const EGO_TRACK_ID: &str = "AV";

/// The column layout, in av2's order.
fn schema() -> Arc<Schema> {
    use DataType::*;
    let f = |n: &str, t: DataType| Field::new(n, t, true);
    Arc::new(Schema::new(vec![
        f("observed", Boolean),
        f("track_id", Utf8),
        f("object_type", Utf8),
        f("object_category", Int64),
        f("timestep", Int64),
        f("position_x", Float64),
        f("position_y", Float64),
        f("heading", Float64),
        f("velocity_x", Float64),
        f("velocity_y", Float64),
        f("scenario_id", Utf8),
        f("start_timestamp", Int64),
        f("end_timestamp", Int64),
        f("num_timestamps", Int64),
        f("focal_track_id", Utf8),
        f("city", Utf8),
    ]))
}

pub(crate) fn track_id_str(scene: &Scene, id: AgentId) -> String {
    if scene.ego == Some(id) {
        EGO_TRACK_ID.to_string()
    } else {
        id.0.to_string()
    }
}

fn dt_ns(dt: f64) -> i64 {
    (dt * 1e9).round() as i64
}

/// The scene's tracks as one arrow record batch in the AV2 layout.
pub fn scenario_batch(scene: &Scene) -> Result<RecordBatch> {
    crate::record::check_scene(scene).map_err(DatasetError::Invalid)?;
    let rows: usize = scene
        .tracks
        .iter()
        .map(|t| t.states.iter().filter(|s| s.valid).count())
        .sum();
    let present = scene.obs_steps - 1;
    let (mut observed, mut track_id, mut object_type, mut category, mut timestep) = (
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
    );
    let (mut px, mut py, mut hd, mut vx, mut vy) = (
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
    );
    for t in &scene.tracks {
        let tid = track_id_str(scene, t.id);
        let cat: i64 = if t.id == scene.focal {
            3
        } else if scene.scored.contains(&t.id) {
            2
        } else if t.states[present].valid {
            1
        } else {
            0
        };
        for (k, s) in t.states.iter().enumerate().filter(|(_, s)| s.valid) {
            observed.push(k < scene.obs_steps);
            track_id.push(tid.clone());
            object_type.push(t.kind.as_str());
            category.push(cat);
            timestep.push(k as i64);
            px.push(s.position.x);
            py.push(s.position.y);
            hd.push(s.heading);
            vx.push(s.velocity.x);
            vy.push(s.velocity.y);
        }
    }
    let n = scene.obs_steps + scene.fut_steps;
    let step_ns = dt_ns(scene.dt);
    let start = scene.tracks.first().map(|t| t.start_step).unwrap_or(0) as i64 * step_ns;
    let end = start + (n as i64 - 1) * step_ns;
    let focal = track_id_str(scene, scene.focal);
    let city = scene.map.name().to_string();
    let columns: Vec<ArrayRef> = vec![
        Arc::new(BooleanArray::from(observed)),
        Arc::new(StringArray::from(track_id)),
        Arc::new(StringArray::from(object_type)),
        Arc::new(Int64Array::from(category)),
        Arc::new(Int64Array::from(timestep)),
        Arc::new(Float64Array::from(px)),
        Arc::new(Float64Array::from(py)),
        Arc::new(Float64Array::from(hd)),
        Arc::new(Float64Array::from(vx)),
        Arc::new(Float64Array::from(vy)),
        Arc::new(StringArray::from(vec![scene.id.as_str(); rows])),
        Arc::new(Int64Array::from(vec![start; rows])),
        Arc::new(Int64Array::from(vec![end; rows])),
        Arc::new(Int64Array::from(vec![n as i64; rows])),
        Arc::new(StringArray::from(vec![focal.as_str(); rows])),
        Arc::new(StringArray::from(vec![city.as_str(); rows])),
    ];
    RecordBatch::try_new(schema(), columns)
        .map_err(|e| DatasetError::Invalid(format!("scene {}: {e}", scene.id)))
}

/// Writes the scene's tracks to `path` (atomically).
pub fn write_scenario(path: &Path, scene: &Scene) -> Result<()> {
    let batch = scenario_batch(scene)?;
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
        .build();
    write_atomic(path, |w| {
        let pq =
            |e: parquet::errors::ParquetError| DatasetError::format(path, format!("parquet: {e}"));
        let mut writer =
            parquet::arrow::ArrowWriter::try_new(w, batch.schema(), Some(props)).map_err(pq)?;
        writer.write(&batch).map_err(pq)?;
        writer.close().map_err(pq)?;
        Ok(())
    })
}

/// The tracks of one AV2 scenario file, before a map is attached.
#[derive(Debug, Clone)]
pub struct ScenarioTracks {
    /// `scenario_id` column.
    pub scenario_id: String,
    /// `city` column.
    pub city: String,
    /// Step length from the timestamps (s).
    pub dt: f64,
    /// Observed steps (last `observed` timestep + 1).
    pub obs_steps: usize,
    /// Future steps (`num_timestamps - obs_steps`).
    pub fut_steps: usize,
    /// Tracks in file order, each with `num_timestamps` states.
    pub tracks: Vec<Track>,
    /// Focal agent.
    pub focal: AgentId,
    /// Focal then scored-category tracks, in file order.
    pub scored: Vec<AgentId>,
    /// The `AV` track, if any.
    pub ego: Option<AgentId>,
}

impl ScenarioTracks {
    /// Attaches a map.
    pub fn into_scene(self, map: Arc<Map>) -> Scene {
        Scene {
            id: self.scenario_id,
            map,
            dt: self.dt,
            obs_steps: self.obs_steps,
            fut_steps: self.fut_steps,
            tracks: self.tracks,
            focal: self.focal,
            scored: self.scored,
            ego: self.ego,
        }
    }
}

struct Columns {
    observed: BooleanArray,
    track_id: StringArray,
    object_type: StringArray,
    category: Int64Array,
    timestep: Int64Array,
    px: Float64Array,
    py: Float64Array,
    heading: Float64Array,
    vx: Float64Array,
    vy: Float64Array,
    scenario_id: StringArray,
    start: Int64Array,
    end: Int64Array,
    num: Int64Array,
    focal: StringArray,
    city: StringArray,
}

fn column<T: Array + Clone + 'static>(
    path: &Path,
    batch: &RecordBatch,
    name: &str,
    ty: DataType,
) -> Result<T> {
    let col = batch.column_by_name(name).ok_or_else(|| {
        DatasetError::format(
            path,
            format!("missing column `{name}`: not an Argoverse 2 scenario file"),
        )
    })?;
    if col.null_count() > 0 {
        return Err(DatasetError::format(
            path,
            format!("column `{name}` has {} null values", col.null_count()),
        ));
    }
    let cast = arrow::compute::cast(col, &ty).map_err(|e| {
        DatasetError::format(
            path,
            format!(
                "column `{name}` is {} and does not convert to {ty}: {e}",
                col.data_type()
            ),
        )
    })?;
    Ok(cast
        .as_any()
        .downcast_ref::<T>()
        .expect("cast gives the requested type")
        .clone())
}

fn read_columns(path: &Path) -> Result<Columns> {
    let file = std::fs::File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let pq = |e: parquet::errors::ParquetError| {
        DatasetError::format(path, format!("not a readable parquet file: {e}"))
    };
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(pq)?
        .build()
        .map_err(pq)?;
    let batches: Vec<RecordBatch> = reader
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| DatasetError::format(path, format!("parquet data: {e}")))?;
    let schema = batches
        .first()
        .map(|b| b.schema())
        .ok_or_else(|| DatasetError::format(path, "the file has no rows"))?;
    let batch = arrow::compute::concat_batches(&schema, &batches)
        .map_err(|e| DatasetError::format(path, format!("parquet data: {e}")))?;
    if batch.num_rows() == 0 {
        return Err(DatasetError::format(path, "the file has no rows"));
    }
    use DataType::*;
    Ok(Columns {
        observed: column(path, &batch, "observed", Boolean)?,
        track_id: column(path, &batch, "track_id", Utf8)?,
        object_type: column(path, &batch, "object_type", Utf8)?,
        category: column(path, &batch, "object_category", Int64)?,
        timestep: column(path, &batch, "timestep", Int64)?,
        px: column(path, &batch, "position_x", Float64)?,
        py: column(path, &batch, "position_y", Float64)?,
        heading: column(path, &batch, "heading", Float64)?,
        vx: column(path, &batch, "velocity_x", Float64)?,
        vy: column(path, &batch, "velocity_y", Float64)?,
        scenario_id: column(path, &batch, "scenario_id", Utf8)?,
        start: column(path, &batch, "start_timestamp", Int64)?,
        end: column(path, &batch, "end_timestamp", Int64)?,
        num: column(path, &batch, "num_timestamps", Int64)?,
        focal: column(path, &batch, "focal_track_id", Utf8)?,
        city: column(path, &batch, "city", Utf8)?,
    })
}

/// Agent ids for AV2 track ids: numeric ids keep their number; other ids
/// (`AV` among them) get the numbers after the largest numeric id, in
/// sorted order.
fn assign_ids(ids: &[&str]) -> HashMap<String, AgentId> {
    let max = ids
        .iter()
        .filter_map(|s| s.parse::<u32>().ok())
        .max()
        .map_or(0, |m| m + 1);
    let mut other: Vec<&str> = ids
        .iter()
        .copied()
        .filter(|s| s.parse::<u32>().is_err())
        .collect();
    other.sort();
    other.dedup();
    let mut map: HashMap<String, AgentId> = ids
        .iter()
        .filter_map(|s| s.parse::<u32>().ok().map(|n| (s.to_string(), AgentId(n))))
        .collect();
    for (i, s) in other.into_iter().enumerate() {
        map.insert(s.to_string(), AgentId(max + i as u32));
    }
    map
}

/// Reads an AV2 scenario file (see [`super::read_scenario_dir`] for what is filled in).
pub fn read_scenario(path: &Path) -> Result<ScenarioTracks> {
    let c = read_columns(path)?;
    let bad = |r: String| DatasetError::format(path, r);
    let num = c.num.value(0);
    let (start, end) = (c.start.value(0), c.end.value(0));
    if num < 2 || end <= start {
        return Err(bad(format!(
            "num_timestamps {num} with timestamps {start}..{end}: need >= 2 increasing timestamps"
        )));
    }
    let step_ns = (end - start) / (num - 1);
    let num = num as usize;
    let rows = c.observed.len();
    let obs_steps = (0..rows)
        .filter(|&r| c.observed.value(r))
        .map(|r| c.timestep.value(r) + 1)
        .max()
        .ok_or_else(|| bad("no row is `observed`: the scenario has no history".into()))?;
    if obs_steps as usize > num {
        return Err(bad(format!(
            "observed timestep {} is past num_timestamps {num}",
            obs_steps - 1
        )));
    }
    let start_step = if start % step_ns == 0 {
        (start / step_ns) as u64
    } else {
        0
    };
    let mut order: Vec<&str> = Vec::new();
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for r in 0..rows {
        let id = c.track_id.value(r);
        if !seen.contains_key(id) {
            seen.insert(id, order.len());
            order.push(id);
        }
    }
    let ids = assign_ids(&order);
    let dt = step_ns as f64 / 1e9;
    let mut tracks: Vec<Option<Track>> = vec![None; order.len()];
    let mut categories = vec![0i64; order.len()];
    for r in 0..rows {
        let name = c.track_id.value(r);
        let slot = seen[name];
        let Some(kind) = AgentKind::parse(c.object_type.value(r)) else {
            continue;
        };
        let id = ids[name];
        let track = tracks[slot].get_or_insert_with(|| Track {
            id,
            kind,
            start_step,
            states: vec![AgentState::invalid(id, kind); num],
        });
        let k = c.timestep.value(r);
        if k < 0 || k as usize >= num {
            return Err(bad(format!("row {r}: timestep {k} outside 0..{num}")));
        }
        categories[slot] = c.category.value(r);
        let (length, width) = kind.default_size();
        track.states[k as usize] = AgentState {
            id,
            kind,
            position: P2::new(c.px.value(r), c.py.value(r)),
            heading: c.heading.value(r),
            velocity: V2::new(c.vx.value(r), c.vy.value(r)),
            acceleration: V2::zeros(),
            length,
            width,
            lane: None,
            valid: true,
            maneuver: Default::default(),
            is_ego: name == EGO_TRACK_ID,
        };
    }
    let focal_name = c.focal.value(0);
    let focal = match (
        ids.get(focal_name),
        seen.get(focal_name).and_then(|&s| tracks[s].as_ref()),
    ) {
        (Some(id), Some(_)) => *id,
        _ => {
            return Err(bad(format!(
                "focal_track_id `{focal_name}` has no track of a moving object type"
            )));
        }
    };
    let mut scored = vec![focal];
    let mut out = Vec::new();
    for (slot, t) in tracks.into_iter().enumerate() {
        let Some(mut t) = t else { continue };
        crate::motion::fill_accelerations(&mut t.states, dt);
        if categories[slot] >= 2 && t.id != focal {
            scored.push(t.id);
        }
        out.push(t);
    }
    let ego = ids
        .get(EGO_TRACK_ID)
        .copied()
        .filter(|id| out.iter().any(|t| t.id == *id));
    Ok(ScenarioTracks {
        scenario_id: c.scenario_id.value(0).to_string(),
        city: c.city.value(0).to_string(),
        dt,
        obs_steps: obs_steps as usize,
        fut_steps: num - obs_steps as usize,
        tracks: out,
        focal,
        scored,
        ego,
    })
}
