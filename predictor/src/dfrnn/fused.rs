//! Fused gate arithmetic of the recurrent cells (the encoder LSTM and the
//! TRC) for forward passes on the Flex CPU device without autodiff, which
//! is how DF-RNN forecasts.
//!
//! Through burn ops, one cell step is a dozen element-wise passes, and
//! Flex evaluates `sigmoid` and `tanh` with scalar libm calls: the profile
//! of an inference put ~20% of its time in `tanhf`/`expm1f`/`expf`. Here
//! the step reads the gate pre-activations once, evaluates them eight
//! lanes at a time (`wide::f32x8`, the same formulas to within a few ulp)
//! and writes `h` and `c`. With autodiff, or on another device, the cells
//! keep their burn ops, so training and GPU backends are unchanged; the
//! two paths agree to ~1e-6 (`tests/dfrnn_model.rs`).

use burn::prelude::*;
use std::sync::LazyLock;
use std::sync::atomic::{AtomicBool, Ordering};
use wide::f32x8;

static ENABLED: AtomicBool = AtomicBool::new(true);

/// The device the fused path runs on, built once rather than per cell step.
static FLEX: LazyLock<Device> = LazyLock::new(Device::flex);

/// Turns the fused path on (the default) or off for the whole process, so
/// that a benchmark can time both paths side by side in one run.
pub fn set_enabled(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// Whether a cell step on these tensors takes the fused path: enabled, the
/// Flex device, without autodiff.
pub fn applies(t: &Tensor<2>) -> bool {
    if !ENABLED.load(Ordering::Relaxed) {
        return false;
    }
    let device = t.device();
    !device.is_autodiff() && device == *FLEX
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data()
        .try_into_vec::<f32>()
        .expect("the recurrent cells run in f32")
}

fn tensor(v: Vec<f32>, shape: [usize; 2], device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(v, shape), device)
}

fn sigmoid(x: f32x8) -> f32x8 {
    f32x8::ONE / (f32x8::ONE + (-x).exp())
}

/// Applies `f` to lanes `[j, j + 8)` of every row, the last lanes of a row
/// whose width is not a multiple of 8 one at a time through the same
/// formulas on a padded vector.
fn for_lanes(rows: usize, width: usize, mut f: impl FnMut(usize, usize, usize)) {
    for r in 0..rows {
        let mut j = 0;
        while j < width {
            let n = 8.min(width - j);
            f(r, j, n);
            j += n;
        }
    }
}

fn load(v: &[f32], at: usize, n: usize) -> f32x8 {
    let mut a = [0.0f32; 8];
    a[..n].copy_from_slice(&v[at..at + n]);
    f32x8::from(a)
}

fn store(v: &mut [f32], at: usize, n: usize, x: f32x8) {
    v[at..at + n].copy_from_slice(&x.to_array()[..n]);
}

/// One LSTM step from its pre-activations `gates` `[N, 4H]` (input,
/// forget, candidate, output, in that order) and `c` `[N, H]`: `(h, c)`.
pub fn lstm_step(gates: Tensor<2>, c: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    let device = c.device();
    let [n, hidden] = c.dims();
    let g = host(gates);
    let mut c = host(c);
    let mut h = vec![0.0f32; n * hidden];
    for_lanes(n, hidden, |r, j, k| {
        let gate = |q: usize| load(&g, r * 4 * hidden + q * hidden + j, k);
        let (i, f, cand, o) = (
            sigmoid(gate(0)),
            sigmoid(gate(1)),
            gate(2).tanh(),
            sigmoid(gate(3)),
        );
        let at = r * hidden + j;
        let c_new = f * load(&c, at, k) + i * cand;
        store(&mut c, at, k, c_new);
        store(&mut h, at, k, o * c_new.tanh());
    });
    (
        tensor(h, [n, hidden], &device),
        tensor(c, [n, hidden], &device),
    )
}

/// One TRC step from `hh` `[N, 5H]` (`H1..H5 h` + biases), `ss` `[N, 3H]`
/// (`S1..S3 s`, `None` without a social input), `pp` `[N, 2H]` (`P1 P2 p`)
/// and `c_prev` `[N, H]`: `(h_new, c)` of the equations in `trc.rs`.
pub fn trc_step(
    hh: Tensor<2>,
    ss: Option<Tensor<2>>,
    pp: Tensor<2>,
    c_prev: Tensor<2>,
) -> (Tensor<2>, Tensor<2>) {
    let device = c_prev.device();
    let [n, hidden] = c_prev.dims();
    let hh = host(hh);
    let ss = ss.map(host);
    let pp = host(pp);
    let mut c = host(c_prev);
    let mut h = vec![0.0f32; n * hidden];
    for_lanes(n, hidden, |r, j, k| {
        let cell = |q: usize| {
            let x = load(&hh, r * 5 * hidden + q * hidden + j, k);
            match &ss {
                Some(ss) => x + load(ss, r * 3 * hidden + q * hidden + j, k),
                None => x,
            }
        };
        let out = |q: usize| {
            load(&hh, r * 5 * hidden + (3 + q) * hidden + j, k)
                + load(&pp, r * 2 * hidden + q * hidden + j, k)
        };
        let (i, cand, f) = (sigmoid(cell(0)), cell(1).tanh(), sigmoid(cell(2)));
        let (o, u) = (sigmoid(out(0)), out(1).tanh());
        let at = r * hidden + j;
        let c_new = load(&c, at, k) * f + i * cand;
        store(&mut c, at, k, c_new);
        store(&mut h, at, k, c_new.tanh() * o + u);
    });
    (
        tensor(h, [n, hidden], &device),
        tensor(c, [n, hidden], &device),
    )
}
