//! The run-directory files read back exactly what was written, and broken
//! files give errors naming the file and the column.

mod common;

use arrow::array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use common::fixture;
use std::sync::Arc;
use trafficloop_rundir::scenario::{
    self as rundata, read_forecasts, read_tracks, write_forecasts, write_tracks,
};

#[test]
fn tracks_and_forecasts_round_trip_exactly() {
    let fx = fixture(0);
    let dir = tempfile::tempdir().unwrap();
    let tp = dir.path().join("tracks.parquet");
    write_tracks(&tp, &fx.name, &fx.tracks).unwrap();
    assert_eq!(read_tracks(&tp).unwrap(), fx.tracks);
    let fp = dir.path().join("forecasts.parquet");
    write_forecasts(&fp, &fx.name, &fx.forecasts).unwrap();
    assert_eq!(read_forecasts(&fp).unwrap(), fx.forecasts);
}

#[test]
fn a_scenario_dir_round_trips() {
    let fx = fixture(0);
    let dir = tempfile::tempdir().unwrap();
    rundata::write_scenario_dir(dir.path(), &fx.log()).unwrap();
    let back = rundata::read_scenario_dir(dir.path()).unwrap();
    assert_eq!(back.tracks, fx.tracks);
    assert_eq!(back.forecasts, fx.forecasts);
    assert_eq!(back.events, fx.events);
    assert_eq!(back.meta.signals, fx.signals);
    assert_eq!(back.meta.ego_plans, fx.ego_plans);
    assert_eq!(back.map.spec().lanes, fx.map.spec().lanes);
}

#[test]
fn missing_column_and_bad_kind_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tracks.parquet");
    let schema = Arc::new(arrow::datatypes::Schema::new(vec![
        arrow::datatypes::Field::new("step", arrow::datatypes::DataType::UInt64, false),
        arrow::datatypes::Field::new("agent_id", arrow::datatypes::DataType::UInt32, false),
    ]));
    let cols: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from(vec![0u64])),
        Arc::new(UInt32Array::from(vec![1u32])),
    ];
    let batch = RecordBatch::try_new(schema.clone(), cols).unwrap();
    let mut w =
        parquet::arrow::ArrowWriter::try_new(std::fs::File::create(&path).unwrap(), schema, None)
            .unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    let err = read_tracks(&path).unwrap_err().to_string();
    assert!(
        err.contains("tracks.parquet") && err.contains("missing column `kind`"),
        "{err}"
    );

    let fx = fixture(0);
    write_tracks(&path, "s", &fx.tracks[..1]).unwrap();
    let mut batches = Vec::new();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
        std::fs::File::open(&path).unwrap(),
    )
    .unwrap()
    .build()
    .unwrap();
    for b in reader {
        batches.push(b.unwrap());
    }
    let b = &batches[0];
    let idx = b.schema().index_of("kind").unwrap();
    let mut cols = b.columns().to_vec();
    cols[idx] = Arc::new(StringArray::from_iter_values(
        (0..b.num_rows()).map(|_| "spaceship"),
    ));
    let broken = RecordBatch::try_new(b.schema(), cols).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(
        std::fs::File::create(&path).unwrap(),
        b.schema(),
        None,
    )
    .unwrap();
    w.write(&broken).unwrap();
    w.close().unwrap();
    let err = read_tracks(&path).unwrap_err().to_string();
    assert!(err.contains("`kind`") && err.contains("spaceship"), "{err}");
    let _ = Float64Array::from(vec![0.0]);
}

#[test]
fn a_missing_run_dir_says_what_it_expected() {
    let dir = tempfile::tempdir().unwrap();
    let err = rundata::scenario_dirs(dir.path()).unwrap_err().to_string();
    assert!(
        err.contains("scenarios") && err.contains("trafficloop run"),
        "{err}"
    );
}
