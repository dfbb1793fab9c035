//! The engines of DF-RNN against burn's ops: the host inference loops
//! (`host`) against the burn-op forward, and the fused training ops
//! (`fused::{op, linear, conv}`: the recurrent cells, the linear
//! layers and the temporal convolutions, with handwritten backwards) against burn's autodiff of burn's
//! ops, loss and every parameter's gradient; and the host social block
//! against burn's `InteractionBlock` (from `tests/dfrnn_fused.rs` and
//! `tests/dfrnn_host.rs`).
//!
//! The fused paths are switched per process, so each test that reads the
//! switches holds one lock while it sets the switches it needs.

use super::{Engine, host_block, switches};
use crate::dfrnn::DfRnnConfig;
use crate::dfrnn::data::batch::Batch;
use crate::dfrnn::data::features::scene_inputs;
use crate::dfrnn::host::attention::AttentionScratch;
use crate::dfrnn::nn::attention::key_bias;
use crate::dfrnn::nn::model::Net;
use crate::dfrnn::nn::social::InteractionBlockConfig;
use crate::dfrnn::test_support::{max_abs_diff, scene, tiny_config, to_vec};
use crate::dfrnn::train::{init_model, training_loss};
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Gradients, Tensor, TensorData};

fn wave(n: usize, k: f32) -> Vec<f32> {
    (0..n).map(|i| (i as f32 * k).sin()).collect()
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
    assert_eq!(Engine::for_device(&device) == Engine::Fused, fused);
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
    // Every net on the Flex device (the host loops of `host` with
    // the fused cells) against the same weights on the autodiff device
    // with the fused training ops off (burn's ops), for the configurations that change the decoder's
    // work: relation features, the map in the encoder, no social layers,
    // and a horizon that ends between two map fusions. Two scenes, the
    // second with padding agents.
    let _switches = switches(true, false);
    let plain = Device::flex();
    let autodiff = plain.clone().autodiff();
    assert_eq!(Engine::for_device(&plain), Engine::Host);
    assert_ne!(Engine::for_device(&autodiff), Engine::Host);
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
        .forward(&Engine::Host, xt, key_bias(mask_t))
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
    let host = host_block(&block);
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
