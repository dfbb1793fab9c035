//! Backend-independent traffic settings: demand, agent mix, driver-parameter
//! distributions and the ego. The `scenarios` crate fills these from files.

use crate::agent::AgentKind;
use crate::map::LaneId;
use serde::{Deserialize, Serialize};

/// A uniform distribution `[lo, hi]` (lo == hi gives a constant).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Uniform {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Uniform {
    /// `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// Draws a value.
    pub fn sample(&self, rng: &mut impl rand::Rng) -> f64 {
        if self.hi > self.lo {
            rng.random_range(self.lo..=self.hi)
        } else {
            self.lo
        }
    }
}

/// Distributions of the driver-model parameters, sampled once per agent
/// (the defaults below are listed in scenarios/README.md, `[drivers]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriverDistributions {
    /// Desired speed as a factor of the lane speed limit.
    pub desire_factor: Uniform,
    /// IDM desired time headway T (s).
    pub time_headway: Uniform,
    /// IDM maximum acceleration a (m/s^2).
    pub max_accel: Uniform,
    /// IDM comfortable deceleration b (m/s^2).
    pub comfort_decel: Uniform,
    /// IDM minimum gap s0 (m).
    pub min_gap: Uniform,
    /// IDM acceleration exponent delta.
    pub delta: f64,
    /// MOBIL politeness p.
    pub politeness: Uniform,
    /// MOBIL safe braking b_safe (m/s^2).
    pub safe_decel: f64,
    /// MOBIL switching threshold (m/s^2).
    pub lane_change_threshold: Uniform,
    /// Duration of a lane change (s).
    pub lane_change_duration: Uniform,
    /// Accepted gap in time at unsignalised conflicts (s).
    pub gap_acceptance: Uniform,
    /// Acceleration noise amplitude, like SUMO's sigma (0..1).
    pub sigma: f64,
}

impl Default for DriverDistributions {
    fn default() -> Self {
        Self {
            desire_factor: Uniform::new(0.9, 1.1),
            time_headway: Uniform::new(1.0, 1.8),
            max_accel: Uniform::new(1.0, 2.5),
            comfort_decel: Uniform::new(2.0, 3.5),
            min_gap: Uniform::new(2.0, 2.0),
            delta: 4.0,
            politeness: Uniform::new(0.0, 0.5),
            safe_decel: 4.0,
            lane_change_threshold: Uniform::new(0.1, 0.3),
            lane_change_duration: Uniform::new(3.0, 5.0),
            gap_acceptance: Uniform::new(3.0, 5.0),
            sigma: 0.2,
        }
    }
}

/// Relative weights of agent kinds among spawned road users.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentMix {
    /// (kind, weight) pairs; weights need not sum to 1.
    pub weights: Vec<(AgentKind, f64)>,
}

impl Default for AgentMix {
    fn default() -> Self {
        Self {
            weights: vec![
                (AgentKind::Vehicle, 0.9),
                (AgentKind::Bus, 0.05),
                (AgentKind::Motorcyclist, 0.05),
            ],
        }
    }
}

/// Vehicles entering at one lane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flow {
    /// Entry lane.
    pub lane: LaneId,
    /// Mean arrivals per hour (Poisson process).
    pub per_hour: f64,
    /// Mix of kinds for this flow.
    pub mix: AgentMix,
}

/// The ego vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EgoSpec {
    /// Route through the lane graph, first lane = start.
    pub route: Vec<LaneId>,
    /// Start arc length on the first lane (m).
    pub start_s: f64,
    /// Start time (s after warm-up begins).
    pub start_time: f64,
    /// Desired speed (m/s).
    pub desired_speed: f64,
}

/// Everything a backend needs besides the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrafficConfig {
    /// Step length (s); 0.1 everywhere in trafficloop.
    pub dt: f64,
    /// Vehicle/cyclist flows per entry lane.
    pub flows: Vec<Flow>,
    /// Pedestrian arrivals per hour per sidewalk entry.
    pub pedestrians_per_hour: f64,
    /// Driver parameters.
    pub drivers: DriverDistributions,
    /// Optional ego.
    pub ego: Option<EgoSpec>,
}

impl Default for TrafficConfig {
    fn default() -> Self {
        Self {
            dt: 0.1,
            flows: Vec::new(),
            pedestrians_per_hour: 0.0,
            drivers: Default::default(),
            ego: None,
        }
    }
}
