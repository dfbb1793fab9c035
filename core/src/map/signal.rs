//! Traffic signals: heads bound to lanes, driven by fixed-time controllers.

use super::LaneId;
use crate::geom::P2;
use serde::{Deserialize, Serialize};

/// Index of a signal head in its map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SignalId(pub u32);

/// What a signal shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignalState {
    /// Go.
    Green,
    /// Stop if you can.
    Amber,
    /// Stop.
    Red,
}

/// A signal head: controls the end of `lane` (the stop line at its end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalHead {
    /// Its id.
    pub id: SignalId,
    /// Controlled lane (vehicles stop at its end).
    pub lane: LaneId,
    /// Where the head is drawn.
    pub position: P2,
    /// Index of its controller in `Map::signal_controllers()`.
    pub controller: usize,
    /// Signal group within the controller.
    pub group: usize,
}

/// One phase of a fixed-time plan: a duration and the state of each group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalPhase {
    /// Duration in seconds.
    pub duration: f64,
    /// State per signal group.
    pub states: Vec<SignalState>,
}

/// A fixed-time signal controller (cycle of phases, with an offset).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalController {
    /// Phases, cycled in order.
    pub phases: Vec<SignalPhase>,
    /// Time offset in seconds into the cycle at t = 0.
    pub offset: f64,
}

impl SignalController {
    /// Cycle length in seconds.
    pub fn cycle(&self) -> f64 {
        self.phases.iter().map(|p| p.duration).sum()
    }

    /// State of `group` at time `t`.
    pub fn state_at(&self, t: f64, group: usize) -> SignalState {
        let cycle = self.cycle();
        if cycle <= 0.0 {
            return SignalState::Green;
        }
        let mut u = (t + self.offset).rem_euclid(cycle);
        for p in &self.phases {
            if u < p.duration {
                return p.states.get(group).copied().unwrap_or(SignalState::Red);
            }
            u -= p.duration;
        }
        self.phases
            .last()
            .and_then(|p| p.states.get(group).copied())
            .unwrap_or(SignalState::Red)
    }

    /// Seconds until `group` next turns green from time `t` (0 when green).
    pub fn time_to_green(&self, t: f64, group: usize) -> f64 {
        let step = 0.1;
        let mut dt = 0.0;
        while dt < self.cycle() + step {
            if self.state_at(t + dt, group) == SignalState::Green {
                return dt;
            }
            dt += step;
        }
        f64::INFINITY
    }
}
