//! The `Simulator` trait both backends implement, and the events they report.

use crate::agent::{AgentId, AgentKind, AgentState};
use crate::map::{LaneId, Map, SignalId, SignalState};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Something that happened during a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum SimEvent {
    /// Two footprints started touching (from the physics engine's contacts).
    Collision {
        /// Step it began.
        step: u64,
        /// First agent.
        a: AgentId,
        /// Second agent.
        b: AgentId,
        /// Kinds of the two.
        kinds: (AgentKind, AgentKind),
        /// Relative speed at contact (m/s).
        relative_speed: f64,
    },
    /// An on-road agent's centre left the drivable area.
    OffRoad {
        /// Step.
        step: u64,
        /// Agent.
        agent: AgentId,
    },
    /// An agent entered the map.
    Spawn {
        /// Step.
        step: u64,
        /// Agent.
        agent: AgentId,
        /// Kind.
        kind: AgentKind,
    },
    /// An agent left the map.
    Despawn {
        /// Step.
        step: u64,
        /// Agent.
        agent: AgentId,
    },
    /// An agent finished moving to a neighbouring lane.
    LaneChange {
        /// Step.
        step: u64,
        /// Agent.
        agent: AgentId,
        /// Lane left.
        from: LaneId,
        /// Lane entered.
        to: LaneId,
    },
    /// A signal changed state.
    Signal {
        /// Step.
        step: u64,
        /// Signal head.
        signal: SignalId,
        /// New state.
        state: SignalState,
    },
}

/// What the ego planner asks of the ego vehicle for the next step; the
/// backend executes it through the same vehicle model as everyone else.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EgoCommand {
    /// Longitudinal acceleration (m/s^2), clipped to the vehicle's limits.
    pub acceleration: f64,
    /// Lane to drive on (a neighbour to change lanes), `None` = stay.
    pub target_lane: Option<LaneId>,
}

/// Errors from a backend.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario cannot be set up.
    #[error("scenario setup failed: {0}")]
    Setup(String),
    /// The backend failed while stepping.
    #[error("simulation step {step} failed: {reason}")]
    Step {
        /// Step index.
        step: u64,
        /// What went wrong.
        reason: String,
    },
    /// The scenario has no ego vehicle.
    #[error("this scenario has no ego vehicle")]
    NoEgo,
}

/// A traffic simulation backend (rapier2d embedded, or SUMO).
pub trait Simulator: Send {
    /// Backend name (`rapier`, `sumo`).
    fn backend(&self) -> &'static str;

    /// Restarts the scenario from step 0 with this seed.
    fn reset(&mut self, seed: u64) -> Result<(), SimError>;

    /// Advances one step of `dt`.
    fn step(&mut self) -> Result<(), SimError>;

    /// Index of the current step (0 after reset).
    fn step_index(&self) -> u64;

    /// Step length (s).
    fn dt(&self) -> f64;

    /// Agents present at the current step, sorted by id.
    fn agents(&self) -> &[AgentState];

    /// The map.
    fn map(&self) -> &Arc<Map>;

    /// Commands the ego for the next step.
    fn set_ego_command(&mut self, command: EgoCommand) -> Result<(), SimError>;

    /// The ego's id, if the scenario has one and it is on the map.
    fn ego(&self) -> Option<AgentId>;

    /// Events of the last step.
    fn events(&self) -> &[SimEvent];

    /// State of every signal head at the current step.
    fn signal_states(&self) -> Vec<(SignalId, SignalState)>;

    /// An independent copy of this simulation in its current state: the
    /// snapshot to look ahead from without disturbing the run (stepping the
    /// copy gives the steps the original would take under the same
    /// commands). `None` where the backend cannot copy itself (SUMO: one
    /// simulation per process); callers then re-simulate from step 0.
    fn fork(&self) -> Option<Box<dyn Simulator>> {
        None
    }
}
