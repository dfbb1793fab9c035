//! Helpers for the fused training ops' Flex tensors: `f32`, row-major.

use burn::backend::flex::FlexTensor;
use burn::tensor::{DType, TensorData};

/// `t` with row-major storage (copied only when it is a view).
pub(super) fn contiguous(t: &FlexTensor) -> FlexTensor {
    assert_eq!(t.dtype(), DType::F32, "the fused training ops run in f32");
    t.to_contiguous()
}

/// The elements of a contiguous tensor.
pub(super) fn values(t: &FlexTensor) -> &[f32] {
    t.as_slice::<f32>().expect("contiguous f32 tensor")
}

/// The shape of a rank-`D` tensor.
pub(super) fn dims<const D: usize>(t: &FlexTensor) -> [usize; D] {
    let s = t.layout().shape();
    assert_eq!(
        s.num_dims(),
        D,
        "a fused op input has rank {}, not {D}",
        s.num_dims()
    );
    std::array::from_fn(|k| s[k])
}

/// A tensor of `shape` from row-major `v`.
pub(super) fn tensor<const D: usize>(v: Vec<f32>, shape: [usize; D]) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(v, shape))
}
