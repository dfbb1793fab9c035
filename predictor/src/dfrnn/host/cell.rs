//! The gate arithmetic of the recurrent cells (the encoder LSTM and the
//! TRC) on host buffers, for forward passes without autodiff, which is how
//! DF-RNN forecasts. Through burn ops one cell step is a dozen element-wise
//! passes, and Flex evaluates `sigmoid` and `tanh` with scalar libm calls
//! (~20% of an inference's profile). Here a step reads the summed gate
//! pre-activations once, evaluates them eight lanes at a time
//! (`wide::f32x8`, the same formulas to within a few ulp) and writes `h`
//! and `c`; the two paths agree to ~1e-6 (the engine's tests). The fused
//! training cells of [`crate::dfrnn::fused::train`] share these formulas.

use wide::f32x8;

pub(crate) fn sigmoid(x: f32x8) -> f32x8 {
    f32x8::ONE / (f32x8::ONE + (-x).exp())
}

/// `tanh x = sign(x) (1 - e^{-2|x|}) / (1 + e^{-2|x|})`: one vector `exp`
/// (`wide`'s own `tanh` took more time in a profile than the rest of the
/// cells' arithmetic), exact to ~1e-7 absolute.
pub(crate) fn tanh(x: f32x8) -> f32x8 {
    let t = (x.abs() * f32x8::splat(-2.0)).exp();
    let y = (f32x8::ONE - t) / (f32x8::ONE + t);
    y.copysign(x)
}

/// Applies `f` to lanes `[j, j + 8)` of every row, the last lanes of a row
/// whose width is not a multiple of 8 through the same formulas on a
/// padded vector.
pub(crate) fn for_lanes(rows: usize, width: usize, mut f: impl FnMut(usize, usize, usize)) {
    for r in 0..rows {
        let mut j = 0;
        while j < width {
            let n = 8.min(width - j);
            f(r, j, n);
            j += n;
        }
    }
}

pub(crate) fn load(v: &[f32], at: usize, n: usize) -> f32x8 {
    if n == 8 {
        return f32x8::from(<[f32; 8]>::try_from(&v[at..at + 8]).expect("8 lanes"));
    }
    let mut a = [0.0f32; 8];
    a[..n].copy_from_slice(&v[at..at + n]);
    f32x8::from(a)
}

pub(crate) fn store(v: &mut [f32], at: usize, n: usize, x: f32x8) {
    // A whole vector as a fixed-size copy (one 32-byte move; a copy of a
    // run-time length is a `memmove` call per vector, ~4% of a training step).
    if n == 8 {
        let out: &mut [f32; 8] = (&mut v[at..at + 8]).try_into().expect("8 lanes");
        *out = x.to_array();
        return;
    }
    v[at..at + n].copy_from_slice(&x.to_array()[..n]);
}

/// One LSTM step from its summed pre-activations `gates` `[N, 4H]` (input,
/// forget, candidate, output, in that order): updates `c` `[N, H]` in place
/// and writes `h` `[N, H]`.
pub fn lstm_cell(hidden: usize, gates: &[f32], c: &mut [f32], h: &mut [f32]) {
    let rows = check_shapes("lstm_cell", hidden, 4, gates, c, h);
    for_lanes(rows, hidden, |r, j, k| {
        let gate = |q: usize| load(gates, r * 4 * hidden + q * hidden + j, k);
        let (i, f, cand, o) = (
            sigmoid(gate(0)),
            sigmoid(gate(1)),
            tanh(gate(2)),
            sigmoid(gate(3)),
        );
        let at = r * hidden + j;
        let c_new = f * load(c, at, k) + i * cand;
        store(c, at, k, c_new);
        store(h, at, k, o * tanh(c_new));
    });
}

/// One TRC step from the summed pre-activations `gates` `[N, 5H]`: columns
/// `i | c~ | f` (`H1..H3 h + S1..S3 s + ka, kb, kd`) then `o | u`
/// (`H4, H5 h + P1, P2 p + ki, kj`). Updates `c` `[N, H]` in place and
/// writes `h` `[N, H]`, by the equations in `trc.rs`.
pub fn trc_cell(hidden: usize, gates: &[f32], c: &mut [f32], h: &mut [f32]) {
    let rows = check_shapes("trc_cell", hidden, 5, gates, c, h);
    for_lanes(rows, hidden, |r, j, k| {
        let gate = |q: usize| load(gates, r * 5 * hidden + q * hidden + j, k);
        let (i, cand, f) = (sigmoid(gate(0)), tanh(gate(1)), sigmoid(gate(2)));
        let (o, u) = (sigmoid(gate(3)), tanh(gate(4)));
        let at = r * hidden + j;
        let c_new = load(c, at, k) * f + i * cand;
        store(c, at, k, c_new);
        store(h, at, k, tanh(c_new) * o + u);
    });
}

/// Rows `N` of a cell step whose `gates` are `[N, groups * H]` and whose
/// `c` and `h` are `[N, H]`; panics on buffers of other sizes (a bug).
fn check_shapes(
    cell: &str,
    hidden: usize,
    groups: usize,
    gates: &[f32],
    c: &[f32],
    h: &[f32],
) -> usize {
    let rows = c.len().checked_div(hidden).unwrap_or(0);
    assert!(
        c.len() == rows * hidden && h.len() == c.len() && gates.len() == groups * c.len(),
        "{cell}: gates {} / c {} / h {} are not [N, {groups}x{hidden}] / [N, {hidden}]",
        gates.len(),
        c.len(),
        h.len()
    );
    rows
}
