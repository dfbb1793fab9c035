//! Fused ops of DF-RNN on the Flex CPU device, in place of chains of small
//! burn ops (the switches that turn them off, and the choice of where they
//! run, are in [`crate::dfrnn::engine`]).
//!
//! - The gate arithmetic of the recurrent cells (the encoder LSTM and the
//!   TRC) on host buffers, for forward passes without autodiff, is in
//!   [`super::host::cell`].
//! - Training (autodiff) runs the same steps as differentiable burn ops
//!   with handwritten backward passes ([`op`], [`train`], the whole encoder
//!   LSTM in [`sequence`]).
//! - Training and inference run the linear layers and temporal
//!   convolutions as fused ops ([`linear`], [`conv`]).
//!
//! On other devices (CUDA, wgpu) all of them keep their burn ops.

pub mod conv;
mod flex;
pub mod linear;
pub mod op;
pub mod sequence;
pub mod train;
