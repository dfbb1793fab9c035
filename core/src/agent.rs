//! Agents: their kind, their state at one step, maneuver labels and tracks.

use crate::geom::{P2, V2};
use crate::map::LaneId;
use serde::{Deserialize, Serialize};

/// Stable id of an agent within one scenario run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct AgentId(pub u32);

impl std::fmt::Display for AgentId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// What an agent is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AgentKind {
    /// Car or van.
    Vehicle,
    /// Bus or truck.
    Bus,
    /// Bicycle.
    Cyclist,
    /// Person on foot.
    Pedestrian,
    /// Motorcycle.
    Motorcyclist,
}

impl AgentKind {
    /// Every kind, in report order.
    pub const ALL: [AgentKind; 5] = [
        AgentKind::Vehicle,
        AgentKind::Bus,
        AgentKind::Cyclist,
        AgentKind::Pedestrian,
        AgentKind::Motorcyclist,
    ];

    /// Lower-case name used in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            AgentKind::Vehicle => "vehicle",
            AgentKind::Bus => "bus",
            AgentKind::Cyclist => "cyclist",
            AgentKind::Pedestrian => "pedestrian",
            AgentKind::Motorcyclist => "motorcyclist",
        }
    }

    /// Parses [`AgentKind::as_str`].
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == s)
    }

    /// Moves on the road (everything but pedestrians); drivable-area
    /// compliance is scored for these kinds.
    pub fn is_on_road(self) -> bool {
        !matches!(self, AgentKind::Pedestrian)
    }

    /// Typical footprint (length, width) in metres.
    pub fn default_size(self) -> (f64, f64) {
        match self {
            AgentKind::Vehicle => (4.6, 1.9),
            AgentKind::Bus => (12.0, 2.55),
            AgentKind::Cyclist => (1.8, 0.7),
            AgentKind::Pedestrian => (0.5, 0.5),
            AgentKind::Motorcyclist => (2.2, 0.8),
        }
    }
}

/// Ground-truth maneuver label of an agent at a step, from the driver
/// model's own state (not inferred from the track).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum Maneuver {
    /// Following its lane without turning.
    #[default]
    Straight,
    /// Turning left at a junction.
    LeftTurn,
    /// Turning right at a junction.
    RightTurn,
    /// Changing to the left lane.
    LaneChangeLeft,
    /// Changing to the right lane.
    LaneChangeRight,
    /// Braking to a stop (signal, queue, crossing).
    Stopping,
    /// Pulling away from a stop.
    Starting,
    /// Waiting for or giving way to another agent.
    Yielding,
    /// Standing still.
    Stationary,
}

impl Maneuver {
    /// Every label, in report order.
    pub const ALL: [Maneuver; 9] = [
        Maneuver::Straight,
        Maneuver::LeftTurn,
        Maneuver::RightTurn,
        Maneuver::LaneChangeLeft,
        Maneuver::LaneChangeRight,
        Maneuver::Stopping,
        Maneuver::Starting,
        Maneuver::Yielding,
        Maneuver::Stationary,
    ];

    /// Lower-case name used in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Maneuver::Straight => "straight",
            Maneuver::LeftTurn => "left_turn",
            Maneuver::RightTurn => "right_turn",
            Maneuver::LaneChangeLeft => "lane_change_left",
            Maneuver::LaneChangeRight => "lane_change_right",
            Maneuver::Stopping => "stopping",
            Maneuver::Starting => "starting",
            Maneuver::Yielding => "yielding",
            Maneuver::Stationary => "stationary",
        }
    }

    /// Parses [`Maneuver::as_str`].
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

/// One agent at one simulation step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgentState {
    /// Agent id.
    pub id: AgentId,
    /// Agent kind.
    pub kind: AgentKind,
    /// Centre of the footprint (m).
    pub position: P2,
    /// Heading (rad, counter-clockwise from +x).
    pub heading: f64,
    /// Velocity (m/s).
    pub velocity: V2,
    /// Acceleration (m/s^2).
    pub acceleration: V2,
    /// Footprint length (m).
    pub length: f64,
    /// Footprint width (m).
    pub width: f64,
    /// Lane the agent is on, if any.
    pub lane: Option<LaneId>,
    /// The state was observed at this step (false = gap or padding).
    pub valid: bool,
    /// Ground-truth maneuver label.
    pub maneuver: Maneuver,
    /// The agent is the ego vehicle.
    pub is_ego: bool,
}

impl AgentState {
    /// A padding state (not observed).
    pub fn invalid(id: AgentId, kind: AgentKind) -> Self {
        let (length, width) = kind.default_size();
        Self {
            id,
            kind,
            position: P2::origin(),
            heading: 0.0,
            velocity: V2::zeros(),
            acceleration: V2::zeros(),
            length,
            width,
            lane: None,
            valid: false,
            maneuver: Maneuver::Straight,
            is_ego: false,
        }
    }

    /// Speed (m/s).
    pub fn speed(&self) -> f64 {
        self.velocity.norm()
    }
}

/// An agent's states at consecutive steps of `dt` starting at `start_step`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// Agent id.
    pub id: AgentId,
    /// Agent kind.
    pub kind: AgentKind,
    /// Simulation step of `states[0]`.
    pub start_step: u64,
    /// One state per step; `valid == false` marks gaps.
    pub states: Vec<AgentState>,
}

impl Track {
    /// State at absolute step `step`, if inside the track and valid.
    pub fn at(&self, step: u64) -> Option<&AgentState> {
        let i = step.checked_sub(self.start_step)? as usize;
        self.states.get(i).filter(|s| s.valid)
    }

    /// Last step covered (inclusive).
    pub fn end_step(&self) -> u64 {
        self.start_step + self.states.len() as u64 - 1
    }

    /// Every state in `[from, from + len)` valid?
    pub fn covers(&self, from: u64, len: usize) -> bool {
        (0..len as u64).all(|k| self.at(from + k).is_some())
    }

    /// The window `[from, from + len)`, padded with invalid states.
    pub fn window(&self, from: u64, len: usize) -> Track {
        let states = (0..len as u64)
            .map(|k| {
                self.at(from + k)
                    .copied()
                    .unwrap_or_else(|| AgentState::invalid(self.id, self.kind))
            })
            .collect();
        Track {
            id: self.id,
            kind: self.kind,
            start_step: from,
            states,
        }
    }
}
