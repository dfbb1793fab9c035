//! The gradients of one optimizer step, data-parallel: the batch is cut
//! into micro-batches of `train.micro_batch` scenes ([`MicroBatches`]),
//! each runs forward and backward on a replica of the model (the same
//! parameters under fresh autodiff nodes, so the micro-batches' graphs are
//! apart and their backward passes run at once) on the rayon pool, and the
//! gradients are summed in micro-batch order ([`gradients`]).
//!
//! The size is fixed, not one per thread: which scenes share a micro-batch,
//! every product inside it and the order of the sum are the same on any
//! number of threads, so a seed gives the same checkpoint bytes on 1 or 16
//! threads. Each micro-batch's loss is weighted by its share of the batch's
//! supervised agent-steps, so the objective is the batch mean of the loss
//! (exactly so for the NLL, whose normalisation is that count).

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use rayon::prelude::*;

use super::loss::scalar;
use super::training_loss;
use crate::dfrnn::config::DfRnnConfig;
use crate::dfrnn::data::batch::Batch;
use crate::dfrnn::data::features::SceneInputs;
use crate::dfrnn::nn::model::DfRnnModel;

/// One micro-batch: its scenes padded on their own, and the weight of its
/// loss in the batch's.
#[derive(Debug, Clone)]
struct MicroBatch {
    batch: Batch,
    weight: f64,
}

/// A training batch cut into micro-batches, ready for [`gradients`].
#[derive(Debug, Clone)]
pub struct MicroBatches {
    parts: Vec<MicroBatch>,
}

/// Supervised agent-steps of `scene`: the known future steps of its agents,
/// which the loss averages over.
fn supervised_steps(scene: &SceneInputs) -> usize {
    scene
        .future
        .iter()
        .map(|f| f.iter().filter(|z| z.is_some()).count())
        .sum()
}

impl MicroBatches {
    /// Cuts `scenes` (in order) into micro-batches of `cfg.train.micro_batch`
    /// scenes with targets on `device`. A micro-batch without a supervised
    /// step has weight 0 and is left out of the step.
    pub fn cut(scenes: &[SceneInputs], cfg: &DfRnnConfig, device: &Device) -> Self {
        let size = cfg.train.micro_batch.max(1);
        let counts: Vec<usize> = scenes
            .chunks(size)
            .map(|c| c.iter().map(supervised_steps).sum())
            .collect();
        let total = counts.iter().sum::<usize>().max(1) as f64;
        let parts = scenes
            .chunks(size)
            .zip(counts)
            .filter(|&(_, count)| count > 0)
            .map(|(chunk, count)| MicroBatch {
                batch: Batch::collate(chunk, &cfg.model, device, true),
                weight: count as f64 / total,
            })
            .collect();
        Self { parts }
    }

    /// Micro-batches that enter the step.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// No micro-batch has a supervised step.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }
}

/// The batch's loss of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLoss {
    /// The objective (sum over the explicit-training nets).
    pub objective: f64,
    /// The plain mixture NLL of the full net.
    pub nll: f64,
}

/// The gradients of the training loss of `batches` at `model` (on an
/// autodiff device), and that loss: the micro-batches run forward and
/// backward in parallel on the rayon pool, each on a replica of `model`
/// ([`Module::fork`]: the same parameter ids and values, fresh graph
/// nodes), and their weighted gradients are summed in micro-batch order.
pub fn gradients(
    model: &DfRnnModel,
    batches: MicroBatches,
    cfg: &DfRnnConfig,
    alpha: f64,
) -> (GradientsParams, StepLoss) {
    let work: Vec<(DfRnnModel, MicroBatch)> = batches
        .parts
        .into_iter()
        .map(|part| (replica(model, &part.batch.history.device(), cfg), part))
        .collect();
    let parts: Vec<(GradientsParams, f64, f64)> = work
        .into_par_iter()
        .map(|(replica, part)| {
            let (objective, nll) = training_loss(&replica, &part.batch, cfg, alpha);
            let (o, n) = (scalar(objective.clone()), scalar(nll));
            let grads = objective.mul_scalar(part.weight).backward();
            (
                GradientsParams::from_grads(grads, &replica),
                part.weight * o,
                part.weight * n,
            )
        })
        .collect();
    let loss = StepLoss {
        objective: parts.iter().map(|p| p.1).sum(),
        nll: parts.iter().map(|p| p.2).sum(),
    };
    let mut sum = SumInOrder {
        parts: parts.into_iter().map(|p| p.0).collect(),
        total: GradientsParams::new(),
    };
    model.visit(&mut sum);
    (sum.total, loss)
}

/// A replica of `model` on `device` for one micro-batch ([`Module::fork`]),
/// with the parameters no net of this training uses untracked
/// ([`untrack_unused`]).
pub(crate) fn replica(model: &DfRnnModel, device: &Device, cfg: &DfRnnConfig) -> DfRnnModel {
    untrack_unused(model.clone().fork(device), cfg)
}

/// `model` with the parameters no net of this training uses untracked:
/// without explicit training the map-only net's `init_fc`, without social
/// interaction the TRC's social input weights (`s_proj`). The training
/// model itself must hold them untracked, not only its replicas: such a
/// parameter gets no gradient, so the optimizer never replaces it, and a
/// tracked tensor that lives through the whole training keeps its autodiff
/// graph alive, which every step's replica adds to and which burn's cleanup
/// scans after every backward pass. Epochs of the rows without explicit
/// training grew from 10 s to 100 s over 40 epochs that way. The gradients
/// and the checkpoint bytes are the same either way (an unused parameter
/// has no gradient and keeps its values).
pub(crate) fn untrack_unused(mut model: DfRnnModel, cfg: &DfRnnConfig) -> DfRnnModel {
    if !cfg.train.explicit_training {
        model.init_fc = model.init_fc.no_grad();
    }
    if !cfg.model.ablation.social {
        model.decoder.trc.s_proj = model.decoder.trc.s_proj.no_grad();
    }
    model
}

/// Sums each parameter's gradient over the micro-batches, in their order.
struct SumInOrder {
    parts: Vec<GradientsParams>,
    total: GradientsParams,
}

impl ModuleVisitor for SumInOrder {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let mut sum: Option<Tensor<D>> = None;
        for part in &mut self.parts {
            if let Some(g) = part.remove::<D>(param.id) {
                sum = Some(match sum {
                    Some(s) => s + g,
                    None => g,
                });
            }
        }
        if let Some(s) = sum {
            self.total.register::<D>(param.id, s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dfrnn::data::features::scene_inputs;
    use crate::dfrnn::engine::switches;
    use crate::dfrnn::test_support::{scene, tiny_config, to_vec};
    use crate::dfrnn::train::init_model;

    /// Every float parameter's summed gradient, in visiting order.
    struct Collect<'a> {
        grads: &'a GradientsParams,
        out: Vec<Option<Vec<f32>>>,
    }

    impl ModuleVisitor for Collect<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.out.push(self.grads.get::<D>(param.id).map(to_vec));
        }
    }

    /// The loss and gradients of one step over five scenes of 1 to 5 agents
    /// (so every micro-batch pads differently) in micro-batches of `micro`
    /// scenes, on a rayon pool of `threads`.
    fn step(micro: usize, threads: usize) -> (StepLoss, Vec<Option<Vec<f32>>>) {
        let mut cfg = tiny_config();
        cfg.train.micro_batch = micro;
        let device = Device::flex().autodiff();
        let model = init_model(&cfg.model, &device, 5);
        let inputs: Vec<SceneInputs> = (0..5)
            .map(|k| scene_inputs(&scene(20 + k, 1 + k as usize), &cfg.model, &[]).unwrap())
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let batches = MicroBatches::cut(&inputs, &cfg, &device);
            assert_eq!(batches.len(), 5usize.div_ceil(micro));
            let (grads, loss) = gradients(&model, batches, &cfg, 0.5);
            let mut c = Collect {
                grads: &grads,
                out: Vec::new(),
            };
            model.visit(&mut c);
            (loss, c.out)
        })
    }

    #[test]
    fn only_parameters_a_net_uses_are_tracked() {
        let device = Device::flex().autodiff();
        let mut cfg = tiny_config();
        let model = init_model(&cfg.model, &device, 5);
        let tracked = |m: &DfRnnModel| {
            (
                m.init_fc.weight.val().is_require_grad(),
                m.decoder.trc.h_proj.weight.val().is_require_grad(),
            )
        };
        assert_eq!(tracked(&replica(&model, &device, &cfg)), (true, true));
        // Without explicit training no net reads the map-only net's h0 FC,
        // without social interaction none reads the TRC's social weights.
        cfg.train.explicit_training = false;
        assert_eq!(tracked(&replica(&model, &device, &cfg)), (false, true));
        let mut no_social = cfg.clone();
        no_social.model.ablation.social = false;
        let r = replica(&model, &device, &no_social);
        assert!(!r.decoder.trc.s_proj.weight.val().is_require_grad());
        assert!(
            replica(&model, &device, &cfg)
                .decoder
                .trc
                .s_proj
                .weight
                .val()
                .is_require_grad()
        );
        // Nor does the full net's gradient: the same gradients either way.
        let inputs: Vec<SceneInputs> = (0..2)
            .map(|k| scene_inputs(&scene(30 + k, 2), &cfg.model, &[]).unwrap())
            .collect();
        let grads = |init_fc_tracked: bool| {
            let mut r = replica(&model, &device, &cfg);
            if init_fc_tracked {
                r.init_fc = model.init_fc.clone().fork(&device);
                assert!(r.init_fc.weight.val().is_require_grad());
            }
            param_gradients(&r, &inputs, &cfg)
        };
        let (with, without) = (grads(true), grads(false));
        assert_eq!(with, without);
        assert!(with.iter().filter(|g| g.is_some()).count() > 10);
    }

    #[test]
    fn every_tracked_parameter_of_every_table_ii_net_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let base = tiny_config();
        type Row = (&'static str, fn(&mut DfRnnConfig));
        let rows: Vec<Row> = vec![
            ("full", |_| {}),
            ("no-explicit", |c| c.train.explicit_training = false),
            ("map-in-encoder", |c| c.model.ablation.decoder_map = false),
            ("no-map", |c| {
                c.model.ablation.map = false;
                c.train.explicit_training = false;
            }),
            ("no-social", |c| {
                c.model.ablation.social = false;
                c.train.explicit_training = false;
            }),
        ];
        for (row, apply) in rows {
            let mut cfg = base.clone();
            apply(&mut cfg);
            let model = init_model(&cfg.model, &device, 5);
            let inputs: Vec<SceneInputs> = (0..2)
                .map(|k| scene_inputs(&scene(30 + k, 3), &cfg.model, &[]).unwrap())
                .collect();
            let r = replica(&model, &device, &cfg);
            let grads = param_gradients(&r, &inputs, &cfg);
            let names = crate::dfrnn::export::parameters(&r);
            let mut tracked = Tracked(Vec::new());
            r.visit(&mut tracked);
            let unused: Vec<&str> = names
                .iter()
                .zip(&grads)
                .zip(&tracked.0)
                .filter(|((_, g), t)| **t && g.is_none())
                .map(|((n, _), _)| n.name.as_str())
                .collect();
            assert_eq!(names.len(), grads.len());
            assert_eq!(names.len(), tracked.0.len());
            assert!(tracked.0.iter().filter(|t| **t).count() > 10, "{row}");
            assert!(
                unused.is_empty(),
                "{row}: tracked without a gradient: {unused:?}"
            );
        }
    }

    /// Every float parameter's gradient of the training loss of `inputs` at
    /// `model`, in visiting order.
    fn param_gradients(
        model: &DfRnnModel,
        inputs: &[SceneInputs],
        cfg: &DfRnnConfig,
    ) -> Vec<Option<Vec<f32>>> {
        let device = model.init_fc.weight.val().device();
        let batch = Batch::collate(inputs, &cfg.model, &device, true);
        let (objective, _) = training_loss(model, &batch, cfg, 0.5);
        let g = GradientsParams::from_grads(objective.backward(), model);
        let mut c = Collect {
            grads: &g,
            out: Vec::new(),
        };
        model.visit(&mut c);
        c.out
    }

    /// Whether each float parameter is tracked, in visiting order.
    struct Tracked(Vec<bool>);

    impl ModuleVisitor for Tracked {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.push(param.val().is_require_grad());
        }
    }

    #[test]
    fn micro_batches_give_the_gradients_of_the_whole_batch() {
        let _switches = switches(true, true);
        let (whole_loss, whole) = step(5, 1);
        for micro in [1, 2] {
            let (loss, parts) = step(micro, 2);
            assert!(
                (loss.objective - whole_loss.objective).abs() <= 1e-5 * whole_loss.objective.abs(),
                "micro-batches of {micro}: objective {} vs {}",
                loss.objective,
                whole_loss.objective
            );
            assert!((loss.nll - whole_loss.nll).abs() <= 1e-5 * whole_loss.nll.abs());
            assert_eq!(parts.len(), whole.len());
            let mut compared = 0;
            for (k, (p, w)) in parts.iter().zip(&whole).enumerate() {
                let (Some(p), Some(w)) = (p, w) else {
                    assert_eq!(
                        p.is_some(),
                        w.is_some(),
                        "parameter {k}: gradient on one side only"
                    );
                    continue;
                };
                let scale = w.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-3);
                let worst = p
                    .iter()
                    .zip(w)
                    .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
                assert!(
                    worst <= 1e-4 * scale,
                    "micro-batches of {micro}: parameter {k} differs by {worst} (scale {scale})"
                );
                compared += usize::from(w.iter().any(|v| v.abs() > 1e-6));
            }
            assert!(compared > 20, "only {compared} parameters have gradients");
        }
    }

    #[test]
    fn the_step_has_the_same_bits_on_one_two_and_three_threads() {
        let _switches = switches(true, true);
        let one = step(1, 1);
        for threads in [2, 3] {
            assert!(
                step(1, threads) == one,
                "{threads} threads changed the step's bits"
            );
        }
    }
}
