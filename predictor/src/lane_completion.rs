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
//! DF-RNN turns it on with `model.lane_completion`, a Python predictor with
//! its class attribute `lane_completion` (`(modes, min_separation_m)`); it
//! runs after the lane projection (`crate::lane_projection`), on the
//! projected modes, both through [`crate::refinement::Refinements`].

use serde::{Deserialize, Serialize};
use trafficloop_core::{Forecast, P2};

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
}

impl LaneCompletionConfig {
    /// The largest `min_separation_m` a checkpoint may ask for (m): beyond
    /// it no branch within a 3 s horizon would ever be taken in.
    pub const MAX_SEPARATION_M: f64 = 100.0;
}

impl Default for LaneCompletionConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            modes: 2,
            min_separation_m: 1.0,
        }
    }
}

impl LaneCompletionConfig {
    /// Completes `forecast` with `lanes`, `lane-follow`'s forecast of the
    /// same agent over the same horizon
    /// ([`LaneFollow::forecast_at`](crate::baselines::LaneFollow::forecast_at)).
    pub fn complete(&self, lanes: &Forecast, forecast: &mut Forecast) {
        let n = forecast.modes.len();
        let replaceable = self.modes.min(n.saturating_sub(1));
        if !self.enabled || replaceable == 0 {
            return;
        }
        let order = most_likely_first(&forecast.probabilities);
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

/// Mode indices by probability, most likely first; equal probabilities
/// keep their order.
fn most_likely_first(probabilities: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..probabilities.len()).collect();
    order.sort_by(|a, b| probabilities[*b].total_cmp(&probabilities[*a]));
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::LaneFollow;
    use crate::baselines::history::Present;
    use trafficloop_core::Map;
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
}
