//! Reading parquet files that may be corrupt or hostile: every parquet
//! reader of trafficloop (Argoverse 2 scenarios and submissions here, run
//! folders in `trafficloop-rundir`) goes through this module, so a bad file
//! is an error naming it, never a panic, a hang or an unbounded allocation.
//!
//! The parquet crate returns errors for most corrupt data, but not all: it
//! asserts on some footers (checked here before decoding,
//! [`check_column_chunks`]) and some pages (a bit-packed run wider than its
//! integer type, definition levels past their buffer: found by `cargo
//! fuzz`), and its run-length and dictionary encodings let a few kilobytes
//! declare billions of rows. [`read_bounded`] bounds the rows before
//! decoding and the decoded bytes while decoding, and runs the decoder
//! under [`without_panics`].

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Once;

use arrow::record_batch::{RecordBatch, RecordBatchReader};
use parquet::arrow::arrow_reader::{
    ArrowReaderOptions, ParquetRecordBatchReader, ParquetRecordBatchReaderBuilder,
};
use parquet::file::metadata::ParquetMetaData;

use crate::DatasetError;
use crate::error::Result;

/// Bounds on what one parquet file may hold, with what a row is (for the
/// message when a file goes past them).
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Most rows the footer may declare.
    pub max_rows: u64,
    /// Most bytes the columns may decode to (arrow's memory size).
    pub max_decoded_bytes: usize,
    /// What one row is, for messages: "one row per agent state".
    pub row: &'static str,
}

/// A file's rows as one record batch, with the footer's key-value metadata.
#[derive(Debug)]
pub struct Decoded {
    /// Every row, in file order.
    pub batch: RecordBatch,
    /// The footer's key-value metadata: (key, value) pairs.
    pub metadata: Vec<(String, Option<String>)>,
}

impl Decoded {
    /// The value of footer key `key`, if the file has it.
    pub fn value_of(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_deref().unwrap_or(""))
    }
}

/// Rows decoded per batch: the decoded-bytes bound is checked after each.
const BATCH_ROWS: usize = 256;

/// Reads every row of the parquet file `path` within `limits`. `expected`
/// ends the message of a file that is not parquet at all ("expected an
/// Argoverse 2 submission ..."); an empty file is an error.
pub fn read_bounded(path: &Path, limits: &Limits, expected: &str) -> Result<Decoded> {
    let file = std::fs::File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let unreadable = |e: parquet::errors::ParquetError| {
        DatasetError::format(
            path,
            format!("not a readable parquet file ({e}); {expected}"),
        )
    };
    let corrupt = |e: &dyn std::fmt::Display| {
        DatasetError::format(path, format!("parquet data is corrupt: {e}"))
    };
    let builder = without_panics(|| {
        ParquetRecordBatchReaderBuilder::try_new_with_options(file, reader_options())
    })
    .map_err(|e| corrupt(&e))?
    .map_err(unreadable)?;
    check_column_chunks(path, builder.metadata())?;
    let footer = builder.metadata().file_metadata();
    let metadata = footer
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone()))
                .collect()
        })
        .unwrap_or_default();
    let declared = footer.num_rows();
    if declared < 0 || declared as u64 > limits.max_rows {
        return Err(DatasetError::format(
            path,
            format!(
                "the file declares {declared} rows; expected {}, at most {}",
                limits.row, limits.max_rows
            ),
        ));
    }
    let reader = builder
        .with_batch_size(BATCH_ROWS)
        .build()
        .map_err(unreadable)?;
    let schema = reader.schema();
    let mut batches: Vec<RecordBatch> = Vec::new();
    let mut decoded = 0usize;
    for batch in guarded_batches(reader) {
        let batch = batch.map_err(|e| corrupt(&e))?;
        decoded += batch.get_array_memory_size();
        if decoded > limits.max_decoded_bytes {
            return Err(DatasetError::format(
                path,
                format!(
                    "the columns decode to more than {} MiB; {} rows of {} need far less (are its strings or lists megabytes long?)",
                    limits.max_decoded_bytes >> 20,
                    limits.max_rows,
                    limits.row
                ),
            ));
        }
        batches.push(batch);
    }
    let batch = arrow::compute::concat_batches(&schema, &batches).map_err(|e| corrupt(&e))?;
    if batch.num_rows() == 0 {
        return Err(DatasetError::format(
            path,
            format!("the file has no rows; expected {}", limits.row),
        ));
    }
    Ok(Decoded { batch, metadata })
}

/// Options of the parquet readers of trafficloop: the `ARROW:schema` the
/// writer may embed (a flatbuffer, base64, in the file metadata) is not
/// decoded. It is only a hint of the arrow types, every column is checked
/// and converted from the parquet schema anyway, and arrow-ipc panics on a
/// malformed one ("Int type with bit width of 822083648", "Type NONE not
/// supported": found by `cargo fuzz`) instead of returning an error.
pub fn reader_options() -> ArrowReaderOptions {
    ArrowReaderOptions::new().with_skip_arrow_metadata(true)
}

/// Checks what parquet's reader asserts about the footer (it panics on
/// it: "column start and length should not be negative", found by `cargo
/// fuzz`): every column chunk starts at an offset >= 0 and is >= 0 bytes.
pub fn check_column_chunks(path: &Path, meta: &ParquetMetaData) -> Result<()> {
    for (g, group) in meta.row_groups().iter().enumerate() {
        for c in group.columns() {
            let start = c.dictionary_page_offset().unwrap_or(c.data_page_offset());
            let len = c.compressed_size();
            if start < 0 || len < 0 {
                return Err(DatasetError::format(
                    path,
                    format!(
                        "row group {g}, column `{}`: the footer puts its data at byte {start}, {len} bytes long; expected an offset and a length >= 0 (the file is corrupt)",
                        c.column_path().string()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The batches of `reader`, each decoded under [`without_panics`]: a
/// decoder panic is an `Err` like a decoding error (with its message) and
/// ends the batches.
pub fn guarded_batches(
    reader: ParquetRecordBatchReader,
) -> impl Iterator<Item = std::result::Result<RecordBatch, String>> {
    let mut reader = Some(reader);
    std::iter::from_fn(move || match without_panics(|| reader.as_mut()?.next()) {
        Ok(batch) => batch.map(|b| b.map_err(|e| e.to_string())),
        Err(panic) => {
            reader = None;
            Some(Err(panic))
        }
    })
}

thread_local! {
    /// How many [`without_panics`] calls are running on this thread.
    static GUARDED: Cell<u32> = const { Cell::new(0) };
}

/// Runs `decode` and returns its value, or the panic's message if it
/// panicked: for third-party decoders that assert on corrupt input (the
/// `parquet` and `arrow` crates) where a bad file must be an error. Nothing
/// is printed for a panic inside it: a process-wide panic hook, installed
/// on the first call around whichever hook was there, stays quiet while a
/// guard runs on the panicking thread and defers to the previous hook
/// otherwise. What `decode` captured must not be used after a panic: the
/// callers drop the reader with the error.
pub fn without_panics<T>(decode: impl FnOnce() -> T) -> std::result::Result<T, String> {
    static QUIET_HOOK: Once = Once::new();
    QUIET_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if GUARDED.with(Cell::get) == 0 {
                previous(info);
            }
        }));
    });
    GUARDED.with(|g| g.set(g.get() + 1));
    let out = catch_unwind(AssertUnwindSafe(decode));
    GUARDED.with(|g| g.set(g.get() - 1));
    out.map_err(|payload| {
        let message = payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "no message".into());
        format!("the decoder failed ({message})")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_the_guard_is_an_error_and_the_guard_unwinds() {
        let err = without_panics(|| -> u32 { panic!("bit width {}", 99) }).unwrap_err();
        assert_eq!(err, "the decoder failed (bit width 99)");
        assert_eq!(without_panics(|| 7).unwrap(), 7);
        // Nested guards keep the count right: after both, none is active.
        let inner = without_panics(|| without_panics(|| -> () { panic!("inner") }));
        assert!(inner.unwrap().is_err());
        assert_eq!(GUARDED.with(Cell::get), 0);
    }
}
