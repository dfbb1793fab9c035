//! DF-RNN, the Decoder Fusion RNN of Mello Rella, Zaech, Liniger and Van Gool
//! (IROS 2021), in burn 0.22: features from `sim::Scene`s, the network and
//! its modules, the loss, training, checkpoints and the `Forecaster`.
//!
//! The module doc of [`config`] lists what the paper fixes and the defaults
//! we chose where it is silent; every setting among them is a documented
//! field of [`DfRnnConfig`].

pub mod agent_lane;
pub mod attention;
pub mod batch;
pub mod checkpoint;
pub mod config;
pub mod decoder;
pub mod encoder;
pub mod export;
pub mod features;
pub mod forecaster;
pub mod fused;
pub mod host;
pub mod init;
pub mod lane_attn;
pub mod loss;
pub mod mixture;
pub mod model;
pub mod offroad;
pub mod oversample;
pub mod polyline;
pub mod social;
pub mod train;
pub mod trc;
pub mod validation;

/// The burn device type (Flex CPU by default; CUDA/wgpu behind burn features).
pub use burn::tensor::Device;
pub use checkpoint::{Checkpoint, CheckpointError};
pub use config::{Ablation, DfRnnConfig, ModelConfig, TrainConfig};
pub use forecaster::DfRnn;
pub use model::{DfRnnModel, Net, Prediction};
