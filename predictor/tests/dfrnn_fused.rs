//! The fused paths of DF-RNN against burn's ops: the host inference loops
//! (`dfrnn::host`) against the burn-op forward, and the fused training ops
//! (`dfrnn::fused::{op, linear, conv}`: the recurrent cells, the linear
//! layers and the temporal convolutions, with handwritten backwards) against burn's autodiff of burn's
//! ops, loss and every parameter's gradient.
//!
//! The fused paths are switched per process, so each test holds one lock
//! while it sets the switches it needs.

mod dfrnn_support;

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Gradients, Tensor};
use dfrnn_support::{max_abs_diff, scene, tiny_config, to_vec};
use std::sync::{Mutex, MutexGuard};
use trafficloop_predictor::dfrnn::batch::Batch;
use trafficloop_predictor::dfrnn::features::scene_inputs;
use trafficloop_predictor::dfrnn::fused::train::{self as cells, CellKind};
use trafficloop_predictor::dfrnn::fused::{applies, set_enabled, set_training_enabled, trains};
use trafficloop_predictor::dfrnn::train::{init_model, training_loss};
use trafficloop_predictor::dfrnn::{DfRnnConfig, Net};

static SWITCHES: Mutex<()> = Mutex::new(());

/// Holds the switch lock with the host inference path and the fused
/// training ops set as asked.
fn switches(inference: bool, training: bool) -> MutexGuard<'static, ()> {
    let guard = SWITCHES.lock().unwrap_or_else(|e| e.into_inner());
    set_enabled(inference);
    set_training_enabled(training);
    guard
}

/// Every float parameter's gradient, in visiting order (None: no gradient).
struct AllGrads<'a> {
    grads: &'a Gradients,
    out: Vec<Option<Vec<f32>>>,
}

impl ModuleVisitor for AllGrads<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.out.push(param.val().grad(self.grads).map(to_vec));
    }
}

/// The training loss of `cfg`'s three explicit-training nets on two scenes
/// (the second padded) and every parameter's gradient, with the fused
/// training ops on or off.
fn loss_and_grads(cfg: &DfRnnConfig, fused: bool) -> (f32, Vec<Option<Vec<f32>>>) {
    let _switches = switches(true, fused);
    let device = Device::flex().autodiff();
    assert_eq!(trains(&Tensor::<2>::zeros([1, 1], &device)), fused);
    let model = init_model(&cfg.model, &device, 11);
    let inputs: Vec<_> = [scene(3, 4), scene(4, 2)]
        .iter()
        .map(|s| scene_inputs(s, &cfg.model, &[]).unwrap())
        .collect();
    let batch = Batch::collate(&inputs, &cfg.model, &device, true);
    let (loss, _) = training_loss(&model, &batch, cfg, 0.5);
    let value = to_vec(loss.clone())[0];
    let grads = loss.backward();
    let mut all = AllGrads {
        grads: &grads,
        out: Vec::new(),
    };
    model.visit(&mut all);
    (value, all.out)
}

#[test]
fn the_fused_training_ops_give_the_loss_and_gradients_of_burns_autodiff() {
    let base = tiny_config();
    let mut configs = vec![("tiny", base.clone())];
    let mut relation = base.clone();
    relation.model.lane_relation = true;
    configs.push(("lane relation", relation));
    let mut no_social = base.clone();
    no_social.model.ablation.social = false;
    configs.push(("no social layers", no_social));
    let mut encoder_map = base.clone();
    encoder_map.model.ablation.decoder_map = false;
    configs.push(("map in the encoder", encoder_map));
    for (name, cfg) in configs {
        let (loss_fused, fused) = loss_and_grads(&cfg, true);
        let (loss_ops, ops) = loss_and_grads(&cfg, false);
        assert!(
            (loss_fused - loss_ops).abs() <= 1e-4 * loss_ops.abs().max(1.0),
            "{name}: loss {loss_fused} (fused cells) against {loss_ops} (burn ops)"
        );
        assert_eq!(fused.len(), ops.len());
        let mut compared = 0;
        for (k, (f, o)) in fused.iter().zip(&ops).enumerate() {
            match (f, o) {
                (Some(f), Some(o)) => {
                    let scale = o.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-3);
                    let worst = max_abs_diff(f, o);
                    assert!(
                        worst <= 3e-5 * scale,
                        "{name}: parameter {k}'s gradient differs by {worst} (largest {scale})"
                    );
                    compared += usize::from(o.iter().any(|v| v.abs() > 1e-6));
                }
                (None, None) => {}
                _ => panic!("{name}: parameter {k} has a gradient on one path only"),
            }
        }
        // The convolutions', LSTM's, TRC's and linear layers' weights are among them,
        // so a wrong backward step could not go unseen.
        assert!(
            compared > 20,
            "{name}: only {compared} nonzero gradients compared"
        );
    }
}

#[test]
fn the_host_inference_path_gives_the_forecasts_of_burns_ops() {
    // Every net on the Flex device (the host loops of `dfrnn::host` with
    // the fused cells) against the same weights on the autodiff device
    // with the fused training ops off (burn's ops), for the configurations that change the decoder's
    // work: relation features, the map in the encoder, no social layers,
    // and a horizon that ends between two map fusions. Two scenes, the
    // second with padding agents.
    let _switches = switches(true, false);
    let plain = Device::flex();
    let autodiff = plain.clone().autodiff();
    assert!(applies(&Tensor::<2>::zeros([1, 1], &plain)));
    assert!(!applies(&Tensor::<2>::zeros([1, 1], &autodiff)));
    let base = tiny_config();
    let mut configs = vec![("tiny", base.clone(), 30)];
    let mut relation = base.clone();
    relation.model.lane_relation = true;
    configs.push(("lane relation", relation, 23));
    let mut encoder_map = base.clone();
    encoder_map.model.ablation.decoder_map = false;
    configs.push(("map in the encoder", encoder_map, 30));
    let mut no_social = base.clone();
    no_social.model.ablation.social = false;
    configs.push(("no social layers", no_social, 12));
    for (name, cfg, horizon) in configs {
        let model = init_model(&cfg.model, &plain, 7);
        let tracked = model.clone().to_device(&autodiff);
        let inputs: Vec<_> = [scene(5, 4), scene(6, 2)]
            .iter()
            .map(|s| scene_inputs(s, &cfg.model, &[]).unwrap())
            .collect();
        let on_plain = Batch::collate(&inputs, &cfg.model, &plain, false);
        let on_autodiff = Batch::collate(&inputs, &cfg.model, &autodiff, false);
        assert_eq!(on_plain.agents, 4, "the second scene is padded");
        for net in Net::ALL {
            let a = model.forward(&on_plain, net, horizon);
            let b = tracked.forward(&on_autodiff, net, horizon);
            assert_eq!(a.pos_mean.dims(), [8, horizon, 3, 2]);
            for (what, x, y) in [
                ("positions", a.pos_mean, b.pos_mean),
                ("velocities", a.vel_mean, b.vel_mean),
                ("position log-stds", a.pos_log_std, b.pos_log_std),
                ("velocity log-stds", a.vel_log_std, b.vel_log_std),
            ] {
                let (x, y) = (to_vec(x), to_vec(y));
                let worst = max_abs_diff(&x, &y);
                assert!(
                    worst < 1e-4,
                    "{name}, {net:?}: the two paths' {what} differ by {worst}"
                );
                assert!(
                    x.iter().any(|v| v.abs() > 1e-3),
                    "{name}, {net:?}: {what} are all zero, the comparison could not fail"
                );
            }
            let worst = max_abs_diff(&to_vec(a.logits), &to_vec(b.logits));
            assert!(worst < 1e-4, "{name}, {net:?}: logits differ by {worst}");
        }
    }
}

#[test]
fn the_cell_steps_in_row_blocks_on_two_threads_give_the_bits_of_one_pass() {
    // 150 rows (blocks of 64 and a short last one), a hidden size that is
    // not a multiple of the 8 vector lanes.
    let (rows, hidden) = (150, 12);
    let wave =
        |n: usize, k: f32| -> Vec<f32> { (0..n).map(|i| (i as f32 * k).sin() * 2.0).collect() };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for kind in [CellKind::Lstm, CellKind::Trc] {
        let width = kind.groups() * hidden;
        let (gates, c_prev) = (wave(rows * width, 0.37), wave(rows * hidden, 0.11));
        let forward = |blocked: bool| {
            let mut out = vec![vec![0.0f32; rows * hidden]; 3];
            let mut acts = vec![0.0f32; rows * width];
            let [h, c, tc] = &mut out[..] else {
                unreachable!()
            };
            let step = if blocked {
                cells::forward_rows
            } else {
                cells::forward
            };
            pool.install(|| step(kind, hidden, &gates, &c_prev, h, c, &mut acts, tc));
            (out, acts)
        };
        let (one, blocks) = (forward(false), forward(true));
        assert!(
            one.0.iter().flatten().any(|v| v.abs() > 0.1),
            "{kind:?}: all zero"
        );
        assert_eq!(one, blocks, "{kind:?}: forward in row blocks differs");
        let (dh, dc) = (wave(rows * hidden, 0.23), wave(rows * hidden, 0.05));
        let (acts, tanh_c) = (&one.1, &one.0[2]);
        let backward = |blocked: bool| {
            let (mut d_gates, mut d_c) = (vec![0.0f32; rows * width], vec![0.0f32; rows * hidden]);
            let step = if blocked {
                cells::backward_rows
            } else {
                cells::backward
            };
            pool.install(|| {
                step(
                    kind,
                    hidden,
                    (&dh, &dc),
                    acts,
                    &c_prev,
                    tanh_c,
                    &mut d_gates,
                    &mut d_c,
                )
            });
            (d_gates, d_c)
        };
        let (one, blocks) = (backward(false), backward(true));
        assert!(one.0.iter().any(|v| v.abs() > 0.01), "{kind:?}: all zero");
        assert_eq!(one, blocks, "{kind:?}: backward in row blocks differs");
    }
}
