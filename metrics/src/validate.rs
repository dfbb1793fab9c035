//! Input checks for a forecast and its ground truth, so that a bad value is
//! reported with the agent and step instead of being averaged in.

use crate::error::MetricsError;
use trafficloop_core::{AgentId, Forecast, P2};

/// Largest accepted coordinate magnitude (m). Keeps every error far inside
/// the range of the exact accumulators ([`crate::ExactSum`]).
pub const MAX_COORDINATE_M: f64 = 1e9;

/// Checks a point; `step` is the 0-based future step.
pub(crate) fn check_point(
    agent: AgentId,
    what: impl Fn() -> String,
    step: usize,
    p: &P2,
) -> Result<(), MetricsError> {
    for v in [p.x, p.y] {
        if !v.is_finite() {
            return Err(MetricsError::NonFinite {
                agent,
                what: what(),
                step: step as u64,
            });
        }
        if v.abs() > MAX_COORDINATE_M {
            return Err(MetricsError::OutOfRange {
                agent,
                what: what(),
                step: step as u64,
                value: v,
            });
        }
    }
    Ok(())
}

/// Finite and within [`MAX_COORDINATE_M`] (false for NaN).
#[inline]
fn in_range(p: &P2) -> bool {
    p.x.abs() <= MAX_COORDINATE_M && p.y.abs() <= MAX_COORDINATE_M
}

/// Validates shapes, finiteness and probabilities; returns the valid future
/// step indices (ascending, non-empty).
pub fn validate_forecast(
    forecast: &Forecast,
    gt: &[P2],
    valid: &[bool],
) -> Result<Vec<usize>, MetricsError> {
    let agent = forecast.agent;
    let shape = |detail: String| MetricsError::Shape { agent, detail };
    if forecast.modes.is_empty() {
        return Err(shape("the forecast has no modes".into()));
    }
    if forecast.probabilities.len() != forecast.modes.len() {
        return Err(shape(format!(
            "{} modes but {} probabilities; give one probability per mode",
            forecast.modes.len(),
            forecast.probabilities.len()
        )));
    }
    let t = gt.len();
    if t == 0 {
        return Err(shape(
            "the ground-truth future is empty (0 steps); nothing to score".into(),
        ));
    }
    if valid.len() != t {
        return Err(shape(format!(
            "ground truth has {t} steps but the validity mask {}",
            valid.len()
        )));
    }
    for (m, mode) in forecast.modes.iter().enumerate() {
        if mode.len() != t {
            return Err(shape(format!(
                "mode {m} has {} steps but the ground truth {t}",
                mode.len()
            )));
        }
        // Fast path: one comparison per coordinate rejects NaN (every
        // comparison with NaN is false), infinities and absurd values; a
        // non-short-circuit fold vectorises. Only a failing mode is searched
        // for the offending step.
        if !mode.iter().fold(true, |ok, p| ok & in_range(p)) {
            for (s, p) in mode.iter().enumerate() {
                check_point(agent, || format!("forecast mode {m}"), s, p)?;
            }
        }
    }
    for (m, &p) in forecast.probabilities.iter().enumerate() {
        if !p.is_finite() {
            return Err(MetricsError::Probabilities {
                agent,
                detail: format!("probability of mode {m} is {p}"),
            });
        }
        if p < 0.0 {
            return Err(MetricsError::Probabilities {
                agent,
                detail: format!("probability of mode {m} is negative ({p})"),
            });
        }
    }
    let mut steps = Vec::with_capacity(t);
    let mut all_in_range = true;
    for (s, (p, &ok)) in gt.iter().zip(valid).enumerate() {
        if ok {
            all_in_range &= in_range(p);
            steps.push(s);
        }
    }
    if !all_in_range {
        for &s in &steps {
            check_point(agent, || "ground truth".to_string(), s, &gt[s])?;
        }
    }
    if steps.is_empty() {
        return Err(MetricsError::NoValidFuture { agent });
    }
    Ok(steps)
}
