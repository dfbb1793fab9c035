//! Ride comfort of one agent: longitudinal acceleration and jerk, lateral
//! acceleration and yaw rate against thresholds (nuPlan's
//! `ego_is_comfortable` limits by default).

use crate::exact::ExactSum;
use serde::{Deserialize, Serialize};
use trafficloop_core::AgentState;
use trafficloop_core::geom::{unit, wrap_angle};

/// Comfort thresholds (absolute values unless noted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ComfortLimits {
    /// Longitudinal jerk (m/s^3); nuPlan 4.13.
    pub max_abs_lon_jerk: f64,
    /// Lateral acceleration (m/s^2); nuPlan 4.89.
    pub max_abs_lat_accel: f64,
    /// Yaw rate (rad/s); nuPlan 0.95.
    pub max_abs_yaw_rate: f64,
    /// Longitudinal acceleration, upper (m/s^2); nuPlan 2.40.
    pub max_lon_accel: f64,
    /// Longitudinal acceleration, lower (m/s^2, negative); nuPlan -4.05.
    pub min_lon_accel: f64,
}

impl Default for ComfortLimits {
    fn default() -> Self {
        Self {
            max_abs_lon_jerk: 4.13,
            max_abs_lat_accel: 4.89,
            max_abs_yaw_rate: 0.95,
            max_lon_accel: 2.40,
            min_lon_accel: -4.05,
        }
    }
}

/// Mergeable comfort counts of one or more agents/episodes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ComfortStats {
    /// Steps evaluated (with a valid previous step, so jerk and yaw rate exist).
    pub steps: u64,
    /// Steps with |jerk| over the limit.
    pub lon_jerk_violations: u64,
    /// Steps with |lateral acceleration| over the limit.
    pub lat_accel_violations: u64,
    /// Steps with |yaw rate| over the limit.
    pub yaw_rate_violations: u64,
    /// Steps with longitudinal acceleration outside [min, max].
    pub lon_accel_violations: u64,
    /// Steps with any violation.
    pub uncomfortable_steps: u64,
    /// Sum of |jerk| (for the mean).
    pub abs_lon_jerk: ExactSum,
    /// Largest |jerk| seen (m/s^3).
    pub max_abs_lon_jerk: f64,
    /// Largest |lateral acceleration| seen (m/s^2).
    pub max_abs_lat_accel: f64,
    /// Largest |yaw rate| seen (rad/s).
    pub max_abs_yaw_rate: f64,
}

impl ComfortStats {
    /// Adds another (exact; max is order-independent).
    pub fn merge(&mut self, o: &ComfortStats) {
        self.steps += o.steps;
        self.lon_jerk_violations += o.lon_jerk_violations;
        self.lat_accel_violations += o.lat_accel_violations;
        self.yaw_rate_violations += o.yaw_rate_violations;
        self.lon_accel_violations += o.lon_accel_violations;
        self.uncomfortable_steps += o.uncomfortable_steps;
        self.abs_lon_jerk.merge(&o.abs_lon_jerk);
        self.max_abs_lon_jerk = self.max_abs_lon_jerk.max(o.max_abs_lon_jerk);
        self.max_abs_lat_accel = self.max_abs_lat_accel.max(o.max_abs_lat_accel);
        self.max_abs_yaw_rate = self.max_abs_yaw_rate.max(o.max_abs_yaw_rate);
    }
}

/// Follows one agent step by step. Accelerations come from the backend's
/// `AgentState::acceleration` projected on the heading (longitudinal) and
/// its left normal (lateral); jerk and yaw rate are finite differences
/// between consecutive steps (a gap restarts the differences).
#[derive(Debug, Clone, Default)]
pub struct ComfortTracker {
    prev: Option<(u64, f64, f64)>,
    /// Counts so far.
    pub stats: ComfortStats,
}

impl ComfortTracker {
    /// Observes the agent at `step` (steps increase by 1 between calls
    /// unless the agent was absent).
    pub fn observe(&mut self, step: u64, s: &AgentState, dt: f64, limits: &ComfortLimits) {
        let h = unit(s.heading);
        let a_lon = s.acceleration.dot(&h);
        let a_lat = h.x * s.acceleration.y - h.y * s.acceleration.x;
        if let Some((prev_step, prev_a_lon, prev_heading)) = self.prev
            && prev_step + 1 == step
        {
            let jerk = (a_lon - prev_a_lon) / dt;
            let yaw_rate = wrap_angle(s.heading - prev_heading) / dt;
            let st = &mut self.stats;
            st.steps += 1;
            let v_jerk = jerk.abs() > limits.max_abs_lon_jerk;
            let v_lat = a_lat.abs() > limits.max_abs_lat_accel;
            let v_yaw = yaw_rate.abs() > limits.max_abs_yaw_rate;
            let v_lon = a_lon > limits.max_lon_accel || a_lon < limits.min_lon_accel;
            st.lon_jerk_violations += u64::from(v_jerk);
            st.lat_accel_violations += u64::from(v_lat);
            st.yaw_rate_violations += u64::from(v_yaw);
            st.lon_accel_violations += u64::from(v_lon);
            st.uncomfortable_steps += u64::from(v_jerk || v_lat || v_yaw || v_lon);
            st.abs_lon_jerk.add(jerk.abs());
            st.max_abs_lon_jerk = st.max_abs_lon_jerk.max(jerk.abs());
            st.max_abs_lat_accel = st.max_abs_lat_accel.max(a_lat.abs());
            st.max_abs_yaw_rate = st.max_abs_yaw_rate.max(yaw_rate.abs());
        }
        self.prev = Some((step, a_lon, s.heading));
    }
}
