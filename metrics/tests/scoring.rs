//! Per-forecast semantics on hand-built cases whose numbers follow from the
//! definitions (README, Metrics), drivable-area compliance on a real `Map`,
//! and the errors bad input gives.

use trafficloop_core::map::LaneSpec;
use trafficloop_core::{AgentId, AgentKind, Forecast, LaneKind, Maneuver, Map, MapSpec, P2};
use trafficloop_metrics::{DacRule, MetricsError, ScoreContext, evaluate_forecast, score_forecast};

/// Ground truth moving 1 m per step along +x for `t` steps.
fn gt(t: usize) -> Vec<P2> {
    (1..=t).map(|i| P2::new(i as f64, 0.0)).collect()
}

/// The ground truth shifted by a per-step offset function.
fn shifted(t: usize, off: impl Fn(usize) -> (f64, f64)) -> Vec<P2> {
    gt(t)
        .iter()
        .enumerate()
        .map(|(i, p)| P2::new(p.x + off(i).0, p.y + off(i).1))
        .collect()
}

fn forecast(modes: Vec<Vec<P2>>, probabilities: Vec<f64>) -> Forecast {
    Forecast {
        agent: AgentId(42),
        modes,
        probabilities,
        std_devs: None,
    }
}

#[test]
fn min_ade_belongs_to_the_best_fde_mode_and_probabilities_are_renormalised() {
    let t = 30;
    // Mode 0: 1 m off all the way (ADE 1, FDE 1).
    // Mode 1: exact until the last step, then 3 m off (ADE 0.1, FDE 3).
    // Mode 2: 0.5 m off at the end only but 4 m off before (FDE 0.5).
    let m0 = shifted(t, |_| (0.0, 1.0));
    let m1 = shifted(t, |i| (0.0, if i == t - 1 { 3.0 } else { 0.0 }));
    let m2 = shifted(t, |i| (0.0, if i == t - 1 { 0.5 } else { 4.0 }));
    let f = forecast(vec![m0, m1, m2], vec![0.2, 0.5, 0.3]);
    let s = score_forecast(&f, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.1)).unwrap();
    assert_eq!(s.best_mode, 2);
    assert_eq!(s.min_fde, 0.5);
    let ade2 = (4.0 * 29.0 + 0.5) / 30.0;
    assert!(
        (s.min_ade - ade2).abs() < 1e-12,
        "minADE is mode 2's ADE, not the smallest ADE"
    );
    assert!((s.p_best - 0.3).abs() < 1e-12);
    assert!((s.brier_min_fde - (0.5 + 0.7 * 0.7)).abs() < 1e-12);
    assert!((s.p_min_ade - (ade2 - 0.3f64.ln())).abs() < 1e-12);
    assert!(!s.miss);
    // K = 1 keeps only the most probable mode (1) and renormalises it to 1.
    let s1 = score_forecast(&f, &gt(t), &vec![true; t], 1, &ScoreContext::new(0.1)).unwrap();
    assert_eq!((s1.best_mode, s1.p_best, s1.min_fde), (1, 1.0, 3.0));
    assert!(s1.miss);
    assert_eq!(s1.brier_min_fde, 3.0);
    // A tiny probability is floored at 0.05 in p-minFDE.
    let g = forecast(f.modes.clone(), vec![0.49, 0.5, 0.01]);
    let s = score_forecast(&g, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.1)).unwrap();
    assert!((s.p_min_fde - (0.5 - 0.05f64.ln())).abs() < 1e-12);
    // Horizons: 1 s = step 10, mode 1 is exact there.
    let h1 = s.horizons[0].unwrap();
    assert_eq!(
        (h1.steps, h1.best_mode, h1.min_fde, h1.min_ade),
        (10, 1, 0.0, 0.0)
    );
    assert_eq!(s.horizons[2].unwrap().best_mode, 2);
}

#[test]
fn equal_fde_goes_to_the_more_probable_mode_regardless_of_submission_order() {
    let t = 5;
    let m = shifted(t, |_| (0.0, 1.0));
    let f = forecast(vec![m.clone(), m.clone(), m], vec![0.2, 0.5, 0.3]);
    let s = score_forecast(&f, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.1)).unwrap();
    assert_eq!(s.best_mode, 1);
    // Equal probabilities too: the first submitted wins (stable sort).
    let f = forecast(f.modes.clone(), vec![0.25, 0.5, 0.25]);
    let f2 = forecast(
        vec![
            f.modes[0].clone(),
            shifted(t, |_| (0.0, 2.0)),
            f.modes[2].clone(),
        ],
        f.probabilities.clone(),
    );
    let s = score_forecast(&f2, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.1)).unwrap();
    assert_eq!(s.best_mode, 0);
}

#[test]
fn partial_futures_are_scored_on_valid_steps_and_flagged() {
    let t = 30;
    let mut valid = vec![true; t];
    valid[25..].iter_mut().for_each(|v| *v = false);
    valid[3] = false;
    let m = shifted(t, |i| (0.0, i as f64 * 0.1));
    let mut truth = gt(t);
    truth[28] = P2::new(f64::NAN, 0.0); // ignored: not valid
    let f = forecast(vec![m], vec![1.0]);
    let e = evaluate_forecast(
        &f,
        &truth,
        &valid,
        AgentKind::Cyclist,
        Maneuver::LeftTurn,
        &ScoreContext::new(0.1),
    )
    .unwrap();
    assert!(!e.complete);
    assert_eq!((e.future_steps, e.valid_future_steps), (30, 24));
    assert!(
        (e.k6.min_fde - 2.4).abs() < 1e-12,
        "FDE at the last valid step (index 24)"
    );
    let valid_idx: Vec<f64> = (0..25)
        .filter(|&i| i != 3)
        .map(|i| i as f64 * 0.1)
        .collect();
    let ade = valid_idx.iter().sum::<f64>() / 24.0;
    assert!((e.k6.min_ade - ade).abs() < 1e-12);
    assert!(e.k6.horizons[0].is_some() && e.k6.horizons[1].is_some());
    assert!(e.k6.horizons[2].is_none(), "step 30 is not valid");
}

#[test]
fn horizons_longer_than_the_forecast_are_absent() {
    let t = 20;
    let f = forecast(vec![gt(t)], vec![1.0]);
    let s = score_forecast(&f, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.1)).unwrap();
    assert!(s.horizons[0].is_some() && s.horizons[1].is_some() && s.horizons[2].is_none());
    // At 10 Hz with dt 0.05 the 1 s horizon is step 20.
    let s = score_forecast(&f, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.05)).unwrap();
    assert_eq!(s.horizons[0].unwrap().steps, 20);
}

#[test]
fn bad_input_is_an_error_naming_agent_and_step() {
    let t = 10;
    let ctx = ScoreContext::new(0.1);
    let mut m = gt(t);
    m[7].y = f64::INFINITY;
    let f = forecast(vec![gt(t), m], vec![0.5, 0.5]);
    let err = score_forecast(&f, &gt(t), &vec![true; t], 6, &ctx).unwrap_err();
    assert_eq!(
        err,
        MetricsError::NonFinite {
            agent: AgentId(42),
            what: "forecast mode 1".into(),
            step: 7
        }
    );
    assert!(
        err.to_string().contains("agent 42") && err.to_string().contains("step 7"),
        "{err}"
    );

    let mut truth = gt(t);
    truth[2].x = f64::NAN;
    let f = forecast(vec![gt(t)], vec![1.0]);
    let err = score_forecast(&f, &truth, &vec![true; t], 6, &ctx).unwrap_err();
    assert!(
        matches!(err, MetricsError::NonFinite { step: 2, .. }),
        "{err}"
    );

    let cases: Vec<(Forecast, Vec<bool>)> = vec![
        (forecast(vec![gt(t)], vec![f64::NAN]), vec![true; t]),
        (forecast(vec![gt(t), gt(t)], vec![0.0, 0.0]), vec![true; t]),
        (forecast(vec![gt(t)], vec![-0.5]), vec![true; t]),
        (forecast(vec![gt(t)], vec![1.0, 0.0]), vec![true; t]),
        (forecast(vec![gt(t - 1)], vec![1.0]), vec![true; t]),
        (forecast(vec![], vec![]), vec![true; t]),
        (forecast(vec![gt(t)], vec![1.0]), vec![false; t]),
        (forecast(vec![gt(t)], vec![1.0]), vec![true; t - 1]),
    ];
    for (f, valid) in cases {
        let err = score_forecast(&f, &gt(t), &valid, 6, &ctx).unwrap_err();
        assert!(err.to_string().contains("agent 42"), "{err}");
    }
    let f = forecast(vec![gt(t)], vec![1.0]);
    assert_eq!(
        score_forecast(&f, &gt(t), &vec![true; t], 0, &ctx).unwrap_err(),
        MetricsError::ZeroK(0)
    );
    assert!(matches!(
        score_forecast(&f, &gt(t), &vec![true; t], 6, &ScoreContext::new(0.0)),
        Err(MetricsError::Config { field: "dt", .. })
    ));
    let empty = forecast(vec![vec![]], vec![1.0]);
    assert!(matches!(
        score_forecast(&empty, &[], &[], 6, &ctx),
        Err(MetricsError::Shape { .. })
    ));
}

/// A straight 4.4 m wide lane along +x from 0 to 100 m: drivable |y| <= 2.2.
fn strip_map() -> Map {
    Map::build(MapSpec {
        name: "strip".into(),
        lanes: vec![LaneSpec {
            centerline: vec![P2::new(0.0, 0.0), P2::new(100.0, 0.0)],
            width: 4.4,
            speed_limit: 13.9,
            kind: LaneKind::Vehicle,
            is_intersection: false,
            predecessors: vec![],
            successors: vec![],
            left: None,
            right: None,
        }],
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn dac_counts_the_first_k_submitted_trajectories_with_exact_or_raster_rule() {
    let map = strip_map();
    let t = 10;
    let inside = shifted(t, |_| (10.0, 1.0));
    let grazing = shifted(t, |i| (10.0, if i == 5 { 2.3 } else { 0.0 })); // 2.3 rounds to 2
    let outside = shifted(t, |i| (10.0, if i == 9 { 3.0 } else { 0.0 }));
    let mut modes = vec![
        inside.clone(),
        grazing,
        outside.clone(),
        inside.clone(),
        inside.clone(),
        inside.clone(),
    ];
    modes.push(outside); // 7th submitted: beyond K = 6, even though most probable
    let probs = vec![0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.4];
    let f = forecast(modes, probs);
    let truth = shifted(t, |_| (10.0, 0.0));
    let valid = vec![true; t];
    let ctx = ScoreContext::new(0.1).with_map(&map);
    let s = score_forecast(&f, &truth, &valid, 6, &ctx).unwrap();
    assert!((s.dac.unwrap() - 4.0 / 6.0).abs() < 1e-15);
    let raster =
        score_forecast(&f, &truth, &valid, 6, &ctx.with_dac_rule(DacRule::Raster1m)).unwrap();
    assert!((raster.dac.unwrap() - 5.0 / 6.0).abs() < 1e-15);
    // K = 1 takes the first submitted trajectory, not the most probable one.
    assert_eq!(
        score_forecast(&f, &truth, &valid, 1, &ctx).unwrap().dac,
        Some(1.0)
    );
    // No map, or a pedestrian: no DAC.
    assert_eq!(
        score_forecast(&f, &truth, &valid, 6, &ScoreContext::new(0.1))
            .unwrap()
            .dac,
        None
    );
    let e = evaluate_forecast(
        &f,
        &truth,
        &valid,
        AgentKind::Pedestrian,
        Maneuver::Straight,
        &ctx,
    )
    .unwrap();
    assert_eq!((e.k1.dac, e.k6.dac), (None, None));
}

#[test]
fn excursions_say_how_deep_and_how_early_modes_leave_the_road() {
    let map = strip_map();
    let t = 10;
    let inside = shifted(t, |_| (10.0, 1.0));
    // Leaves at future step 6 by 0.1 m (y = 2.3 against the 2.2 m edge).
    let grazing = shifted(t, |i| (10.0, if i == 5 { 2.3 } else { 0.0 }));
    // Leaves at step 8 and is 4 m out at step 10.
    let deep = shifted(t, |i| (10.0, [0.0, 3.0, 4.2, 6.2][i.saturating_sub(6)]));
    let f = forecast(vec![inside, grazing, deep], vec![0.5, 0.3, 0.2]);
    let truth = shifted(t, |_| (10.0, 0.0));
    let mut d = trafficloop_metrics::ModeDiagnostics::new(2.0);
    d.add(&f, &truth, AgentKind::Vehicle, Some(&map));
    // Pedestrians are not held to the drivable area.
    d.add(&f, &truth, AgentKind::Pedestrian, Some(&map));
    let r = d.report();
    let drivable: Vec<_> = r.modes.iter().map(|m| m.drivable_share).collect();
    assert_eq!(drivable, vec![Some(1.0), Some(0.0), Some(0.0)]);
    let x = &r.excursions;
    assert_eq!((x.modes, x.offroad_modes), (3, 2));
    assert!(
        (x.mean_depth_m.unwrap() - (0.1 + 4.0) / 2.0).abs() < 1e-9,
        "{x:?}"
    );
    assert!((x.mean_first_exit_step.unwrap() - (6.0 + 8.0) / 2.0).abs() < 1e-12);
    // At its first exit the deep mode is 0.8 m out (y = 3.0), the grazing one 0.1 m.
    assert!(
        (x.mean_first_exit_depth_m.unwrap() - (0.1 + 0.8) / 2.0).abs() < 1e-9,
        "{x:?}"
    );
    let shares: Vec<_> = x
        .depth_shares
        .iter()
        .map(|b| (b.up_to_m, b.share))
        .collect();
    assert_eq!(
        shares,
        vec![
            (Some(0.25), 0.5),
            (Some(0.5), 0.0),
            (Some(1.0), 0.0),
            (Some(2.0), 0.0),
            (None, 0.5)
        ]
    );
}
