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
use trafficloop_core::{AgentId, AgentKind, AgentState, Map, P2, Scene, Track, V2};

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
    crate::scene_record::check_scene(scene).map_err(DatasetError::Invalid)?;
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

/// Writes the scene's tracks to `path` (atomically), with the CRC-32 of
/// its decoded columns in the file metadata ([`CONTENT_CRC_KEY`]).
pub fn write_scenario(path: &Path, scene: &Scene) -> Result<()> {
    let batch = scenario_batch(scene)?;
    let crc = content_crc32(&columns_of(path, &batch)?);
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
        .set_key_value_metadata(Some(vec![parquet::file::metadata::KeyValue::new(
            CONTENT_CRC_KEY.to_string(),
            format!("{crc:08x}"),
        )]))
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

/// Most timestamps one scenario may have (`num_timestamps`): Argoverse 2
/// scenarios have 110 (11 s at 10 Hz); trafficloop exports its windows.
pub const MAX_TIMESTAMPS: i64 = 100_000;
/// Most agent states (kept tracks x `num_timestamps`) the reader holds for
/// one scenario, about 200 MB: a real Argoverse 2 scenario has ~10^4.
pub const MAX_STATES: usize = 2_000_000;
/// Most bytes the columns of one scenario file may decode to (1 GiB).
pub const MAX_DECODED_BYTES: usize = 1 << 30;
/// What a scenario file may hold: one row per agent state.
const SCENARIO_FILE: crate::parquet_input::Limits = crate::parquet_input::Limits {
    max_rows: MAX_STATES as u64,
    max_decoded_bytes: MAX_DECODED_BYTES,
    row: "one row per agent state",
};
/// Shortest and longest step (ns) the timestamps may give: 1 ms and 60 s
/// (Argoverse 2: 100 ms).
pub const STEP_NS_RANGE: (i64, i64) = (1_000_000, 60_000_000_000);
/// Largest |position| (m) and |velocity| (m/s) a row may hold.
pub const MAX_ABS_POSITION_M: f64 = 1e7;
/// See [`MAX_ABS_POSITION_M`].
pub const MAX_ABS_VELOCITY: f64 = 1e4;
/// Key of the file metadata under which [`write_scenario`] stores the
/// CRC-32 of the decoded columns (`content_crc32`); the reader checks it
/// when present, so a flipped byte in a page of our own exports is an
/// error, not numbers. (Page checksums, as pyarrow writes them with
/// `write_page_checksum=True`, are checked too.)
pub const CONTENT_CRC_KEY: &str = "trafficloop.content_crc32";

/// The columns of a scenario file, each converted to the type av2 writes.
struct Columns {
    observed: Vec<bool>,
    track_id: StringArray,
    object_type: StringArray,
    category: Vec<i64>,
    timestep: Vec<i64>,
    px: Vec<f64>,
    py: Vec<f64>,
    heading: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    scenario_id: StringArray,
    start: Vec<i64>,
    end: Vec<i64>,
    num: Vec<i64>,
    focal: StringArray,
    city: StringArray,
}

fn raw_column<'a>(path: &Path, batch: &'a RecordBatch, name: &str) -> Result<&'a ArrayRef> {
    let col = batch.column_by_name(name).ok_or_else(|| {
        DatasetError::format(
            path,
            format!("missing column `{name}`: not an Argoverse 2 scenario file"),
        )
    })?;
    if col.null_count() > 0 {
        return Err(DatasetError::format(
            path,
            format!(
                "column `{name}` has {} null values; expected a value in every row",
                col.null_count()
            ),
        ));
    }
    Ok(col)
}

fn wrong_type(path: &Path, name: &str, found: &DataType, expected: &str) -> DatasetError {
    DatasetError::format(
        path,
        format!(
            "column `{name}` is {found}; expected {expected}, as av2's scenario serializer writes it"
        ),
    )
}

fn is_string(t: &DataType) -> bool {
    match t {
        DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View => true,
        DataType::Dictionary(_, v) => matches!(
            v.as_ref(),
            DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View
        ),
        _ => false,
    }
}

fn cast_to(path: &Path, name: &str, col: &ArrayRef, ty: &DataType) -> Result<ArrayRef> {
    let cast = arrow::compute::cast(col, ty).map_err(|e| {
        DatasetError::format(
            path,
            format!(
                "column `{name}` ({}) does not convert to {ty}: {e}",
                col.data_type()
            ),
        )
    })?;
    if cast.null_count() > 0 {
        return Err(DatasetError::format(
            path,
            format!(
                "column `{name}` ({}): {} values do not fit {ty}",
                col.data_type(),
                cast.null_count()
            ),
        ));
    }
    Ok(cast)
}

/// A string column (`string`, `large_string`, string views or dictionaries of them).
fn str_column(path: &Path, batch: &RecordBatch, name: &str) -> Result<StringArray> {
    let col = raw_column(path, batch, name)?;
    if !is_string(col.data_type()) {
        return Err(wrong_type(path, name, col.data_type(), "string"));
    }
    let cast = cast_to(path, name, col, &DataType::Utf8)?;
    Ok(cast
        .as_any()
        .downcast_ref::<StringArray>()
        .expect("cast gives Utf8")
        .clone())
}

fn bool_column(path: &Path, batch: &RecordBatch, name: &str) -> Result<Vec<bool>> {
    let col = raw_column(path, batch, name)?;
    let Some(b) = col.as_any().downcast_ref::<BooleanArray>() else {
        return Err(wrong_type(path, name, col.data_type(), "bool"));
    };
    Ok(b.iter().map(|v| v.unwrap_or(false)).collect())
}

/// A float column (float16/32/64), every value finite.
fn f64_column(path: &Path, batch: &RecordBatch, name: &str) -> Result<Vec<f64>> {
    use DataType::*;
    let col = raw_column(path, batch, name)?;
    if !matches!(col.data_type(), Float16 | Float32 | Float64) {
        return Err(wrong_type(path, name, col.data_type(), "double (float64)"));
    }
    let cast = cast_to(path, name, col, &Float64)?;
    let values: Vec<f64> = cast
        .as_any()
        .downcast_ref::<Float64Array>()
        .expect("cast gives Float64")
        .values()
        .to_vec();
    if let Some((r, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(DatasetError::format(
            path,
            format!("row {r}: `{name}` is {v}; expected a finite number"),
        ));
    }
    Ok(values)
}

/// An integer column: any integer type whose values fit an int64, or (as
/// real Argoverse 2 files store their timestamps) a float column of whole
/// numbers.
fn i64_column(path: &Path, batch: &RecordBatch, name: &str) -> Result<Vec<i64>> {
    use DataType::*;
    let col = raw_column(path, batch, name)?;
    match col.data_type() {
        Int8 | Int16 | Int32 | Int64 | UInt8 | UInt16 | UInt32 | UInt64 => {
            let cast = cast_to(path, name, col, &Int64)?;
            Ok(cast
                .as_any()
                .downcast_ref::<Int64Array>()
                .expect("cast gives Int64")
                .values()
                .to_vec())
        }
        Float16 | Float32 | Float64 => {
            let floats = f64_column(path, batch, name)?;
            // 2^63 is the first float past i64::MAX.
            let limit = 9.223_372_036_854_776e18;
            floats
                .iter()
                .enumerate()
                .map(|(r, &v)| {
                    if v.fract() == 0.0 && v >= -limit && v < limit {
                        Ok(v as i64)
                    } else {
                        Err(DatasetError::format(
                            path,
                            format!(
                                "row {r}: `{name}` is {v}; expected a whole number that fits an int64"
                            ),
                        ))
                    }
                })
                .collect()
        }
        t => Err(wrong_type(path, name, t, "int64")),
    }
}

fn columns_of(path: &Path, batch: &RecordBatch) -> Result<Columns> {
    Ok(Columns {
        observed: bool_column(path, batch, "observed")?,
        track_id: str_column(path, batch, "track_id")?,
        object_type: str_column(path, batch, "object_type")?,
        category: i64_column(path, batch, "object_category")?,
        timestep: i64_column(path, batch, "timestep")?,
        px: f64_column(path, batch, "position_x")?,
        py: f64_column(path, batch, "position_y")?,
        heading: f64_column(path, batch, "heading")?,
        vx: f64_column(path, batch, "velocity_x")?,
        vy: f64_column(path, batch, "velocity_y")?,
        scenario_id: str_column(path, batch, "scenario_id")?,
        start: i64_column(path, batch, "start_timestamp")?,
        end: i64_column(path, batch, "end_timestamp")?,
        num: i64_column(path, batch, "num_timestamps")?,
        focal: str_column(path, batch, "focal_track_id")?,
        city: str_column(path, batch, "city")?,
    })
}

/// CRC-32 of the decoded columns, in av2's column order: what
/// [`write_scenario`] stores under [`CONTENT_CRC_KEY`].
fn content_crc32(c: &Columns) -> u32 {
    let mut h = crc32fast::Hasher::new();
    let strings = |h: &mut crc32fast::Hasher, a: &StringArray| {
        for v in a.iter() {
            let v = v.unwrap_or("").as_bytes();
            h.update(&(v.len() as u64).to_le_bytes());
            h.update(v);
        }
    };
    let ints =
        |h: &mut crc32fast::Hasher, a: &[i64]| a.iter().for_each(|v| h.update(&v.to_le_bytes()));
    let floats = |h: &mut crc32fast::Hasher, a: &[f64]| {
        a.iter().for_each(|v| h.update(&v.to_bits().to_le_bytes()))
    };
    h.update(&(c.observed.len() as u64).to_le_bytes());
    c.observed.iter().for_each(|&b| h.update(&[b as u8]));
    strings(&mut h, &c.track_id);
    strings(&mut h, &c.object_type);
    ints(&mut h, &c.category);
    ints(&mut h, &c.timestep);
    for f in [&c.px, &c.py, &c.heading, &c.vx, &c.vy] {
        floats(&mut h, f);
    }
    strings(&mut h, &c.scenario_id);
    for i in [&c.start, &c.end, &c.num] {
        ints(&mut h, i);
    }
    strings(&mut h, &c.focal);
    strings(&mut h, &c.city);
    h.finalize()
}

fn read_columns(path: &Path) -> Result<Columns> {
    let decoded = crate::parquet_input::read_bounded(
        path,
        &SCENARIO_FILE,
        "expected an Argoverse 2 scenario (scenario_<id>.parquet)",
    )?;
    let stored_crc = decoded.value_of(CONTENT_CRC_KEY).map(str::to_string);
    let batch = decoded.batch;
    let columns = columns_of(path, &batch)?;
    if let Some(stored) = stored_crc {
        let computed = content_crc32(&columns);
        if u32::from_str_radix(&stored, 16).ok() != Some(computed) {
            return Err(DatasetError::format(
                path,
                format!(
                    "content checksum mismatch (stored `{CONTENT_CRC_KEY}` {stored}, computed {computed:08x}): the file changed after trafficloop wrote it; it is corrupt (re-copy or re-export it), or a tool edited it and kept the old key (remove the key from the file's metadata)"
                ),
            ));
        }
    }
    Ok(columns)
}

/// Agent ids for AV2 track ids: numeric ids (in canonical form, no sign or
/// leading zero) keep their number; other ids (`AV` among them) get the
/// numbers after the largest numeric id, in sorted order.
fn assign_ids(ids: &[&str]) -> std::result::Result<HashMap<String, AgentId>, String> {
    let numeric = |s: &str| s.parse::<u32>().ok().filter(|n| n.to_string() == s);
    let mut other: Vec<&str> = ids
        .iter()
        .copied()
        .filter(|s| numeric(s).is_none())
        .collect();
    other.sort();
    other.dedup();
    let first_other = match ids.iter().filter_map(|s| numeric(s)).max() {
        Some(m) => m as u64 + 1,
        None => 0,
    };
    if first_other + other.len() as u64 > u32::MAX as u64 + 1 {
        return Err(format!(
            "track ids up to {} and {} non-numeric ids do not fit the 32-bit agent ids; expected numeric track ids below {}",
            first_other - 1,
            other.len(),
            u32::MAX as u64 + 1 - other.len() as u64
        ));
    }
    let mut map: HashMap<String, AgentId> = ids
        .iter()
        .filter_map(|s| numeric(s).map(|n| (s.to_string(), AgentId(n))))
        .collect();
    for (i, s) in other.into_iter().enumerate() {
        map.insert(s.to_string(), AgentId((first_other + i as u64) as u32));
    }
    Ok(map)
}

/// The one value of a column av2 repeats in every row (scenario_id,
/// timestamps, focal track, city); a row that differs is an error.
fn constant<T: PartialEq + std::fmt::Debug>(
    path: &Path,
    name: &str,
    rows: usize,
    value: impl Fn(usize) -> T,
) -> Result<T> {
    let first = value(0);
    if let Some(r) = (1..rows).find(|&r| value(r) != first) {
        return Err(DatasetError::format(
            path,
            format!(
                "column `{name}` is {:?} in row 0 but {:?} in row {r}; expected one value for the whole scenario",
                first,
                value(r)
            ),
        ));
    }
    Ok(first)
}

/// A scenario id that can name a folder or file: non-empty, at most 255
/// bytes, no path separator, `..`, NUL or other control characters.
fn check_scenario_id(id: &str) -> std::result::Result<(), String> {
    if id.is_empty()
        || id.len() > 255
        || id == "."
        || id == ".."
        || id.chars().any(|c| c == '/' || c == '\\' || c.is_control())
    {
        return Err(format!(
            "`scenario_id` is {id:?}; expected 1 to 255 bytes without `/`, `\\`, control characters, and not `.` or `..` (it names output files)"
        ));
    }
    Ok(())
}

/// Reads an AV2 scenario file (see [`super::read_scenario_dir`] for what is filled in).
///
/// Every column is checked before use: its type (strings, bools, int64 or
/// whole-number floats for the integer columns, floats for the
/// coordinates), no nulls, finite coordinates within [`MAX_ABS_POSITION_M`]
/// and [`MAX_ABS_VELOCITY`], categories 0 to 3, timesteps inside
/// `0..num_timestamps` and at most one row per track and timestep,
/// `observed` exactly on the history steps, one value per file of the
/// scenario-wide columns, `num_timestamps` in `2..=`[`MAX_TIMESTAMPS`],
/// a step between the timestamps in [`STEP_NS_RANGE`], and at most
/// [`MAX_STATES`] states in all, so what is allocated is bounded by what
/// the file holds. Each error names the file, the column (and row), what
/// was found and what is expected.
pub fn read_scenario(path: &Path) -> Result<ScenarioTracks> {
    let c = read_columns(path)?;
    let bad = |r: String| DatasetError::format(path, r);
    let rows = c.observed.len();
    let scenario_id = constant(path, "scenario_id", rows, |r| c.scenario_id.value(r))?;
    check_scenario_id(scenario_id).map_err(bad)?;
    let city = constant(path, "city", rows, |r| c.city.value(r))?;
    let focal_name = constant(path, "focal_track_id", rows, |r| c.focal.value(r))?;
    let num = constant(path, "num_timestamps", rows, |r| c.num[r])?;
    let start = constant(path, "start_timestamp", rows, |r| c.start[r])?;
    let end = constant(path, "end_timestamp", rows, |r| c.end[r])?;
    if !(2..=MAX_TIMESTAMPS).contains(&num) {
        return Err(bad(format!(
            "`num_timestamps` is {num}; expected 2 to {MAX_TIMESTAMPS} (Argoverse 2: 110)"
        )));
    }
    // i128: the span of any two int64 timestamps fits.
    let span = end as i128 - start as i128;
    let step = span / (num as i128 - 1);
    let (lo, hi) = STEP_NS_RANGE;
    if span <= 0 || step < lo as i128 || step > hi as i128 {
        return Err(bad(format!(
            "`start_timestamp` {start} to `end_timestamp` {end} over {num} timestamps is a step of {} ns; expected increasing timestamps (ns) {lo} to {hi} ns apart (Argoverse 2: 100000000)",
            span as f64 / (num as f64 - 1.0)
        )));
    }
    let step_ns = step as i64;
    let num = num as usize;
    for r in 0..rows {
        let k = c.timestep[r];
        if k < 0 || k as usize >= num {
            return Err(bad(format!(
                "row {r}: `timestep` is {k}; expected 0 to {} (num_timestamps {num})",
                num - 1
            )));
        }
        let cat = c.category[r];
        if !(0..=3).contains(&cat) {
            return Err(bad(format!(
                "row {r}: `object_category` is {cat}; expected 0 (fragment), 1 (unscored), 2 (scored) or 3 (focal)"
            )));
        }
        for (name, v, limit) in [
            ("position_x", c.px[r], MAX_ABS_POSITION_M),
            ("position_y", c.py[r], MAX_ABS_POSITION_M),
            ("velocity_x", c.vx[r], MAX_ABS_VELOCITY),
            ("velocity_y", c.vy[r], MAX_ABS_VELOCITY),
        ] {
            if v.abs() > limit {
                return Err(bad(format!(
                    "row {r}: `{name}` is {v:e}; expected at most {limit:e} in magnitude"
                )));
            }
        }
        if c.track_id.value(r).is_empty() {
            return Err(bad(format!("row {r}: `track_id` is empty")));
        }
    }
    let obs_steps = (0..rows)
        .filter(|&r| c.observed[r])
        .map(|r| c.timestep[r] as usize + 1)
        .max()
        .ok_or_else(|| bad("no row is `observed`: the scenario has no history".into()))?;
    if let Some(r) = (0..rows).find(|&r| !c.observed[r] && (c.timestep[r] as usize) < obs_steps) {
        return Err(bad(format!(
            "row {r}: timestep {} is not `observed` but the history runs to timestep {}; expected `observed` true exactly on timesteps 0 to {}",
            c.timestep[r],
            obs_steps - 1,
            obs_steps - 1
        )));
    }
    let start_step = if start >= 0 && start % step_ns == 0 {
        (start / step_ns) as u64
    } else {
        0
    };
    let mut order: Vec<&str> = Vec::new();
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut kinds: Vec<Option<AgentKind>> = Vec::new();
    for r in 0..rows {
        let id = c.track_id.value(r);
        let kind = AgentKind::parse(c.object_type.value(r));
        match seen.get(id) {
            None => {
                seen.insert(id, order.len());
                order.push(id);
                kinds.push(kind);
            }
            Some(&slot) if kinds[slot] != kind => {
                return Err(bad(format!(
                    "row {r}: track `{id}` is `{}` here but another type in an earlier row; expected one object_type per track",
                    c.object_type.value(r)
                )));
            }
            Some(_) => {}
        }
    }
    let kept = kinds.iter().filter(|k| k.is_some()).count();
    if kept.saturating_mul(num) > MAX_STATES {
        return Err(bad(format!(
            "{kept} tracks x {num} timestamps = {} states; this reader holds at most {MAX_STATES} per scenario (Argoverse 2: ~10^4)",
            kept.saturating_mul(num)
        )));
    }
    let ids = assign_ids(&order).map_err(bad)?;
    let dt = step_ns as f64 / 1e9;
    let mut tracks: Vec<Option<Track>> = vec![None; order.len()];
    let mut categories = vec![0i64; order.len()];
    for r in 0..rows {
        let name = c.track_id.value(r);
        let slot = seen[name];
        let Some(kind) = kinds[slot] else {
            continue;
        };
        let id = ids[name];
        let track = tracks[slot].get_or_insert_with(|| Track {
            id,
            kind,
            start_step,
            states: vec![AgentState::invalid(id, kind); num],
        });
        let k = c.timestep[r] as usize;
        if track.states[k].valid {
            return Err(bad(format!(
                "row {r}: a second row for track `{name}` at timestep {k}; expected one row per track and timestep"
            )));
        }
        categories[slot] = c.category[r];
        let (length, width) = kind.default_size();
        track.states[k] = AgentState {
            id,
            kind,
            position: P2::new(c.px[r], c.py[r]),
            heading: c.heading[r],
            velocity: V2::new(c.vx[r], c.vy[r]),
            acceleration: V2::zeros(),
            length,
            width,
            lane: None,
            valid: true,
            maneuver: Default::default(),
            is_ego: name == EGO_TRACK_ID,
        };
    }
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
        scenario_id: scenario_id.to_string(),
        city: city.to_string(),
        dt,
        obs_steps,
        fut_steps: num - obs_steps,
        tracks: out,
        focal,
        scored,
        ego,
    })
}
