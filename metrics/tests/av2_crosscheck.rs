//! Cross-check against the real av2 package: thousands of random forecasts
//! (random K, probabilities, lengths, validity, ties, equal modes, stationary
//! trajectories, exact hits, FDE exactly 2 m) scored by trafficloop and by
//! `av2.datasets.motion_forecasting.eval.metrics` (compute_ade, compute_fde,
//! compute_is_missed_prediction, compute_brier_fde), with the pruning and
//! best-mode rule of README, Metrics on the Python side; agreement to 1e-9.

mod common;

use common::{random_case, read_f64s, run_reference, write_exchange};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use trafficloop_metrics::{ScoreContext, score_forecast};

const CASES: usize = 4000;
const KS: [usize; 2] = [1, 6];
const HORIZONS: [usize; 3] = [10, 20, 30];
const ROW: usize = 8 + 4 * HORIZONS.len();

fn close(what: &str, case: usize, k: usize, ours: f64, theirs: f64) {
    assert!(
        (ours - theirs).abs() <= 1e-9,
        "case {case} k={k} {what}: trafficloop {ours} vs av2 {theirs}"
    );
}

#[test]
fn agrees_with_av2_on_random_and_degenerate_forecasts() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let cases: Vec<_> = (0..CASES)
        .map(|i| random_case(&mut rng, i % 10, i as u32))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    write_exchange(dir.path(), &cases, &KS, &HORIZONS, 1);
    run_reference("crosscheck", dir.path());
    let out = read_f64s(&dir.path().join("out.f64"));
    assert_eq!(
        out.len(),
        CASES * KS.len() * ROW,
        "reference output has the wrong length"
    );

    let ctx = ScoreContext::new(0.1);
    let (mut fde_ties, mut misses, mut exact_two, mut partial, mut horizon_rows) = (0, 0, 0, 0, 0);
    for (i, c) in cases.iter().enumerate() {
        for (j, &k) in KS.iter().enumerate() {
            let r = &out[(i * KS.len() + j) * ROW..][..ROW];
            let s = score_forecast(&c.forecast, &c.gt, &c.valid, k, &ctx).unwrap();
            assert_eq!(
                s.best_mode, r[0] as usize,
                "case {i} k={k}: best mode differs"
            );
            close("minADE", i, k, s.min_ade, r[1]);
            close("minFDE", i, k, s.min_fde, r[2]);
            assert_eq!(
                s.miss,
                r[3] == 1.0,
                "case {i} k={k}: miss flag differs (minFDE {})",
                s.min_fde
            );
            close("brier-minFDE", i, k, s.brier_min_fde, r[4]);
            close("p_best", i, k, s.p_best, r[5]);
            close("p-minADE", i, k, s.p_min_ade, r[6]);
            close("p-minFDE", i, k, s.p_min_fde, r[7]);
            for (h, hs) in s.horizons.iter().enumerate() {
                let rh = &r[8 + 4 * h..][..4];
                assert_eq!(
                    hs.is_some(),
                    rh[0] == 1.0,
                    "case {i} k={k} horizon {h}: availability differs"
                );
                if let Some(hs) = hs {
                    horizon_rows += 1;
                    assert_eq!(
                        hs.best_mode, rh[1] as usize,
                        "case {i} k={k} horizon {h}: best mode differs"
                    );
                    close("horizon ADE", i, k, hs.min_ade, rh[2]);
                    close("horizon FDE", i, k, hs.min_fde, rh[3]);
                }
            }
            misses += usize::from(s.miss);
            exact_two += usize::from(s.min_fde == 2.0);
            partial += usize::from(c.valid.iter().any(|v| !v));
            // Count forecasts where another kept mode has the same FDE as the best.
            let kept = trafficloop_metrics::prune_top_k(&c.forecast.probabilities, k);
            let valid_steps: Vec<usize> = (0..c.gt.len()).filter(|&t| c.valid[t]).collect();
            let same = kept
                .indices
                .iter()
                .filter(|&&m| {
                    trafficloop_metrics::displacement(&c.forecast.modes[m], &c.gt, &valid_steps).fde
                        == s.min_fde
                })
                .count();
            fde_ties += usize::from(same > 1);
        }
    }
    // The degenerate cases really were exercised.
    assert!(fde_ties > 300, "only {fde_ties} FDE ties exercised");
    assert!(
        exact_two > 100,
        "only {exact_two} forecasts with minFDE exactly 2 m"
    );
    assert!(
        misses > 1000 && partial > 300 && horizon_rows > 5000,
        "{misses} misses, {partial} partial, {horizon_rows} horizons"
    );
}
