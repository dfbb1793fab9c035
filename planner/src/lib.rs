//! The prediction-aware ego planner: at every planning step it samples
//! candidate trajectories (acceleration profiles x lane choices along the
//! route), scores each against the current forecasts of all other agents
//! (every mode weighted by its probability, oriented footprints with a
//! safety margin), progress and comfort, and commands the best one. The
//! backend then drives the ego through the same vehicle model as everyone.
//!
//! Geometry of candidates is in the `candidates` module; their cost in `cost`.

mod candidates;
mod cost;

pub use candidates::{Candidate, candidate_paths};
pub use cost::{Obstacle, footprint_distance};

use serde::{Deserialize, Serialize};
use trafficloop_core::agent::AgentState;
use trafficloop_core::forecast::Forecast;
use trafficloop_core::geom::P2;
use trafficloop_core::map::{LaneId, Map, SignalId, SignalState};
use trafficloop_core::simulator::EgoCommand;

/// Planner settings (defaults documented per field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Planning horizon (s). Default 3 s, the forecast horizon.
    pub horizon_s: f64,
    /// Rollout step (s). Default 0.1 s, the simulation step.
    pub step_s: f64,
    /// Candidate constant accelerations (m/s^2). Default -6 .. 2.
    pub accelerations: Vec<f64>,
    /// Clearance below which a predicted footprint counts as a conflict (m). Default 0.5 m.
    pub safety_margin_m: f64,
    /// Weight of the probability-weighted conflict cost. Default 200.
    pub w_conflict: f64,
    /// Weight of progress (reward per metre). Default 1.
    pub w_progress: f64,
    /// Weight of squared acceleration and its change (comfort). Default 0.5.
    pub w_comfort: f64,
    /// Fixed cost of starting a lane change. Default 3.
    pub w_lane_change: f64,
    /// Duration of a lane change in the rollout (s). Default 3 s.
    pub lane_change_s: f64,
    /// Ego footprint (length, width) in metres. Default a car, 4.6 x 1.9.
    pub ego_size: (f64, f64),
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            horizon_s: 3.0,
            step_s: 0.1,
            accelerations: vec![-6.0, -3.0, -1.5, -0.5, 0.0, 0.5, 1.0, 2.0],
            safety_margin_m: 0.5,
            w_conflict: 200.0,
            w_progress: 1.0,
            w_comfort: 0.5,
            w_lane_change: 3.0,
            lane_change_s: 3.0,
            ego_size: (4.6, 1.9),
        }
    }
}

/// What the planner sees of another agent: its current state and forecast
/// (the forecast was made `age_steps` simulation steps ago).
#[derive(Debug, Clone)]
pub struct PredictedAgent<'a> {
    /// Current state.
    pub state: &'a AgentState,
    /// Latest forecast of it, if any (otherwise it is held at constant velocity).
    pub forecast: Option<&'a Forecast>,
    /// Steps since the forecast was made.
    pub age_steps: usize,
}

/// A chosen plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Command for the next step.
    pub command: EgoCommand,
    /// Planned positions, one per rollout step.
    pub path: Vec<P2>,
    /// Total cost of the plan.
    pub cost: f64,
    /// Conflict part of the cost (0 = no predicted conflict).
    pub conflict: f64,
}

/// The ego planner (keeps the previous acceleration for the comfort term).
#[derive(Debug, Clone)]
pub struct EgoPlanner {
    cfg: PlannerConfig,
    route: Vec<LaneId>,
    desired_speed: f64,
    previous_accel: f64,
}

impl EgoPlanner {
    /// A planner following `route` at up to `desired_speed`.
    pub fn new(cfg: PlannerConfig, route: Vec<LaneId>, desired_speed: f64) -> Self {
        Self {
            cfg,
            route,
            desired_speed,
            previous_accel: 0.0,
        }
    }

    /// Settings.
    pub fn config(&self) -> &PlannerConfig {
        &self.cfg
    }

    /// Plans from the ego's state against the predicted agents; signal
    /// states make red and amber stop lines on the route hard limits.
    pub fn plan(
        &mut self,
        map: &Map,
        ego: &AgentState,
        others: &[PredictedAgent<'_>],
        signals: &[(SignalId, SignalState)],
        time_s: f64,
    ) -> Plan {
        let _ = time_s;
        let steps = (self.cfg.horizon_s / self.cfg.step_s).round() as usize;
        let obstacles: Vec<Obstacle> = others
            .iter()
            .map(|o| Obstacle::from_prediction(o, steps))
            .collect();
        let paths = candidate_paths(map, ego, &self.route, &self.cfg);
        let stop = cost::red_stop_distance(map, ego, &self.route, signals);
        let mut best: Option<Plan> = None;
        for cand in &paths {
            for &a in &self.cfg.accelerations {
                let roll = cand.rollout(
                    ego.speed(),
                    a,
                    self.desired_speed,
                    steps,
                    self.cfg.step_s,
                    stop,
                );
                let conflict = cost::conflict_cost(&roll, &obstacles, &self.cfg);
                let progress = roll.distance;
                let comfort = a * a + (a - self.previous_accel).powi(2);
                let total = self.cfg.w_conflict * conflict - self.cfg.w_progress * progress
                    + self.cfg.w_comfort * comfort
                    + if cand.lane_change {
                        self.cfg.w_lane_change
                    } else {
                        0.0
                    }
                    + roll.stop_violation * 1e3;
                if best.as_ref().is_none_or(|b| total < b.cost) {
                    best = Some(Plan {
                        command: EgoCommand {
                            acceleration: roll.first_accel,
                            target_lane: cand.lane_change.then_some(cand.target_lane),
                        },
                        path: roll.poses.iter().map(|(p, _)| *p).collect(),
                        cost: total,
                        conflict,
                    });
                }
            }
        }
        let plan = best.unwrap_or_else(|| Plan {
            command: EgoCommand {
                acceleration: -6.0,
                target_lane: None,
            },
            path: Vec::new(),
            cost: f64::INFINITY,
            conflict: 0.0,
        });
        self.previous_accel = plan.command.acceleration;
        plan
    }
}

#[cfg(test)]
mod tests;
