//! Scores 100,000 forecasts (K = 6, 30 steps) with trafficloop and the same
//! inputs with the av2 numpy functions (through
//! `tests/reference/av2_metrics.py bench`), and prints both times and the
//! ratio (target >= 50x). Run: `cargo bench -p trafficloop-metrics --bench score`.
//! Needs the reference venv (`scripts/bootstrap`).

#[path = "../tests/common/mod.rs"]
mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;
use trafficloop_metrics::{ScoreContext, evaluate_forecast, score_forecast};
use trafficloop_sim::{AgentKind, Maneuver};

const FORECASTS: usize = 100_000;

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let cases: Vec<_> = (0..FORECASTS)
        .map(|i| common::random_case(&mut rng, 9, i as u32))
        .collect();
    let ctx = ScoreContext::new(0.1);

    // Warm-up pass, then the timed pass.
    for pass in 0..2 {
        let mut sum_fde = 0.0;
        let start = Instant::now();
        for c in &cases {
            let s = score_forecast(black_box(&c.forecast), &c.gt, &c.valid, 6, &ctx)
                .expect("valid input");
            sum_fde += s.min_fde;
        }
        let ours = start.elapsed().as_secs_f64();
        if pass == 1 {
            println!(
                "trafficloop score_forecast(k=6): {FORECASTS} forecasts in {ours:.4} s ({:.3} us each)",
                ours * 1e6 / FORECASTS as f64
            );
            let start = Instant::now();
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
            let both = start.elapsed().as_secs_f64();
            println!("trafficloop evaluate_forecast(k=1 and k=6): {both:.4} s");
            let start = Instant::now();
            for c in &cases {
                black_box(
                    trafficloop_metrics::validate::validate_forecast(&c.forecast, &c.gt, &c.valid)
                        .expect("valid input"),
                );
            }
            println!(
                "  of which input validation alone: {:.4} s",
                start.elapsed().as_secs_f64()
            );
            let dir = tempfile::tempdir().expect("temp dir");
            common::write_exchange(dir.path(), &cases, &[6], &[]);
            let out = common::run_reference("bench", dir.path());
            let av2: f64 = out
                .lines()
                .find_map(|l| l.strip_prefix("av2_seconds="))
                .and_then(|v| v.trim().parse().ok())
                .expect("av2_metrics.py bench prints av2_seconds=");
            let av2_fde: f64 = out
                .lines()
                .find_map(|l| l.strip_prefix("av2_mean_min_fde="))
                .and_then(|v| v.trim().parse().ok())
                .expect("av2_metrics.py bench prints av2_mean_min_fde=");
            let ours_fde = sum_fde / FORECASTS as f64;
            println!(
                "av2 numpy (prune + compute_ade/fde/is_missed/brier_fde + argmin): {av2:.4} s ({:.3} us each)",
                av2 * 1e6 / FORECASTS as f64
            );
            println!(
                "ratio av2 / trafficloop: {:.1}x (target >= 50x)",
                av2 / ours
            );
            println!("mean minFDE: trafficloop {ours_fde:.9} m, av2 {av2_fde:.9} m");
            assert!(
                (ours_fde - av2_fde).abs() < 1e-9,
                "the two implementations disagree on the same inputs"
            );
        }
    }
}
