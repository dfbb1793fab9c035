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

/// Rows per row group of the run tables a run writes while it goes on:
/// the writer holds one row group in memory, so this bounds what a long
/// run's tables cost in memory. A table this size or smaller is one row
/// group, as it was before the tables were streamed.
pub const TRACK_ROWS_PER_GROUP: usize = 1 << 16;

/// A parquet file written batch by batch, each batch at most one row
/// group, with errors that name the file.
pub(crate) struct ParquetSink {
    path: std::path::PathBuf,
    schema: Arc<Schema>,
    writer: ArrowWriter<File>,
}

impl ParquetSink {
    /// Creates `path` for rows of `schema`, `rows_per_group` rows to a row
    /// group, snappy-compressed or not.
    pub(crate) fn create(
        path: &Path,
        schema: Arc<Schema>,
        rows_per_group: usize,
        snappy: bool,
    ) -> Result<Self, RunDirError> {
        let file = File::create(path).map_err(|e| RunDirError::io(path, e))?;
        let mut props =
            WriterProperties::builder().set_max_row_group_row_count(Some(rows_per_group));
        if snappy {
            props = props.set_compression(Compression::SNAPPY);
        }
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(props.build()))
            .map_err(|e| writing(path, &e))?;
        Ok(Self {
            path: path.to_owned(),
            schema,
            writer,
        })
    }

    /// Appends one batch of `columns`.
    pub(crate) fn write(&mut self, columns: Vec<ArrayRef>) -> Result<(), RunDirError> {
        let batch = RecordBatch::try_new(self.schema.clone(), columns)
            .map_err(|e| writing(&self.path, &e))?;
        self.writer
            .write(&batch)
            .map_err(|e| writing(&self.path, &e))
    }

    /// Writes the footer.
    pub(crate) fn close(self) -> Result<(), RunDirError> {
        self.writer.close().map_err(|e| writing(&self.path, &e))?;
        Ok(())
    }
}

/// A parquet file written row by row: rows of type `R` are buffered and
/// turned into columns (`columns`, in the schema's order) a row group at a
/// time, so at most one row group is held in memory.
pub(crate) struct RowGroupWriter<R> {
    sink: ParquetSink,
    rows: Vec<R>,
    rows_per_group: usize,
    columns: ToColumns<R>,
}

/// Turns a row group's rows into its columns, in the schema's order.
type ToColumns<R> = Box<dyn Fn(&[R]) -> Vec<ArrayRef> + Send>;

impl<R> RowGroupWriter<R> {
    /// Creates `path` for rows of `schema`, snappy-compressed, whose
    /// columns `columns` builds.
    pub(crate) fn create(
        path: &Path,
        schema: Arc<Schema>,
        rows_per_group: usize,
        columns: impl Fn(&[R]) -> Vec<ArrayRef> + Send + 'static,
    ) -> Result<Self, RunDirError> {
        Ok(Self {
            sink: ParquetSink::create(path, schema, rows_per_group, true)?,
            rows: Vec::new(),
            rows_per_group,
            columns: Box::new(columns),
        })
    }

    /// Appends one row, writing a row group when the buffer is full.
    pub(crate) fn push(&mut self, row: R) -> Result<(), RunDirError> {
        self.rows.push(row);
        if self.rows.len() == self.rows_per_group {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the last rows and the footer.
    pub(crate) fn close(mut self) -> Result<(), RunDirError> {
        if !self.rows.is_empty() {
            self.flush()?;
        }
        self.sink.close()
    }

    /// Writes the rows as one batch and empties the buffer, keeping its
    /// capacity for the next row group.
    fn flush(&mut self) -> Result<(), RunDirError> {
        self.sink.write((self.columns)(&self.rows))?;
        self.rows.clear();
        Ok(())
    }
}

fn writing(path: &Path, e: &dyn std::fmt::Display) -> RunDirError {
    RunDirError::bad_file(path, format!("writing parquet: {e}"))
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
    batches(path)?.collect()
}

/// The record batches of the parquet file `path` ([`open_parquet`]), one
/// at a time: a reader that keeps little of a large file.
pub(super) fn batches(
    path: &Path,
) -> Result<impl Iterator<Item = Result<RecordBatch, RunDirError>> + '_, RunDirError> {
    let reader = open_parquet(path)?
        .build()
        .map_err(|e| unreadable(path, &e))?;
    Ok(guarded_batches(reader).map(move |b| b.map_err(|e| unreadable(path, &e))))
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
