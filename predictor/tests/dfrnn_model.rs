//! DF-RNN network tests: shapes and masks, the TRC and the loss against
//! hand-computed values, and where gradients go in the explicit-training nets.

mod dfrnn_support;

use burn::module::{Module, ModuleVisitor, Param};
use burn::nn::Linear;
use burn::tensor::{Device, Tensor, TensorData};
use dfrnn_support::{max_abs_diff, rotate, scene, scene_rotated, tiny_config, to_vec};
use trafficloop_core::AgentId;
use trafficloop_predictor::dfrnn::checkpoint::Checkpoint;
use trafficloop_predictor::dfrnn::data::batch::{Batch, Targets};
use trafficloop_predictor::dfrnn::data::features::{
    RELATION_FEATURES, discount, lane_relation, scene_inputs,
};
use trafficloop_predictor::dfrnn::engine::Engine;
use trafficloop_predictor::dfrnn::nn::trc::{Trc, TrcConfig};
use trafficloop_predictor::dfrnn::train::init_model;
use trafficloop_predictor::dfrnn::train::loss::{
    SoftWta, mixture_loss, mode_regression, soft_wta_log_weights,
};
use trafficloop_predictor::dfrnn::{DfRnn, Net, Prediction};

fn tensor<const D: usize>(v: Vec<f32>, shape: [usize; D], device: &Device) -> Tensor<D> {
    Tensor::from_data(TensorData::new(v, shape), device)
}

#[test]
fn output_shapes_follow_the_batch_and_horizon() {
    let cfg = tiny_config();
    let device = Device::flex();
    let model = init_model(&cfg.model, &device, 1);
    let inputs: Vec<_> = [scene(1, 3), scene(2, 5)]
        .iter()
        .map(|s| scene_inputs(s, &cfg.model, &[]).unwrap())
        .collect();
    let batch = Batch::collate(&inputs, &cfg.model, &device, true);
    assert_eq!((batch.scenes, batch.agents), (2, 5));
    assert!(
        batch.polylines >= 2,
        "the test map gives several polylines, got {}",
        batch.polylines
    );
    for (net, horizon) in [(Net::Full, 30), (Net::SocialOnly, 7), (Net::MapOnly, 12)] {
        let p = model.forward(&batch, net, horizon);
        assert_eq!(p.pos_mean.dims(), [10, horizon, 3, 2]);
        assert_eq!(p.vel_mean.dims(), [10, horizon, 3, 2]);
        assert_eq!(p.pos_log_std.dims(), [10, horizon, 3, 2]);
        assert_eq!(p.vel_log_std.dims(), [10, horizon, 3, 2]);
        assert_eq!(p.logits.dims(), [10, horizon, 3]);
        assert!(to_vec(p.pos_mean).iter().all(|x| x.is_finite()));
    }
    // Agent 1 of the 3-agent scene joined late: its first steps are padding.
    assert_eq!(inputs[0].first_observed[1], 5);
    let hist = to_vec(batch.history);
    let f = trafficloop_predictor::dfrnn::data::features::AGENT_FEATURES;
    assert!(
        hist[(20 + 4) * f..(20 + 5) * f].iter().all(|x| *x == 0.0),
        "padded history steps are zero"
    );
    assert_eq!(
        hist[(20 + 5) * f + 7],
        1.0,
        "first observed step is marked valid"
    );
}

#[test]
fn padding_agents_and_polylines_changes_nothing() {
    padding_changes_nothing(false);
}

#[test]
fn padding_changes_nothing_with_the_lane_relation_either() {
    padding_changes_nothing(true);
}

fn padding_changes_nothing(lane_relation: bool) {
    let mut cfg = tiny_config();
    cfg.model.lane_relation = lane_relation;
    let device = Device::flex();
    let mut model = init_model(&cfg.model, &device, 3);
    if lane_relation {
        // Zero at initialisation; give it weights so the test can fail.
        let layer = model.decoder.agent_lane.as_mut().unwrap();
        layer.relation = Some(
            burn::nn::LinearConfig::new(RELATION_FEATURES, cfg.model.hidden)
                .with_bias(false)
                .init(&device),
        );
    }
    let small = scene_inputs(&scene(4, 3), &cfg.model, &[]).unwrap();
    let mut big_scene = scene(5, 7);
    for t in &mut big_scene.tracks {
        for s in &mut t.states {
            s.position.x += 40.0; // a different anchor -> a different polyline set
        }
    }
    let big = scene_inputs(&big_scene, &cfg.model, &[]).unwrap();
    assert!(
        big.polylines.len() != small.polylines.len(),
        "the test needs different polyline counts"
    );
    let alone = Batch::collate(std::slice::from_ref(&small), &cfg.model, &device, false);
    let padded = Batch::collate(&[small.clone(), big], &cfg.model, &device, false);
    assert!(padded.agents > alone.agents && padded.polylines >= alone.polylines);
    for net in Net::ALL {
        let a = to_vec(model.forward(&alone, net, 30).pos_mean);
        let b = to_vec(model.forward(&padded, net, 30).pos_mean);
        let rows = 3 * 30 * 3 * 2;
        let worst = max_abs_diff(&a, &b[..rows]);
        assert!(
            worst < 1e-4,
            "{net:?}: padding changed the forecast by {worst}"
        );
    }
}

fn linear(w: Vec<f32>, b: Option<Vec<f32>>, d_in: usize, d_out: usize, device: &Device) -> Linear {
    Linear {
        weight: Param::from_tensor(tensor(w, [d_in, d_out], device)),
        bias: b.map(|b| Param::from_tensor(tensor(b, [d_out], device))),
    }
}

#[test]
fn trc_matches_the_paper_equations_by_hand() {
    // On the Flex device the gates run fused; with autodiff, as burn ops.
    for device in [Device::flex(), Device::flex().autodiff()] {
        let device = &device;
        // hidden 2, s and p of size 1. h_proj columns: H1 | H2 | H3 | H4 | H5 (2 each).
        let hw: Vec<f32> = (0..20).map(|k| ((k as f32) * 0.37).sin() * 0.8).collect();
        let hb: Vec<f32> = (0..10).map(|k| 0.1 * k as f32 - 0.4).collect();
        let sw: Vec<f32> = vec![0.5, -0.3, 0.2, 0.7, -0.6, 0.1];
        let pw: Vec<f32> = vec![-0.2, 0.4, 0.9, -0.8];
        let mut trc: Trc = TrcConfig::new(2, 1, 1).init(device);
        trc.h_proj = linear(hw.clone(), Some(hb.clone()), 2, 10, device);
        trc.s_proj = linear(sw.clone(), None, 1, 6, device);
        trc.p_proj = linear(pw.clone(), None, 1, 4, device);
        let (h, s, p, c) = ([0.3f32, -0.7], 0.9f32, -0.4f32, [0.25f32, -1.1]);
        let (h_new, c_new) = trc.forward(
            &Engine::for_device(device),
            tensor(h.to_vec(), [1, 2], device),
            Some(tensor(vec![s], [1, 1], device)),
            tensor(vec![p], [1, 1], device),
            tensor(c.to_vec(), [1, 2], device),
        );
        let sig = |x: f64| 1.0 / (1.0 + (-x).exp());
        // (H h)_j for output column j, (S s)_j, (P p)_j.
        let hh = |j: usize| {
            (0..2)
                .map(|r| hw[r * 10 + j] as f64 * h[r] as f64)
                .sum::<f64>()
                + hb[j] as f64
        };
        let ss = |j: usize| sw[j] as f64 * s as f64;
        let pp = |j: usize| pw[j] as f64 * p as f64;
        #[allow(clippy::needless_range_loop)] // `unit` indexes the gates, c and h alike
        for unit in 0..2 {
            let i = sig(hh(unit) + ss(unit));
            let cand = (hh(2 + unit) + ss(2 + unit)).tanh();
            let f = sig(hh(4 + unit) + ss(4 + unit));
            let cc = c[unit] as f64 * f + i * cand;
            let o = sig(hh(6 + unit) + pp(unit));
            let u = (hh(8 + unit) + pp(2 + unit)).tanh();
            let expect_h = cc.tanh() * o + u;
            let got_h = to_vec(h_new.clone())[unit] as f64;
            let got_c = to_vec(c_new.clone())[unit] as f64;
            assert!((got_c - cc).abs() < 1e-5, "c[{unit}]: {got_c} vs {cc}");
            assert!(
                (got_h - expect_h).abs() < 1e-5,
                "h[{unit}]: {got_h} vs {expect_h}"
            );
        }
    }
}

#[test]
fn the_trc_without_a_social_input_matches_on_both_paths() {
    // The fused path (Flex, no autodiff) against burn's ops (autodiff).
    let run = |device: &Device| {
        let mut trc: Trc = TrcConfig::new(11, 3, 4).init(device);
        let w = |n: usize, k: f32| {
            (0..n)
                .map(|i| (i as f32 * k).sin() * 0.6)
                .collect::<Vec<_>>()
        };
        trc.h_proj = linear(w(11 * 55, 0.31), Some(w(55, 0.7)), 11, 55, device);
        trc.p_proj = linear(w(4 * 22, 0.53), None, 4, 22, device);
        let (h, c) = trc.forward(
            &Engine::for_device(device),
            tensor(w(2 * 11, 0.17), [2, 11], device),
            None,
            tensor(w(2 * 4, 0.91), [2, 4], device),
            tensor(w(2 * 11, 0.23), [2, 11], device),
        );
        (to_vec(h), to_vec(c))
    };
    let (fused, ops) = (run(&Device::flex()), run(&Device::flex().autodiff()));
    for (a, b) in fused
        .0
        .iter()
        .chain(&fused.1)
        .zip(ops.0.iter().chain(&ops.1))
    {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    assert!(
        fused.0.iter().any(|x| x.abs() > 0.1),
        "a test that can fail"
    );
}

/// One agent, one step, two modes.
fn tiny_prediction(device: &Device) -> (Prediction, Targets) {
    let pred = Prediction {
        pos_mean: tensor(vec![0.0, 0.0, 1.0, 1.0], [1, 1, 2, 2], device),
        vel_mean: tensor(vec![1.0, 0.0, 0.0, 1.0], [1, 1, 2, 2], device),
        pos_log_std: tensor(vec![0.0, 0.5, (2.0f32).ln(), -0.3], [1, 1, 2, 2], device),
        vel_log_std: tensor(vec![0.2, 0.0, 0.1, -0.1], [1, 1, 2, 2], device),
        logits: tensor(vec![0.5, -0.5], [1, 1, 2], device),
    };
    let targets = Targets {
        z: tensor(vec![0.5, 0.2, 0.8, 0.1], [1, 1, 4], device),
        step_mask: tensor(vec![1.0], [1, 1], device),
        final_step: tensor(vec![1.0], [1, 1], device),
        agent_mask: tensor(vec![1.0], [1], device),
        positions: vec![vec![Some([0.5, 0.2])]],
    };
    (pred, targets)
}

fn log_normal(x: f64, mean: f64, log_std: f64) -> f64 {
    let sd = log_std.exp();
    -0.5 * ((x - mean) / sd).powi(2) - log_std - 0.5 * (2.0 * std::f64::consts::PI).ln()
}

#[test]
fn mixture_nll_and_soft_wta_match_hand_computed_values() {
    let device = Device::flex();
    let (pred, targets) = tiny_prediction(&device);
    let z = [0.5, 0.2, 0.8, 0.1];
    let comps = [
        ([0.0, 0.0, 1.0, 0.0], [0.0, 0.5, 0.2, 0.0], 0.5f64),
        ([1.0, 1.0, 0.0, 1.0], [(2.0f64).ln(), -0.3, 0.1, -0.1], -0.5),
    ];
    let lse = (0.5f64.exp() + (-0.5f64).exp()).ln();
    let log_w: Vec<f64> = comps.iter().map(|c| c.2 - lse).collect();
    let log_n: Vec<f64> = comps
        .iter()
        .map(|(m, s, _)| (0..4).map(|d| log_normal(z[d], m[d], s[d])).sum::<f64>())
        .collect();
    let nll = -((log_w[0] + log_n[0]).exp() + (log_w[1] + log_n[1]).exp()).ln();
    let plain = mixture_loss(&pred, &targets, None);
    let got = to_vec(plain.nll)[0] as f64;
    assert!((got - nll).abs() < 1e-4, "nll {got} vs hand {nll}");

    let wta = SoftWta {
        m: 20.0,
        d_hat: 2.0,
        alpha: 0.5,
    };
    let fde = [
        (0.5f64.powi(2) + 0.2f64.powi(2)).sqrt(),
        (0.5f64.powi(2) + 0.8f64.powi(2)).sqrt(),
    ];
    let log_a: Vec<f64> = fde.iter().map(|f| 20.0 * 0.5 * (2.0 - f)).collect();
    let got_a = to_vec(soft_wta_log_weights(&pred, &targets, wta));
    for k in 0..2 {
        assert!(
            (got_a[k] as f64 - log_a[k]).abs() < 1e-3,
            "log a_{k}: {} vs {}",
            got_a[k],
            log_a[k]
        );
    }
    let obj =
        -((log_w[0] + log_a[0] + log_n[0]).exp() + (log_w[1] + log_a[1] + log_n[1]).exp()).ln();
    let got_obj = to_vec(mixture_loss(&pred, &targets, Some(wta)).objective)[0] as f64;
    assert!(
        (got_obj - obj).abs() < 1e-3 * obj.abs().max(1.0),
        "soft-WTA objective {got_obj} vs {obj}"
    );
    // alpha = 1 switches soft WTA off.
    let off = to_vec(mixture_loss(&pred, &targets, Some(SoftWta { alpha: 1.0, ..wta })).objective)
        [0] as f64;
    assert!((off - nll).abs() < 1e-4);
}

#[test]
fn mode_regression_is_a_per_mode_huber_and_trains_modes_soft_wta_leaves_alone() {
    let device = Device::flex().autodiff();
    let (mut pred, targets) = tiny_prediction(&device);
    // Truth at (0.5, 0.2); mode 0 at the origin, mode 1 30 m away.
    pred.pos_mean = tensor(vec![0.0, 0.0, 30.0, 1.0], [1, 1, 2, 2], &device).require_grad();
    let huber = |d: f64| {
        let a = d.abs();
        if a < 1.0 { 0.5 * a * a } else { a - 0.5 }
    };
    let per_mode = [huber(0.5) + huber(0.2), huber(29.5) + huber(0.8)];
    let reg = mode_regression(&pred, &targets);
    let got = to_vec(reg.clone())[0] as f64;
    let want = (per_mode[0] + per_mode[1]) / 2.0;
    assert!((got - want).abs() < 1e-4, "regression {got} vs hand {want}");

    // Soft WTA at alpha = 0 gives the far mode no gradient at all ...
    let wta = SoftWta {
        m: 20.0,
        d_hat: 2.0,
        alpha: 0.0,
    };
    let grads = mixture_loss(&pred, &targets, Some(wta))
        .objective
        .backward();
    let g = to_vec(pred.pos_mean.grad(&grads).unwrap());
    assert!(
        g[0].abs() + g[1].abs() > 1e-3,
        "the winner is trained: {g:?}"
    );
    assert!(g[2].abs() + g[3].abs() < 1e-12, "the far mode gets {g:?}");
    // ... the regression does: d/dmu of the mean over two modes.
    let grads = reg.backward();
    let g = to_vec(pred.pos_mean.grad(&grads).unwrap());
    let want = [-0.25, -0.1, 0.5, 0.4];
    for k in 0..4 {
        assert!(
            (g[k] as f64 - want[k]).abs() < 1e-5,
            "grad {g:?} vs {want:?}"
        );
    }
}

/// Largest distance between the forecasts of `scene_rotated(theta)` and the
/// forecasts of the unturned scene turned by `theta`, over agents, modes and steps.
fn rotation_gap(rotate_to_anchor: bool, theta: f64) -> f64 {
    let mut cfg = tiny_config();
    cfg.model.rotate_to_anchor = rotate_to_anchor;
    let device = Device::flex();
    let net = DfRnn::new(init_model(&cfg.model, &device, 11), &device);
    let predict = |s: &trafficloop_core::Scene| net.predict(s, &s.scored, 30, 3).unwrap();
    let (plain, turned) = (predict(&scene(5, 4)), predict(&scene_rotated(5, 4, theta)));
    let mut gap: f64 = 0.0;
    for (a, b) in plain.iter().zip(&turned) {
        assert_eq!(a.agent, b.agent);
        for (ma, mb) in a.modes.iter().zip(&b.modes) {
            for (pa, pb) in ma.iter().zip(mb) {
                gap = gap.max((rotate(*pa, theta) - pb).norm());
            }
        }
    }
    gap
}

#[test]
fn in_the_anchor_frame_forecasts_turn_with_the_world() {
    for theta in [0.7, 2.5, -1.9] {
        let gap = rotation_gap(true, theta);
        assert!(gap < 1e-3, "theta {theta}: forecasts differ by {gap} m");
    }
    // Without it the (untrained) network sees another input and answers otherwise.
    assert!(rotation_gap(false, 0.7) > 1e-2);
}

struct GradSum<'a> {
    grads: &'a burn::tensor::Gradients,
    params: usize,
    with_grad: usize,
    abs_sum: f64,
}

impl ModuleVisitor for GradSum<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.params += 1;
        if let Some(g) = param.val().grad(self.grads) {
            self.with_grad += 1;
            self.abs_sum += to_vec(g.abs().sum())[0] as f64;
        }
    }
}

fn grad_of<M: Module>(m: &M, grads: &burn::tensor::Gradients) -> f64 {
    let mut v = GradSum {
        grads,
        params: 0,
        with_grad: 0,
        abs_sum: 0.0,
    };
    m.visit(&mut v);
    assert!(v.params > 0);
    v.abs_sum
}

#[test]
fn gradients_reach_exactly_the_modules_each_net_uses() {
    let cfg = tiny_config();
    let device = Device::flex().autodiff();
    let model = init_model(&cfg.model, &device, 7);
    let inputs: Vec<_> = [scene(8, 4), scene(9, 3)]
        .iter()
        .map(|s| scene_inputs(s, &cfg.model, &[]).unwrap())
        .collect();
    let batch = Batch::collate(&inputs, &cfg.model, &device, true);
    let groups = |m: &trafficloop_predictor::dfrnn::DfRnnModel, g: &burn::tensor::Gradients| {
        let d = &m.decoder;
        vec![
            ("encoder", grad_of(&m.encoder, g)),
            ("enc_social", grad_of(m.enc_social.as_ref().unwrap(), g)),
            ("polyline", grad_of(m.polyline.as_ref().unwrap(), g)),
            ("lane_attn", grad_of(m.lane_attn.as_ref().unwrap(), g)),
            ("agent_lane", grad_of(d.agent_lane.as_ref().unwrap(), g)),
            ("init_fc", grad_of(&m.init_fc, g)),
            ("trc.h", grad_of(&d.trc.h_proj, g)),
            ("trc.s", grad_of(&d.trc.s_proj, g)),
            ("trc.p", grad_of(&d.trc.p_proj, g)),
            ("dec_social", grad_of(d.social.as_ref().unwrap(), g)),
            ("head", grad_of(&d.head, g)),
        ]
    };
    let expect_unused = |net: Net| -> &'static [&'static str] {
        match net {
            Net::Full => &["init_fc"],
            Net::SocialOnly => &["polyline", "lane_attn", "agent_lane", "init_fc"],
            Net::MapOnly => &["encoder", "enc_social", "dec_social", "trc.s"],
        }
    };
    for net in Net::ALL {
        let loss = mixture_loss(
            &model.forward(&batch, net, 30),
            batch.targets.as_ref().unwrap(),
            None,
        );
        let grads = loss.objective.backward();
        for (name, g) in groups(&model, &grads) {
            if expect_unused(net).contains(&name) {
                assert_eq!(
                    g, 0.0,
                    "{net:?}: gradient reached the skipped module {name}"
                );
            } else {
                assert!(
                    g > 0.0 && g.is_finite(),
                    "{net:?}: no gradient reached {name}"
                );
            }
        }
    }
}

#[test]
fn targets_are_forecast_from_their_own_neighbourhood() {
    use trafficloop_predictor::dfrnn::forecaster::target_groups;
    let s = scene(5, 6);
    let all = s.scored.clone();
    assert_eq!(target_groups(&s, &all, 1e6), vec![all.clone()]);
    let singletons = target_groups(&s, &all, 0.0);
    assert_eq!(singletons.len(), all.len());
    assert_eq!(
        singletons[0],
        vec![s.focal],
        "the focal agent anchors first"
    );
    // With the default radius the 6 agents (8-16 m apart along the road) form
    // several groups, and a group's forecasts do not depend on the targets
    // of the other groups.
    let groups = target_groups(
        &s,
        &all,
        trafficloop_predictor::dfrnn::forecaster::GROUP_RADIUS_M,
    );
    assert!(groups.len() > 1, "{groups:?}");
    let at = |id: trafficloop_core::AgentId| s.track(id).unwrap().states[s.obs_steps - 1].position;
    let r = trafficloop_predictor::dfrnn::forecaster::GROUP_RADIUS_M;
    for (k, g) in groups.iter().enumerate() {
        for m in g {
            assert!(
                (at(*m) - at(g[0])).norm() <= r,
                "{m:?} is far from its anchor"
            );
        }
        for earlier in &groups[..k] {
            assert!(
                (at(g[0]) - at(earlier[0])).norm() > r,
                "{:?} could have joined {earlier:?}",
                g[0]
            );
        }
    }
    let cfg = tiny_config();
    let device = Device::flex();
    let net = DfRnn::new(init_model(&cfg.model, &device, 3), &device);
    let together = net.predict(&s, &all, 30, 3).unwrap();
    let last = groups.last().unwrap();
    let alone = net.predict(&s, last, 30, 3).unwrap();
    for f in &alone {
        let g = together.iter().find(|t| t.agent == f.agent).unwrap();
        assert_eq!(g.modes, f.modes, "agent {:?}", f.agent);
    }
}

#[test]
fn lane_relation_features_match_a_hand_example() {
    let cfg = tiny_config().model;
    let bend = [[0.0, 3.0], [10.0, 3.0], [20.0, 13.0]];
    let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
    // Heading +x: the lane is 3 m to the left, parallel here, 45 degrees left at its end.
    let r = lane_relation([0.0, 0.0], [10.0, 0.0], &bend, &cfg);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    assert!((r.discount + 0.3).abs() < 1e-6, "{r:?}");
    assert!(close(&r.features, &[0.0, 0.15, 1.0, 0.0, h, h]), "{r:?}");
    // Heading +y: the same lane is 3 m ahead, crossing from left to right.
    let r = lane_relation([0.0, 0.0], [0.0, 5.0], &bend, &cfg);
    assert!((r.discount + 2.3).abs() < 1e-5, "{r:?}");
    assert!(close(&r.features, &[0.15, 0.0, 0.0, -1.0, h, -h]), "{r:?}");
    // Standing still: the scene frame, no heading term.
    let r = lane_relation([5.0, 0.0], [0.0, 0.0], &bend, &cfg);
    assert!((r.discount + 0.3).abs() < 1e-6, "{r:?}");
    assert!(close(&r.features, &[0.0, 0.15, 1.0, 0.0, h, h]), "{r:?}");
    // The discount alone (the path without the relation) is the same number.
    for (pos, vel) in [
        ([0.0, 0.0], [10.0, 0.0]),
        ([0.0, 0.0], [0.0, 5.0]),
        ([5.0, 0.0], [0.0, 0.0]),
    ] {
        let r = lane_relation(pos, vel, &bend, &cfg);
        assert_eq!(
            discount(pos, vel, &bend, &cfg),
            r.discount,
            "{pos:?} {vel:?}"
        );
    }
}

#[test]
fn an_added_lane_relation_starts_at_zero_and_gets_gradients_where_the_map_is_used() {
    let cfg = tiny_config();
    let device = Device::flex();
    let plain = init_model(&cfg.model, &device, 5);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plain.dfrnn");
    Checkpoint::new(&plain, Checkpoint::header(&cfg, 1, 1, 5, vec![]), vec![])
        .unwrap()
        .save(&path)
        .unwrap();
    let mut with = cfg.model.clone();
    with.lane_relation = true;
    let grown = Checkpoint::load(&path)
        .unwrap()
        .model_for(&with, &device, &path)
        .unwrap();
    assert!(
        grown
            .decoder
            .agent_lane
            .as_ref()
            .unwrap()
            .relation
            .is_some()
    );
    let s = scene(12, 4).without_future();
    let targets = [AgentId(0), AgentId(3)];
    let before = DfRnn::new(plain, &device)
        .predict(&s, &targets, 30, 3)
        .unwrap();
    let after = DfRnn::new(grown.clone(), &device)
        .predict(&s, &targets, 30, 3)
        .unwrap();
    assert_eq!(before, after, "a zero projection changes nothing");

    let ad = Device::flex().autodiff();
    let grown = grown.fork(&ad).train();
    let inputs: Vec<_> = [scene(8, 4), scene(9, 3)]
        .iter()
        .map(|s| scene_inputs(s, &with, &[]).unwrap())
        .collect();
    let batch = Batch::collate(&inputs, &with, &ad, true);
    for net in Net::ALL {
        let loss = mixture_loss(
            &grown.forward(&batch, net, 30),
            batch.targets.as_ref().unwrap(),
            None,
        );
        let grads = loss.objective.backward();
        let relation = grown
            .decoder
            .agent_lane
            .as_ref()
            .unwrap()
            .relation
            .as_ref()
            .unwrap();
        let g = grad_of(relation, &grads);
        if net == Net::SocialOnly {
            assert_eq!(g, 0.0, "{net:?} has no map");
        } else {
            assert!(
                g > 0.0 && g.is_finite(),
                "{net:?}: no gradient reached the relation"
            );
        }
    }
}
