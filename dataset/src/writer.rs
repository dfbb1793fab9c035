//! Writing a dataset: scenes go to `<root>/<split>/` in the chosen format.
//!
//! - `av2`: `<split>/<id>/scenario_<id>.parquet` + `log_map_archive_<id>.json`
//! - `av1`: `<split>/data/<id>.csv` + `<split>/maps/log_map_archive_<id>.json`
//! - `native`: `<split>/shard_<nnnnn>.tlshard`, [`DatasetWriter::shard_size`] scenes each

use crate::error::Result;
use crate::format::Format;
use crate::split::Split;
use crate::{av1, av2, native};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use trafficloop_core::Scene;

/// Scenes per native shard unless set otherwise.
pub const DEFAULT_SHARD_SIZE: usize = 256;

/// Streams scenes to a dataset folder.
#[derive(Debug)]
pub struct DatasetWriter {
    root: PathBuf,
    format: Format,
    /// Scenes per native shard.
    pub shard_size: usize,
    pending: BTreeMap<Split, Vec<Scene>>,
    shards: BTreeMap<Split, usize>,
    written: BTreeMap<Split, usize>,
}

impl DatasetWriter {
    /// A writer into `root` (created on the first write).
    pub fn new(root: &Path, format: Format) -> Self {
        Self {
            root: root.to_path_buf(),
            format,
            shard_size: DEFAULT_SHARD_SIZE,
            pending: BTreeMap::new(),
            shards: BTreeMap::new(),
            written: BTreeMap::new(),
        }
    }

    /// Adds a scene to a split (native shards are written when full).
    pub fn push(&mut self, split: Split, scene: Scene) -> Result<()> {
        let dir = self.root.join(split.as_str());
        match self.format {
            Format::Av2 => {
                av2::write_scene(&dir, &scene)?;
            }
            Format::Av1 => {
                av1::write_scene(&dir, &scene)?;
            }
            Format::Native => {
                let pending = self.pending.entry(split).or_default();
                pending.push(scene);
                if pending.len() >= self.shard_size.max(1) {
                    self.flush_split(split)?;
                }
            }
        }
        *self.written.entry(split).or_default() += 1;
        Ok(())
    }

    fn flush_split(&mut self, split: Split) -> Result<()> {
        let scenes = self.pending.remove(&split).unwrap_or_default();
        if scenes.is_empty() {
            return Ok(());
        }
        let n = self.shards.entry(split).or_default();
        let path =
            self.root
                .join(split.as_str())
                .join(format!("shard_{:05}.{}", *n, native::EXTENSION));
        *n += 1;
        native::write_shard(&path, &scenes)
    }

    /// Writes what is pending; returns the scene count per split.
    pub fn finish(mut self) -> Result<BTreeMap<Split, usize>> {
        for split in Split::ALL {
            self.flush_split(split)?;
        }
        Ok(self.written)
    }
}
