//! Lane following: constant speed along every centerline branch reachable
//! from the agent's lane, one mode per branch, probabilities from how well
//! each branch's heading ahead agrees with the agent's motion.

mod motions;

pub use motions::{ROAD_BRAKING_MPS2, ROAD_SPEED_MARGIN};

use super::history::{Present, check_request, constant_velocity, present_state};
use crate::kalman::KalmanConfig;
use serde::{Deserialize, Serialize};
use trafficloop_core::geom::{unit, wrap_angle};
use trafficloop_core::map::LaneSequence;
use trafficloop_core::{
    AgentId, AgentKind, Forecast, ForecastError, ForecastRequest, Forecaster, LaneId, LaneKind,
    Map, P2, Polyline, V2,
};

/// Tuning of the lane-following baseline.
///
/// Defaults: an agent belongs to a lane whose centerline is within 3 m (a
/// lane's half width plus a typical in-lane offset) and within 60 degrees of
/// its heading; branch heading is compared 1 s ahead (at least 5 m, so slow
/// agents still see a junction's branches) with a von Mises concentration of
/// 10 (a branch 30 degrees off gets a quarter of the weight of a matching one);
/// the lateral offset from the centerline decays with a 1.5 s time constant
/// (a lane-keeping correction), slowed proportionally below 1 m/s so a
/// standing agent does not slide sideways.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LaneFollowConfig {
    /// Largest distance from agent to centerline for the agent to be on it (m).
    pub search_radius: f64,
    /// Largest heading difference between agent and lane (rad).
    pub max_heading_diff: f64,
    /// How far ahead the agent's heading is compared with a branch (s).
    pub lookahead_s: f64,
    /// Lower bound of the lookahead distance (m).
    pub min_lookahead_m: f64,
    /// Concentration of the heading-agreement weight `exp(kappa (cos d - 1))`.
    pub heading_concentration: f64,
    /// Time constant of the lateral offset's decay to the centerline (s).
    pub lateral_decay_s: f64,
}

impl Default for LaneFollowConfig {
    fn default() -> Self {
        Self {
            search_radius: 3.0,
            max_heading_diff: 60f64.to_radians(),
            lookahead_s: 1.0,
            min_lookahead_m: 5.0,
            heading_concentration: 10.0,
            lateral_decay_s: 1.5,
        }
    }
}

/// Lane kinds an agent of `kind` follows.
pub fn lane_kinds(kind: AgentKind) -> &'static [LaneKind] {
    match kind {
        AgentKind::Vehicle | AgentKind::Motorcyclist | AgentKind::Bus => {
            &[LaneKind::Vehicle, LaneKind::Bus]
        }
        AgentKind::Cyclist => &[LaneKind::Bike, LaneKind::Vehicle],
        AgentKind::Pedestrian => &[LaneKind::Sidewalk],
    }
}

/// The lane-following baseline (`lane-follow`). Agents with no lane that
/// fits (pedestrians off sidewalks, agents driving against the lane) get the
/// constant-velocity forecast.
#[derive(Debug, Clone, Default)]
pub struct LaneFollow {
    /// Smoother applied to the observed history.
    pub kalman: KalmanConfig,
    /// Most modes produced (the request may ask for fewer).
    pub modes: usize,
    /// Tuning.
    pub config: LaneFollowConfig,
}

/// A centerline path an agent may follow: a branch from the lane it is on.
#[derive(Debug, Clone)]
pub struct LanePath {
    /// The centerline from the agent's projection onto its lane onwards.
    pub path: Polyline,
    /// The agent's present offset from it (m, positive to the left).
    pub lateral: f64,
    /// The path's lanes in driving order, from the agent's onwards.
    pub stretches: Vec<Stretch>,
}

/// One lane of a [`LanePath`]: where along the path it begins and what
/// the road allows there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    /// How far along the path (m) the lane begins (0 for the agent's).
    pub start_s: f64,
    /// Its speed limit (m/s).
    pub speed_limit: f64,
    /// Inside a junction.
    pub is_intersection: bool,
}

impl LanePath {
    /// The speed limit of the path's last lane (m/s): the road it leads to.
    pub fn speed_limit(&self) -> f64 {
        self.stretches.last().map_or(0.0, |s| s.speed_limit)
    }

    /// How far along the path (m) it enters its first junction lane: the
    /// stop line of the agent's approach. `None` when the agent is in a
    /// junction already or the path enters none.
    pub fn junction_s(&self) -> Option<f64> {
        if self.stretches.first()?.is_intersection {
            return None;
        }
        self.stretches
            .iter()
            .find(|s| s.is_intersection)
            .map(|s| s.start_s)
    }
}

/// One candidate branch: the path along it and its unnormalised weight.
struct Branch<'a> {
    lane: &'a LanePath,
    weight: f64,
}

impl LaneFollowConfig {
    /// How far ahead (m) the agent's heading is compared with a branch.
    fn lookahead_m(&self, now: &Present) -> f64 {
        (now.speed * self.lookahead_s).max(self.min_lookahead_m)
    }

    /// The lane the agent is on: the one that best explains its position
    /// and heading, if it is within `max_heading_diff` of it.
    fn best_lane(
        &self,
        map: &Map,
        now: &Present,
    ) -> Option<(LaneId, trafficloop_core::map::LanePosition)> {
        let kinds = lane_kinds(now.kind);
        map.best_lane_for(&now.position, now.heading, self.search_radius, kinds)
            .filter(|(_, pos)| wrap_angle(pos.heading - now.heading).abs() <= self.max_heading_diff)
    }

    /// Lanes the agent may be on: the best lane, plus lanes diverging from
    /// the same predecessor that the agent is also inside (the start of a
    /// junction, where turn lanes overlap).
    fn start_lanes(
        &self,
        map: &Map,
        now: &Present,
    ) -> Vec<(LaneId, trafficloop_core::map::LanePosition)> {
        let kinds = lane_kinds(now.kind);
        let fits = |heading: f64| wrap_angle(heading - now.heading).abs() <= self.max_heading_diff;
        let Some((best, pos)) = self.best_lane(map, now) else {
            return Vec::new();
        };
        let preds = &map.lane(best).predecessors;
        let mut out = vec![(best, pos)];
        for (id, p) in map.lanes_within(&now.position, self.search_radius) {
            let lane = map.lane(id);
            let sibling = id != best && lane.predecessors.iter().any(|q| preds.contains(q));
            if sibling
                && kinds.contains(&lane.kind)
                && p.distance <= lane.width / 2.0
                && fits(p.heading)
            {
                out.push((id, p));
            }
        }
        out
    }

    /// Every centerline path reachable from the lanes the agent is on, each
    /// at least `reach` metres long (or to a dead end), in the lane graph's
    /// order; empty when no lane fits the agent.
    pub fn lane_paths(&self, map: &Map, now: &Present, reach: f64) -> Vec<LanePath> {
        let reach = reach.max(self.lookahead_m(now));
        self.start_lanes(map, now)
            .into_iter()
            .flat_map(|(start, pos)| paths_from(map, start, pos, reach))
            .collect()
    }

    /// Every centerline path reachable from the same-direction neighbours
    /// (left, then right) of the lane the agent is on, as
    /// [`LaneFollowConfig::lane_paths`] gives them: the branches of a lane
    /// change, each with the agent's offset from the neighbour. With
    /// `min_drift` above 0, only the neighbours the agent moves towards,
    /// across its lane, at least that fast (m/s).
    pub fn neighbour_paths(
        &self,
        map: &Map,
        now: &Present,
        reach: f64,
        min_drift: f64,
    ) -> Vec<LanePath> {
        let reach = reach.max(self.lookahead_m(now));
        let Some((lane, pos)) = self.best_lane(map, now) else {
            return Vec::new();
        };
        let drift = now
            .velocity
            .dot(&V2::new(-pos.heading.sin(), pos.heading.cos()));
        let lane = map.lane(lane);
        [(lane.left, drift), (lane.right, -drift)]
            .into_iter()
            .filter(|(_, towards)| min_drift <= 0.0 || *towards >= min_drift)
            .filter_map(|(side, _)| side)
            .filter(|side| map.lane(*side).kind == lane.kind)
            .flat_map(|side| {
                let pos = map.lane(side).position_of(&now.position);
                paths_from(map, side, pos, reach)
            })
            .collect()
    }

    /// Rate (1/s) at which the lateral offset decays: `1 / lateral_decay_s`,
    /// slowed proportionally below 1 m/s so a standing agent does not slide.
    pub fn lateral_decay_rate(&self, speed: f64) -> f64 {
        speed.min(1.0) / self.lateral_decay_s
    }
}

impl LaneFollow {
    /// A lane-following forecaster producing up to `modes` modes.
    pub fn new(kalman: KalmanConfig, modes: usize) -> Self {
        Self {
            kalman,
            modes,
            config: LaneFollowConfig::default(),
        }
    }

    /// `paths` weighed by how well each one's heading ahead agrees with
    /// the agent's motion.
    fn branches<'a>(
        &self,
        now: &Present,
        paths: impl IntoIterator<Item = &'a LanePath>,
    ) -> Vec<Branch<'a>> {
        let cfg = &self.config;
        let lookahead = cfg.lookahead_m(now);
        let turn = (now.yaw_rate() * cfg.lookahead_s)
            .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        let expected = now.heading + turn;
        paths
            .into_iter()
            .map(|lane| {
                let (_, ahead) = lane.path.at(lookahead);
                let weight =
                    (cfg.heading_concentration * (wrap_angle(ahead - expected).cos() - 1.0)).exp();
                Branch { lane, weight }
            })
            .collect()
    }

    /// The lateral offset `lateral` decayed over `time` s, keeping lane.
    fn keeping_lane(&self, now: &Present) -> impl Fn(f64, f64) -> f64 {
        let decay_rate = self.config.lateral_decay_rate(now.speed);
        move |lateral, time| lateral * (-time * decay_rate).exp()
    }

    /// The forecast of the agent whose smoothed present state is `now` on
    /// `map`: at most `k` modes of `horizon` steps `dt` apart (constant
    /// velocity when no lane fits it). DF-RNN's lane completion
    /// (`crate::lane_completion`) and mode ranking (`crate::mode_ranking`)
    /// take their modes from here.
    pub fn forecast_at(
        &self,
        map: &Map,
        dt: f64,
        horizon: usize,
        k: usize,
        now: Present,
    ) -> Forecast {
        let paths = self.constant_speed_paths(map, dt, horizon, &now);
        self.forecast_on(&paths, dt, horizon, k, now)
    }

    /// The lane paths [`LaneFollow::forecast_at`] follows: as far as the
    /// agent drives in `horizon` steps `dt` apart at its present speed.
    pub fn constant_speed_paths(
        &self,
        map: &Map,
        dt: f64,
        horizon: usize,
        now: &Present,
    ) -> Vec<LanePath> {
        let reach = constant_speed_reach(now, dt, horizon);
        self.config.lane_paths(map, now, reach)
    }

    /// [`LaneFollow::forecast_at`] along `paths`, the agent's
    /// [`LaneFollow::constant_speed_paths`] (searched once for the lane
    /// completion's pool too).
    pub fn forecast_on(
        &self,
        paths: &[LanePath],
        dt: f64,
        horizon: usize,
        k: usize,
        now: Present,
    ) -> Forecast {
        let shift = self.keeping_lane(&now);
        modes_along(now.id, k, self.branches(&now, paths), |lane| {
            at_steps(dt, horizon, |time| {
                (now.speed * time, shift(lane.lateral, time))
            })
        })
        .unwrap_or_else(|| constant_velocity_forecast(&now, dt, horizon))
    }
}

/// How far (m) the agent's branches reach at its present speed over
/// `horizon` steps `dt` apart, with a metre to spare.
fn constant_speed_reach(now: &Present, dt: f64, horizon: usize) -> f64 {
    now.speed * horizon as f64 * dt + 1.0
}

/// The constant-velocity forecast of an agent no lane fits.
fn constant_velocity_forecast(now: &Present, dt: f64, horizon: usize) -> Forecast {
    Forecast::single(
        now.id,
        constant_velocity(now.position, now.velocity, dt, horizon),
    )
}

/// `at(t)` at each of `horizon` steps `dt` apart.
fn at_steps(dt: f64, horizon: usize, at: impl Fn(f64) -> (f64, f64)) -> Vec<(f64, f64)> {
    (1..=horizon).map(|t| at(t as f64 * dt)).collect()
}

/// One mode per branch (the `k` likeliest), `motion(branch)` giving how
/// far along it and how far to its left the agent is at each step; `None`
/// without branches.
fn modes_along(
    agent: AgentId,
    k: usize,
    mut branches: Vec<Branch<'_>>,
    motion: impl Fn(&LanePath) -> Vec<(f64, f64)>,
) -> Option<Forecast> {
    if branches.is_empty() {
        return None;
    }
    // Stable sort: equal weights keep the lane graph's order.
    branches.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    branches.truncate(k);
    let total: f64 = branches.iter().map(|b| b.weight).sum();
    let n = branches.len() as f64;
    let probabilities = branches
        .iter()
        .map(|b| {
            if total > 0.0 {
                b.weight / total
            } else {
                1.0 / n
            }
        })
        .collect();
    let modes = branches
        .iter()
        .map(|b| {
            motion(b.lane)
                .into_iter()
                .map(|(s, lateral)| along(&b.lane.path, s, lateral))
                .collect()
        })
        .collect();
    Some(Forecast {
        agent,
        modes,
        probabilities,
        std_devs: None,
    })
}

/// The paths of every lane sequence reachable from `pos` on `start`, at
/// least `reach` m long (or to a dead end).
fn paths_from(
    map: &Map,
    start: LaneId,
    pos: trafficloop_core::map::LanePosition,
    reach: f64,
) -> impl Iterator<Item = LanePath> + '_ {
    map.reachable_sequences(start, pos.s, reach)
        .into_iter()
        .map(move |seq| LanePath {
            path: sequence_path(map, &seq),
            lateral: pos.lateral,
            stretches: stretches(map, &seq),
        })
}

/// The lanes of `seq`, each with where along it (m) the lane begins.
fn stretches(map: &Map, seq: &LaneSequence) -> Vec<Stretch> {
    let mut start_s = 0.0;
    seq.lanes
        .iter()
        .enumerate()
        .map(|(k, id)| {
            let lane = map.lane(*id);
            let stretch = Stretch {
                start_s,
                speed_limit: lane.speed_limit,
                is_intersection: lane.is_intersection,
            };
            let skipped = if k == 0 {
                seq.start_s.clamp(0.0, lane.length())
            } else {
                0.0
            };
            start_s += lane.length() - skipped;
            stretch
        })
        .collect()
}

/// The centerline of a lane sequence from its start position onwards.
fn sequence_path(map: &Map, seq: &LaneSequence) -> Polyline {
    let first = &map.lane(seq.lanes[0]).centerline;
    let (start, start_heading) = first.at(seq.start_s);
    let mut points = vec![start];
    points.extend(
        first
            .points()
            .iter()
            .zip(first.cumulative())
            .filter(|(_, c)| **c > seq.start_s)
            .map(|(p, _)| *p),
    );
    for id in &seq.lanes[1..] {
        points.extend_from_slice(map.lane(*id).centerline.points());
    }
    // At the very end of a dead-end lane only one point is left: continue straight.
    let fallback = vec![start, start + unit(start_heading)];
    Polyline::new(points)
        .or_else(|_| Polyline::new(fallback))
        .expect("two distinct finite points")
}

/// The point `s` metres along `path` (straight on past its end), shifted
/// `lateral` metres to the left of it.
pub fn along(path: &Polyline, s: f64, lateral: f64) -> P2 {
    let len = path.length();
    let (mut point, heading) = path.at(s);
    if s > len {
        point += unit(heading) * (s - len);
    }
    point + V2::new(-heading.sin(), heading.cos()) * lateral
}

impl Forecaster for LaneFollow {
    fn name(&self) -> &str {
        "lane-follow"
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        check_request(request)?;
        let k = request.modes.min(self.modes.max(1));
        let scene = request.scene;
        request
            .targets
            .iter()
            .map(|&id| {
                let now = present_state(scene, id, &self.kalman)?;
                Ok(self.forecast_at(&scene.map, scene.dt, request.horizon, k, now))
            })
            .collect()
    }
}
