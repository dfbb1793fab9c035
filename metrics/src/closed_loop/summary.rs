//! Serialisable closed-loop summaries (summary.json, README, Outputs of
//! `trafficloop run`: `closed_loop` with `collisions,
//! collision_rate_per_km, offroad_rate, progress_m, ...`, and
//! `traffic` with `background_collisions, offroad_agent_steps, ...`).
//! Rates over nothing (no ego, no distance) are `null`.

use super::stats::{ClosedLoopStats, EgoStats, TrafficStats};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `closed_loop` object: the ego's driving.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ClosedLoopSummary {
    /// Episodes with an ego.
    pub episodes: u64,
    /// Steps the ego was observed.
    pub ego_steps: u64,
    /// Distance the ego drove (km).
    pub distance_km: f64,
    /// Collisions involving the ego.
    pub collisions: u64,
    /// Collisions per km driven.
    pub collision_rate_per_km: Option<f64>,
    /// Collisions with the ego at fault (rear-ending, hitting a stopped agent).
    pub at_fault_collisions: u64,
    /// At-fault collisions per km driven.
    pub at_fault_collision_rate_per_km: Option<f64>,
    /// Collisions by partner kind (`vehicle`, `pedestrian`, ...).
    pub collisions_by_partner: BTreeMap<String, u64>,
    /// Collisions by type (`rear_end`, `angle`, ...).
    pub collisions_by_type: BTreeMap<String, u64>,
    /// Fraction of ego steps with its centre off the drivable area.
    pub offroad_rate: Option<f64>,
    /// Steps with time to collision below the threshold.
    pub ttc_violations: u64,
    /// `ttc_violations` / ego steps.
    pub ttc_violation_rate: Option<f64>,
    /// Smallest time to collision seen below the threshold (s).
    pub min_ttc_s: Option<f64>,
    /// Mean progress along the route per episode (m).
    pub progress_m: Option<f64>,
    /// Progress over the route length ahead of the start, all episodes.
    pub route_completion: Option<f64>,
    /// Fraction of comfort-evaluated steps with no comfort violation.
    pub comfortable_rate: Option<f64>,
    /// Steps over the longitudinal jerk limit.
    pub lon_jerk_violations: u64,
    /// Steps over the lateral acceleration limit.
    pub lat_accel_violations: u64,
    /// Steps over the yaw rate limit.
    pub yaw_rate_violations: u64,
    /// Steps outside the longitudinal acceleration range.
    pub lon_accel_violations: u64,
    /// Mean |longitudinal jerk| (m/s^3).
    pub mean_abs_lon_jerk: Option<f64>,
    /// Largest |longitudinal jerk| (m/s^3).
    pub max_abs_lon_jerk: f64,
    /// Largest |lateral acceleration| (m/s^2).
    pub max_abs_lat_accel: f64,
    /// Largest |yaw rate| (rad/s).
    pub max_abs_yaw_rate: f64,
}

fn ratio(num: f64, den: f64) -> Option<f64> {
    (den > 0.0).then(|| num / den)
}

impl ClosedLoopSummary {
    /// Summary of ego statistics.
    pub fn from_stats(e: &EgoStats) -> Self {
        let km = e.distance_m.value() / 1000.0;
        let steps = e.steps as f64;
        let c = &e.comfort;
        Self {
            episodes: e.episodes,
            ego_steps: e.steps,
            distance_km: km,
            collisions: e.collisions,
            collision_rate_per_km: ratio(e.collisions as f64, km),
            at_fault_collisions: e.at_fault_collisions,
            at_fault_collision_rate_per_km: ratio(e.at_fault_collisions as f64, km),
            collisions_by_partner: e
                .collisions_by_partner
                .iter()
                .map(|(k, v)| (k.as_str().to_string(), *v))
                .collect(),
            collisions_by_type: e
                .collisions_by_type
                .iter()
                .map(|(k, v)| (k.as_str().to_string(), *v))
                .collect(),
            offroad_rate: ratio(e.offroad_steps as f64, steps),
            ttc_violations: e.ttc_violations,
            ttc_violation_rate: ratio(e.ttc_violations as f64, steps),
            min_ttc_s: e.min_ttc_s,
            progress_m: e.progress_m.mean(e.route_episodes),
            route_completion: ratio(e.progress_m.value(), e.route_remaining_m.value()),
            comfortable_rate: ratio((c.steps - c.uncomfortable_steps) as f64, c.steps as f64),
            lon_jerk_violations: c.lon_jerk_violations,
            lat_accel_violations: c.lat_accel_violations,
            yaw_rate_violations: c.yaw_rate_violations,
            lon_accel_violations: c.lon_accel_violations,
            mean_abs_lon_jerk: c.abs_lon_jerk.mean(c.steps),
            max_abs_lon_jerk: c.max_abs_lon_jerk,
            max_abs_lat_accel: c.max_abs_lat_accel,
            max_abs_yaw_rate: c.max_abs_yaw_rate,
        }
    }
}

/// The `traffic` object: the background agents.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrafficSummary {
    /// Collisions between background agents.
    pub background_collisions: u64,
    /// On-road agent-steps with the centre off the drivable area.
    pub offroad_agent_steps: u64,
    /// Background agent-steps.
    pub agent_steps: u64,
    /// `offroad_agent_steps` / `agent_steps`.
    pub offroad_rate: Option<f64>,
    /// Distance background agents drove (km).
    pub distance_km: f64,
    /// Background collisions per km driven.
    pub collision_rate_per_km: Option<f64>,
    /// Collisions by kind pair (`bus-vehicle`).
    pub collisions_by_kinds: BTreeMap<String, u64>,
    /// Collisions by type.
    pub collisions_by_type: BTreeMap<String, u64>,
}

impl TrafficSummary {
    /// Summary of traffic statistics.
    pub fn from_stats(t: &TrafficStats) -> Self {
        let km = t.distance_m.value() / 1000.0;
        Self {
            background_collisions: t.background_collisions,
            offroad_agent_steps: t.offroad_agent_steps,
            agent_steps: t.agent_steps,
            offroad_rate: ratio(t.offroad_agent_steps as f64, t.agent_steps as f64),
            distance_km: km,
            collision_rate_per_km: ratio(t.background_collisions as f64, km),
            collisions_by_kinds: t.collisions_by_kinds.clone(),
            collisions_by_type: t
                .collisions_by_type
                .iter()
                .map(|(k, v)| (k.as_str().to_string(), *v))
                .collect(),
        }
    }
}

impl ClosedLoopStats {
    /// Both summaries.
    pub fn summary(&self) -> (ClosedLoopSummary, TrafficSummary) {
        (
            ClosedLoopSummary::from_stats(&self.ego),
            TrafficSummary::from_stats(&self.traffic),
        )
    }
}
