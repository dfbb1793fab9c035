//! DF-RNN's inputs, from scenes to tensors: [`features`] turns a `Scene`
//! into plain `f32` histories, targets and lane polylines around an anchor,
//! [`batch`] pads and stacks them into tensors, and [`oversample`] picks the
//! scenes of a training epoch. Nothing here depends on the network.

pub mod batch;
pub mod features;
pub mod oversample;
