//! Forecasts and the `Forecaster` trait that predictors implement.

use crate::agent::AgentId;
use crate::geom::P2;
use crate::scene::Scene;

/// A multi-modal forecast for one agent: K modes of T future positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Forecast {
    /// Agent forecast.
    pub agent: AgentId,
    /// `modes[k][t]`: position of mode k at future step t+1.
    pub modes: Vec<Vec<P2>>,
    /// Mode probabilities, summing to 1.
    pub probabilities: Vec<f64>,
    /// Optional per-mode per-step standard deviations (sx, sy).
    pub std_devs: Option<Vec<Vec<(f64, f64)>>>,
}

impl Forecast {
    /// A single-mode forecast with probability 1.
    pub fn single(agent: AgentId, trajectory: Vec<P2>) -> Self {
        Self {
            agent,
            modes: vec![trajectory],
            probabilities: vec![1.0],
            std_devs: None,
        }
    }

    /// Number of modes.
    pub fn num_modes(&self) -> usize {
        self.modes.len()
    }

    /// Number of future steps.
    pub fn horizon(&self) -> usize {
        self.modes.first().map(Vec::len).unwrap_or(0)
    }

    /// The mode indices by probability, most likely first; modes of equal
    /// probability keep their order.
    pub fn most_likely_order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.probabilities.len()).collect();
        order.sort_by(|a, b| self.probabilities[*b].total_cmp(&self.probabilities[*a]));
        order
    }

    /// Orders the modes (and their spreads) most likely first
    /// ([`Forecast::most_likely_order`]). A refinement that changes the
    /// probabilities keeps the convention that mode 0 is the top mode.
    pub fn sort_most_likely_first(&mut self) {
        let order = self.most_likely_order();
        fn permuted<T: Clone>(v: &[T], order: &[usize]) -> Vec<T> {
            order.iter().map(|&k| v[k].clone()).collect()
        }
        self.modes = permuted(&self.modes, &order);
        if let Some(std) = &self.std_devs {
            self.std_devs = Some(permuted(std, &order));
        }
        self.probabilities = permuted(&self.probabilities, &order);
    }
}

/// What a forecaster is asked for.
#[derive(Debug, Clone, Copy)]
pub struct ForecastRequest<'a> {
    /// The scene; its future is hidden unless the forecaster asked for it.
    pub scene: &'a Scene,
    /// Agents to forecast (each has a full observed history).
    pub targets: &'a [AgentId],
    /// Future steps to forecast.
    pub horizon: usize,
    /// Maximum number of modes.
    pub modes: usize,
}

/// What a scenario or dataset will ask of a predictor, known before anything
/// runs, so that a predictor that cannot serve it says so at once instead of
/// failing a run halfway.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForecastSetting {
    /// Time step of the scenes (s).
    pub dt: f64,
    /// Observed history steps of the scenes.
    pub obs_steps: usize,
    /// Future steps asked.
    pub horizon: usize,
    /// Modes asked.
    pub modes: usize,
}

/// The part of a [`ForecastSetting`] a predictor refuses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SettingField {
    /// [`ForecastSetting::dt`].
    Dt,
    /// [`ForecastSetting::obs_steps`].
    ObsSteps,
    /// [`ForecastSetting::horizon`].
    Horizon,
    /// [`ForecastSetting::modes`].
    Modes,
}

/// Why a predictor cannot serve a setting: the field, and what to change.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{message}")]
pub struct SettingMismatch {
    /// The field at fault.
    pub field: SettingField,
    /// What is wrong and the fix.
    pub message: String,
}

/// Errors a forecaster can report.
#[derive(Debug, thiserror::Error)]
pub enum ForecastError {
    /// Input the forecaster cannot use.
    #[error("bad forecast input: {0}")]
    BadInput(String),
    /// Anything else (model failure, device error).
    #[error("forecaster failed: {0}")]
    Failed(String),
}

/// A trajectory predictor. Implemented by the `predictor` crate; `sim`
/// defines it so the closed loop can call a predictor without depending on it.
pub trait Forecaster: Send {
    /// Short name used in reports (`cv`, `lane-follow`, `dfrnn`, ...).
    fn name(&self) -> &str;

    /// Whether it reads the ground-truth future (only the oracle).
    fn needs_future(&self) -> bool {
        false
    }

    /// Refuses a setting it cannot serve (a shorter history than it reads,
    /// another time step, a longer horizon than it forecasts). The runner
    /// asks before simulating; the default accepts every setting.
    fn check_setting(&self, _setting: &ForecastSetting) -> Result<(), SettingMismatch> {
        Ok(())
    }

    /// Forecasts every target of the request, in the order given.
    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError>;

    /// Forecasts several requests, in order. Predictors that batch (a
    /// Python model on a GPU) answer them in one call; the default asks
    /// [`Forecaster::forecast`] once per request.
    fn forecast_batch(
        &mut self,
        requests: &[ForecastRequest<'_>],
    ) -> Result<Vec<Vec<Forecast>>, ForecastError> {
        requests.iter().map(|r| self.forecast(r)).collect()
    }
}
