//! Per-agent driver parameters, sampled once at spawn from the scenario's
//! [`DriverDistributions`], and the physical limits of each agent kind.

use rand::Rng;
use trafficloop_core::agent::AgentKind;
use trafficloop_core::traffic::DriverDistributions;

/// The driver model's parameters for one agent.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DriverParams {
    /// Desired speed as a factor of the lane limit.
    pub desire: f64,
    /// IDM time headway T (s).
    pub headway: f64,
    /// IDM maximum acceleration a (m/s^2).
    pub accel: f64,
    /// IDM comfortable deceleration b (m/s^2).
    pub decel: f64,
    /// IDM minimum gap s0 (m).
    pub min_gap: f64,
    /// IDM exponent delta.
    pub delta: f64,
    /// MOBIL politeness.
    pub politeness: f64,
    /// MOBIL safe deceleration (m/s^2).
    pub safe_decel: f64,
    /// MOBIL threshold (m/s^2).
    pub threshold: f64,
    /// Lane-change duration (s).
    pub lc_duration: f64,
    /// Accepted time gap at unsignalised conflicts (s).
    pub gap: f64,
    /// Acceleration noise amplitude (SUMO-like sigma, 0..1).
    pub sigma: f64,
}

impl DriverParams {
    /// Samples a driver. Pedestrians and cyclists keep the scenario's
    /// headways and gaps but their own desired speeds ([`KindLimits`]).
    pub(crate) fn sample(d: &DriverDistributions, rng: &mut impl Rng) -> Self {
        Self {
            desire: d.desire_factor.sample(rng),
            headway: d.time_headway.sample(rng),
            accel: d.max_accel.sample(rng),
            decel: d.comfort_decel.sample(rng),
            min_gap: d.min_gap.sample(rng),
            delta: d.delta,
            politeness: d.politeness.sample(rng),
            safe_decel: d.safe_decel,
            threshold: d.lane_change_threshold.sample(rng),
            lc_duration: d.lane_change_duration.sample(rng),
            gap: d.gap_acceptance.sample(rng),
            sigma: d.sigma,
        }
    }
}

/// Physical limits of an agent kind.
#[derive(Debug, Clone, Copy)]
pub(crate) struct KindLimits {
    /// Distance between the axles (m), for the bicycle model.
    pub wheelbase: f64,
    /// Where the steering aims from, as a fraction of the wheelbase ahead of
    /// the rear axle (1 = front axle, 0.5 = the body's centre). A bus aims
    /// from a little behind its front axle, as a bus driver swings wide: the
    /// point at `t wb` on the lane puts the centre `R - sqrt(R^2 - (t^2 -
    /// 1/4) wb^2)` inside a curve of radius R. With t = 1 that was 1.8 m at
    /// a roundabout entry, off the road; t = 0.85 gives 1.1 m; t = 0.75 let
    /// the front swing into waiting traffic and gridlocked a four-way stop.
    pub track: f64,
    /// Largest steering angle (rad).
    pub max_steer: f64,
    /// Largest steering rate (rad/s).
    pub max_steer_rate: f64,
    /// Hardest possible braking (m/s^2, positive).
    pub max_brake: f64,
    /// Own top speed (m/s) regardless of the lane limit, before the desire factor.
    pub top_speed: f64,
    /// Largest comfortable lateral acceleration in curves (m/s^2).
    pub max_lateral: f64,
}

impl KindLimits {
    /// Limits of `kind` with footprint length `length`.
    pub(crate) fn of(kind: AgentKind, length: f64) -> Self {
        match kind {
            AgentKind::Vehicle => Self {
                wheelbase: 0.6 * length,
                track: 1.0,
                max_steer: 0.62,
                max_steer_rate: 1.0,
                max_brake: 8.0,
                top_speed: 60.0,
                max_lateral: 3.0,
            },
            AgentKind::Bus => Self {
                wheelbase: 0.55 * length,
                track: 0.85,
                max_steer: 0.75,
                max_steer_rate: 0.8,
                max_brake: 6.0,
                top_speed: 28.0,
                max_lateral: 2.0,
            },
            AgentKind::Motorcyclist => Self {
                wheelbase: 0.65 * length,
                track: 1.0,
                max_steer: 0.6,
                max_steer_rate: 1.2,
                max_brake: 8.0,
                top_speed: 60.0,
                max_lateral: 3.5,
            },
            AgentKind::Cyclist => Self {
                wheelbase: 0.6 * length,
                track: 1.0,
                max_steer: 0.7,
                max_steer_rate: 1.5,
                max_brake: 4.0,
                top_speed: 5.5,
                max_lateral: 2.0,
            },
            AgentKind::Pedestrian => Self {
                wheelbase: 0.0,
                track: 1.0,
                max_steer: 0.0,
                max_steer_rate: 0.0,
                max_brake: 3.0,
                top_speed: 1.4,
                max_lateral: 10.0,
            },
        }
    }
}
