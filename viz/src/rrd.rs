//! A deterministic `.rrd` writer: rerun's own chunk builder and encoder, with
//! every id chosen by us instead of drawn from the clock.
//!
//! `RecordingStream` stamps the store-info message and every row with a
//! wall-clock TUID and adds a `log_time` timeline, so two runs of the same
//! data never give the same bytes. Here rows are collected per entity, get
//! row ids from a counter in logging order (so "latest at" ordering at equal
//! times is the logging order), and are encoded with `re_log_encoding`'s
//! `Encoder` without the optional footer (see [`encoder`]).

use crate::VizError;
use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{Encoder, EncodingOptions};
use rerun::external::re_log_types::{
    LogMsg, SetStoreInfo, StoreId, StoreInfo, StoreKind, StoreSource,
};
use rerun::log::{Chunk, ChunkId, RowId};
use rerun::{AsComponents, EntityPath, SerializedComponentBatch, TimeCell, TimePoint};
use std::collections::BTreeMap;

/// Fixed TUID time part of every id (2025-01-01T00:00:00Z): not the clock.
const ID_EPOCH_NANOS: u128 = 1_735_689_600_000_000_000;
/// Rows per chunk: small enough for the viewer's chunk store, large enough
/// to keep per-chunk overhead low.
const MAX_ROWS_PER_CHUNK: usize = 1024;

/// Name of the sequence timeline (simulation step index).
pub const STEP_TIMELINE: &str = "step";
/// Name of the duration timeline (simulation time, `step * dt` seconds).
pub const SIM_TIME_TIMELINE: &str = "sim_time";

struct Row {
    id: RowId,
    step: Option<u64>,
    batches: Vec<SerializedComponentBatch>,
}

/// Rows of one recording, grouped by (static?, entity path).
pub(crate) struct RecordingBuilder {
    dt: f64,
    next_id: u64,
    entities: BTreeMap<(bool, String), (EntityPath, Vec<Row>)>,
}

impl RecordingBuilder {
    /// An empty recording whose `sim_time` is `step * dt`.
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            next_id: 0,
            entities: BTreeMap::new(),
        }
    }

    fn next_tuid(&mut self) -> u128 {
        self.next_id += 1;
        (ID_EPOCH_NANOS << 64) | self.next_id as u128
    }

    fn push(&mut self, path: EntityPath, step: Option<u64>, data: &dyn AsComponents) {
        let id = RowId::from_u128(self.next_tuid());
        let batches = data.as_serialized_batches();
        let key = (step.is_none(), path.to_string());
        self.entities
            .entry(key)
            .or_insert_with(|| (path, Vec::new()))
            .1
            .push(Row { id, step, batches });
    }

    /// Logs static data (valid at every time).
    pub fn log_static(&mut self, path: EntityPath, data: &dyn AsComponents) {
        self.push(path, None, data);
    }

    /// Logs data at simulation step `step`.
    pub fn log(&mut self, path: EntityPath, step: u64, data: &dyn AsComponents) {
        self.push(path, Some(step), data);
    }

    fn time_point(&self, step: u64) -> TimePoint {
        let nanos = (step as f64 * self.dt * 1e9).round() as i64;
        TimePoint::from([
            (STEP_TIMELINE, TimeCell::from_sequence(step as i64)),
            (SIM_TIME_TIMELINE, TimeCell::from_duration_nanos(nanos)),
        ])
    }

    /// Appends the store info and every chunk of this recording to `encoder`
    /// as recording `recording_id` of application `app_id`.
    pub fn encode_into<W: std::io::Write>(
        mut self,
        encoder: &mut Encoder<W>,
        app_id: &str,
        recording_id: &str,
    ) -> Result<(), VizError> {
        let store_id = StoreId::new(
            StoreKind::Recording,
            rerun::external::re_log_types::ApplicationId::new_or_unknown(app_id),
            recording_id.to_owned(),
        );
        let info = StoreInfo::new(
            store_id.clone(),
            StoreSource::Other(format!("trafficloop-viz {}", env!("CARGO_PKG_VERSION"))),
        );
        let store_row = RowId::from_u128(self.next_tuid());
        encoder
            .append(&LogMsg::SetStoreInfo(SetStoreInfo {
                row_id: *store_row,
                info,
            }))
            .map_err(rerun_err)?;
        let entities = std::mem::take(&mut self.entities);
        for (path, rows) in entities.into_values() {
            for part in rows.chunks(MAX_ROWS_PER_CHUNK) {
                let chunk_id = ChunkId::from_u128(self.next_tuid());
                let mut builder = Chunk::builder_with_id(chunk_id, path.clone());
                for row in part {
                    let tp = row.step.map(|s| self.time_point(s)).unwrap_or_default();
                    builder =
                        builder.with_serialized_batches(row.id, tp, row.batches.iter().cloned());
                }
                let chunk = builder.build().map_err(rerun_err)?;
                let msg = chunk.to_arrow_msg().map_err(rerun_err)?;
                encoder
                    .append(&LogMsg::ArrowMsg(store_id.clone(), msg))
                    .map_err(rerun_err)?;
            }
        }
        Ok(())
    }
}

fn rerun_err(e: impl std::fmt::Display) -> VizError {
    VizError::Rerun(e.to_string())
}

/// A footer-less RRD encoder over `write`.
///
/// The RRD footer is an optional index for lazy loading. With several stores
/// in one stream rerun writes it in hash-map order (not reproducible), so
/// trafficloop files carry none; the viewer then streams the file.
pub(crate) fn encoder<W: std::io::Write>(write: W) -> Result<Encoder<W>, VizError> {
    let mut encoder = Encoder::new_eager(
        CrateVersion::LOCAL,
        EncodingOptions::PROTOBUF_COMPRESSED,
        write,
    )
    .map_err(rerun_err)?;
    encoder.do_not_emit_footer();
    Ok(encoder)
}
