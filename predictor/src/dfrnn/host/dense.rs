//! A linear layer's weights on the host and the matrix product behind it
//! (`gemm`, the crate burn's Flex backend multiplies with).

use super::to_host;
use burn::nn::Linear;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A `[rows, cols]` matrix view of a host buffer: element `(r, c)` is at
/// `r * stride + c * col_stride`. Row-major views (`col_stride` 1,
/// `stride >= cols`) may be column blocks of a wider buffer; a transposed
/// view swaps the two strides.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Elements between the starts of two rows.
    pub stride: usize,
    /// Elements between two columns of a row.
    pub col_stride: usize,
}

impl Layout {
    /// A dense row-major `[rows, cols]` buffer.
    pub fn dense(rows: usize, cols: usize) -> Self {
        Self::block(rows, cols, cols)
    }

    /// `[rows, cols]` columns of a row-major buffer `stride` wide.
    pub fn block(rows: usize, cols: usize, stride: usize) -> Self {
        Self {
            rows,
            cols,
            stride,
            col_stride: 1,
        }
    }

    /// The transpose `[cols, rows]` of this view, over the same elements.
    pub fn t(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            stride: self.col_stride,
            col_stride: self.stride,
        }
    }

    fn fits(&self, len: usize) -> bool {
        self.rows == 0
            || self.cols == 0
            || (self.rows - 1) * self.stride + (self.cols - 1) * self.col_stride < len
    }

    /// No two elements of the view share a place in the buffer (either
    /// stride steps over the whole extent of the other).
    fn distinct(&self) -> bool {
        let (r, c) = (self.rows.max(1), self.cols.max(1));
        self.stride > (c - 1) * self.col_stride || self.col_stride > (r - 1) * self.stride
    }
}

/// Whether [`matmul`] counts its multiply-adds ([`count_multiply_adds`]).
static COUNTING: AtomicBool = AtomicBool::new(false);

/// Multiply-adds [`matmul`] has counted in this process.
static MULTIPLY_ADDS: AtomicU64 = AtomicU64::new(0);

/// Makes [`matmul`] count its multiply-adds from now on (`true`), or stop
/// (`false`, the default: the products' hot path then only reads a flag,
/// and no thread writes a shared counter).
pub fn count_multiply_adds(on: bool) {
    COUNTING.store(on, Ordering::Relaxed);
}

/// How many multiply-adds the matrix products of DF-RNN's host paths and
/// fused ops have run while counting was on ([`count_multiply_adds`]): the
/// loop bench divides a forecast's share by its time, to show how near the
/// products run to what the CPU can do (README, DF-RNN in the loop).
pub fn multiply_adds() -> u64 {
    MULTIPLY_ADDS.load(Ordering::Relaxed)
}

/// `dst (+)= lhs x rhs` for matrix views: `dst` `[m, n]`, `lhs` `[m, k]`,
/// `rhs` `[k, n]`; with `accumulate` the product is added to `dst`.
/// Panics when a view does not fit its buffer or the shapes disagree (a bug).
pub fn matmul(
    lhs: (&[f32], Layout),
    rhs: (&[f32], Layout),
    dst: (&mut [f32], Layout),
    accumulate: bool,
) {
    let ((a, la), (b, lb), (c, lc)) = (lhs, rhs, dst);
    let (m, k, n) = (la.rows, la.cols, lb.cols);
    assert!(
        lb.rows == k && lc.rows == m && lc.cols == n,
        "matmul: [{m}, {k}] x [{}, {n}] into [{}, {}]",
        lb.rows,
        lc.rows,
        lc.cols
    );
    assert!(
        la.fits(a.len()) && lb.fits(b.len()) && lc.fits(c.len()),
        "matmul: a view does not fit its buffer"
    );
    assert!(
        lc.distinct(),
        "matmul: the destination view overlaps itself"
    );
    if m == 0 || n == 0 {
        return;
    }
    if COUNTING.load(Ordering::Relaxed) {
        MULTIPLY_ADDS.fetch_add((m * n * k) as u64, Ordering::Relaxed);
    }
    if k == 0 {
        if !accumulate {
            for r in 0..m {
                for col in 0..n {
                    c[r * lc.stride + col * lc.col_stride] = 0.0;
                }
            }
        }
        return;
    }
    // SAFETY: the asserts above keep every index gemm touches,
    // `r * stride + c * col_stride` with `r < rows` and `c < cols`, inside
    // its buffer, and no two destination elements share a place; `dst` is a
    // unique borrow, so it aliases neither input.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            lc.col_stride as isize,
            lc.stride as isize,
            accumulate,
            a.as_ptr(),
            la.col_stride as isize,
            la.stride as isize,
            b.as_ptr(),
            lb.col_stride as isize,
            lb.stride as isize,
            1.0f32,
            1.0f32,
            false,
            false,
            false,
            // One thread, like the Flex backend of this build (its `rayon`
            // feature is off); the products are small.
            gemm::Parallelism::None,
        );
    }
}

/// Rows of `dst` per block of [`matmul_rows`]: fixed, so that how a
/// product is cut into blocks never depends on the number of threads.
const ROW_BLOCK: usize = 64;

/// Multiply-adds from which [`matmul_rows`] spreads its blocks over the
/// rayon pool (training's products; inference's are far smaller).
const PARALLEL_WORK: usize = 1 << 22;

/// [`matmul`] into a dense row-major `dst` `[m, n]`, in blocks of
/// [`ROW_BLOCK`] rows of `dst` and `lhs`. Large products run their blocks
/// on the threads of the current rayon pool. Each block is the same
/// one-thread product whichever thread runs it, so the result has the same
/// bits for any number of threads ("same seed, same bytes").
pub fn matmul_rows(
    lhs: (&[f32], Layout),
    rhs: (&[f32], Layout),
    dst: &mut [f32],
    accumulate: bool,
) {
    let (a, la) = lhs;
    let (m, k, n) = (la.rows, la.cols, rhs.1.cols);
    assert_eq!(dst.len(), m * n, "matmul_rows: dst is not [{m}, {n}]");
    if m == 0 || n == 0 {
        return;
    }
    let block = |(i, out): (usize, &mut [f32])| {
        let (first, rows) = (i * ROW_BLOCK, out.len() / n);
        let view = Layout { rows, ..la };
        matmul(
            (&a[first * la.stride..], view),
            rhs,
            (out, Layout::dense(rows, n)),
            accumulate,
        );
    };
    if m * k * n >= PARALLEL_WORK && rayon::current_num_threads() > 1 {
        dst.par_chunks_mut(ROW_BLOCK * n)
            .enumerate()
            .for_each(block);
    } else {
        dst.chunks_mut(ROW_BLOCK * n).enumerate().for_each(block);
    }
}

/// The weights of a burn [`Linear`] on the host: `y = x W + b` with `W`
/// `[in, out]`, row-major as burn stores it.
#[derive(Debug, Clone)]
pub struct Dense {
    /// Input size.
    pub d_in: usize,
    /// Output size.
    pub d_out: usize,
    w: Vec<f32>,
    b: Option<Vec<f32>>,
}

impl Dense {
    /// Copies the weights of `layer` to the host.
    pub fn from_linear(layer: &Linear) -> Self {
        let [d_in, d_out] = layer.weight.dims();
        Self {
            d_in,
            d_out,
            w: to_host(layer.weight.val()),
            b: layer.bias.as_ref().map(|b| to_host(b.val())),
        }
    }

    /// `out` `[rows, d_out]` (a row-major view, possibly a column block of
    /// a wider buffer) `= x W + b`, or `+= x W + b` with `accumulate`; `x`
    /// is `[rows, d_in]` dense.
    pub fn apply(&self, x: &[f32], out: &mut [f32], out_layout: Layout, accumulate: bool) {
        assert_eq!(
            out_layout.col_stride, 1,
            "Dense::apply writes row-major views"
        );
        let rows = out_layout.rows;
        let mut accumulate = accumulate;
        if let Some(b) = &self.b {
            for r in 0..rows {
                let row = &mut out[r * out_layout.stride..][..self.d_out];
                if accumulate {
                    row.iter_mut().zip(b).for_each(|(o, b)| *o += b);
                } else {
                    row.copy_from_slice(b);
                }
            }
            accumulate = true;
        }
        matmul(
            (x, Layout::dense(rows, self.d_in)),
            (&self.w, Layout::dense(self.d_in, self.d_out)),
            (out, out_layout),
            accumulate,
        );
    }
}

#[cfg(test)]
mod tests;
