//! Scaled dot-product attention shared by the social, lane-to-lane and
//! agent-to-lane layers: head splitting and additive masks.

use burn::tensor::Tensor;
use burn::tensor::activation::softmax;

use crate::dfrnn::data::batch::MASKED;

/// `[B, N]` 0/1 key mask -> `[B, 1, 1, N]` additive bias.
pub fn key_bias(mask: Tensor<2>) -> Tensor<4> {
    let [b, n] = mask.dims();
    mask.sub_scalar(1.0)
        .mul_scalar(-MASKED)
        .reshape([b, 1, 1, n])
}

/// `[B, N, H*dh]` -> `[B, H, N, dh]`.
pub fn split_heads(x: Tensor<3>, heads: usize) -> Tensor<4> {
    let [b, n, d] = x.dims();
    x.reshape([b, n, heads, d / heads]).swap_dims(1, 2)
}

/// `[B, H, N, dh]` -> `[B, N, H*dh]`.
pub fn merge_heads(x: Tensor<4>) -> Tensor<3> {
    let [b, h, n, dh] = x.dims();
    x.swap_dims(1, 2).reshape([b, n, h * dh])
}

/// softmax(q k^T / sqrt(dh) + bias) v, with `bias` broadcastable to `[B, H, Nq, Nk]`.
pub fn attend(q: Tensor<4>, k: Tensor<4>, v: Tensor<4>, bias: Tensor<4>) -> Tensor<4> {
    let dh = q.dims()[3];
    let scores = q
        .matmul(k.swap_dims(2, 3))
        .mul_scalar(1.0 / (dh as f64).sqrt())
        + bias;
    softmax(scores, 3).matmul(v)
}
