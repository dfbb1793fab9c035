//! Costs of a rollout: probability-weighted clearance to the predicted
//! footprints of other agents, and red-signal stop lines on the route.

use super::candidates::{Rollout, lanes_ahead};
use super::{PlannerConfig, PredictedAgent};
use parry2d::math::Pose;
use parry2d::query::details::distance_cuboid_cuboid;
use parry2d::shape::Cuboid;
use trafficloop_core::agent::AgentState;
use trafficloop_core::geom::{P2, heading_of, to_parry};
use trafficloop_core::map::{LaneId, Map, SignalId, SignalState};

/// Another agent's predicted footprints per rollout step: `(position, heading, probability)` per mode.
#[derive(Debug, Clone)]
pub struct Obstacle {
    /// `steps[t]` = modes at rollout step t.
    pub steps: Vec<Vec<(P2, f64, f64)>>,
    /// Footprint length (m).
    pub length: f64,
    /// Footprint width (m).
    pub width: f64,
}

impl Obstacle {
    /// Aligns a forecast made `age_steps` ago with the rollout steps;
    /// agents without a forecast are held at constant velocity.
    pub fn from_prediction(p: &PredictedAgent<'_>, steps: usize) -> Self {
        let s = p.state;
        let per_step = match p.forecast.filter(|f| f.horizon() > 0) {
            Some(f) => (0..steps)
                .map(|t| {
                    f.modes
                        .iter()
                        .zip(&f.probabilities)
                        .map(|(m, prob)| {
                            let i = (p.age_steps + t).min(m.len() - 1);
                            let prev = if i == 0 { s.position } else { m[i - 1] };
                            let d = m[i] - prev;
                            let h = if d.norm() > 1e-3 {
                                heading_of(&d)
                            } else {
                                s.heading
                            };
                            (m[i], h, *prob)
                        })
                        .collect()
                })
                .collect(),
            None => (0..steps)
                .map(|t| {
                    vec![(
                        s.position + s.velocity * (0.1 * (t + 1) as f64),
                        s.heading,
                        1.0,
                    )]
                })
                .collect(),
        };
        Self {
            steps: per_step,
            length: s.length,
            width: s.width,
        }
    }
}

/// Clearance between two oriented boxes (0 when they overlap), parry2d.
pub fn footprint_distance(
    a: (P2, f64),
    a_size: (f64, f64),
    b: (P2, f64),
    b_size: (f64, f64),
) -> f64 {
    let ca = Cuboid::new(parry2d::math::Vector::new(
        a_size.0 as f32 / 2.0,
        a_size.1 as f32 / 2.0,
    ));
    let cb = Cuboid::new(parry2d::math::Vector::new(
        b_size.0 as f32 / 2.0,
        b_size.1 as f32 / 2.0,
    ));
    let pa = Pose::new(to_parry(&a.0), a.1 as f32);
    let pb = Pose::new(to_parry(&b.0), b.1 as f32);
    distance_cuboid_cuboid(&pa.inv_mul(&pb), &ca, &cb) as f64
}

/// Probability-weighted conflict of a rollout: per step and mode, the
/// clearance deficit below the margin (1 for an overlap), discounted with time.
pub fn conflict_cost(roll: &Rollout, obstacles: &[Obstacle], cfg: &PlannerConfig) -> f64 {
    let ego = cfg.ego_size;
    let reach = 0.5 * (ego.0.hypot(ego.1)) + cfg.safety_margin_m;
    let n = roll.poses.len().max(1) as f64;
    let mut total = 0.0;
    for (t, pose) in roll.poses.iter().enumerate() {
        let discount = 1.0 - 0.5 * t as f64 / n;
        for o in obstacles {
            let Some(modes) = o.steps.get(t) else {
                continue;
            };
            let r = reach + 0.5 * o.length.hypot(o.width);
            for (p, h, prob) in modes {
                if (p - pose.0).norm() > r {
                    continue;
                }
                let d = footprint_distance(*pose, ego, (*p, *h), (o.length, o.width));
                if d < cfg.safety_margin_m {
                    let deficit = if d <= 0.0 {
                        1.0
                    } else {
                        (cfg.safety_margin_m - d) / cfg.safety_margin_m * 0.5
                    };
                    total += prob * deficit * discount;
                }
            }
        }
    }
    total
}

/// Distance along the route to the first stop line of a red (or amber, when
/// the ego can still stop comfortably) signal ahead, if any.
pub fn red_stop_distance(
    map: &Map,
    ego: &AgentState,
    route: &[LaneId],
    signals: &[(SignalId, SignalState)],
) -> Option<f64> {
    let current = ego.lane?;
    let lanes = lanes_ahead(map, current, route)?;
    let mut dist = -map.lane(current).position_of(&ego.position).s;
    let comfortable = ego.speed() * ego.speed() / (2.0 * 3.0);
    for id in lanes {
        let lane = map.lane(id);
        dist += lane.length();
        if dist > 150.0 {
            break;
        }
        if let Some(head) = map.signal_for_lane(id) {
            let state = signals
                .iter()
                .find(|(s, _)| *s == head.id)
                .map(|(_, st)| *st)
                .unwrap_or(SignalState::Green);
            let stop = match state {
                SignalState::Red => true,
                SignalState::Amber => dist > comfortable,
                SignalState::Green => false,
            };
            if stop && dist > 0.0 {
                return Some(dist);
            }
        }
    }
    None
}
