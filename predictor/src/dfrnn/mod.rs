//! DF-RNN, the Decoder Fusion RNN of Mello Rella, Zaech, Liniger and Van Gool
//! (IROS 2021), in burn 0.22: features from `sim::Scene`s, the network and
//! its modules, the loss, training, checkpoints and the `Forecaster`.
//!
//! The code is grouped by role: [`nn`] holds the network layers, [`data`]
//! turns scenes into batched tensors, [`train`] the losses and the training
//! loop; [`engine`] picks once per forward pass how the layers run (burn's
//! ops, the fused training ops of `fused`, or the host loops of `host`,
//! both crate-private), and [`forecaster`] serves the model.
//!
//! The module doc of [`config`] lists what the paper fixes and the defaults
//! we chose where it is silent; every setting among them is a documented
//! field of [`DfRnnConfig`].

pub mod checkpoint;
pub mod config;
pub mod data;
pub mod engine;
pub mod export;
pub mod forecaster;
pub(crate) mod fused;
pub(crate) mod host;
#[doc(hidden)]
pub use host::dense::{Layout, count_multiply_adds, matmul, multiply_adds};
#[doc(hidden)]
pub use host::force_sse_lanes;
pub mod nn;
pub mod train;

/// The synthetic scenes and comparisons of the DF-RNN tests, shared with
/// the integration tests in `tests/`.
#[cfg(test)]
#[path = "../../tests/dfrnn_support/mod.rs"]
pub(crate) mod test_support;

/// The burn device type (Flex CPU by default; CUDA/wgpu behind burn features).
pub use burn::tensor::Device;
pub use checkpoint::{Checkpoint, CheckpointError, INPUT_SETTINGS};
pub use config::{Ablation, DfRnnConfig, ModelConfig, TrainConfig};
pub use forecaster::DfRnn;
pub use nn::model::{DfRnnModel, Net, Prediction};
