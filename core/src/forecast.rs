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
