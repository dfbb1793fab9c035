//! Forecast stability: how much a predictor's forecast for the same future
//! moments changes from one forecast step to the next (README, Metrics,
//! "Forecast stability"). A planner suffers from forecasts that jump or flip
//! between manoeuvres even when each one scores well on its own.
//!
//! A *pair* is two forecasts of one agent by one predictor made at
//! consecutive forecast steps `s1 < s2` (`s2 - s1` is the scenario's
//! `forecasting.every`). Their overlap is the future steps both cover,
//! `s2 + 1 ..= min(s1 + H1, s2 + H2)`; a pair without overlap is not
//! counted. For each pair:
//!
//! - **top-mode change**: the mean over the overlap of the distance between
//!   the most probable modes of the two forecasts (the first on ties);
//! - **best-match change**: the smallest such mean over every pair of modes
//!   (one from each forecast);
//! - **switch**: whether the most probable modes' overlaps are different
//!   [`Manoeuvre`]s, both classified from the agent's pose at `s2`.
//!
//! [`StabilityStats`] sums them exactly ([`ExactSum`]), so runs merge in any
//! order to the same bits.

use crate::exact::ExactSum;
use serde::{Deserialize, Serialize};
use trafficloop_core::Forecast;
use trafficloop_core::geom::{P2, wrap_angle};

/// What the overlap of a mode does, seen from the agent's pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Manoeuvre {
    /// Moves less than [`STOP_DISTANCE_M`] from the pose.
    Stop,
    /// Neither turns nor changes lane.
    Straight,
    /// Ends heading more than [`TURN_ANGLE_RAD`] to the left.
    LeftTurn,
    /// Ends heading more than [`TURN_ANGLE_RAD`] to the right.
    RightTurn,
    /// Ends more than [`LANE_CHANGE_OFFSET_M`] to the left, not turning.
    LaneChangeLeft,
    /// Ends more than [`LANE_CHANGE_OFFSET_M`] to the right, not turning.
    LaneChangeRight,
}

/// Below this distance from the pose at the end, a mode stops (m).
pub const STOP_DISTANCE_M: f64 = 2.0;
/// Heading change that makes a turn (30 degrees).
pub const TURN_ANGLE_RAD: f64 = std::f64::consts::PI / 6.0;
/// Lateral offset that makes a lane change (m): half a 3.5 m lane.
pub const LANE_CHANGE_OFFSET_M: f64 = 1.75;

impl Manoeuvre {
    /// Classifies `path` (future positions, in order) seen from an agent at
    /// `position` heading `heading` (rad): stop, then turns by the heading
    /// of the path's last segment (or of the whole path when that segment
    /// is under 0.1 m), then lane changes by the lateral offset of its end.
    pub fn of(path: &[P2], position: P2, heading: f64) -> Manoeuvre {
        let Some(&end) = path.last() else {
            return Manoeuvre::Stop;
        };
        if (end - position).norm() < STOP_DISTANCE_M {
            return Manoeuvre::Stop;
        }
        let before = if path.len() >= 2 {
            path[path.len() - 2]
        } else {
            position
        };
        let last = if (end - before).norm() >= 0.1 {
            end - before
        } else {
            end - position
        };
        let turn = wrap_angle(last.y.atan2(last.x) - heading);
        if turn > TURN_ANGLE_RAD {
            return Manoeuvre::LeftTurn;
        }
        if turn < -TURN_ANGLE_RAD {
            return Manoeuvre::RightTurn;
        }
        let d = end - position;
        let lateral = -heading.sin() * d.x + heading.cos() * d.y;
        if lateral > LANE_CHANGE_OFFSET_M {
            Manoeuvre::LaneChangeLeft
        } else if lateral < -LANE_CHANGE_OFFSET_M {
            Manoeuvre::LaneChangeRight
        } else {
            Manoeuvre::Straight
        }
    }
}

/// What one pair of consecutive forecasts gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityPair {
    /// Future steps both forecasts cover.
    pub overlap_steps: usize,
    /// Mean distance between the most probable modes over the overlap (m).
    pub top_mode_change: f64,
    /// Smallest mean distance over every pair of modes (m).
    pub best_match_change: f64,
    /// Whether the most probable modes are different manoeuvres.
    pub switched: bool,
}

/// The index of the most probable mode (the first on ties).
fn top_mode(f: &Forecast) -> usize {
    let mut best = 0;
    for (k, p) in f.probabilities.iter().enumerate() {
        if *p > f.probabilities[best] {
            best = k;
        }
    }
    best
}

/// Mean distance between `a` and `b` over their first `n` points.
fn mean_distance(a: &[P2], b: &[P2], n: usize) -> f64 {
    a.iter()
        .zip(b)
        .take(n)
        .map(|(p, q)| (p - q).norm())
        .sum::<f64>()
        / n as f64
}

/// Compares `first` (made at step `s1`) with `next` (made at `s2 > s1`),
/// the agent being at `position` with `heading` at `s2`. `None` when the
/// forecasts do not overlap or have no modes.
pub fn compare(
    first: &Forecast,
    s1: u64,
    next: &Forecast,
    s2: u64,
    position: P2,
    heading: f64,
) -> Option<StabilityPair> {
    if s2 <= s1 || first.modes.is_empty() || next.modes.is_empty() {
        return None;
    }
    let shift = (s2 - s1) as usize;
    let end = (first.horizon()).min(next.horizon() + shift);
    if end <= shift {
        return None;
    }
    let n = end - shift;
    // Mode k of `first` at step s2 + 1 + j is first.modes[k][shift + j].
    let tail = |m: &[P2]| m[shift..].to_vec();
    let (t1, t2) = (top_mode(first), top_mode(next));
    let a = tail(&first.modes[t1]);
    let b = &next.modes[t2];
    let top_mode_change = mean_distance(&a, b, n);
    let mut best_match_change = f64::INFINITY;
    for m1 in &first.modes {
        let a = tail(m1);
        for m2 in &next.modes {
            best_match_change = best_match_change.min(mean_distance(&a, m2, n));
        }
    }
    let switched =
        Manoeuvre::of(&a[..n], position, heading) != Manoeuvre::of(&b[..n], position, heading);
    Some(StabilityPair {
        overlap_steps: n,
        top_mode_change,
        best_match_change,
        switched,
    })
}

/// Stability of many pairs, summed exactly.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StabilityStats {
    /// Pairs counted.
    pub pairs: u64,
    /// Sum of their overlaps (steps).
    pub overlap_steps: u64,
    /// Sum of top-mode changes (m).
    pub top_mode_change: ExactSum,
    /// Sum of best-match changes (m).
    pub best_match_change: ExactSum,
    /// Pairs whose most probable mode switched manoeuvre.
    pub switches: u64,
}

impl StabilityStats {
    /// Adds one pair.
    pub fn add(&mut self, p: &StabilityPair) {
        self.pairs += 1;
        self.overlap_steps += p.overlap_steps as u64;
        self.top_mode_change.add(p.top_mode_change);
        self.best_match_change.add(p.best_match_change);
        self.switches += u64::from(p.switched);
    }

    /// Adds another run's stats; exact and order-independent.
    pub fn merge(&mut self, o: &StabilityStats) {
        self.pairs += o.pairs;
        self.overlap_steps += o.overlap_steps;
        self.top_mode_change.merge(&o.top_mode_change);
        self.best_match_change.merge(&o.best_match_change);
        self.switches += o.switches;
    }

    /// The means, as summary.json reports them.
    pub fn summary(&self) -> StabilitySummary {
        StabilitySummary {
            pairs: self.pairs,
            top_mode_change_m: self.top_mode_change.mean(self.pairs),
            best_match_change_m: self.best_match_change.mean(self.pairs),
            top_mode_switch_rate: (self.pairs > 0)
                .then(|| self.switches as f64 / self.pairs as f64),
        }
    }
}

/// A predictor's forecast stability in summary.json.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StabilitySummary {
    /// Pairs of consecutive forecasts compared.
    pub pairs: u64,
    /// Mean top-mode change (m); `null` without pairs.
    pub top_mode_change_m: Option<f64>,
    /// Mean best-match change (m).
    pub best_match_change_m: Option<f64>,
    /// Fraction of pairs whose most probable mode switched manoeuvre.
    pub top_mode_switch_rate: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(modes: Vec<Vec<(f64, f64)>>, probabilities: Vec<f64>) -> Forecast {
        Forecast {
            agent: trafficloop_core::AgentId(1),
            modes: modes
                .into_iter()
                .map(|m| m.into_iter().map(|(x, y)| P2::new(x, y)).collect())
                .collect(),
            probabilities,
            std_devs: None,
        }
    }

    /// A constant-velocity agent at 1 m/step along x, forecast by constant
    /// velocity at steps 0 and 1 (3 steps each): the overlap is identical.
    #[test]
    fn a_constant_forecast_of_a_constant_agent_is_perfectly_stable() {
        let at0 = f(vec![vec![(1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]], vec![1.0]);
        let at1 = f(vec![vec![(2.0, 0.0), (3.0, 0.0), (4.0, 0.0)]], vec![1.0]);
        let p = compare(&at0, 0, &at1, 1, P2::new(1.0, 0.0), 0.0).unwrap();
        assert_eq!(p.overlap_steps, 2);
        assert_eq!(p.top_mode_change, 0.0);
        assert_eq!(p.best_match_change, 0.0);
        assert!(!p.switched);
    }

    /// By hand: at step 0 the top mode goes straight along y = 0 and a
    /// second one along y = 3; at step 2 (every = 2) the top mode is the
    /// second one shifted by (0, 1). Overlap: steps 3 and 4 (first's
    /// indices 2, 3; next's 0, 1).
    #[test]
    fn hand_computed_pair() {
        let at0 = f(
            vec![
                vec![(2.0, 0.0), (4.0, 0.0), (6.0, 0.0), (8.0, 0.0)],
                vec![(2.0, 3.0), (4.0, 3.0), (6.0, 3.0), (8.0, 3.0)],
            ],
            vec![0.7, 0.3],
        );
        let at2 = f(
            vec![
                vec![(6.0, 3.0), (8.0, 3.0), (10.0, 3.0), (12.0, 3.0)],
                vec![(6.0, 4.0), (8.0, 4.0), (10.0, 4.0), (12.0, 4.0)],
            ],
            vec![0.2, 0.8],
        );
        let p = compare(&at0, 0, &at2, 2, P2::new(4.0, 0.0), 0.0).unwrap();
        assert_eq!(p.overlap_steps, 2);
        // Top modes: (6,0),(8,0) vs (6,4),(8,4): 4 m apart at both steps.
        assert_eq!(p.top_mode_change, 4.0);
        // Best match: first's second mode (y = 3) and next's first (y = 3).
        assert_eq!(p.best_match_change, 0.0);
        // From (4, 0) heading +x: (8, 0) is straight, (8, 4) ends 4 m left.
        assert!(p.switched);
        let mut s = StabilityStats::default();
        s.add(&p);
        s.add(&compare(&at0, 0, &at0.clone(), 1, P2::new(2.0, 0.0), 0.0).unwrap());
        let sum = s.summary();
        assert_eq!(sum.pairs, 2);
        // The second pair: at0 against itself one step later, 3 overlap
        // steps, top modes 2 m apart at each (x shifted by one step).
        assert_eq!(sum.top_mode_change_m, Some((4.0 + 2.0) / 2.0));
        assert_eq!(sum.top_mode_switch_rate, Some(0.5));
    }

    #[test]
    fn no_overlap_no_pair_and_merge_is_exact() {
        let a = f(vec![vec![(1.0, 0.0), (2.0, 0.0)]], vec![1.0]);
        assert!(compare(&a, 0, &a, 2, P2::new(0.0, 0.0), 0.0).is_none());
        assert!(compare(&a, 3, &a, 2, P2::new(0.0, 0.0), 0.0).is_none());
        let p = compare(&a, 0, &a, 1, P2::new(0.0, 0.0), 0.0).unwrap();
        let (mut x, mut y) = (StabilityStats::default(), StabilityStats::default());
        x.add(&p);
        y.add(&p);
        y.add(&p);
        let mut xy = x.clone();
        xy.merge(&y);
        let mut yx = y.clone();
        yx.merge(&x);
        assert_eq!(xy, yx);
        assert_eq!(xy.pairs, 3);
    }

    #[test]
    fn manoeuvres_are_classified_from_the_pose() {
        let o = P2::new(0.0, 0.0);
        let path = |pts: &[(f64, f64)]| pts.iter().map(|&(x, y)| P2::new(x, y)).collect::<Vec<_>>();
        assert_eq!(
            Manoeuvre::of(&path(&[(0.5, 0.0), (1.0, 0.0)]), o, 0.0),
            Manoeuvre::Stop
        );
        assert_eq!(
            Manoeuvre::of(&path(&[(5.0, 0.0), (10.0, 0.5)]), o, 0.0),
            Manoeuvre::Straight
        );
        assert_eq!(
            Manoeuvre::of(&path(&[(5.0, 1.0), (6.0, 5.0)]), o, 0.0),
            Manoeuvre::LeftTurn
        );
        assert_eq!(
            Manoeuvre::of(&path(&[(5.0, -1.0), (6.0, -5.0)]), o, 0.0),
            Manoeuvre::RightTurn
        );
        assert_eq!(
            Manoeuvre::of(&path(&[(10.0, 2.5), (20.0, 3.5)]), o, 0.0),
            Manoeuvre::LaneChangeLeft
        );
        // Heading +y: a path along +x is a right turn.
        assert_eq!(
            Manoeuvre::of(
                &path(&[(5.0, 0.0), (10.0, 0.0)]),
                o,
                std::f64::consts::FRAC_PI_2
            ),
            Manoeuvre::RightTurn
        );
    }
}
