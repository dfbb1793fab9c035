//! Joins the per-run files of a run directory into the suite-level files.

use anyhow::{Context, Result};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::Path;

/// Concatenates parquet files of one schema into `out` (temp + rename).
/// With no inputs nothing is written.
pub fn concat_parquet(inputs: &[std::path::PathBuf], out: &Path) -> Result<()> {
    let Some(first) = inputs.first() else {
        return Ok(());
    };
    let tmp = out.with_extension("parquet.tmp");
    let schema = ParquetRecordBatchReaderBuilder::try_new(
        std::fs::File::open(first).with_context(|| format!("opening {}", first.display()))?,
    )?
    .schema()
    .clone();
    let mut w = ArrowWriter::try_new(std::fs::File::create(&tmp)?, schema, None)?;
    for input in inputs {
        let file =
            std::fs::File::open(input).with_context(|| format!("opening {}", input.display()))?;
        let reader = ParquetRecordBatchReaderBuilder::try_new(file)
            .with_context(|| format!("reading {}", input.display()))?
            .build()?;
        for batch in reader {
            w.write(&batch.with_context(|| format!("reading {}", input.display()))?)?;
        }
    }
    w.close()?;
    std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}
