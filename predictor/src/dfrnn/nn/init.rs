//! Deterministic weight initialisation from a seed.
//!
//! burn's initialisers draw from a device RNG that is shared by every
//! thread of the process, so two models built at the same time (parallel
//! tests, a trainer beside a forecaster) could interleave their draws. We
//! redraw every parameter from our own ChaCha8 stream instead, with the
//! distribution burn (and PyTorch) use for `Linear` and `Conv1d`:
//! U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases alike
//! (fan_in = input size, or input channels x kernel for convolutions).
//!
//! The parameter ids are numbered in visiting order too: burn draws them at
//! random, and they are written into checkpoints (and key the optimizer
//! state), so random ids made two runs of the same seed write different
//! checkpoint bytes.

use burn::module::{Module, ModuleMapper, Param, ParamId};
use burn::tensor::{Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::model::DfRnnModel;
use crate::dfrnn::config::ModelConfig;

struct SeededInit {
    rng: ChaCha8Rng,
    fan_in: usize,
    next_id: u64,
}

impl ModuleMapper for SeededInit {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let shape = param.lazy_shape();
        let dims = shape.as_slice().to_vec();
        // Weights come before their bias in every layer we use.
        match D {
            2 => self.fan_in = dims[0],
            3 => self.fan_in = dims[1] * dims[2],
            _ => {}
        }
        let bound = 1.0 / (self.fan_in.max(1) as f64).sqrt();
        let values: Vec<f32> = (0..shape.num_elements())
            .map(|_| self.rng.random_range(-bound..bound) as f32)
            .collect();
        let device = param.lazy_device();
        let mut fresh = Param::from_tensor(Tensor::<D>::from_data(
            TensorData::new(values, shape),
            &device,
        ));
        fresh.id = ParamId::from(self.next_id);
        self.next_id += 1;
        fresh
    }
}

/// Builds a model on `device` whose weights depend only on `seed`.
pub fn init_model(cfg: &ModelConfig, device: &burn::tensor::Device, seed: u64) -> DfRnnModel {
    let model = cfg.init(device);
    model.map(&mut SeededInit {
        rng: ChaCha8Rng::seed_from_u64(seed),
        fan_in: 1,
        next_id: 1,
    })
}
