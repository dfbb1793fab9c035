//! Joins the per-run files of a run directory into the suite-level files.

use crate::scenario::columns::open_parquet;
use anyhow::{Context, Result, anyhow, bail};
use parquet::arrow::ArrowWriter;
use parquet::file::properties::WriterProperties;
use std::path::Path;
use trafficloop_dataset::parquet_input::guarded_batches;

/// Concatenates parquet files of one schema into `out` (temp + rename),
/// `rows_per_group` rows to a row group (the writer holds one in memory).
/// With no inputs nothing is written; a corrupt input or one of another
/// schema is an error naming it, and leaves no file behind.
pub fn concat_parquet(
    inputs: &[std::path::PathBuf],
    out: &Path,
    rows_per_group: usize,
) -> Result<()> {
    if inputs.is_empty() {
        return Ok(());
    }
    let tmp = out.with_extension("parquet.tmp");
    let written = write_all(inputs, &tmp, rows_per_group);
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written?;
    std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}

fn write_all(inputs: &[std::path::PathBuf], tmp: &Path, rows_per_group: usize) -> Result<()> {
    let mut writer: Option<(ArrowWriter<std::fs::File>, arrow::datatypes::SchemaRef)> = None;
    for input in inputs {
        let reading = || format!("reading {}", input.display());
        let builder = open_parquet(input)?;
        let schema = builder.schema().clone();
        let w = match &mut writer {
            Some((w, first)) => {
                if first != &schema {
                    bail!(
                        "{}: its columns differ from {}'s; every run folder of one suite has the same tables (was it written by another trafficloop version?)",
                        input.display(),
                        inputs[0].display()
                    );
                }
                w
            }
            None => {
                let props = WriterProperties::builder()
                    .set_max_row_group_row_count(Some(rows_per_group))
                    .build();
                let file = std::fs::File::create(tmp)?;
                let w = ArrowWriter::try_new(file, schema.clone(), Some(props))?;
                &mut writer.insert((w, schema)).0
            }
        };
        let reader = builder.build().with_context(reading)?;
        for batch in guarded_batches(reader) {
            w.write(&batch.map_err(|e| anyhow!(e)).with_context(reading)?)?;
        }
    }
    if let Some((w, _)) = writer {
        w.close()?;
    }
    Ok(())
}
