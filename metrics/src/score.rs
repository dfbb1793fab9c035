//! Scoring one forecast against its ground-truth future (definitions in the
//! README, Metrics; with the semantics of argoverse-api `eval_forecasting`
//! and av2-api `metrics`).

use crate::dac::{DacRule, drivable_area_compliance};
use crate::displacement::Displacement;
use crate::error::MetricsError;
use crate::prune::prune_top_k;
use crate::validate::validate_forecast;
use serde::{Deserialize, Serialize};
use trafficloop_core::{AgentId, AgentKind, Forecast, Maneuver, Map, P2};

/// Horizons (seconds) at which errors are also reported; one is reported
/// only when the forecast reaches it (`round(h / dt) <= T`).
pub const HORIZONS_S: [f64; 3] = [1.0, 2.0, 3.0];
/// A forecast misses when its minFDE exceeds this (metres; AV1 and av2).
pub const MISS_THRESHOLD_M: f64 = 2.0;
/// Floor of the probability in p-minADE/p-minFDE: they add
/// `min(-ln p, -ln 0.05)` (AV1 `LOW_PROB_THRESHOLD_FOR_METRICS`).
pub const LOW_PROB_THRESHOLD: f64 = 0.05;
/// The two K values every report carries.
pub const K_VALUES: [usize; 2] = [1, 6];

/// Settings shared by every forecast of a run.
#[derive(Debug, Clone, Copy)]
pub struct ScoreContext<'a> {
    /// Step length of the forecast (s); 0.1 in trafficloop. Maps the
    /// horizons in seconds to steps.
    pub dt: f64,
    /// The map for drivable-area compliance; `None` skips DAC.
    pub map: Option<&'a Map>,
    /// Exact polygons or the AV1 1 m raster rule.
    pub dac_rule: DacRule,
    /// Miss threshold (m), 2.0 by default.
    pub miss_threshold_m: f64,
}

impl<'a> ScoreContext<'a> {
    /// Context with step `dt`, no map, exact DAC and the 2 m miss threshold.
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            map: None,
            dac_rule: DacRule::Exact,
            miss_threshold_m: MISS_THRESHOLD_M,
        }
    }

    /// The same context scoring DAC against `map`.
    pub fn with_map(self, map: &'a Map) -> Self {
        Self {
            map: Some(map),
            ..self
        }
    }

    /// The same context with another DAC rule.
    pub fn with_dac_rule(self, dac_rule: DacRule) -> Self {
        Self { dac_rule, ..self }
    }

    fn check(&self) -> Result<(), MetricsError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(MetricsError::Config {
                field: "dt",
                detail: format!("must be a positive step length in seconds, got {}", self.dt),
            });
        }
        if !(self.miss_threshold_m.is_finite() && self.miss_threshold_m >= 0.0) {
            return Err(MetricsError::Config {
                field: "miss_threshold_m",
                detail: format!(
                    "must be a non-negative distance in metres, got {}",
                    self.miss_threshold_m
                ),
            });
        }
        Ok(())
    }

    /// Steps of each horizon in [`HORIZONS_S`].
    pub fn horizon_steps(&self) -> [usize; 3] {
        HORIZONS_S.map(|h| (h / self.dt).round() as usize)
    }
}

/// Errors at one horizon: the forecast truncated to the first `steps`
/// steps and scored like a whole forecast (its own best mode by FDE at the
/// horizon, among the same top-K modes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HorizonScore {
    /// Horizon in seconds.
    pub seconds: f64,
    /// Horizon in steps.
    pub steps: usize,
    /// Best mode at this horizon (index into the submitted modes).
    pub best_mode: usize,
    /// ADE of that mode over the (valid) steps up to the horizon.
    pub min_ade: f64,
    /// Its error at the horizon step.
    pub min_fde: f64,
}

/// The scores of one forecast for one K: every field of a per-forecast row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForecastScore {
    /// K asked for.
    pub k: usize,
    /// Modes actually kept: `min(k, number of modes)`.
    pub modes_used: usize,
    /// Best mode (index into the submitted `Forecast::modes`): the first
    /// mode, in descending-probability order, with the smallest FDE.
    pub best_mode: usize,
    /// Renormalised probability of the best mode.
    pub p_best: f64,
    /// ADE of the best-FDE mode (not the minimum ADE).
    pub min_ade: f64,
    /// FDE of the best mode.
    pub min_fde: f64,
    /// `min_fde > miss_threshold_m`.
    pub miss: bool,
    /// `min_fde + (1 - p_best)^2`.
    pub brier_min_fde: f64,
    /// `min_ade + min(-ln p_best, -ln 0.05)`.
    pub p_min_ade: f64,
    /// `min_fde + min(-ln p_best, -ln 0.05)`.
    pub p_min_fde: f64,
    /// Drivable-area compliance of the first K submitted trajectories;
    /// `None` without a map (or for agents that do not drive).
    pub dac: Option<f64>,
    /// Errors at 1, 2 and 3 s ([`HORIZONS_S`]); `None` where the forecast is
    /// shorter or the ground truth is not valid at the horizon step.
    pub horizons: [Option<HorizonScore>; 3],
}

/// Scores a forecast for one `k` against the ground truth `gt` (one point
/// per future step; `valid[t]` false marks unknown steps, whose points are
/// ignored). A partial future is scored on its valid steps, FDE at the last
/// valid one (av2's functions applied to the valid steps only).
pub fn score_forecast(
    forecast: &Forecast,
    gt: &[P2],
    valid: &[bool],
    k: usize,
    ctx: &ScoreContext<'_>,
) -> Result<ForecastScore, MetricsError> {
    ctx.check()?;
    let steps = validate_forecast(forecast, gt, valid)?;
    score_validated(forecast, gt, valid, &steps, k, ctx, ctx.map)
}

fn score_validated(
    forecast: &Forecast,
    gt: &[P2],
    valid: &[bool],
    steps: &[usize],
    k: usize,
    ctx: &ScoreContext<'_>,
    map: Option<&Map>,
) -> Result<ForecastScore, MetricsError> {
    if k == 0 {
        return Err(MetricsError::ZeroK(k));
    }
    let pruned = prune_top_k(&forecast.probabilities, k);
    if !pruned.probabilities.iter().all(|p| p.is_finite()) {
        return Err(MetricsError::Probabilities {
            agent: forecast.agent,
            detail: format!(
                "the {} most probable modes have probability sum 0; cannot renormalise",
                pruned.indices.len()
            ),
        });
    }
    let errors = StepErrors::new(forecast, gt, &pruned.indices, steps);
    let (best, d) = errors.best(steps.len());
    let p_best = pruned.probabilities[best];
    let penalty = (-p_best.ln()).min(-LOW_PROB_THRESHOLD.ln());
    let horizon_steps = ctx.horizon_steps();
    let mut horizons = [None; 3];
    for (i, &h) in horizon_steps.iter().enumerate() {
        if h == 0 || h > gt.len() || !valid[h - 1] {
            continue;
        }
        let (hb, hd) = errors.best(steps.partition_point(|&t| t < h));
        horizons[i] = Some(HorizonScore {
            seconds: HORIZONS_S[i],
            steps: h,
            best_mode: pruned.indices[hb],
            min_ade: hd.ade,
            min_fde: hd.fde,
        });
    }
    Ok(ForecastScore {
        k,
        modes_used: pruned.indices.len(),
        best_mode: pruned.indices[best],
        p_best,
        min_ade: d.ade,
        min_fde: d.fde,
        miss: d.fde > ctx.miss_threshold_m,
        brier_min_fde: d.fde + (1.0 - p_best) * (1.0 - p_best),
        p_min_ade: d.ade + penalty,
        p_min_fde: d.fde + penalty,
        dac: map.map(|m| drivable_area_compliance(m, &forecast.modes, k, ctx.dac_rule)),
        horizons,
    })
}

/// Euclidean errors of the kept modes at the valid steps, computed once
/// and shared by the full-horizon and the 1/2/3 s scores.
struct StepErrors {
    /// `errors[j * n + q]`: kept mode j (probability order), q-th valid step.
    errors: Vec<f64>,
    n: usize,
}

impl StepErrors {
    fn new(forecast: &Forecast, gt: &[P2], order: &[usize], steps: &[usize]) -> Self {
        let n = steps.len();
        let mut errors = Vec::with_capacity(order.len() * n);
        let complete = n == gt.len();
        for &m in order {
            let mode = &forecast.modes[m];
            let dist = |a: &P2, b: &P2| {
                let (dx, dy) = (a.x - b.x, a.y - b.y);
                (dx * dx + dy * dy).sqrt()
            };
            if complete {
                // Every step scored: a straight zip the compiler vectorises.
                errors.extend(mode.iter().zip(gt).map(|(a, b)| dist(a, b)));
            } else {
                errors.extend(steps.iter().map(|&t| dist(&mode[t], &gt[t])));
            }
        }
        Self { errors, n }
    }

    /// Over the first `upto` valid steps (>= 1): position in the kept order
    /// of the first mode with the smallest FDE (strict `<`, so ties go to
    /// the earlier = more probable mode), and that mode's errors.
    fn best(&self, upto: usize) -> (usize, Displacement) {
        let fde = |j: usize| self.errors[j * self.n + upto - 1];
        let modes = self.errors.len() / self.n;
        let mut best = 0;
        for j in 1..modes {
            if fde(j) < fde(best) {
                best = j;
            }
        }
        let row = &self.errors[best * self.n..][..upto];
        let sum = row.iter().fold(0.0, |acc, e| acc + e);
        (
            best,
            Displacement {
                ade: sum / upto as f64,
                fde: fde(best),
            },
        )
    }
}

/// Everything the runner stores about one scored forecast: its group keys,
/// whether its future was complete, and the K = 1 and K = 6 scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForecastEvaluation {
    /// Agent forecast.
    pub agent: AgentId,
    /// Its kind (group key).
    pub kind: AgentKind,
    /// Its maneuver label at the forecast's present step (group key).
    pub maneuver: Maneuver,
    /// Every future step valid: counts for the AV1-style numbers; otherwise
    /// reported in the partial-future block.
    pub complete: bool,
    /// Future steps forecast (T).
    pub future_steps: usize,
    /// Valid ground-truth steps among them.
    pub valid_future_steps: usize,
    /// Scores with the single most probable mode.
    pub k1: ForecastScore,
    /// Scores with the six most probable modes.
    pub k6: ForecastScore,
}

/// Scores a forecast with K = 1 and K = 6. DAC is scored only for agents
/// that drive ([`AgentKind::is_on_road`]) and when `ctx` has a map.
pub fn evaluate_forecast(
    forecast: &Forecast,
    gt: &[P2],
    valid: &[bool],
    kind: AgentKind,
    maneuver: Maneuver,
    ctx: &ScoreContext<'_>,
) -> Result<ForecastEvaluation, MetricsError> {
    ctx.check()?;
    let steps = validate_forecast(forecast, gt, valid)?;
    let map = ctx.map.filter(|_| kind.is_on_road());
    let k1 = score_validated(forecast, gt, valid, &steps, K_VALUES[0], ctx, map)?;
    let k6 = score_validated(forecast, gt, valid, &steps, K_VALUES[1], ctx, map)?;
    Ok(ForecastEvaluation {
        agent: forecast.agent,
        kind,
        maneuver,
        complete: steps.len() == gt.len(),
        future_steps: gt.len(),
        valid_future_steps: steps.len(),
        k1,
        k6,
    })
}
