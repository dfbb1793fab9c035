//! Small helpers to write and read parquet files of plain arrow columns,
//! with errors that name the file and the column.

use crate::RunDirError;
use arrow::array::{Array, ArrayRef, RecordBatch};
use arrow::datatypes::Schema;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;
use trafficloop_dataset::parquet_input::{check_column_chunks, guarded_batches, without_panics};

/// Writes one record batch of `columns` (matching `schema`) to `path`.
pub(super) fn write_parquet(
    path: &Path,
    schema: Arc<Schema>,
    columns: Vec<ArrayRef>,
) -> Result<(), RunDirError> {
    let bad =
        |e: &dyn std::fmt::Display| RunDirError::bad_file(path, format!("writing parquet: {e}"));
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| bad(&e))?;
    let file = std::fs::File::create(path).map_err(|e| RunDirError::io(path, e))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .build();
    let mut writer = ArrowWriter::try_new(file, schema, Some(props)).map_err(|e| bad(&e))?;
    writer.write(&batch).map_err(|e| bad(&e))?;
    writer.close().map_err(|e| bad(&e))?;
    Ok(())
}

/// Opens the parquet file `path` for reading batches: its footer decoded
/// under [`without_panics`] and checked by [`check_column_chunks`], so a
/// corrupt file is an error naming it, never a panic
/// ([`trafficloop_dataset::parquet_input`]). The default options keep the
/// writer's embedded arrow schema, so batches have the exact types written.
pub fn open_parquet(path: &Path) -> Result<ParquetRecordBatchReaderBuilder<File>, RunDirError> {
    let file = File::open(path).map_err(|e| RunDirError::io(path, e))?;
    let builder = without_panics(|| ParquetRecordBatchReaderBuilder::try_new(file))
        .map_err(|e| unreadable(path, &e))?
        .map_err(|e| unreadable(path, &e))?;
    check_column_chunks(path, builder.metadata()).map_err(|e| unreadable(path, &e))?;
    Ok(builder)
}

fn unreadable(path: &Path, e: &dyn std::fmt::Display) -> RunDirError {
    RunDirError::bad_file(path, format!("not a readable parquet file: {e}"))
}

/// Reads every record batch of the parquet file `path` ([`open_parquet`]).
pub(super) fn read_parquet(path: &Path) -> Result<Vec<RecordBatch>, RunDirError> {
    let reader = open_parquet(path)?
        .build()
        .map_err(|e| unreadable(path, &e))?;
    guarded_batches(reader)
        .map(|b| b.map_err(|e| unreadable(path, &e)))
        .collect()
}

/// Column `name` of `batch` as array type `T`, or an error naming the file,
/// the column and the type expected.
pub(super) fn column<'b, T: Array + 'static>(
    path: &Path,
    batch: &'b RecordBatch,
    name: &str,
    expected: &str,
) -> Result<&'b T, RunDirError> {
    let col = batch.column_by_name(name).ok_or_else(|| {
        RunDirError::bad_file(path, format!("missing column `{name}` ({expected})"))
    })?;
    col.as_any().downcast_ref::<T>().ok_or_else(|| {
        RunDirError::bad_file(
            path,
            format!(
                "column `{name}` has type {}, expected {expected}",
                col.data_type()
            ),
        )
    })
}

/// Fails when the non-nullable column `name` is null at `r` (row `row` of the file).
pub(super) fn required(
    path: &Path,
    name: &str,
    a: &dyn Array,
    r: usize,
    row: usize,
) -> Result<(), RunDirError> {
    if a.is_null(r) {
        Err(RunDirError::bad_file(
            path,
            format!("column `{name}` is null at row {row}; it must have a value"),
        ))
    } else {
        Ok(())
    }
}
