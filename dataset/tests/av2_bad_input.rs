//! Bad Argoverse 2 scenario files are errors naming the file, the column
//! and what was expected: never a panic, a terabyte allocation or numbers
//! made up from the wrong type. Each file is written here with arrow from a
//! valid export with one thing broken.

use arrow::array::{
    Array, ArrayRef, DictionaryArray, Float32Array, Float64Array, Int32Array, Int64Array,
    LargeStringArray, ListArray, RecordBatch, StringArray,
};
use arrow::datatypes::{Field, Float64Type, Int32Type, Schema};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use trafficloop_dataset::{DatasetError, Window, av2, synthetic};

fn scene() -> trafficloop_core::Scene {
    synthetic::synthetic_scenes(1, Window::AV2).remove(0)
}

/// A valid export's columns.
fn valid_batch() -> RecordBatch {
    av2::scenario_batch(&scene()).unwrap()
}

/// `batch` with column `name` replaced by `array` (of any type).
fn with_column(batch: &RecordBatch, name: &str, array: ArrayRef) -> RecordBatch {
    let schema = batch.schema();
    let fields: Vec<Field> = schema
        .fields()
        .iter()
        .map(|f| {
            if f.name() == name {
                Field::new(name, array.data_type().clone(), true)
            } else {
                f.as_ref().clone()
            }
        })
        .collect();
    let columns: Vec<ArrayRef> = schema
        .fields()
        .iter()
        .zip(batch.columns())
        .map(|(f, c)| {
            if f.name() == name {
                array.clone()
            } else {
                c.clone()
            }
        })
        .collect();
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).unwrap()
}

fn ints(batch: &RecordBatch, name: &str) -> Vec<i64> {
    batch
        .column_by_name(name)
        .unwrap()
        .as_any()
        .downcast_ref::<Int64Array>()
        .unwrap()
        .values()
        .to_vec()
}

fn floats(batch: &RecordBatch, name: &str) -> Vec<f64> {
    batch
        .column_by_name(name)
        .unwrap()
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap()
        .values()
        .to_vec()
}

fn constant_i64(batch: &RecordBatch, name: &str, value: i64) -> RecordBatch {
    let n = batch.num_rows();
    with_column(batch, name, Arc::new(Int64Array::from(vec![value; n])))
}

fn write(dir: &Path, name: &str, batch: &RecordBatch) -> PathBuf {
    let path = dir.join(format!("scenario_{name}.parquet"));
    let file = std::fs::File::create(&path).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).unwrap();
    w.write(batch).unwrap();
    w.close().unwrap();
    path
}

/// Reading `batch` written as `name` fails with a format error naming the
/// file and holding every fragment.
fn rejects(batch: &RecordBatch, name: &str, fragments: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), name, batch);
    let err = av2::read_scenario(&path).expect_err(name);
    assert!(
        matches!(err, DatasetError::Format { .. }),
        "{name}: {err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains(&format!("scenario_{name}.parquet")),
        "{name}: {msg}"
    );
    for f in fragments {
        assert!(msg.contains(f), "{name}: `{f}` not in: {msg}");
    }
}

#[test]
fn timestamps_that_give_no_valid_step_are_errors() {
    let b = valid_batch();
    let start = ints(&b, "start_timestamp")[0];
    let num = ints(&b, "num_timestamps")[0];
    // Spanning less than one nanosecond per step: was a remainder by zero.
    let short = constant_i64(&b, "end_timestamp", start + num - 2);
    rejects(
        &short,
        "short_span",
        &["start_timestamp", "step of", "ns apart"],
    );
    // The widest span int64 holds: was an overflow.
    let wide = constant_i64(
        &constant_i64(&b, "start_timestamp", i64::MIN),
        "end_timestamp",
        i64::MAX,
    );
    rejects(
        &wide,
        "int64_extremes",
        &["-9223372036854775808", "ns apart"],
    );
    // Backwards.
    let back = constant_i64(&b, "end_timestamp", start - 1);
    rejects(&back, "backwards", &["increasing timestamps"]);
}

#[test]
fn num_timestamps_is_bounded_before_anything_is_allocated() {
    let b = valid_batch();
    // Was an attempt to allocate 88 TB.
    let huge = constant_i64(&b, "num_timestamps", 1_000_000_000_000);
    rejects(
        &huge,
        "num_1e12",
        &["`num_timestamps` is 1000000000000", "100000"],
    );
    rejects(
        &constant_i64(&b, "num_timestamps", -3),
        "num_negative",
        &["`num_timestamps` is -3"],
    );
    // Within MAX_TIMESTAMPS, but tracks x timestamps beyond MAX_STATES:
    // 25 one-row tracks of MAX_TIMESTAMPS timestamps.
    let n = 25;
    let num = av2::MAX_TIMESTAMPS;
    assert!(n * num as usize > av2::MAX_STATES);
    let mut few = b.slice(0, n);
    let ids: Vec<String> = (0..n).map(|i| format!("{}", 100 + i)).collect();
    few = with_column(&few, "track_id", Arc::new(StringArray::from(ids)));
    few = with_column(
        &few,
        "focal_track_id",
        Arc::new(StringArray::from(vec!["100"; n])),
    );
    few = with_column(&few, "timestep", Arc::new(Int64Array::from(vec![0i64; n])));
    let start = ints(&b, "start_timestamp")[0];
    few = constant_i64(
        &constant_i64(&few, "num_timestamps", num),
        "end_timestamp",
        start + (num - 1) * 100_000_000,
    );
    rejects(
        &few,
        "over_budget",
        &["25 tracks x 100000 timestamps", "at most 2000000"],
    );
}

#[test]
fn columns_of_the_wrong_type_are_errors_not_numbers() {
    let b = valid_batch();
    // position_x as strings that would parse as numbers.
    let strings: Vec<String> = floats(&b, "position_x")
        .iter()
        .map(|v| v.to_string())
        .collect();
    let s = with_column(&b, "position_x", Arc::new(StringArray::from(strings)));
    rejects(
        &s,
        "position_strings",
        &["column `position_x` is Utf8", "expected double (float64)"],
    );
    // Integers where av2 writes strings, floats where it writes bools.
    let n = b.num_rows();
    let t = with_column(&b, "track_id", Arc::new(Int64Array::from(vec![1i64; n])));
    rejects(
        &t,
        "track_ints",
        &["column `track_id` is Int64", "expected string"],
    );
    let o = with_column(&b, "observed", Arc::new(Float64Array::from(vec![1.0; n])));
    rejects(
        &o,
        "observed_floats",
        &["column `observed` is Float64", "expected bool"],
    );
    // Fractional or non-finite values in an integer column.
    let mut steps: Vec<f64> = ints(&b, "timestep").iter().map(|&k| k as f64).collect();
    steps[3] += 0.5;
    let f = with_column(&b, "timestep", Arc::new(Float64Array::from(steps)));
    rejects(
        &f,
        "timestep_fraction",
        &["row 3", "expected a whole number"],
    );
}

#[test]
fn equivalent_types_are_read_like_av2_writes_them() {
    // Real Argoverse 2 files store the timestamps as doubles; other tools
    // write float32 coordinates, int32 integers, large or dictionary strings.
    let b = valid_batch();
    let as_f64 = |name: &str| -> ArrayRef {
        Arc::new(Float64Array::from(
            ints(&b, name).iter().map(|&v| v as f64).collect::<Vec<_>>(),
        ))
    };
    let mut c = with_column(&b, "start_timestamp", as_f64("start_timestamp"));
    c = with_column(&c, "end_timestamp", as_f64("end_timestamp"));
    let px32: Vec<f32> = floats(&b, "position_x").iter().map(|&v| v as f32).collect();
    c = with_column(&c, "position_x", Arc::new(Float32Array::from(px32)));
    let k32: Vec<i32> = ints(&b, "timestep").iter().map(|&k| k as i32).collect();
    c = with_column(&c, "timestep", Arc::new(Int32Array::from(k32)));
    let city: Vec<String> = (0..b.num_rows()).map(|_| "city".to_string()).collect();
    c = with_column(&c, "city", Arc::new(LargeStringArray::from(city)));
    let ids = b
        .column_by_name("track_id")
        .unwrap()
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap()
        .clone();
    let dict: DictionaryArray<Int32Type> = ids.iter().collect();
    c = with_column(&c, "track_id", Arc::new(dict));

    let dir = tempfile::tempdir().unwrap();
    let plain = av2::read_scenario(&write(dir.path(), "plain", &b)).unwrap();
    let other = av2::read_scenario(&write(dir.path(), "other", &c)).unwrap();
    assert_eq!(other.city, "city");
    assert_eq!(plain.tracks.len(), other.tracks.len());
    assert_eq!(plain.dt, other.dt);
    assert_eq!(plain.focal, other.focal);
    for (p, o) in plain.tracks.iter().zip(&other.tracks) {
        assert_eq!(p.id, o.id);
        for (sp, so) in p.states.iter().zip(&o.states) {
            assert_eq!(sp.valid, so.valid);
            assert!((sp.position.x - so.position.x).abs() < 1e-3);
        }
    }
}

#[test]
fn bad_values_are_errors_naming_the_row_and_column() {
    let b = valid_batch();
    let mut py = floats(&b, "position_y");
    py[2] = f64::NAN;
    let nan = with_column(&b, "position_y", Arc::new(Float64Array::from(py)));
    rejects(&nan, "nan", &["row 2", "`position_y` is NaN", "finite"]);

    let mut vx = floats(&b, "velocity_x");
    vx[1] = 1e300;
    let fast = with_column(&b, "velocity_x", Arc::new(Float64Array::from(vx)));
    rejects(&fast, "fast", &["row 1", "`velocity_x` is 1e300"]);

    let mut cat = ints(&b, "object_category");
    cat[0] = 9;
    let c = with_column(&b, "object_category", Arc::new(Int64Array::from(cat)));
    rejects(&c, "category", &["row 0", "`object_category` is 9"]);

    let mut k = ints(&b, "timestep");
    k[5] = 10_000;
    let t = with_column(&b, "timestep", Arc::new(Int64Array::from(k.clone())));
    rejects(&t, "timestep", &["row 5", "`timestep` is 10000"]);
    k[5] = k[4];
    let dup = with_column(&b, "timestep", Arc::new(Int64Array::from(k)));
    rejects(&dup, "duplicate", &["row 5", "a second row"]);

    let mut num = ints(&b, "num_timestamps");
    let last = num.len() - 1;
    num[last] += 1;
    let v = with_column(&b, "num_timestamps", Arc::new(Int64Array::from(num)));
    rejects(
        &v,
        "varies",
        &["`num_timestamps`", "one value for the whole scenario"],
    );

    let n = b.num_rows();
    let id = with_column(
        &b,
        "scenario_id",
        Arc::new(StringArray::from(vec!["../../escaped"; n])),
    );
    rejects(&id, "traversal", &["`scenario_id` is \"../../escaped\""]);

    // Track ids at the top of the 32-bit range and a non-numeric one (a
    // row of another track made an `AV` track): was an overflow.
    let focal = b
        .column_by_name("focal_track_id")
        .unwrap()
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap()
        .value(0)
        .to_string();
    let mut moved_one = false;
    let ids: Vec<String> = b
        .column_by_name("track_id")
        .unwrap()
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap()
        .iter()
        .map(|s| match s.unwrap() {
            t if t == focal => "4294967295".to_string(),
            _ if !moved_one => {
                moved_one = true;
                "AV".to_string()
            }
            other => other.to_string(),
        })
        .collect();
    let big = with_column(&b, "track_id", Arc::new(StringArray::from(ids)));
    let big = with_column(
        &big,
        "focal_track_id",
        Arc::new(StringArray::from(vec!["4294967295"; n])),
    );
    rejects(&big, "big_ids", &["32-bit agent ids"]);
}

/// The byte range of column `name`'s chunk in a parquet file.
fn column_chunk(path: &Path, name: &str) -> (usize, usize) {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let r = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let rg = r.metadata().row_group(0);
    let col = (0..rg.num_columns())
        .map(|i| rg.column(i))
        .find(|c| c.column_path().string() == name)
        .unwrap();
    let start = col
        .dictionary_page_offset()
        .unwrap_or(col.data_page_offset()) as usize;
    (start, start + col.compressed_size() as usize)
}

#[test]
fn flipped_bytes_in_an_export_are_an_error_not_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene();
    let folder = av2::write_scene(dir.path(), &scene).unwrap();
    let path = folder.join(av2::scenario_file(&scene.id));
    // The export reads back and carries its content checksum.
    let original = av2::read_scenario(&path).unwrap();
    let good = std::fs::read(&path).unwrap();
    assert!(
        good.windows(av2::CONTENT_CRC_KEY.len())
            .any(|w| w == av2::CONTENT_CRC_KEY.as_bytes()),
        "no content checksum in the export"
    );
    for column in [
        "position_x",
        "velocity_y",
        "heading",
        "timestep",
        "track_id",
        "observed",
    ] {
        let (start, end) = column_chunk(&path, column);
        // 64 bytes at the end of the chunk (its values), then every 7th byte alone.
        let flips = std::iter::once((end.saturating_sub(64).max(start), 64))
            .chain((start..end).step_by(7).map(|at| (at, 1)));
        for (from, len) in flips {
            let mut bad = good.clone();
            for b in &mut bad[from..(from + len).min(end)] {
                *b ^= 0x5A;
            }
            std::fs::write(&path, &bad).unwrap();
            match av2::read_scenario(&path) {
                // A flip in page metadata the values do not depend on (its
                // statistics) leaves them intact: then they must be the same.
                Ok(read) => assert!(
                    read.tracks == original.tracks,
                    "{column}: {len} flipped bytes at {from} read as other numbers"
                ),
                Err(e) => {
                    let msg = e.to_string();
                    assert!(msg.contains(&av2::scenario_file(&scene.id)), "{msg}");
                }
            }
        }
    }
    std::fs::write(&path, &good).unwrap();
    av2::read_scenario(&path).unwrap();
}

#[test]
fn map_coordinates_and_lane_lengths_are_bounded() {
    // A lane reaching 1e12 m made DF-RNN resample it into 5e11 points (an
    // 8 TB allocation); such maps are errors naming the lane and the point.
    let scene = scene();
    let cases: [(&str, f64, &[&str]); 2] = [
        (
            "far",
            1e12,
            &["_lane_boundary[", ".x is 1e12", "at most 1e7 m"],
        ),
        ("long", 5e6, &["centerline is", "at most 1e5 m"]),
    ];
    for (name, x, fragments) in cases {
        let dir = tempfile::tempdir().unwrap();
        let folder = av2::write_scene(dir.path(), &scene).unwrap();
        let path = folder.join(av2::map_file(&scene.id));
        let mut doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let lane = doc["lane_segments"]
            .as_object_mut()
            .unwrap()
            .values_mut()
            .next()
            .unwrap();
        for side in ["left_lane_boundary", "right_lane_boundary"] {
            let pts = lane[side].as_array_mut().unwrap();
            let last = pts.len() - 1;
            pts[last]["x"] = x.into();
        }
        std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
        let msg = av2::read_scenario_dir(&folder).unwrap_err().to_string();
        assert!(msg.contains(&av2::map_file(&scene.id)), "{name}: {msg}");
        for f in fragments {
            assert!(msg.contains(f), "{name}: `{f}` not in {msg}");
        }
    }
}

#[test]
fn a_small_file_that_decodes_to_gigabytes_is_an_error() {
    // One 1 MiB city name, dictionary-encoded, in 1500 rows: a ~1 MiB file
    // whose column decodes to 1.5 GiB of strings (no arrow schema in the
    // file, so the reader materialises them).
    let b = valid_batch();
    let rows = 1500;
    let c = arrow::compute::concat_batches(&b.schema(), &vec![b.slice(0, 1); rows]).unwrap();
    let long = "x".repeat(1 << 20);
    let values = StringArray::from(vec![long.as_str()]);
    let keys = Int32Array::from(vec![0; rows]);
    let city = DictionaryArray::<Int32Type>::try_new(keys, Arc::new(values)).unwrap();
    let c = with_column(&c, "city", Arc::new(city));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scenario_bomb.parquet");
    let props = parquet::file::properties::WriterProperties::builder()
        .set_dictionary_page_size_limit(4 << 20)
        .set_statistics_enabled(parquet::file::properties::EnabledStatistics::None)
        .build();
    let opts = parquet::arrow::arrow_writer::ArrowWriterOptions::new()
        .with_properties(props)
        .with_skip_arrow_metadata(true);
    let mut w = parquet::arrow::ArrowWriter::try_new_with_options(
        std::fs::File::create(&path).unwrap(),
        c.schema(),
        opts,
    )
    .unwrap();
    w.write(&c).unwrap();
    w.close().unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size < 4 << 20, "{size} bytes");
    let msg = av2::read_scenario(&path).unwrap_err().to_string();
    assert!(
        msg.contains("scenario_bomb.parquet") && msg.contains("decode to more than 1024 MiB"),
        "{msg}"
    );
}

/// `ARROW:schema` values `cargo fuzz` made from our own exports (flipped
/// bytes in the base64 flatbuffer) on which arrow-ipc panics while the
/// parquet reader decodes them: "Int type with bit width of 822083648 and
/// signed of true not supported" (target av2_scenario) and "Type NONE not
/// supported" (target av2_submission).
const BAD_ARROW_SCHEMAS: [&str; 2] = [
    concat!(
        "/////6ADAAAQAAAAAAAKAAwABgAFAAgACgAAAAABBAAMAAAACAAIAAAABAAIAAAABAAAABAAAAA8AwAA/AIAAMwC",
        "AACIAgAAUAIAABQCAADgAQAAsAEAAHwBAABIAQAAGAEAANwAAACgAAAAZAAAADAAAAAEAAAAFP3//wAAAQUQAAAA",
        "GAAAAAQAAAAAAAAABAAAAGNpdHkAAAAAAP3//zz9//8AAAEFEAAAACAAAAAEAAAAAAAAAA4AAABmb2NhbF90cmFj",
        "a19pZAAAMP3//2z9//8AAAECEAAAACAAAAAEAAAAAAAAAA4AAABudW1fdGltZXN0YW1wcwAABP7//wAAAAFAAAAx",
        "pP3//wAAAQIQAAAAIAAAAAQAAAAAAAAADQAAAGVuZF90aW1lc3RhbXAAAAA8/v//AAAAAUAAAADc/f//AAABAhAA",
        "AAAgAAAABAAAAAAAAAAPAAAAc3RhcnRfdGltZXN0YW1wAHT+//8AAAABQAAAABT+//8AAAEFEAAAABwAAAAEAAAA",
        "AAAAAAsAAABzY2VuYXJpb19pZAAE/v//QP7//wAAAQMQAAAAHAAAAAQAAAAAAAAACgAAAHZlbG9jaXR5X3kAAEL/",
        "//8AAAIAcP7//wAAAQMQAAAAHAAAAAQAAAAAAAAACgAAAHZlbG9jaXR5X3gAAHL///8AAAIAoP7//wAAAQMQAAAA",
        "GAAAAAQAAAAAAAAABwAAAGhlYWRpbmcAnv///wAAAgDM/v//AAABAxAAAAAcAAAABAAAAAAAAAAKAAAAcG9zaXRp",
        "b25feQAAzv///wAAAgD8/v//AAABAxAAAAAkAAAABAAAAAAAAAAKAAAAcG9zaXRpb25feAAAAAAGAAgABgAGAAAA",
        "AAACADT///8AAAECEAAAABwAAAAEAAAAAAAAAAgAAAB0aW1lc3RlcAAAAADI////AAAAAUAAAABo////AAABAhAA",
        "AAAoAAAABAAAAAAAAAAPAAAAb2JqZWN0X2NhdGVnb3J5AAgADAAIAAcACAAAAAAAAAFAAAAAqP///wAAAQUQAAAA",
        "HAAAAAQAAAAAAAAACwAAAG9iamVjdF90eXBlAJj////U////AAABBRAAAAAcAAAABAAAAAAAAAAIAAAAdHJhY2tf",
        "aWQAAAAAxP///xAAFAAIAAYABwAMAAAAEAAQAAAAAAABBhAAAAAgAAAABAAAAAAAAAAIAAAAb2JzZXJ2ZWQAAAAA",
        "BAAEAAQAAAAAAAAA",
    ),
    concat!(
        "/////9gBAAAQAAAAAAAKAAwACgAJAAQACgAAABAAAAAAAQQACAAIAAAABAAIAAAABAAAAAUAAAB8AQAAOAEAAPwA",
        "AABwAAAABAAAAKz+//8YAAAADAAAAAAAAAw8AAAAAQAAAAgAAACg/v//mP///xAAAAAUAAAAAAABAxAAAAAu////",
        "AAACAAAAAAAEAAAAaXRlbQAAAAAWAAAAcHJlZGljdGVkX3RyYWplY3RvcnlfeQAAFP///xgAAAAMAAAAAAAADEwA",
        "AAABAAAAGAAAAAj///8QABQAEAAOAA8ABAAAAAgAEAAAABAAAAAUAAAAAAABAxAAAACm////AAACAAAAAAAEAAAA",
        "aXRlbQAAAAAWAAAAcHJlZGljdGVkX3RyYWplY3RvcnlfeAAAEAAWABAAAAAPAAQAAAAIABAAAAAYAAAAHAAAAAAA",
        "AAMYAAAAAAAGAAgABgAGAAAAAAACAAAAAAALAAAAcHJvYmFiaWxpdHkA1P///xQAAAAMAAAAAAAABQwAAAAAAAAA",
        "xP///wgAAAB0cmFja19pZAAAAAAQABQAEAAAAA8ABAAAAAgAEAAAABgAAAAMAAAAAAAABRAAAAAAAAAABAAEAAQA",
        "AAALAAAAc2NlbmFyaW9faWQA",
    ),
];

/// `batch` written to `path` with `ARROW:schema` set to `schema`.
fn write_with_arrow_schema(path: &Path, batch: &RecordBatch, schema: &str) {
    let props = parquet::file::properties::WriterProperties::builder()
        .set_key_value_metadata(Some(vec![parquet::file::metadata::KeyValue::new(
            "ARROW:schema".to_string(),
            schema.to_string(),
        )]))
        .build();
    let opts = parquet::arrow::arrow_writer::ArrowWriterOptions::new()
        .with_properties(props)
        .with_skip_arrow_metadata(true);
    let file = std::fs::File::create(path).unwrap();
    let mut w =
        parquet::arrow::ArrowWriter::try_new_with_options(file, batch.schema(), opts).unwrap();
    w.write(batch).unwrap();
    w.close().unwrap();
}

#[test]
fn a_malformed_embedded_arrow_schema_is_ignored_not_a_panic() {
    let scene = scene();
    let dir = tempfile::tempdir().unwrap();
    for (i, schema) in BAD_ARROW_SCHEMAS.iter().enumerate() {
        // The columns are read from the parquet schema, as from files without the hint.
        let path = dir.path().join(format!("scenario_bad_schema_{i}.parquet"));
        write_with_arrow_schema(&path, &valid_batch(), schema);
        let tracks = av2::read_scenario(&path).unwrap();
        assert_eq!(tracks.scenario_id, scene.id);
        assert_eq!(tracks.tracks.len(), scene.tracks.len());
        let path = dir
            .path()
            .join(format!("submission_bad_schema_{i}.parquet"));
        let forecast = |x: f64| Some(vec![Some(x); scene.fut_steps]);
        let columns: Vec<(&str, ArrayRef)> = vec![
            (
                "scenario_id",
                Arc::new(StringArray::from(vec![scene.id.as_str()])),
            ),
            (
                "track_id",
                Arc::new(StringArray::from(vec![av2::track_id_of(
                    &scene,
                    scene.focal,
                )])),
            ),
            ("probability", Arc::new(Float64Array::from(vec![1.0]))),
            (
                "predicted_trajectory_x",
                Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>([
                    forecast(1.0),
                ])),
            ),
            (
                "predicted_trajectory_y",
                Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>([
                    forecast(2.0),
                ])),
            ),
        ];
        write_with_arrow_schema(&path, &RecordBatch::try_from_iter(columns).unwrap(), schema);
        let sub = av2::read_submission(&path).unwrap();
        assert_eq!(sub.rows, 1);
    }
}

/// The parquet file at `path` with its footer rewritten so the first
/// column chunk of the first row group starts at byte -1, as a flipped
/// footer byte can make it.
fn with_negative_chunk_offset(path: &Path) {
    use parquet::file::metadata::{ParquetMetaDataReader, ParquetMetaDataWriter};
    let bytes = std::fs::read(path).unwrap();
    let meta = ParquetMetaDataReader::new()
        .parse_and_finish(&std::fs::File::open(path).unwrap())
        .unwrap();
    let n = bytes.len();
    let footer = u32::from_le_bytes(bytes[n - 8..n - 4].try_into().unwrap()) as usize;
    let mut groups = meta.row_groups().to_vec();
    let mut columns = groups[0].columns().to_vec();
    columns[0] = columns[0]
        .clone()
        .into_builder()
        .set_dictionary_page_offset(None)
        .set_data_page_offset(-1)
        .build()
        .unwrap();
    groups[0] = groups[0]
        .clone()
        .into_builder()
        .set_column_metadata(columns)
        .build()
        .unwrap();
    let meta = meta.into_builder().set_row_groups(groups).build();
    let mut out = bytes[..n - 8 - footer].to_vec();
    ParquetMetaDataWriter::new(&mut out, &meta)
        .finish()
        .unwrap();
    std::fs::write(path, out).unwrap();
}

#[test]
fn a_negative_column_chunk_offset_is_an_error_not_a_panic() {
    // parquet's reader asserts offsets >= 0 ("column start and length
    // should not be negative"); found by `cargo fuzz` (target av2_scenario_dir).
    let scene = scene();
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "negative_offset", &valid_batch());
    with_negative_chunk_offset(&path);
    let msg = av2::read_scenario(&path).unwrap_err().to_string();
    assert!(
        msg.contains("scenario_negative_offset.parquet")
            && msg.contains("row group 0, column `observed`: the footer puts its data at byte -1"),
        "{msg}"
    );
    let path = dir.path().join("submission_negative_offset.parquet");
    let columns: Vec<(&str, ArrayRef)> = vec![
        (
            "scenario_id",
            Arc::new(StringArray::from(vec![scene.id.as_str()])),
        ),
        ("track_id", Arc::new(StringArray::from(vec!["1"]))),
        ("probability", Arc::new(Float64Array::from(vec![1.0]))),
        (
            "predicted_trajectory_x",
            Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>([Some(
                vec![Some(1.0)],
            )])),
        ),
        (
            "predicted_trajectory_y",
            Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>([Some(
                vec![Some(2.0)],
            )])),
        ),
    ];
    let batch = RecordBatch::try_from_iter(columns).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(
        std::fs::File::create(&path).unwrap(),
        batch.schema(),
        None,
    )
    .unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    with_negative_chunk_offset(&path);
    let msg = av2::read_submission(&path).unwrap_err().to_string();
    assert!(
        msg.contains("submission_negative_offset.parquet")
            && msg.contains("column `scenario_id`: the footer puts its data at byte -1"),
        "{msg}"
    );
}
