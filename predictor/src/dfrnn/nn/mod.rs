//! The DF-RNN network layers, each a burn `Module` with its `Config`: the
//! encoder, social and lane attention, polylines, agent-to-lane attention,
//! the Triple Recurrent Cell, the decoder, the mixture head, the whole
//! model and its initialisation. Layers run their arithmetic through the
//! [`ops`] traits, so the choice of inference engine (made once in
//! [`crate::dfrnn::engine`]) never happens inside a layer.

pub mod agent_lane;
pub mod attention;
pub mod decoder;
pub mod encoder;
pub mod init;
pub mod lane_attn;
pub mod mixture;
pub mod model;
pub mod ops;
pub mod polyline;
pub mod social;
pub mod trc;
