//! Accumulators: merging in any order gives bit-identical results, means
//! equal the plain means, complete and partial futures stay apart, and the
//! summary serialises with the summary.json field names (README, Outputs
//! of `trafficloop run`).

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trafficloop_core::{AgentKind, Maneuver};
use trafficloop_metrics::{
    ForecastEvaluation, PredictionAccumulator, ScenarioKey, ScoreContext, SuiteAccumulator,
    evaluate_forecast,
};

fn evaluations(n: usize, seed: u64) -> Vec<ForecastEvaluation> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ctx = ScoreContext::new(0.1);
    (0..n)
        .map(|i| {
            let c = common::random_case(&mut rng, i % 10, i as u32);
            let kind = AgentKind::ALL[rng.random_range(0..AgentKind::ALL.len())];
            let maneuver = Maneuver::ALL[rng.random_range(0..Maneuver::ALL.len())];
            evaluate_forecast(&c.forecast, &c.gt, &c.valid, kind, maneuver, &ctx).unwrap()
        })
        .collect()
}

fn accumulate(evals: &[ForecastEvaluation]) -> PredictionAccumulator {
    let mut acc = PredictionAccumulator::new();
    evals.iter().for_each(|e| acc.add(e));
    acc
}

#[test]
fn any_merge_order_gives_identical_bits() {
    let evals = evaluations(3000, 1);
    let chunks: Vec<PredictionAccumulator> = evals.chunks(137).map(accumulate).collect();
    let mut forward = PredictionAccumulator::new();
    chunks.iter().for_each(|c| forward.merge(c));
    let mut backward = PredictionAccumulator::new();
    chunks.iter().rev().for_each(|c| backward.merge(c));
    // Pairwise tree merge with a shuffled leaf order.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut level: Vec<PredictionAccumulator> = chunks.clone();
    for i in (1..level.len()).rev() {
        level.swap(i, rng.random_range(0..=i));
    }
    while level.len() > 1 {
        level = level
            .chunks(2)
            .map(|p| {
                let mut a = p[0].clone();
                if let Some(b) = p.get(1) {
                    a.merge(b);
                }
                a
            })
            .collect();
    }
    let single = accumulate(&evals);
    assert_eq!(forward, backward);
    assert_eq!(forward, level[0]);
    assert_eq!(forward, single);
    let json = |a: &PredictionAccumulator| serde_json::to_string(&a.summary()).unwrap();
    assert_eq!(json(&forward), json(&backward));
    assert_eq!(json(&forward), json(&level[0]));
    // Exact accumulators survive a serde round trip (merging across processes).
    let back: PredictionAccumulator =
        serde_json::from_str(&serde_json::to_string(&forward).unwrap()).unwrap();
    assert_eq!(back, forward);
}

#[test]
fn means_match_plain_means_and_partial_futures_are_apart() {
    let evals = evaluations(2000, 2);
    let s = accumulate(&evals).summary();
    let complete: Vec<&ForecastEvaluation> = evals.iter().filter(|e| e.complete).collect();
    let partial = evals.len() - complete.len();
    assert!(partial > 0 && !complete.is_empty());
    assert_eq!(s.overall.complete.forecasts as usize, complete.len());
    assert_eq!(s.overall.partial.forecasts as usize, partial);
    let n = complete.len() as f64;
    let mean =
        |f: &dyn Fn(&ForecastEvaluation) -> f64| complete.iter().map(|e| f(e)).sum::<f64>() / n;
    let c = &s.overall.complete;
    assert!((c.min_ade_k6.unwrap() - mean(&|e| e.k6.min_ade)).abs() < 1e-9);
    assert!((c.min_fde_k1.unwrap() - mean(&|e| e.k1.min_fde)).abs() < 1e-9);
    assert!((c.brier_min_fde_k6.unwrap() - mean(&|e| e.k6.brier_min_fde)).abs() < 1e-9);
    assert!((c.miss_rate_k6.unwrap() - mean(&|e| f64::from(u8::from(e.k6.miss)))).abs() < 1e-12);
    let h: Vec<f64> = complete
        .iter()
        .filter_map(|e| e.k6.horizons[1].map(|h| h.min_fde))
        .collect();
    assert!((c.fde_2s_k6.unwrap() - h.iter().sum::<f64>() / h.len() as f64).abs() < 1e-9);
    // K = 6 is never worse than K = 1 on minFDE.
    assert!(c.min_fde_k6.unwrap() <= c.min_fde_k1.unwrap());
    // Breakdowns add up to the total.
    let by_kind: u64 = s
        .by_kind
        .values()
        .map(|g| g.complete.forecasts + g.partial.forecasts)
        .sum();
    assert_eq!(by_kind as usize, evals.len());
    // No map: DAC is null, not 0.
    assert_eq!(c.dac_k6, None);
}

#[test]
fn summary_uses_the_design_field_names() {
    let v = serde_json::to_value(accumulate(&evaluations(200, 3)).summary()).unwrap();
    for key in [
        "forecasts",
        "min_ade_k1",
        "min_fde_k1",
        "miss_rate_k1",
        "min_ade_k6",
        "min_fde_k6",
        "miss_rate_k6",
        "brier_min_fde_k6",
        "dac_k6",
        "p_min_ade_k6",
        "p_min_fde_k6",
        "dac_k1",
        "ade_1s_k6",
        "fde_3s_k1",
        "partial",
        "by_kind",
        "by_maneuver",
    ] {
        assert!(v.get(key).is_some(), "summary.json lacks `{key}`: {v}");
    }
    assert!(v["partial"]["min_fde_k6"].is_number());
    assert!(
        v["by_kind"]["vehicle"]["min_ade_k6"].is_number()
            || v["by_kind"]["vehicle"]["partial"].is_object()
    );
    assert!(
        v["by_maneuver"]
            .as_object()
            .unwrap()
            .keys()
            .all(|k| Maneuver::parse(k).is_some())
    );
    let empty = serde_json::to_value(PredictionAccumulator::new().summary()).unwrap();
    assert_eq!(empty["forecasts"], 0);
    assert!(empty["min_ade_k6"].is_null());
}

#[test]
fn suite_keeps_scenarios_sorted_and_merges_totals_exactly() {
    let evals = evaluations(600, 4);
    let parts: Vec<PredictionAccumulator> = evals.chunks(100).map(accumulate).collect();
    let keys: Vec<ScenarioKey> = (0..parts.len())
        .map(|i| ScenarioKey {
            name: format!("s{}", i % 3),
            seed: i as u64,
        })
        .collect();
    let mut a = SuiteAccumulator::new();
    let mut b = SuiteAccumulator::new();
    for i in 0..parts.len() {
        a.add_scenario(keys[i].clone(), &parts[i]);
        let j = parts.len() - 1 - i;
        b.add_scenario(keys[j].clone(), &parts[j]);
    }
    assert_eq!(a, b);
    assert_eq!(a.total, accumulate(&evals));
    assert!(a.per_scenario.windows(2).all(|w| w[0].key < w[1].key));
    let mut c = SuiteAccumulator::new();
    c.merge(&b);
    assert_eq!(c, a);
}
