//! A temporal 1-D convolution (stride 1, same padding) on `[N, T, C]`
//! sequences for training on the Flex CPU device: the sequence unfolded
//! into its `K`-step windows `[N*T, K*C]` by one differentiable op (a
//! backend extension, backward by hand: the windows' gradients added back
//! onto the steps), then the fused linear layer of [`super::linear`] with
//! the kernel as its weight.
//!
//! Why: Flex's convolution runs on one thread and took ~8% of a training
//! step (forward and weight gradient), with a transpose on each side; as a
//! product it runs on `gemm` in row blocks over the pool's threads
//! ([`crate::dfrnn::host::dense::matmul_rows`]).

use super::flex::{contiguous, dims, tensor, values};
use super::linear;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::{Autodiff, Backend, Dispatch, Flex, backend_extension, tensor::FloatTensor};
use burn::nn::PaddingConfig1d;
use burn::nn::conv::Conv1d;
use burn::prelude::*;
use rayon::prelude::*;

/// Unfolding a sequence into its windows as a backend operation.
#[backend_extension(Flex, Autodiff)]
pub trait UnfoldOps: Backend {
    /// The `kernel`-step windows `[N*T, kernel*C]` of `x` `[N, T, C]`,
    /// centred on each step, zero beyond the ends (`kernel` odd).
    fn unfold_time(x: FloatTensor<Self>, kernel: usize) -> FloatTensor<Self>;
}

/// Step `t + j - kernel / 2` of window `j` around step `t`, if inside `0..steps`.
fn source(t: usize, j: usize, kernel: usize, steps: usize) -> Option<usize> {
    (t + j).checked_sub(kernel / 2).filter(|&s| s < steps)
}

fn unfold_flex(x: &FlexTensor, kernel: usize) -> FlexTensor {
    let [n, steps, c] = dims::<3>(x);
    let x = contiguous(x);
    let v = values(&x);
    let width = kernel * c;
    let mut cols = vec![0.0f32; n * steps * width];
    cols.par_chunks_exact_mut(width.max(1))
        .enumerate()
        .for_each(|(row, out)| {
            let (seq, t) = (row / steps, row % steps);
            for j in 0..kernel {
                if let Some(s) = source(t, j, kernel, steps) {
                    out[j * c..][..c].copy_from_slice(&v[(seq * steps + s) * c..][..c]);
                }
            }
        });
    tensor(cols, [n * steps, width])
}

impl UnfoldOps for Flex {
    fn unfold_time(x: FlexTensor, kernel: usize) -> FlexTensor {
        unfold_flex(&x, kernel)
    }
}

/// The handwritten backward: each window's gradient added onto its steps.
#[derive(Debug)]
struct UnfoldBackward;

impl Backward<Flex, 1> for UnfoldBackward {
    /// The `[N, T, C]` shape and the kernel.
    type State = ([usize; 3], usize);

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let ([n, steps, c], kernel) = ops.state;
        let grad = contiguous(&grads.consume::<Flex>(&ops.node));
        let [Some(parent)] = &ops.parents else {
            return;
        };
        let g = values(&grad);
        let width = kernel * c;
        let mut dx = vec![0.0f32; n * steps * c];
        // One sequence per task, its windows in order: the sums do not
        // depend on the number of threads.
        let seq_len = (steps * c).max(1);
        dx.par_chunks_mut(seq_len)
            .zip(g.par_chunks((steps * width).max(1)))
            .for_each(|(dx, windows)| {
                for (t, win) in windows.chunks_exact(width.max(1)).enumerate() {
                    for j in 0..kernel {
                        if let Some(s) = source(t, j, kernel, steps) {
                            dx[s * c..][..c]
                                .iter_mut()
                                .zip(&win[j * c..][..c])
                                .for_each(|(d, w)| *d += w);
                        }
                    }
                }
            });
        grads.register::<Flex>(parent.id, tensor(dx, [n, steps, c]));
    }
}

impl<C: CheckpointStrategy> UnfoldOps for Autodiff<Flex, C> {
    fn unfold_time(x: FloatTensor<Self>, kernel: usize) -> FloatTensor<Self> {
        let (x, node) = x.into_parts();
        let prep = UnfoldBackward
            .prepare::<C>([node])
            .compute_bound()
            .stateful();
        let out = unfold_flex(&x, kernel);
        match prep {
            OpsKind::Tracked(prep) => prep.finish((dims::<3>(&x), kernel), out),
            OpsKind::UnTracked(prep) => prep.finish(out),
        }
    }
}

/// `conv` over the time axis of `x` `[N, T, C_in]` -> `[N, T, C_out]`
/// (where the engine takes the fused layers): for a stride-1,
/// same-padded, undilated, ungrouped convolution of odd kernel, as
/// windows and the fused linear layer; otherwise burn's `Conv1d` (on the
/// channels-first transpose).
pub fn forward(conv: &Conv1d, x: Tensor<3>) -> Tensor<3> {
    let plain = conv.stride == 1
        && conv.dilation == 1
        && conv.groups == 1
        && conv.kernel_size % 2 == 1
        && matches!(conv.padding, PaddingConfig1d::Same);
    if !plain {
        return conv.forward(x.swap_dims(1, 2)).swap_dims(1, 2);
    }
    let [n, steps, c] = x.dims();
    let k = conv.kernel_size;
    let cols = Tensor::<2>::from_dispatch(Dispatch::unfold_time(x.into_dispatch(), k));
    // The kernel [C_out, C_in, K] as the weight [K*C_in, C_out] of the windows.
    let weight = conv.weight.val();
    let c_out = weight.dims()[0];
    let weight = weight.permute([2, 1, 0]).reshape([k * c, c_out]);
    let bias = conv.bias.as_ref().map(|b| b.val());
    linear::apply(cols, weight, bias).reshape([n, steps, c_out])
}
