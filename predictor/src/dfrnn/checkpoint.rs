//! Checkpoint files: the weights, the full configuration, training progress
//! and (for `--resume`) the optimizer state, closed by a CRC-32 checksum.
//!
//! Layout (little endian): magic `DFRNNCK\x01`, then three length-prefixed
//! (`u64`) sections — header JSON, weights (burnpack bytes of the model
//! record), optimizer state (burnpack, may be empty) — then the CRC-32 of
//! everything before it. A truncated, corrupt or foreign file is an error
//! that names the file; so is a checkpoint whose architecture differs from
//! the configuration it is loaded for, and so is one whose header config
//! breaks the rules of a training config (checked on every load).

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::config::{DfRnnConfig, ModelConfig};
use super::nn::agent_lane::zero_relation;
use super::nn::model::DfRnnModel;

const MAGIC: &[u8; 8] = b"DFRNNCK\x01";
const FORMAT: &str = "trafficloop-dfrnn-checkpoint";
const VERSION: u32 = 1;

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointHeader {
    /// Always `trafficloop-dfrnn-checkpoint`.
    pub format: String,
    /// Layout version (1).
    pub version: u32,
    /// The full configuration the weights were trained with.
    pub config: DfRnnConfig,
    /// Epochs completed.
    pub epoch: usize,
    /// Optimizer steps completed.
    pub step: u64,
    /// Seed of the run.
    pub seed: u64,
    /// Validation metrics of the last epoch (name -> value).
    pub metrics: Vec<(String, f64)>,
}

/// A checkpoint in memory.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// Header.
    pub header: CheckpointHeader,
    /// Model record (burnpack bytes).
    pub weights: Vec<u8>,
    /// Optimizer record (burnpack bytes), empty when absent.
    pub optimizer: Vec<u8>,
}

/// `[model]` fields that shape the inputs or outputs but no weight: a checkpoint
/// fine-tunes (`trafficloop train --init`) under other values of these.
pub const INPUT_SETTINGS: &[&str] = &[
    "discount_lambda_m",
    "discount_beta",
    "discount_min_speed",
    "map_radius_m",
    "map_lookahead_s",
    "polyline_spacing_m",
    "max_polylines",
    "max_agents",
    "lane_projection",
    "lane_completion",
    "mode_ranking",
];

/// A checkpoint that cannot be written, read or used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// File system error.
    #[error("checkpoint {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not a DF-RNN checkpoint, truncated, or its checksum does not match.
    #[error(
        "checkpoint {path} is corrupt: {reason}; re-copy it or retrain (the file must come from `trafficloop train`)"
    )]
    Corrupt {
        /// File.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Its architecture differs from the configuration asked for.
    #[error(
        "checkpoint {path} does not match the config: model.{field} is {checkpoint} in the checkpoint but {config} in the config; use the checkpoint's config or start a fresh run"
    )]
    Mismatch {
        /// File.
        path: PathBuf,
        /// Differing field of `[model]`.
        field: String,
        /// Value in the checkpoint.
        checkpoint: String,
        /// Value in the config.
        config: String,
    },
    /// The header's config breaks the rules every training config is held
    /// to ([`DfRnnConfig::validate`]): an edited or foreign file.
    #[error(
        "checkpoint {path} holds an invalid config: {source}; a checkpoint written by `trafficloop train` always passes this check, so the file was edited or does not come from it (re-copy it or retrain)"
    )]
    Config {
        /// File.
        path: PathBuf,
        /// The rule broken.
        source: super::config::ConfigError,
    },
    /// The weights do not fit the model the header (or config) describes.
    #[error("checkpoint {path}: weights do not fit the model: {reason}")]
    Weights {
        /// File.
        path: PathBuf,
        /// Loader message.
        reason: String,
    },
}

fn put_section(out: &mut Vec<u8>, bytes: &[u8]) {
    out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
    out.extend_from_slice(bytes);
}

/// burn's optimizer record (`ModuleOptimizer::into_bytes`) rewritten with
/// its tensors in name order: burn writes them in the order of a hash map,
/// so two runs of one seed wrote different bytes. Loading reads tensors by
/// name, so the order does not change what loads.
pub fn canonical_optimizer_record(bytes: Bytes) -> Result<Vec<u8>, String> {
    let reader = burn_pack::Reader::from_bytes(bytes).map_err(|e| e.to_string())?;
    let scalars = reader.scalars().clone();
    let metadata = reader.metadata().clone();
    let mut tensors = reader.into_tensors().map_err(|e| e.to_string())?;
    tensors.sort_by(|a, b| a.name.cmp(&b.name));
    let mut writer = burn_pack::Writer::new(tensors);
    for (key, value) in &scalars {
        writer = writer.with_scalar(key, *value);
    }
    for (key, value) in &metadata {
        writer = writer.with_metadata(key, value);
    }
    Ok(writer.into_bytes().map_err(|e| e.to_string())?.to_vec())
}

impl Checkpoint {
    /// Captures a model (the optimizer record may be empty).
    pub fn new(
        model: &DfRnnModel,
        header: CheckpointHeader,
        optimizer: Vec<u8>,
    ) -> Result<Self, String> {
        let weights = model
            .clone()
            .into_record()
            .into_bytes()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            header,
            weights: weights.to_vec(),
            optimizer,
        })
    }

    /// A fresh header for `config`.
    pub fn header(
        config: &DfRnnConfig,
        epoch: usize,
        step: u64,
        seed: u64,
        metrics: Vec<(String, f64)>,
    ) -> CheckpointHeader {
        CheckpointHeader {
            format: FORMAT.into(),
            version: VERSION,
            config: config.clone(),
            epoch,
            step,
            seed,
            metrics,
        }
    }

    /// Serialises to bytes (with the checksum).
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = serde_json::to_vec_pretty(&self.header).expect("the header always serialises");
        let mut out =
            Vec::with_capacity(self.weights.len() + self.optimizer.len() + header.len() + 64);
        out.extend_from_slice(MAGIC);
        put_section(&mut out, &header);
        put_section(&mut out, &self.weights);
        put_section(&mut out, &self.optimizer);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Writes atomically (temporary file + rename).
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        let io = |source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        };
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, self.to_bytes()).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Parses bytes read from `path` (used in error messages).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, CheckpointError> {
        let corrupt = |reason: String| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            reason,
        };
        if bytes.len() < MAGIC.len() + 4 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(corrupt(
                "it does not start with the DF-RNN checkpoint magic".into(),
            ));
        }
        let (body, crc) = bytes.split_at(bytes.len() - 4);
        let stored = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
        let actual = crc32fast::hash(body);
        if stored != actual {
            return Err(corrupt(format!(
                "checksum mismatch (stored {stored:08x}, computed {actual:08x})"
            )));
        }
        let mut at = MAGIC.len();
        let mut section = |name: &str| -> Result<&[u8], CheckpointError> {
            let len = body
                .get(at..at + 8)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")) as usize)
                .ok_or_else(|| corrupt(format!("truncated before the {name} length")))?;
            let data = (at + 8)
                .checked_add(len)
                .and_then(|end| body.get(at + 8..end))
                .ok_or_else(|| corrupt(format!("truncated inside the {name}")))?;
            at += 8 + len;
            Ok(data)
        };
        let header = section("header")?;
        let header: CheckpointHeader =
            serde_json::from_slice(header).map_err(|e| corrupt(format!("header JSON: {e}")))?;
        if header.format != FORMAT || header.version != VERSION {
            return Err(corrupt(format!(
                "format {} v{}, expected {FORMAT} v{VERSION}",
                header.format, header.version
            )));
        }
        header
            .config
            .validate()
            .map_err(|source| CheckpointError::Config {
                path: path.to_path_buf(),
                source,
            })?;
        if header.epoch > super::config::MAX_EPOCHS {
            return Err(corrupt(format!(
                "it claims {} completed epochs; at most {} are possible",
                header.epoch,
                super::config::MAX_EPOCHS
            )));
        }
        let weights = section("weights")?.to_vec();
        let optimizer = section("optimizer state")?.to_vec();
        Ok(Self {
            header,
            weights,
            optimizer,
        })
    }

    /// Reads and verifies a checkpoint file.
    pub fn load(path: &Path) -> Result<Self, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Builds the model its header describes, with its weights, on `device`.
    pub fn model(&self, device: &Device, path: &Path) -> Result<DfRnnModel, CheckpointError> {
        self.model_for(&self.header.config.model, device, path)
    }

    /// The checkpoint's weights in a model built from `config`, whose
    /// architecture must match and whose input settings
    /// ([`INPUT_SETTINGS`]) may differ: fine-tuning with, say, a wider map.
    /// A checkpoint without `lane_relation` gains a zero-initialised
    /// relation projection when `config` asks for one (the same forecasts
    /// until fine-tuning trains it).
    pub fn model_for(
        &self,
        config: &ModelConfig,
        device: &Device,
        path: &Path,
    ) -> Result<DfRnnModel, CheckpointError> {
        let saved = &self.header.config.model;
        let add_relation = config.lane_relation && !saved.lane_relation;
        let mut may_differ = INPUT_SETTINGS.to_vec();
        if add_relation {
            may_differ.push("lane_relation");
        }
        self.check_fields(config, path, &may_differ)?;
        let weights = |e: String| CheckpointError::Weights {
            path: path.to_path_buf(),
            reason: e,
        };
        let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(self.weights.clone()))
            .map_err(|e| weights(e.to_string()))?;
        let mut base = config.clone();
        base.lane_relation = saved.lane_relation;
        let mut model = base
            .init(device)
            .try_load_record(record)
            .map_err(|e| weights(e.to_string()))?;
        if add_relation && let Some(layer) = model.decoder.agent_lane.as_mut() {
            layer.relation = Some(zero_relation(config.hidden, device));
        }
        model.cfg = config.clone();
        Ok(model)
    }

    /// Errors unless the checkpoint's architecture equals `config`'s.
    pub fn check_matches(&self, config: &ModelConfig, path: &Path) -> Result<(), CheckpointError> {
        self.check_fields(config, path, &[])
    }

    fn check_fields(
        &self,
        config: &ModelConfig,
        path: &Path,
        may_differ: &[&str],
    ) -> Result<(), CheckpointError> {
        let ours = serde_json::to_value(&self.header.config.model).expect("serialisable");
        let theirs = serde_json::to_value(config).expect("serialisable");
        if let (Some(a), Some(b)) = (ours.as_object(), theirs.as_object()) {
            for (k, v) in a.iter().filter(|(k, _)| !may_differ.contains(&k.as_str())) {
                let w = b.get(k).cloned().unwrap_or(serde_json::Value::Null);
                if *v != w {
                    return Err(CheckpointError::Mismatch {
                        path: path.to_path_buf(),
                        field: k.clone(),
                        checkpoint: v.to_string(),
                        config: w.to_string(),
                    });
                }
            }
        }
        Ok(())
    }
}
