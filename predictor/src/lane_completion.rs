//! Lane completion: a forecast's least likely modes give way to the lane
//! branches it left out. A learned predictor's modes crowd where its
//! training data went; the lane graph knows every branch an agent can take
//! from where it is, and constant speed along a branch is a good guess
//! that the network often does not make (a right turn at a SUMO junction
//! taken faster than any in our rapier corpus, a car that keeps its speed
//! where most slowed down). Each of `lane-follow`'s modes for the agent, in
//! its order of likelihood, is taken in if its end is more than
//! [`LaneCompletionConfig::min_separation_m`] from the end of every mode
//! kept and every mode taken in before it, until
//! [`LaneCompletionConfig::modes`] are in. Each replaces one of the least
//! likely modes and keeps its spread; those modes' probability is split
//! among the newcomers by `lane-follow`'s weights. The most likely mode is
//! never replaced.
//!
//! With [`LaneCompletionConfig::max_acceleration_mps2`] above 0, an agent
//! that is speeding up has each branch twice in that order, at constant
//! speed and then keeping its present acceleration (at most that) until it
//! drives at the speed limit of the road the branch leads to: a driver out
//! of a turn or off a stop line, whom constant speed leaves behind and a
//! network trained on slower traffic too. With
//! [`LaneCompletionConfig::max_deceleration_mps2`] above 0, likewise an
//! agent slowing down keeps its deceleration until it stands: a driver
//! braking for a light or a queue. With
//! [`LaneCompletionConfig::road_speed_mps2`] above 0, each branch also
//! comes at the road's speed (speeding up to each lane's limit, braking in
//! time for a lower one ahead: a turn). Last, when asked for, come the
//! agent braking to stand before the junction its lane leads into
//! ([`LaneCompletionConfig::stop_deceleration_mps2`]) and changing to a
//! neighbour lane ([`LaneCompletionConfig::lane_change_s`]).
//!
//! DF-RNN turns it on with `model.lane_completion`, a Python predictor with
//! its class attribute `lane_completion` (`(modes, min_separation_m)`,
//! optionally with `max_acceleration_mps2`, `max_deceleration_mps2`,
//! `lane_change_s`, `stop_deceleration_mps2` and `road_speed_mps2` after
//! them, and `lane_change_drift_mps` last); it runs after the lane projection (`crate::lane_projection`), on
//! the projected modes, both through [`crate::refinement::Refinements`].

use crate::baselines::history::Present;
use crate::baselines::{LaneFollow, LanePath};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use trafficloop_core::{Forecast, Map, P2, V2};

/// Settings of the lane completion (off by default: a checkpoint turns it on).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LaneCompletionConfig {
    /// Complete the forecasts (ours: off).
    pub enabled: bool,
    /// Most modes replaced per forecast (ours: 2 of 6, chosen on the
    /// validation splits, models/README.md "Lane completion").
    pub modes: usize,
    /// A branch's end must be farther than this (m) from every kept mode's
    /// end to be taken in (ours: 1 m, chosen with `modes`).
    pub min_separation_m: f64,
    /// When above 0, an agent speeding up also has each branch at its
    /// present acceleration along its heading, at most this (m/s²), until
    /// the speed limit of the road it leads to, right after the branch at
    /// constant speed ([`LaneFollow::accelerating_at`]; default 0, off;
    /// ours: models/README.md "Speeding-up branches").
    pub max_acceleration_mps2: f64,
    /// When above 0, an agent slowing down also has each branch at its
    /// present deceleration, at most this (m/s²), until it stands, right
    /// after the branch at constant speed (default 0, off; ours:
    /// models/README.md "Speeding-up branches").
    pub max_deceleration_mps2: f64,
    /// When above 0, the pool also has the agent changing to each
    /// neighbour lane of its kind at constant speed, the change taking
    /// this long (s), after every branch of its own lane
    /// ([`LaneFollow::changing_lanes_at`]; default 0, off).
    pub lane_change_s: f64,
    /// When above 0, the lane change is offered only onto a neighbour the
    /// agent moves towards, across its lane, at least this fast (m/s): a
    /// driver who has begun to steer over (default 0: onto every
    /// neighbour).
    pub lane_change_drift_mps: f64,
    /// When above 0, the pool also has the agent braking to stand before
    /// the stop line of the junction its lane leads into, when that takes
    /// at most this deceleration (m/s²), after the branches of its own
    /// lane ([`LaneFollow::stopping_at_junction`]; default 0, off).
    pub stop_deceleration_mps2: f64,
    /// When above 0, each branch in the pool also comes driven at the
    /// road's speed, speeding up at this (m/s²) to each lane's limit and
    /// braking in time for a lower one, right after its speed-changing twin
    /// ([`LaneFollow::road_speed_at`]; default 0, off).
    pub road_speed_mps2: f64,
}

impl LaneCompletionConfig {
    /// The largest `min_separation_m` a checkpoint may ask for (m): beyond
    /// it no branch within a 3 s horizon would ever be taken in.
    pub const MAX_SEPARATION_M: f64 = 100.0;
    /// The largest `max_acceleration_mps2` or `max_deceleration_mps2` a
    /// checkpoint may ask for (m/s²): a sports car's, an emergency stop's.
    pub const MAX_ACCELERATION: f64 = 10.0;
    /// The longest `lane_change_s` a checkpoint may ask for (s): a lane
    /// change slower than this is a drift, not a manoeuvre.
    pub const MAX_LANE_CHANGE_S: f64 = 20.0;
    /// The largest `lane_change_drift_mps` a checkpoint may ask for (m/s):
    /// no lane change moves across faster.
    pub const MAX_DRIFT_MPS: f64 = 5.0;
    /// How far before the stop line (m) the centre of a car stopping at a
    /// junction stands: half a car's length plus the gap left to the line.
    pub const STOP_GAP_M: f64 = 3.0;
}

impl Default for LaneCompletionConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            modes: 2,
            min_separation_m: 1.0,
            max_acceleration_mps2: 0.0,
            max_deceleration_mps2: 0.0,
            lane_change_s: 0.0,
            lane_change_drift_mps: 0.0,
            stop_deceleration_mps2: 0.0,
            road_speed_mps2: 0.0,
        }
    }
}

impl LaneCompletionConfig {
    /// The modes the completion draws from for the agent whose present state
    /// is `now`, in the order they are taken in: `lanes`, `lane-follow`'s
    /// constant-speed forecast of it, each branch followed (when the agent
    /// speeds up and `max_acceleration_mps2` is above 0, or slows down and
    /// `max_deceleration_mps2` is) by the same branch keeping the agent's
    /// acceleration, then (with `road_speed_mps2` above 0) by the same
    /// branch at the road's speed, each weighed as its branch is; then, when
    /// asked for, the agent stopping at the junction ahead and changing
    /// lanes (onto the neighbours it drifts towards, with
    /// `lane_change_drift_mps` above 0). `paths` are the lane paths `lanes`
    /// follows ([`LaneFollow::constant_speed_paths`]).
    pub fn pool<'a>(
        &self,
        map: &Map,
        now: &Present,
        dt: f64,
        lanes: &'a Forecast,
        paths: &[LanePath],
    ) -> Cow<'a, Forecast> {
        if !self.enabled {
            return Cow::Borrowed(lanes);
        }
        let (horizon, k) = (lanes.horizon(), lanes.num_modes());
        let follow = LaneFollow::default();
        let mut extra = Vec::new();
        if self.stop_deceleration_mps2 > 0.0 {
            let (decel, gap) = (self.stop_deceleration_mps2, Self::STOP_GAP_M);
            extra.extend(follow.stopping_at_junction(paths, dt, horizon, k, *now, decel, gap));
        }
        if self.lane_change_s > 0.0 {
            let (duration, drift) = (self.lane_change_s, self.lane_change_drift_mps);
            extra.extend(follow.changing_lanes_at(map, dt, horizon, k, *now, duration, drift));
        }
        let mut pool = match self.speed_changing(map, now, dt, lanes) {
            Some(pool) => pool,
            None if extra.is_empty() => return Cow::Borrowed(lanes),
            None => lanes.clone(),
        };
        for f in &extra {
            pool.modes.extend_from_slice(&f.modes);
            pool.probabilities.extend_from_slice(&f.probabilities);
        }
        Cow::Owned(pool)
    }

    /// `lanes` with each branch followed by its twin keeping the agent's
    /// acceleration along its heading (capped; none when that is 0), then
    /// by its twin at the road's speed (when asked for); `None` when there
    /// are no twins.
    fn speed_changing(
        &self,
        map: &Map,
        now: &Present,
        dt: f64,
        lanes: &Forecast,
    ) -> Option<Forecast> {
        let ahead = V2::new(now.heading.cos(), now.heading.sin());
        let accel = now
            .acceleration
            .dot(&ahead)
            .clamp(-self.max_deceleration_mps2, self.max_acceleration_mps2);
        let (horizon, k) = (lanes.horizon(), lanes.num_modes());
        let follow = LaneFollow::default();
        let mut twins = Vec::new();
        if accel != 0.0 {
            twins.push(follow.accelerating_at(map, dt, horizon, k, *now, accel));
        }
        if self.road_speed_mps2 > 0.0 {
            twins.push(follow.road_speed_at(map, dt, horizon, k, *now, self.road_speed_mps2));
        }
        if twins.is_empty() {
            return None;
        }
        let branches = twins.iter().map(Forecast::num_modes).fold(k, usize::max);
        let mut pool = Forecast {
            agent: lanes.agent,
            modes: Vec::with_capacity((1 + twins.len()) * branches),
            probabilities: Vec::with_capacity((1 + twins.len()) * branches),
            std_devs: None,
        };
        for branch in 0..branches {
            for f in std::iter::once(lanes).chain(&twins) {
                if let Some(mode) = f.modes.get(branch) {
                    pool.modes.push(mode.clone());
                    pool.probabilities.push(f.probabilities[branch]);
                }
            }
        }
        Some(pool)
    }

    /// Completes `forecast` with `lanes`, `lane-follow`'s forecast of the
    /// same agent over the same horizon
    /// ([`LaneFollow::forecast_at`](crate::baselines::LaneFollow::forecast_at)).
    pub fn complete(&self, lanes: &Forecast, forecast: &mut Forecast) {
        let n = forecast.modes.len();
        let replaceable = self.modes.min(n.saturating_sub(1));
        if !self.enabled || replaceable == 0 {
            return;
        }
        let order = forecast.most_likely_order();
        let mut ends: Vec<P2> = order[..n - replaceable]
            .iter()
            .map(|&k| end(&forecast.modes[k]))
            .collect();
        let mut taken = Vec::with_capacity(replaceable);
        for (k, mode) in lanes.modes.iter().enumerate() {
            if taken.len() == replaceable {
                break;
            }
            let e = end(mode);
            if ends.iter().all(|p| (p - e).norm() > self.min_separation_m) {
                ends.push(e);
                taken.push(k);
            }
        }
        replace(forecast, &order[n - taken.len()..], lanes, &taken);
    }
}

/// A mode's last point.
pub(crate) fn end(mode: &[P2]) -> P2 {
    *mode.last().expect("a forecast mode has at least one point")
}

/// Puts `lanes`' modes `taken` in the slots `slots` of `forecast`, giving
/// them the slots' probability split by `lanes`' weights, and orders the
/// modes most likely first.
fn replace(forecast: &mut Forecast, slots: &[usize], lanes: &Forecast, taken: &[usize]) {
    if taken.is_empty() {
        return;
    }
    let mass: f64 = slots.iter().map(|&s| forecast.probabilities[s]).sum();
    let weight: f64 = taken.iter().map(|&k| lanes.probabilities[k]).sum();
    for (&slot, &k) in slots.iter().zip(taken) {
        forecast.modes[slot] = lanes.modes[k].clone();
        forecast.probabilities[slot] = if weight > 0.0 {
            mass * lanes.probabilities[k] / weight
        } else {
            mass / taken.len() as f64
        };
    }
    forecast.sort_most_likely_first();
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::map::LaneSpec;
    use trafficloop_core::{AgentId, AgentKind, LaneId, MapSpec, V2};

    const DT: f64 = 0.1;
    const STEPS: usize = 30;

    /// Lane 0 east from (0, 0) to (50, 0); lane 1 straight on to (120, 0);
    /// lane 2 a right turn (a quarter circle of 10 m radius) then south.
    fn right_turn() -> Map {
        let lane = |points: Vec<P2>, successors: Vec<u32>, predecessors: Vec<u32>| LaneSpec {
            successors: successors.into_iter().map(LaneId).collect(),
            predecessors: predecessors.into_iter().map(LaneId).collect(),
            ..LaneSpec::vehicle(points)
        };
        let mut turn: Vec<P2> = (0..=12)
            .map(|i| {
                let a = std::f64::consts::FRAC_PI_2 * i as f64 / 12.0;
                P2::new(50.0 + 10.0 * a.sin(), -10.0 + 10.0 * a.cos())
            })
            .collect();
        turn.push(P2::new(60.0, -80.0));
        Map::build(MapSpec {
            name: "right turn".into(),
            lanes: vec![
                lane(
                    vec![P2::new(0.0, 0.0), P2::new(50.0, 0.0)],
                    vec![1, 2],
                    vec![],
                ),
                lane(
                    vec![P2::new(50.0, 0.0), P2::new(120.0, 0.0)],
                    vec![],
                    vec![0],
                ),
                lane(turn, vec![], vec![0]),
            ],
            ..MapSpec::default()
        })
        .unwrap()
    }

    /// A car at (40, 0) going east at 10 m/s.
    fn car() -> Present {
        Present {
            id: AgentId(7),
            kind: AgentKind::Vehicle,
            position: P2::new(40.0, 0.0),
            velocity: V2::new(10.0, 0.0),
            acceleration: V2::zeros(),
            heading: 0.0,
            speed: 10.0,
        }
    }

    /// Six modes straight east ending at x = `ends`, mode k with a spread of k m.
    fn straight_on(ends: [f64; 6], probabilities: Vec<f64>) -> Forecast {
        let mode = |x: f64| {
            (1..=STEPS)
                .map(|t| P2::new(40.0 + (x - 40.0) * t as f64 / STEPS as f64, 0.0))
                .collect()
        };
        Forecast {
            agent: AgentId(7),
            modes: ends.iter().map(|&x| mode(x)).collect(),
            probabilities,
            std_devs: Some((0..6).map(|k| vec![(k as f64, k as f64); STEPS]).collect()),
        }
    }

    /// The agent's constant-speed lane paths, as the pool is given them.
    fn paths_of(map: &Map, now: &Present) -> Vec<LanePath> {
        LaneFollow::default().constant_speed_paths(map, DT, STEPS, now)
    }

    /// `config`'s pool for `now` with `lanes`, given `now`'s lane paths.
    fn pooled(
        config: &LaneCompletionConfig,
        map: &Map,
        now: &Present,
        lanes: &Forecast,
    ) -> Forecast {
        config
            .pool(map, now, DT, lanes, &paths_of(map, now))
            .into_owned()
    }

    fn lane_follow(map: &Map) -> Forecast {
        LaneFollow::default().forecast_at(map, DT, STEPS, 6, car())
    }

    fn on() -> LaneCompletionConfig {
        LaneCompletionConfig {
            enabled: true,
            ..Default::default()
        }
    }

    #[test]
    fn the_turn_the_modes_left_out_replaces_the_least_likely_mode() {
        let map = right_turn();
        let lanes = lane_follow(&map);
        let turn = lanes
            .modes
            .iter()
            .find(|m| m[STEPS - 1].y < -5.0)
            .expect("a turning branch");
        let ahead = lanes
            .modes
            .iter()
            .find(|m| m[STEPS - 1].y.abs() < 0.1)
            .expect("a straight one");
        assert!((ahead[STEPS - 1].x - 70.0).abs() < 0.5, "30 m on at 10 m/s");
        // The network's modes all go straight on; one ends 0.5 m from
        // lane-follow's straight mode, so only the turn is taken in.
        let p = vec![0.3, 0.1, 0.2, 0.1, 0.2, 0.1];
        let mut f = straight_on([62.0, 58.0, 70.5, 54.0, 66.0, 74.0], p);
        let before = f.clone();
        on().complete(&lanes, &mut f);
        assert_eq!(f.modes.len(), 6);
        assert!((f.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(
            f.probabilities.windows(2).all(|w| w[0] >= w[1]),
            "{:?}",
            f.probabilities
        );
        // The least likely mode (the last of the three at 0.1) gave way, with its
        // probability and spread; the other five are kept, most likely first.
        let taken: Vec<_> = f
            .modes
            .iter()
            .filter(|m| !before.modes.contains(m))
            .collect();
        assert_eq!(taken, vec![turn]);
        assert!(!f.modes.contains(&before.modes[5]));
        for k in [0, 2, 4, 1, 3] {
            let at = f
                .modes
                .iter()
                .position(|m| *m == before.modes[k])
                .expect("kept");
            assert_eq!(f.probabilities[at], before.probabilities[k]);
            assert_eq!(f.std_devs.as_ref().unwrap()[at][0], (k as f64, k as f64));
        }
        let at = f.modes.iter().position(|m| m == turn).unwrap();
        assert_eq!(f.probabilities[at], 0.1);
        assert_eq!(f.std_devs.as_ref().unwrap()[at][0], (5.0, 5.0));
        assert_eq!(
            f.modes[0], before.modes[0],
            "the most likely mode stays first"
        );
    }

    #[test]
    fn two_branches_share_the_replaced_probability_by_lane_follow_weights() {
        let map = right_turn();
        let lanes = lane_follow(&map);
        assert_eq!(lanes.modes.len(), 2);
        // Every mode stops short of the junction: both branches are far.
        let p = vec![0.05, 0.3, 0.25, 0.2, 0.15, 0.05];
        let mut f = straight_on([41.0, 42.0, 43.0, 44.0, 45.0, 46.0], p);
        on().complete(&lanes, &mut f);
        for (mode, weight) in lanes.modes.iter().zip(&lanes.probabilities) {
            let at = f
                .modes
                .iter()
                .position(|m| m == mode)
                .expect("branch taken in");
            assert!((f.probabilities[at] - 0.1 * weight).abs() < 1e-12);
        }
        assert!((f.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // The two least likely (0.05 each) went; the rest are there.
        assert!(
            f.modes
                .iter()
                .all(|m| m[STEPS - 1].x != 41.0 && m[STEPS - 1].x != 46.0)
        );
    }

    #[test]
    fn nothing_changes_when_off_covered_or_single() {
        let map = right_turn();
        let f = straight_on([62.0, 58.0, 70.5, 54.0, 66.0, 74.0], vec![1.0 / 6.0; 6]);
        let off = LaneCompletionConfig::default();
        let far = LaneCompletionConfig {
            min_separation_m: 100.0,
            ..on()
        };
        for config in [off, far] {
            let mut g = f.clone();
            config.complete(&lane_follow(&map), &mut g);
            assert_eq!(g, f, "{config:?}");
        }
        let mut single = Forecast::single(AgentId(7), f.modes[0].clone());
        let one = single.clone();
        on().complete(&lane_follow(&map), &mut single);
        assert_eq!(single, one, "the only mode is the most likely one");
    }

    /// [`car`] speeding up at 2.5 m/s².
    fn speeding_car() -> Present {
        Present {
            acceleration: V2::new(2.5, 0.0),
            ..car()
        }
    }

    fn speeding(modes: usize) -> LaneCompletionConfig {
        LaneCompletionConfig {
            modes,
            max_acceleration_mps2: 2.0,
            ..on()
        }
    }

    /// The pool's speed-changing twins of `lanes`' branches.
    fn twins<'a>(pool: &'a Forecast, lanes: &Forecast) -> Vec<&'a Vec<P2>> {
        (0..lanes.num_modes())
            .map(|k| &pool.modes[2 * k + 1])
            .collect()
    }

    /// The twin of the branch straight on (east along y = 0).
    fn straight_twin<'a>(pool: &'a Forecast, lanes: &Forecast) -> &'a Vec<P2> {
        twins(pool, lanes)
            .into_iter()
            .find(|m| m[STEPS - 1].y.abs() < 0.1)
            .expect("the straight branch's twin")
    }

    #[test]
    fn the_pool_has_each_branch_then_the_same_speeding_up_or_slowing_down() {
        let map = right_turn();
        let lanes = lane_follow(&map);
        let pool = pooled(&speeding(2), &map, &speeding_car(), &lanes);
        assert_eq!(pool.num_modes(), 2 * lanes.num_modes());
        for (k, mode) in lanes.modes.iter().enumerate() {
            assert_eq!(&pool.modes[2 * k], mode);
            assert_eq!(pool.probabilities[2 * k], pool.probabilities[2 * k + 1]);
        }
        // Straight on: from 10 m/s at 2 m/s² (2.5 capped) to the 15 m/s
        // limit in 2.5 s, then 0.5 s at 15: 25 + 6.25 + 7.5 m from x = 40.
        let ahead = straight_twin(&pool, &lanes);
        assert!(
            (ahead[STEPS - 1].x - 78.75).abs() < 1e-9,
            "{}",
            ahead[STEPS - 1]
        );
        assert!(ahead.windows(2).all(|w| w[1].x > w[0].x));
        // Slowing at 2.5 m/s² with decelerations up to 2 allowed: from
        // 10 m/s, 3 s at -2 m/s²: 30 - 9 m from x = 40.
        let braking = Present {
            acceleration: V2::new(-2.5, 0.0),
            ..car()
        };
        let slows = LaneCompletionConfig {
            max_deceleration_mps2: 2.0,
            ..speeding(2)
        };
        let pool = pooled(&slows, &map, &braking, &lanes);
        let ahead = straight_twin(&pool, &lanes);
        assert!(
            (ahead[STEPS - 1].x - 61.0).abs() < 1e-9,
            "{}",
            ahead[STEPS - 1]
        );
        // Off, at 0 m/s², or for an agent that is not speeding up (nor
        // slowing down, with no deceleration allowed), the pool is
        // lane-follow's forecast.
        let slowing = Present {
            acceleration: V2::new(-1.0, 0.0),
            ..car()
        };
        for (config, now) in [
            (on(), speeding_car()),
            (speeding(2), car()),
            (speeding(2), slowing),
            (
                LaneCompletionConfig {
                    enabled: false,
                    ..speeding(2)
                },
                speeding_car(),
            ),
        ] {
            assert_eq!(pooled(&config, &map, &now, &lanes), lanes, "{config:?}");
        }
    }

    #[test]
    fn a_speeding_branch_fills_in_where_the_constant_speed_ones_are_covered() {
        let map = right_turn();
        let lanes = lane_follow(&map);
        let pool = pooled(&speeding(1), &map, &speeding_car(), &lanes);
        // Every constant-speed branch is within 1 m of a kept mode: one mode
        // ends where the straight branch does, one where the turn does.
        let mut f = straight_on([62.0, 58.0, 54.0, 66.0, 74.0, 46.0], vec![1.0 / 6.0; 6]);
        for (k, mode) in lanes.modes.iter().enumerate() {
            f.modes[k][STEPS - 1] = mode[STEPS - 1];
        }
        speeding(1).complete(&pool, &mut f);
        let speeding_modes = twins(&pool, &lanes);
        let taken = f
            .modes
            .iter()
            .filter(|m| speeding_modes.contains(m))
            .count();
        assert_eq!(taken, 1, "one speeding branch taken in");
    }

    /// Lane 0 east from (0, 0) to (50, 0) into junction lane 2 (to
    /// (70, 0)), then lane 3 to (150, 0); lane 1 its left neighbour at
    /// y = 3.5, to (50, 3.5), then lane 4 to (150, 3.5), no junction. The
    /// junction lane's limit is `junction_mps`, the others' 15 m/s.
    fn junction_at(junction_mps: f64) -> Map {
        let lane = |ends: [(f64, f64); 2], successors: Vec<u32>, predecessors: Vec<u32>| LaneSpec {
            successors: successors.into_iter().map(LaneId).collect(),
            predecessors: predecessors.into_iter().map(LaneId).collect(),
            ..LaneSpec::vehicle(ends.iter().map(|&(x, y)| P2::new(x, y)).collect())
        };
        let mut lanes = vec![
            lane([(0.0, 0.0), (50.0, 0.0)], vec![2], vec![]),
            lane([(0.0, 3.5), (50.0, 3.5)], vec![4], vec![]),
            lane([(50.0, 0.0), (70.0, 0.0)], vec![3], vec![0]),
            lane([(70.0, 0.0), (150.0, 0.0)], vec![], vec![2]),
            lane([(50.0, 3.5), (150.0, 3.5)], vec![], vec![1]),
        ];
        lanes[0].left = Some(LaneId(1));
        lanes[1].right = Some(LaneId(0));
        lanes[2].is_intersection = true;
        lanes[2].speed_limit = junction_mps;
        Map::build(MapSpec {
            name: "two lanes into a junction".into(),
            lanes,
            ..MapSpec::default()
        })
        .unwrap()
    }

    /// A car at (`x`, `y`) going east at 10 m/s.
    fn car_at(x: f64, y: f64) -> Present {
        Present {
            position: P2::new(x, y),
            ..car()
        }
    }

    #[test]
    fn a_lane_change_closes_the_offset_to_the_neighbour_smoothly() {
        let map = junction_at(15.0);
        let follow = LaneFollow::default();
        let change = follow
            .changing_lanes_at(&map, DT, STEPS, 6, car_at(30.0, 0.0), 3.0, 0.0)
            .expect("lane 0 has a left neighbour");
        assert_eq!(change.num_modes(), 1);
        assert_eq!(change.probabilities, vec![1.0]);
        // Halfway (1.5 s) half the 3.5 m is closed, at 3 s all of it, at
        // 10 m/s along the neighbour.
        let (mid, last) = (change.modes[0][14], change.modes[0][STEPS - 1]);
        assert!((mid - P2::new(45.0, 1.75)).norm() < 1e-9, "{mid}");
        assert!((last - P2::new(60.0, 3.5)).norm() < 1e-9, "{last}");
        // From the left lane the change goes right; a lane with no
        // neighbour has none.
        let back = follow
            .changing_lanes_at(&map, DT, STEPS, 6, car_at(30.0, 3.5), 3.0, 0.0)
            .expect("lane 1 has a right neighbour");
        assert!((back.modes[0][STEPS - 1] - P2::new(60.0, 0.0)).norm() < 1e-9);
        let none = follow.changing_lanes_at(&right_turn(), DT, STEPS, 6, car(), 3.0, 0.0);
        assert!(none.is_none());
        // With a drift asked for, only towards the side the car moves to,
        // at least that fast: 0.5 m/s to the left.
        let drifting = |y: f64| Present {
            velocity: V2::new(10.0, 0.5),
            ..car_at(30.0, y)
        };
        let change = |y: f64, drift: f64| {
            follow.changing_lanes_at(&map, DT, STEPS, 6, drifting(y), 3.0, drift)
        };
        assert!(change(0.0, 0.4).is_some(), "left, 0.5 m/s >= 0.4");
        assert!(change(0.0, 0.6).is_none(), "left, 0.5 m/s < 0.6");
        assert!(change(3.5, 0.4).is_none(), "lane 1 has no left neighbour");
    }

    #[test]
    fn a_stop_line_branch_stands_before_the_junction_when_braking_allows() {
        let map = junction_at(15.0);
        let follow = LaneFollow::default();
        let gap = LaneCompletionConfig::STOP_GAP_M;
        // The junction begins 20 m ahead: 17 m to stand from 10 m/s takes
        // 100 / 34 m/s², and 3 s of it cover 30 - 4.5 * 100 / 34 m.
        let stop = follow
            .stopping_at_junction(
                &paths_of(&map, &car_at(30.0, 0.0)),
                DT,
                STEPS,
                6,
                car_at(30.0, 0.0),
                3.0,
                gap,
            )
            .expect("2.94 m/s² is allowed");
        assert_eq!(stop.num_modes(), 1);
        let last = stop.modes[0][STEPS - 1];
        assert!(
            (last.x - (60.0 - 4.5 * 100.0 / 34.0)).abs() < 1e-9,
            "{last}"
        );
        assert!(last.y.abs() < 1e-9);
        assert!(
            stop.modes[0]
                .windows(2)
                .all(|w| w[1].x >= w[0].x && w[1].x < 47.0)
        );
        // Too hard a stop, no junction ahead, or in the junction already.
        for (now, decel) in [
            (car_at(30.0, 0.0), 2.0),
            (car_at(30.0, 3.5), 6.0),
            (car_at(55.0, 0.0), 6.0),
        ] {
            let none =
                follow.stopping_at_junction(&paths_of(&map, &now), DT, STEPS, 6, now, decel, gap);
            assert!(none.is_none(), "{now:?} at {decel}");
        }
    }

    #[test]
    fn the_pool_takes_the_stop_then_the_lane_change_after_the_own_lane() {
        let map = junction_at(15.0);
        let now = car_at(30.0, 0.0);
        let lanes = LaneFollow::default().forecast_at(&map, DT, STEPS, 6, now);
        let both = LaneCompletionConfig {
            lane_change_s: 3.0,
            stop_deceleration_mps2: 6.0,
            ..on()
        };
        let pool = pooled(&both, &map, &now, &lanes);
        let n = lanes.num_modes();
        assert_eq!(pool.num_modes(), n + 2);
        assert_eq!(pool.modes[..n], lanes.modes[..]);
        assert!(pool.modes[n][STEPS - 1].x < 47.0, "the stop");
        assert!(
            (pool.modes[n + 1][STEPS - 1].y - 3.5).abs() < 1e-9,
            "the change"
        );
        assert_eq!(pooled(&on(), &map, &now, &lanes), lanes, "both off");
        // Where the network's modes cover the road ahead, the completion
        // takes the stop and the change in.
        let mut f = straight_on([60.0, 59.5, 60.5, 59.0, 61.0, 58.5], vec![1.0 / 6.0; 6]);
        LaneCompletionConfig { modes: 2, ..both }.complete(&pool, &mut f);
        for taken in &pool.modes[n..] {
            assert!(f.modes.contains(taken), "{:?} taken in", taken[STEPS - 1]);
        }
    }

    #[test]
    fn at_the_road_speed_a_driver_slows_for_a_slower_junction_and_speeds_up() {
        let follow = LaneFollow::default();
        let now = car_at(30.0, 0.0);
        // Every lane at 15 m/s: the road asks for no change of speed.
        let uniform = junction_at(15.0);
        let road = follow.road_speed_at(&uniform, DT, STEPS, 6, now, 2.0);
        assert_eq!(road, follow.forecast_at(&uniform, DT, STEPS, 6, now));
        // A junction lane at 5 m/s: at 10 m/s of 15 the driver brakes to
        // 10/3 by its entry (20 m ahead) and keeps to it inside.
        let map = junction_at(5.0);
        let slow = follow.road_speed_at(&map, DT, STEPS, 6, now, 2.0);
        let xs: Vec<f64> = std::iter::once(30.0)
            .chain(slow.modes[0].iter().map(|p| p.x))
            .collect();
        let speeds: Vec<f64> = xs.windows(2).map(|w| (w[1] - w[0]) / DT).collect();
        assert!(
            speeds.iter().all(|v| *v >= 0.0 && *v <= 10.0 + 1e-9),
            "{speeds:?}"
        );
        for (k, v) in speeds.iter().enumerate() {
            if xs[k] >= 52.0 {
                assert!(*v <= 10.0 / 3.0 + 1e-9, "{v} m/s at x = {}", xs[k]);
            }
        }
        assert!(xs[STEPS] > 50.0 && xs[STEPS] < 60.0, "{}", xs[STEPS]);
        // Out of the junction at its limit, 10 m before its end: 2 s at
        // 5 m/s, then 1 s speeding up at 2 m/s²: 10 + 6 m.
        let out = Present {
            velocity: V2::new(5.0, 0.0),
            speed: 5.0,
            ..car_at(60.0, 0.0)
        };
        let exit = follow.road_speed_at(&map, DT, STEPS, 6, out, 2.0);
        let end = exit.modes[0][STEPS - 1];
        assert!((end.x - 76.0).abs() < 1e-9, "{end}");
        // The twin follows its branch in the pool.
        let config = LaneCompletionConfig {
            road_speed_mps2: 2.0,
            ..on()
        };
        let lanes = follow.forecast_at(&map, DT, STEPS, 6, now);
        let pool = pooled(&config, &map, &now, &lanes);
        assert_eq!(
            pool.modes,
            vec![lanes.modes[0].clone(), slow.modes[0].clone()]
        );
    }
}
