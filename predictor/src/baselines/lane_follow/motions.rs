//! The lane-following branches driven otherwise than at constant speed, or
//! onto a neighbour lane: the modes DF-RNN's lane completion
//! (`crate::lane_completion`) adds to `lane-follow`'s in its pool.

use super::{
    LaneFollow, LanePath, Stretch, at_steps, constant_speed_reach, constant_velocity_forecast,
    modes_along,
};
use crate::baselines::history::Present;
use trafficloop_core::{Forecast, Map};

impl LaneFollow {
    /// [`LaneFollow::forecast_at`] with the agent's speed changing at
    /// `accel` m/s² along each branch: speeding up until it drives at the
    /// speed limit of the branch's last lane, or slowing down until it
    /// stands (a driver out of a turn or off a stop line, one braking for a
    /// light). The lane completion's pool takes these too when asked
    /// (`LaneCompletionConfig::max_acceleration_mps2`,
    /// `max_deceleration_mps2`).
    pub fn accelerating_at(
        &self,
        map: &Map,
        dt: f64,
        horizon: usize,
        k: usize,
        now: Present,
        accel: f64,
    ) -> Forecast {
        let span = horizon as f64 * dt;
        let reach = now.speed * span + 0.5 * accel.max(0.0) * span * span + 1.0;
        let shift = self.keeping_lane(&now);
        let paths = self.config.lane_paths(map, &now, reach);
        modes_along(now.id, k, self.branches(&now, &paths), |lane| {
            let top = lane.speed_limit().max(now.speed);
            at_steps(dt, horizon, |time| {
                (
                    speeding_up(now.speed, top, accel, time),
                    shift(lane.lateral, time),
                )
            })
        })
        .unwrap_or_else(|| constant_velocity_forecast(&now, dt, horizon))
    }

    /// The agent driving each branch at the road's speed: keeping to each
    /// lane's speed limit times the share of its own lane's limit it drives
    /// at now (at most [`ROAD_SPEED_MARGIN`]), speeding up at `accel` m/s²
    /// and braking at [`ROAD_BRAKING_MPS2`] in time for a lower limit
    /// ahead: a driver slowing for a turn and speeding up out of it. On a
    /// path whose lanes share one limit it is constant speed. At most `k`
    /// modes; constant velocity when no lane fits.
    pub fn road_speed_at(
        &self,
        map: &Map,
        dt: f64,
        horizon: usize,
        k: usize,
        now: Present,
        accel: f64,
    ) -> Forecast {
        let span = horizon as f64 * dt;
        let reach = now.speed * span + 0.5 * accel * span * span + 1.0;
        let shift = self.keeping_lane(&now);
        let paths = self.config.lane_paths(map, &now, reach);
        modes_along(now.id, k, self.branches(&now, &paths), |lane| {
            let travel = road_travel(&lane.stretches, now.speed, accel, dt, horizon);
            (1..)
                .zip(travel)
                .map(|(t, s)| (s, shift(lane.lateral, t as f64 * dt)))
                .collect()
        })
        .unwrap_or_else(|| constant_velocity_forecast(&now, dt, horizon))
    }

    /// The agent changing to a neighbour lane at constant speed, its
    /// offset from the neighbour's centerline closing over `duration` s
    /// (smoothly, as a driver steers over and straightens out): at most `k`
    /// modes, one per branch of the neighbours (with `min_drift` above 0,
    /// of those it moves towards at least that fast, m/s); `None` when the
    /// agent's lane has no such neighbour of its kind.
    #[allow(clippy::too_many_arguments)]
    pub fn changing_lanes_at(
        &self,
        map: &Map,
        dt: f64,
        horizon: usize,
        k: usize,
        now: Present,
        duration: f64,
        min_drift: f64,
    ) -> Option<Forecast> {
        let reach = constant_speed_reach(&now, dt, horizon);
        let paths = self.config.neighbour_paths(map, &now, reach, min_drift);
        modes_along(now.id, k, self.branches(&now, &paths), |lane| {
            at_steps(dt, horizon, |time| {
                let u = (time / duration).min(1.0);
                (
                    now.speed * time,
                    lane.lateral * (1.0 - u * u * (3.0 - 2.0 * u)),
                )
            })
        })
    }

    /// The agent braking to stand `gap` m before the stop line of the
    /// junction its lane leads into, on each of `paths` (the agent's
    /// [`LaneFollow::constant_speed_paths`]) that enters one and needs at
    /// most `max_decel` m/s² to stop there (a driver at a red light or
    /// giving way): at most `k` modes; `None` when no path qualifies.
    #[allow(clippy::too_many_arguments)]
    pub fn stopping_at_junction(
        &self,
        paths: &[LanePath],
        dt: f64,
        horizon: usize,
        k: usize,
        now: Present,
        max_decel: f64,
        gap: f64,
    ) -> Option<Forecast> {
        let stop = |lane: &LanePath| {
            let room = lane.junction_s()? - gap;
            let decel = now.speed * now.speed / (2.0 * room);
            (room > 0.0 && decel <= max_decel).then_some(decel)
        };
        let stopping = paths.iter().filter(|p| stop(p).is_some());
        let shift = self.keeping_lane(&now);
        modes_along(now.id, k, self.branches(&now, stopping), |lane| {
            let decel = stop(lane).unwrap_or(0.0);
            at_steps(dt, horizon, |time| {
                (
                    speeding_up(now.speed, now.speed, -decel, time),
                    shift(lane.lateral, time),
                )
            })
        })
    }
}

/// How hard (m/s²) a driver at the road's speed brakes for a lower limit
/// ahead ([`LaneFollow::road_speed_at`]): a comfortable deceleration.
pub const ROAD_BRAKING_MPS2: f64 = 3.0;

/// The largest share of each limit a driver at the road's speed keeps
/// ([`LaneFollow::road_speed_at`]): SUMO's drivers' speed factors reach
/// about 1.2.
pub const ROAD_SPEED_MARGIN: f64 = 1.2;

/// Distance (m) along `stretches` at each of `horizon` steps `dt` apart
/// of a driver starting at `speed` who keeps to each stretch's limit times
/// its present share of the first one's (at most [`ROAD_SPEED_MARGIN`]),
/// speeding up at `accel` and braking at [`ROAD_BRAKING_MPS2`] in time
/// for a lower one ahead.
fn road_travel(stretches: &[Stretch], speed: f64, accel: f64, dt: f64, horizon: usize) -> Vec<f64> {
    let first = stretches.first().map_or(speed, |s| s.speed_limit);
    let margin = if first > 0.0 {
        (speed / first).min(ROAD_SPEED_MARGIN)
    } else {
        1.0
    };
    let braking = ROAD_BRAKING_MPS2;
    let (mut s, mut v) = (0.0, speed);
    (0..horizon)
        .map(|_| {
            let here = stretches
                .iter()
                .rposition(|st| st.start_s <= s)
                .unwrap_or(0);
            let target = stretches.get(here).map_or(v, |st| margin * st.speed_limit);
            let allowed = stretches[(here + 1).min(stretches.len())..]
                .iter()
                .map(|st| {
                    ((margin * st.speed_limit).powi(2) + 2.0 * braking * (st.start_s - s)).sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            let next = if v < target {
                (v + accel * dt).min(target)
            } else {
                target
            };
            let next = next.min(allowed).max(v - braking * dt).max(0.0);
            s += 0.5 * (v + next) * dt;
            v = next;
            s
        })
        .collect()
}

/// Distance (m) covered in `time` s from `speed` at `accel` m/s²: speeding
/// up until `top` (m/s), then at `top`; slowing down until it stands.
fn speeding_up(speed: f64, top: f64, accel: f64, time: f64) -> f64 {
    if accel < 0.0 {
        let ramp = (speed / -accel).min(time);
        return speed * ramp + 0.5 * accel * ramp * ramp;
    }
    if accel == 0.0 || speed >= top {
        return speed * time;
    }
    let ramp = ((top - speed) / accel).min(time);
    speed * ramp + 0.5 * accel * ramp * ramp + top * (time - ramp)
}
