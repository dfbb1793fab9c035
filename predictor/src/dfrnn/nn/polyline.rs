//! Polyline encoder: two 1-D convolutions along the points of a lane
//! segment, then a learned weighted average of the points -> one 64-d vector.

use burn::nn::conv::{Conv1d, Conv1dConfig};
use burn::nn::{Linear, LinearConfig, PaddingConfig1d};
use burn::prelude::*;
use burn::tensor::activation::{relu, softmax};

use super::ops::Ops;
use crate::dfrnn::data::batch::MASKED;

/// Configuration of a [`PolylineEncoder`].
#[derive(Config, Debug)]
pub struct PolylineEncoderConfig {
    /// Features per point.
    pub input: usize,
    /// Output size (paper: 64).
    pub hidden: usize,
    /// Convolution kernel (odd, same padding).
    pub kernel: usize,
}

/// Conv1d x 2 + attention-weighted average over points.
#[derive(Module, Debug)]
pub struct PolylineEncoder {
    /// First convolution along the polyline.
    pub conv1: Conv1d,
    /// Second convolution along the polyline.
    pub conv2: Conv1d,
    /// Score of each point for the weighted average.
    pub score: Linear,
}

impl PolylineEncoderConfig {
    /// Builds the encoder.
    pub fn init(&self, device: &Device) -> PolylineEncoder {
        let conv = |i, o| {
            Conv1dConfig::new(i, o, self.kernel)
                .with_padding(PaddingConfig1d::Same)
                .init(device)
        };
        PolylineEncoder {
            conv1: conv(self.input, self.hidden),
            conv2: conv(self.hidden, self.hidden),
            score: LinearConfig::new(self.hidden, 1).init(device),
        }
    }
}

impl PolylineEncoder {
    /// `points`: `[N, L, F]`, `mask`: `[N, L]` -> `[N, hidden]`.
    pub fn forward(&self, ops: &impl Ops, points: Tensor<3>, mask: Tensor<2>) -> Tensor<2> {
        let [n, l, _] = points.dims();
        let x = relu(ops.conv1d(&self.conv1, points));
        let x = relu(ops.conv1d(&self.conv2, x));
        let score = ops.linear(&self.score, x.clone()).reshape([n, l])
            + mask.sub_scalar(1.0).mul_scalar(-MASKED);
        let w = softmax(score, 1).unsqueeze_dim::<3>(2);
        let d = x.dims()[2];
        (x * w).sum_dim(1).reshape([n, d])
    }
}
