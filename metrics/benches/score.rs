//! Scores 100,000 forecasts (K = 6, 30 steps) with trafficloop and the same
//! inputs with the av2 numpy functions (through
//! `tests/reference/av2_metrics.py bench`), and prints both times and the
//! ratio (target >= 50x). Run: `cargo bench -p trafficloop-metrics --bench score`.
//! Needs the reference venv (`scripts/bootstrap`).
//!
//! The machine this runs on is often shared, so each side is timed several
//! times and the fastest repetition is reported (the least-disturbed run);
//! the median is printed too.

#[path = "../tests/common/mod.rs"]
mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;
use trafficloop_core::{AgentKind, Maneuver};
use trafficloop_metrics::validate::validate_forecast;
use trafficloop_metrics::{ScoreContext, evaluate_forecast, score_forecast};

const FORECASTS: usize = 100_000;
const RUST_REPS: usize = 7;
const PYTHON_REPS: usize = 3;

/// (fastest, median) wall seconds of `reps` runs of `f`.
fn time(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[0], t[reps / 2])
}

fn value(out: &str, key: &str) -> f64 {
    out.lines()
        .find_map(|l| l.strip_prefix(key))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("av2_metrics.py bench did not print {key}: {out}"))
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let cases: Vec<_> = (0..FORECASTS)
        .map(|i| common::random_case(&mut rng, 9, i as u32))
        .collect();
    let ctx = ScoreContext::new(0.1);
    let us = |s: f64| s * 1e6 / FORECASTS as f64;

    let mut sum_fde = 0.0;
    let (ours, ours_med) = time(RUST_REPS, || {
        sum_fde = 0.0;
        for c in &cases {
            let s = score_forecast(black_box(&c.forecast), &c.gt, &c.valid, 6, &ctx)
                .expect("valid input");
            sum_fde += s.min_fde;
        }
    });
    println!(
        "trafficloop score_forecast(k=6): {FORECASTS} forecasts in {ours:.4} s ({:.3} us each; median of {RUST_REPS} {ours_med:.4} s)",
        us(ours)
    );
    let (both, _) = time(RUST_REPS, || {
        for c in &cases {
            black_box(
                evaluate_forecast(
                    &c.forecast,
                    &c.gt,
                    &c.valid,
                    AgentKind::Vehicle,
                    Maneuver::Straight,
                    &ctx,
                )
                .expect("valid input"),
            );
        }
    });
    println!(
        "trafficloop evaluate_forecast(k=1 and k=6, horizons): {both:.4} s ({:.3} us each)",
        us(both)
    );
    let (validation, _) = time(RUST_REPS, || {
        for c in &cases {
            black_box(validate_forecast(&c.forecast, &c.gt, &c.valid).expect("valid input"));
        }
    });
    println!(
        "  of which input validation (first touch of the 300 MB of inputs): {validation:.4} s"
    );
    let (cached, _) = time(RUST_REPS, || {
        for _ in 0..100 {
            for c in &cases[..1000] {
                black_box(
                    score_forecast(black_box(&c.forecast), &c.gt, &c.valid, 6, &ctx)
                        .expect("valid input"),
                );
            }
        }
    });
    println!("  the same count over 1,000 cache-resident forecasts x 100: {cached:.4} s");

    let dir = tempfile::tempdir().expect("temp dir");
    common::write_exchange(dir.path(), &cases, &[6], &[], PYTHON_REPS);
    let out = common::run_reference("bench", dir.path());
    let (av2, av2_med, av2_fde) = (
        value(&out, "av2_seconds="),
        value(&out, "av2_median_seconds="),
        value(&out, "av2_mean_min_fde="),
    );
    println!(
        "av2 numpy (stable argsort prune + compute_ade/fde/is_missed/brier_fde + argmin): {av2:.4} s ({:.3} us each; median of {PYTHON_REPS} {av2_med:.4} s)",
        us(av2)
    );
    println!(
        "ratio av2 / trafficloop (fastest runs): {:.1}x (target >= 50x); medians: {:.1}x",
        av2 / ours,
        av2_med / ours_med
    );
    println!(
        "ratio av2 / trafficloop with cache-resident inputs (compute only): {:.1}x",
        av2 / cached
    );
    let ours_fde = sum_fde / FORECASTS as f64;
    println!("mean minFDE: trafficloop {ours_fde:.9} m, av2 {av2_fde:.9} m");
    assert!(
        (ours_fde - av2_fde).abs() < 1e-9,
        "the two implementations disagree on the same inputs"
    );
}
