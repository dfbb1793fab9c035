//! The building blocks of DF-RNN's host inference path against plain
//! references: the matrix product on row-major views (column blocks of a
//! wider buffer, accumulation) against a triple loop, the blocked product
//! of training the same on one thread and two, and the host social block
//! against burn's `InteractionBlock` with padding keys.

use burn::tensor::{Device, Tensor, TensorData};
use trafficloop_predictor::dfrnn::attention::key_bias;
use trafficloop_predictor::dfrnn::host::attention::{AttentionScratch, HostBlock};
use trafficloop_predictor::dfrnn::host::dense::{Layout, matmul, matmul_rows};
use trafficloop_predictor::dfrnn::social::InteractionBlockConfig;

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

#[test]
fn the_host_social_block_matches_burns_with_padding_keys() {
    let device = Device::flex();
    let (scenes, agents, d) = (2, 5, 16);
    let block = InteractionBlockConfig::new(d, 4).init(&device);
    let x = wave(scenes * agents * d, 0.29);
    // Scene 0 has all five agents, scene 1 the first three.
    let mask: Vec<bool> = (0..scenes * agents).map(|r| r < 8).collect();
    let mask_t = Tensor::<2>::from_data(
        TensorData::new(
            mask.iter().map(|&m| m as u8 as f32).collect::<Vec<_>>(),
            [scenes, agents],
        ),
        &device,
    );
    let xt = Tensor::<3>::from_data(TensorData::new(x.clone(), [scenes, agents, d]), &device);
    let want: Vec<f32> = block
        .forward(xt, key_bias(mask_t))
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    let host = HostBlock::new(&block);
    let run = |x: &[f32]| {
        let mut out = vec![0.0; x.len()];
        host.forward(x, agents, &mask, &mut out, &mut AttentionScratch::default());
        out
    };
    let got = run(&x);
    let worst = want
        .iter()
        .zip(&got)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "host and burn blocks differ by {worst}");
    // The padding agents are keys of nothing: changing them changes no
    // real agent's output.
    let mut moved = x.clone();
    moved[9 * d..10 * d].iter_mut().for_each(|v| *v += 5.0);
    let again = run(&moved);
    assert_eq!(got[..8 * d], again[..8 * d]);
    assert_ne!(got[9 * d..], again[9 * d..]);
}
