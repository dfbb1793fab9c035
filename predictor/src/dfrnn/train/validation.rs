//! Validation during training: the full net on the validation inputs,
//! without autodiff, scored with the metrics crate at K = 1 and K = 6.

use burn::module::Module;
use burn::tensor::Device;
use trafficloop_core::{AgentId, Forecast, P2};
use trafficloop_metrics::{ScoreContext, score_forecast};

use super::loss::mixture_loss;
use super::loss::scalar;
use super::offroad::{OffroadRate, OffroadTargets};
use crate::dfrnn::config::DfRnnConfig;
use crate::dfrnn::data::batch::Batch;
use crate::dfrnn::data::features::SceneInputs;
use crate::dfrnn::nn::model::{DfRnnModel, Net};

/// Validation metrics of one epoch (K = 1 and K = 6, defined in README,
/// Metrics, via `trafficloop-metrics`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ValMetrics {
    /// Forecasts scored. With none, the metrics below are NaN (`null` in
    /// JSON), never 0: there is nothing they could average.
    pub forecasts: usize,
    /// Agents with a known future whose forecast could not be scored (a
    /// non-finite prediction).
    pub unscored: usize,
    /// Plain mixture NLL per known agent-step.
    pub nll: f64,
    /// minADE, K = 1.
    pub min_ade_k1: f64,
    /// minFDE, K = 1.
    pub min_fde_k1: f64,
    /// Miss rate, K = 1.
    pub miss_rate_k1: f64,
    /// minADE, K = 6.
    pub min_ade_k6: f64,
    /// minFDE, K = 6.
    pub min_fde_k6: f64,
    /// Miss rate, K = 6.
    pub miss_rate_k6: f64,
    /// Fraction of the modes that leave the input's drivable lanes
    /// (`dfrnn::offroad`; by more than the truth does): the stand-in for
    /// 1 - DAC (K = 6) that needs no map beyond the input.
    pub offroad_modes: f64,
    /// Mean distance (m) by which the modes leave them, per mode and
    /// sampled step (the off-road loss).
    pub offroad_m: f64,
}

/// Validation: the full net on `val` (no autodiff), scored with the metrics crate.
pub fn validate(
    model: &DfRnnModel,
    val: &[SceneInputs],
    cfg: &DfRnnConfig,
    device: &Device,
) -> ValMetrics {
    let device = device.clone().without_autodiff();
    let model = model.valid().fork(&device);
    let mc = &cfg.model;
    let ctx = ScoreContext::new(mc.dt);
    let mut m = ValMetrics::default();
    let (mut nll_sum, mut nll_batches) = (0.0, 0usize);
    let mut offroad = OffroadRate::default();
    for chunk in val.chunks(cfg.train.batch_size.max(1)) {
        let batch = Batch::collate(chunk, mc, &device, true);
        let targets = batch.targets.as_ref().expect("with targets");
        let pred = model.forward(&batch, Net::Full, mc.fut_steps);
        nll_sum += scalar(mixture_loss(&pred, targets, None).nll);
        nll_batches += 1;
        if let Some(o) = OffroadTargets::of(&batch, mc.fut_steps) {
            offroad.add(&pred, &o);
        }
        let i = mc.modes;
        let t = mc.fut_steps;
        let probs: Vec<f32> = burn::tensor::activation::softmax(
            pred.logits
                .mean_dim(1)
                .reshape([batch.scenes * batch.agents, i]),
            1,
        )
        .into_data()
        .try_to_vec::<f32>()
        .unwrap_or_default();
        let pos: Vec<f32> = pred
            .pos_mean
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default();
        for (row, gt) in targets.positions.iter().enumerate() {
            if !batch.geometry.agent_mask[row] || gt.iter().all(Option::is_none) {
                continue;
            }
            let at = |s: usize, k: usize| ((row * t + s) * i + k) * 2;
            let forecast = Forecast {
                agent: AgentId(row as u32),
                modes: (0..i)
                    .map(|k| {
                        (0..t)
                            .map(|s| P2::new(pos[at(s, k)] as f64, pos[at(s, k) + 1] as f64))
                            .collect()
                    })
                    .collect(),
                probabilities: {
                    let p = &probs[row * i..(row + 1) * i];
                    let sum: f64 = p.iter().map(|x| *x as f64).sum();
                    p.iter().map(|x| *x as f64 / sum).collect()
                },
                std_devs: None,
            };
            let gt_pts: Vec<P2> = gt
                .iter()
                .map(|g| {
                    g.map(|g| P2::new(g[0] as f64, g[1] as f64))
                        .unwrap_or(P2::origin())
                })
                .collect();
            let valid: Vec<bool> = gt.iter().map(Option::is_some).collect();
            let (Ok(k1), Ok(k6)) = (
                score_forecast(&forecast, &gt_pts, &valid, 1, &ctx),
                score_forecast(&forecast, &gt_pts, &valid, 6, &ctx),
            ) else {
                m.unscored += 1;
                continue;
            };
            m.forecasts += 1;
            m.min_ade_k1 += k1.min_ade;
            m.min_fde_k1 += k1.min_fde;
            m.miss_rate_k1 += k1.miss as u8 as f64;
            m.min_ade_k6 += k6.min_ade;
            m.min_fde_k6 += k6.min_fde;
            m.miss_rate_k6 += k6.miss as u8 as f64;
        }
    }
    // No forecast scored: NaN, not a perfect 0.
    let n = if m.forecasts == 0 {
        f64::NAN
    } else {
        m.forecasts as f64
    };
    for v in [
        &mut m.min_ade_k1,
        &mut m.min_fde_k1,
        &mut m.miss_rate_k1,
        &mut m.min_ade_k6,
        &mut m.min_fde_k6,
        &mut m.miss_rate_k6,
    ] {
        *v /= n;
    }
    m.nll = nll_sum / nll_batches.max(1) as f64;
    m.offroad_modes = offroad.rate();
    m.offroad_m = offroad.mean_excess();
    m
}
