//! Candidate paths (stay, or change to a neighbour lane, then follow the
//! route) and their constant-acceleration rollouts.

use super::PlannerConfig;
use trafficloop_core::agent::AgentState;
use trafficloop_core::geom::{P2, Polyline, V2};
use trafficloop_core::map::{LaneId, Map};

/// One lane choice: a path from the ego's position along the lane graph.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Lane the candidate drives on (the current one, or a neighbour).
    pub target_lane: LaneId,
    /// Whether it changes lanes.
    pub lane_change: bool,
    /// Centerline path from the ego's projection on `target_lane` onwards.
    pub path: Polyline,
    /// Offset of the ego from `path`'s start, blended out over `blend_m`.
    pub offset: V2,
    /// Distance over which the offset is blended out (m).
    pub blend_m: f64,
}

/// A candidate driven with one acceleration.
#[derive(Debug, Clone)]
pub struct Rollout {
    /// Pose (position, heading) at each rollout step.
    pub poses: Vec<(P2, f64)>,
    /// Distance travelled (m).
    pub distance: f64,
    /// Acceleration over the first step (after speed limits).
    pub first_accel: f64,
    /// How far the rollout passes a red stop line (m, 0 = it stops in time).
    pub stop_violation: f64,
}

impl Candidate {
    /// Drives the path with constant acceleration `a` from speed `v0`, the
    /// speed kept in `[0, v_max]`, stopping before `stop` (m along the path) if given.
    pub fn rollout(
        &self,
        v0: f64,
        a: f64,
        v_max: f64,
        steps: usize,
        dt: f64,
        stop: Option<f64>,
    ) -> Rollout {
        let mut poses = Vec::with_capacity(steps);
        let (mut s, mut v) = (0.0f64, v0);
        let mut first_accel = a;
        for k in 0..steps {
            let v_next = (v + a * dt).clamp(0.0, v_max.max(v0.min(v_max + 0.5)));
            if k == 0 {
                first_accel = (v_next - v) / dt;
            }
            s += 0.5 * (v + v_next) * dt;
            v = v_next;
            let (p, h) = self.path.at(s);
            let w = 1.0 - (s / self.blend_m).min(1.0);
            poses.push((p + self.offset * w, h));
        }
        let stop_violation = stop
            .map(|d| (s - (d - 1.0)).max(0.0) * f64::from(u8::from(v > 0.1 || s > d)))
            .unwrap_or(0.0);
        Rollout {
            poses,
            distance: s,
            first_accel,
            stop_violation,
        }
    }
}

/// The lane sequence ahead of `lane` along `route` (or the shortest route
/// to the route's last lane when `lane` is off it).
pub fn lanes_ahead(map: &Map, lane: LaneId, route: &[LaneId]) -> Option<Vec<LaneId>> {
    if let Some(i) = route.iter().position(|l| *l == lane) {
        return Some(route[i..].to_vec());
    }
    let last = *route.last()?;
    map.route(lane, last).ok()
}

/// A polyline along `lanes` from arc length `s0` on the first, at most `max_len` long.
fn path_along(map: &Map, lanes: &[LaneId], s0: f64, max_len: f64) -> Option<Polyline> {
    let mut pts: Vec<P2> = Vec::new();
    let mut len = 0.0;
    for (i, id) in lanes.iter().enumerate() {
        let lane = map.lane(*id);
        let start = if i == 0 { s0 } else { 0.0 };
        pts.push(lane.centerline.at(start).0);
        for (p, c) in lane
            .centerline
            .points()
            .iter()
            .zip(lane.centerline.cumulative())
        {
            if *c > start {
                pts.push(*p);
            }
        }
        len += lane.length() - start;
        if len >= max_len {
            break;
        }
    }
    // Extend straight ahead so rollouts never run off the end of the map.
    let n = pts.len();
    if n >= 2 {
        let dir = (pts[n - 1] - pts[n - 2])
            .try_normalize(1e-9)
            .unwrap_or(V2::x());
        pts.push(pts[n - 1] + dir * max_len);
    }
    Polyline::new(pts).ok()
}

/// Stay on the current lane, or change to a same-kind neighbour from which
/// the route's goal is still reachable.
pub fn candidate_paths(
    map: &Map,
    ego: &AgentState,
    route: &[LaneId],
    cfg: &PlannerConfig,
) -> Vec<Candidate> {
    let Some(current) = ego.lane.or_else(|| {
        map.best_lane_for(&ego.position, ego.heading, 10.0, &[])
            .map(|(l, _)| l)
    }) else {
        return Vec::new();
    };
    let max_len = ego.speed().max(15.0) * cfg.horizon_s * 1.5 + 20.0;
    let lane = map.lane(current);
    let mut options = vec![(current, false)];
    for n in [lane.left, lane.right].into_iter().flatten() {
        if map.lane(n).kind == lane.kind {
            options.push((n, true));
        }
    }
    let mut out = Vec::new();
    for (target, change) in options {
        let Some(lanes) = lanes_ahead(map, target, route) else {
            continue;
        };
        let s0 = map.lane(target).position_of(&ego.position).s;
        let Some(path) = path_along(map, &lanes, s0, max_len) else {
            continue;
        };
        let offset = ego.position - path.at(0.0).0;
        let blend_m = if change {
            (ego.speed() * cfg.lane_change_s).max(12.0)
        } else {
            (ego.speed() * 1.5).max(6.0)
        };
        out.push(Candidate {
            target_lane: target,
            lane_change: change,
            path,
            offset,
            blend_m,
        });
    }
    out
}
