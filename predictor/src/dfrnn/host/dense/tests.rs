//! The matrix product of DF-RNN's host inference path against plain
//! references: the product on row-major views (column blocks of a
//! wider buffer, accumulation) against a triple loop, and the blocked product
//! of training the same on one thread and two (from `tests/dfrnn_host.rs`;
//! its host social block test is in the engine's tests).

use super::{Layout, matmul, matmul_rows};

fn wave(n: usize, k: f32) -> Vec<f32> {
    (0..n).map(|i| (i as f32 * k).sin()).collect()
}

#[test]
fn matmul_writes_and_accumulates_into_a_column_block() {
    let (m, k, n, stride, from) = (5, 7, 3, 10, 4);
    let (a, b) = (wave(m * k, 0.37), wave(k * n, 0.71));
    let before = wave(m * stride, 0.13);
    let expect = |r: usize, c: usize| (0..k).map(|j| a[r * k + j] * b[j * n + c]).sum::<f32>();
    for accumulate in [false, true] {
        let mut dst = before.clone();
        let layout = Layout::block(m, n, stride);
        matmul(
            (&a, Layout::dense(m, k)),
            (&b, Layout::dense(k, n)),
            (&mut dst[from..], layout),
            accumulate,
        );
        for r in 0..m {
            for col in 0..stride {
                let at = r * stride + col;
                let want = if (from..from + n).contains(&col) {
                    let base = if accumulate { before[at] } else { 0.0 };
                    base + expect(r, col - from)
                } else {
                    before[at]
                };
                assert!(
                    (dst[at] - want).abs() < 1e-5,
                    "accumulate {accumulate}, [{r}, {col}]: {} vs {want}",
                    dst[at]
                );
            }
        }
    }
}

#[test]
fn matmul_rows_gives_the_same_bits_on_one_thread_and_two() {
    // Large enough to be spread over the threads, with a last block of
    // fewer rows, and a transposed left operand (as in a weight gradient).
    let (m, k, n) = (300, 128, 130);
    let x = wave(k * m, 0.29);
    let b = wave(k * n, 0.53);
    let start = wave(m * n, 0.11);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut dst = start.clone();
            matmul_rows(
                (&x, Layout::dense(k, m).t()),
                (&b, Layout::dense(k, n)),
                &mut dst,
                true,
            );
            dst
        })
    };
    let (one, two) = (on(1), on(2));
    assert!(
        one.iter()
            .zip(&two)
            .all(|(p, q)| p.to_bits() == q.to_bits()),
        "the product depends on the number of threads"
    );
    for (r, c) in [(0, 0), (63, 129), (64, 5), (299, 77)] {
        let want = start[r * n + c] + (0..k).map(|j| x[j * m + r] * b[j * n + c]).sum::<f32>();
        let got = one[r * n + c];
        assert!((got - want).abs() < 1e-3, "[{r}, {c}]: {got} vs {want}");
    }
}

#[test]
#[should_panic(expected = "does not fit")]
fn matmul_refuses_a_view_larger_than_its_buffer() {
    let (a, b) = (vec![1.0; 6], vec![1.0; 6]);
    let mut dst = vec![0.0; 8];
    matmul(
        (&a, Layout::dense(3, 2)),
        (&b, Layout::dense(2, 3)),
        (&mut dst, Layout::dense(3, 3)),
        false,
    );
}
