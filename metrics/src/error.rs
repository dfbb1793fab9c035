//! Errors of the metrics crate. Every variant names the agent (and step,
//! where there is one) so a bad forecast or state can be found in the run.

use trafficloop_core::{AgentId, LaneId};

/// Why a forecast or a closed-loop step could not be scored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A coordinate, probability or state value is NaN or infinite.
    #[error(
        "agent {agent}: {what} at step {step} is NaN or infinite; fix the predictor/backend output, it is never averaged in"
    )]
    NonFinite {
        /// Agent concerned.
        agent: AgentId,
        /// Which input (e.g. `forecast mode 2`, `ground truth`, `velocity`).
        what: String,
        /// Future step index (forecasts, 0-based) or simulation step (closed loop).
        step: u64,
    },
    /// A coordinate is finite but absurdly far away (|x| or |y| > 1e9 m).
    #[error(
        "agent {agent}: {what} at step {step} is {value} m from the origin, beyond the 1e9 m every map fits in"
    )]
    OutOfRange {
        /// Agent concerned.
        agent: AgentId,
        /// Which input.
        what: String,
        /// Step index.
        step: u64,
        /// The offending coordinate.
        value: f64,
    },
    /// The arrays of a forecast do not fit together.
    #[error("agent {agent}: {detail}")]
    Shape {
        /// Agent concerned.
        agent: AgentId,
        /// What does not match.
        detail: String,
    },
    /// Mode probabilities that cannot be renormalised.
    #[error("agent {agent}: bad mode probabilities: {detail}")]
    Probabilities {
        /// Agent concerned.
        agent: AgentId,
        /// What is wrong.
        detail: String,
    },
    /// The ground truth has no valid future step, so nothing can be scored.
    #[error(
        "agent {agent}: the ground-truth future has no valid step; skip this forecast instead of scoring it"
    )]
    NoValidFuture {
        /// Agent concerned.
        agent: AgentId,
    },
    /// `k` must be at least 1.
    #[error("the number of modes to keep (k) must be at least 1, got {0}")]
    ZeroK(usize),
    /// A configuration value is unusable.
    #[error("bad metrics configuration `{field}`: {detail}")]
    Config {
        /// Field name.
        field: &'static str,
        /// What is wrong and how to fix it.
        detail: String,
    },
    /// A route lane does not exist or does not follow the previous one.
    #[error("route lane {lane} (position {index} in the route): {detail}")]
    Route {
        /// The lane.
        lane: LaneId,
        /// Position in the route.
        index: usize,
        /// What is wrong.
        detail: String,
    },
    /// Closed-loop steps must be observed in increasing order.
    #[error(
        "closed-loop step {step} observed after step {previous}; feed steps in increasing order"
    )]
    StepOrder {
        /// Step given.
        step: u64,
        /// The previous step.
        previous: u64,
    },
}
