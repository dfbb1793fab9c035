//! Mode ranking: a forecast's probabilities re-weighed by where its modes
//! end, so that its most likely mode is the one the forecast as a whole
//! backs. A network trained winner-takes-all splits the probability of one
//! outcome among the modes that crowd near it (a car that waits at a light:
//! four modes within a metre of where it stands, a fifth that drives off
//! and is the likeliest alone), and where it has not met the traffic its
//! modes' probabilities say little. Each mode's weight becomes the
//! probability of every mode near its end (a Gaussian kernel of
//! [`ModeRankingConfig::spread_m`]), times one plus
//! [`ModeRankingConfig::lane_follow_weight`] times how near its end is to
//! `lane-follow`'s ends (a kernel of [`ModeRankingConfig::lane_follow_m`],
//! by `lane-follow`'s weights); the weights are normalised back to
//! probabilities and the modes ordered most likely first. The modes
//! themselves do not change, so neither do minADE₆, minFDE₆, MR₆ or DAC₆:
//! minFDE₁ and brier-minFDE₆ do.
//!
//! DF-RNN turns it on with `model.mode_ranking`, a Python predictor with its
//! class attribute `mode_ranking` (`(spread_m, lane_follow_m,
//! lane_follow_weight)`); it runs last, after the lane completion
//! (`crate::lane_completion`), through [`crate::refinement::Refinements`].

use crate::lane_completion::end;
use serde::{Deserialize, Serialize};
use trafficloop_core::{Forecast, P2};

/// Settings of the mode ranking (off by default: a checkpoint turns it on).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModeRankingConfig {
    /// Re-rank the modes (ours: off).
    pub enabled: bool,
    /// Width (m) of the kernel that pools the probability of modes ending
    /// near each other (ours: 1 m, chosen on the validation splits,
    /// models/README.md "Mode ranking").
    pub spread_m: f64,
    /// Width (m) of the kernel around `lane-follow`'s ends (ours: 0.5 m).
    pub lane_follow_m: f64,
    /// How much nearness to `lane-follow`'s ends counts; 0 leaves it out
    /// (ours: 1).
    pub lane_follow_weight: f64,
    /// `lane_follow_weight` for an agent that stands (`lane-follow`'s most
    /// likely mode moves less than [`ModeRankingConfig::STANDING_M`]): most
    /// of them still stand three seconds on, where the network's modes
    /// often drive off (default 1, as `lane_follow_weight`; ours: see
    /// models/README.md "Mode ranking").
    pub standing_weight: f64,
}

impl ModeRankingConfig {
    /// The widest kernel a checkpoint may ask for (m): wider, every mode
    /// of a 3 s forecast pools every other's probability.
    pub const MAX_WIDTH_M: f64 = 100.0;
    /// The largest `lane_follow_weight` a checkpoint may ask for: beyond it
    /// `lane-follow` alone picks the top mode wherever a mode is near it.
    pub const MAX_WEIGHT: f64 = 1000.0;
    /// How little `lane-follow`'s most likely mode moves (m, its first point
    /// to its last) for its agent to stand.
    pub const STANDING_M: f64 = 0.5;
}

impl Default for ModeRankingConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            spread_m: 1.0,
            lane_follow_m: 0.5,
            lane_follow_weight: 1.0,
            standing_weight: 1.0,
        }
    }
}

impl ModeRankingConfig {
    /// Re-weighs `forecast`'s probabilities, with `lanes` `lane-follow`'s
    /// forecast of the same agent over the same horizon, and orders its
    /// modes most likely first. Modes of probability 0 stay at 0.
    pub fn rank(&self, lanes: &Forecast, forecast: &mut Forecast) {
        if !self.enabled || forecast.modes.len() < 2 {
            return;
        }
        let ends: Vec<P2> = forecast.modes.iter().map(|m| end(m)).collect();
        let lane_ends: Vec<P2> = lanes.modes.iter().map(|m| end(m)).collect();
        let lane_weight = if stands(lanes) {
            self.standing_weight
        } else {
            self.lane_follow_weight
        };
        let weights: Vec<f64> = ends
            .iter()
            .zip(&forecast.probabilities)
            .map(|(e, &p)| {
                if p <= 0.0 {
                    return 0.0;
                }
                let pooled = nearness(e, &ends, &forecast.probabilities, self.spread_m);
                let lane = nearness(e, &lane_ends, &lanes.probabilities, self.lane_follow_m);
                pooled * (1.0 + lane_weight * lane)
            })
            .collect();
        let total: f64 = weights.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return;
        }
        forecast.probabilities = weights.iter().map(|w| w / total).collect();
        forecast.sort_most_likely_first();
    }
}

/// Whether `lanes`' most likely mode (its first: `lane-follow` orders them)
/// moves less than [`ModeRankingConfig::STANDING_M`] from its first point to
/// its last.
fn stands(lanes: &Forecast) -> bool {
    lanes
        .modes
        .first()
        .is_some_and(|mode| (end(mode) - mode[0]).norm() < ModeRankingConfig::STANDING_M)
}

/// Σ_j `weights[j]` · exp(−|`at` − `points[j]`|² / 2`width`²).
fn nearness(at: &P2, points: &[P2], weights: &[f64], width: f64) -> f64 {
    let scale = 2.0 * width * width;
    points
        .iter()
        .zip(weights)
        .map(|(p, w)| w * (-(p - at).norm_squared() / scale).exp())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::AgentId;

    const STEPS: usize = 30;

    /// Modes straight east from the origin, mode k ending at `ends[k]` (x)
    /// with a spread of k m.
    fn east(ends: &[f64], probabilities: Vec<f64>) -> Forecast {
        let mode = |x: f64| {
            (1..=STEPS)
                .map(|t| P2::new(x * t as f64 / STEPS as f64, 0.0))
                .collect()
        };
        Forecast {
            agent: AgentId(3),
            modes: ends.iter().map(|&x| mode(x)).collect(),
            probabilities,
            std_devs: Some(
                (0..ends.len())
                    .map(|k| vec![(k as f64, k as f64); STEPS])
                    .collect(),
            ),
        }
    }

    fn on(lane_follow_weight: f64) -> ModeRankingConfig {
        ModeRankingConfig {
            enabled: true,
            lane_follow_weight,
            ..Default::default()
        }
    }

    #[test]
    fn crowded_modes_outrank_a_likelier_lone_one() {
        // A car that waits: three modes within 0.4 m of where it stands
        // (0.2 each), one that drives off 15 m (0.3), two far apart (0.05).
        let p = vec![0.3, 0.2, 0.2, 0.2, 0.05, 0.05];
        let mut f = east(&[15.0, 0.0, 0.2, 0.4, 8.0, 25.0], p);
        let before = f.clone();
        let lanes = east(&[30.0], vec![1.0]); // far from every mode
        on(1.0).rank(&lanes, &mut f);
        assert_eq!(f.modes[0], before.modes[2], "the middle of the three leads");
        assert!((f.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(f.probabilities.windows(2).all(|w| w[0] >= w[1]));
        // Each mode keeps its spread; the modes are the same set.
        for (mode, std) in f.modes.iter().zip(f.std_devs.as_ref().unwrap()) {
            let k = before.modes.iter().position(|m| m == mode).unwrap();
            assert_eq!(std[0], (k as f64, k as f64));
        }
        // The lone modes keep their own probability, by the pooled total.
        let by_hand = {
            let w = ModeRankingConfig::default().spread_m;
            let k = |d: f64| (-d * d / (2.0 * w * w)).exp();
            let stand = |x: f64| 0.2 * (k(x) + k(x - 0.2) + k(x - 0.4));
            let total = 0.3 + stand(0.0) + stand(0.2) + stand(0.4) + 0.05 + 0.05;
            0.3 / total
        };
        let at = f.modes.iter().position(|m| *m == before.modes[0]).unwrap();
        assert!((f.probabilities[at] - by_hand).abs() < 1e-9);
    }

    #[test]
    fn lane_follow_breaks_a_tie_towards_its_end() {
        let p = vec![0.5, 0.5];
        let lanes = east(&[20.0], vec![1.0]);
        for (weight, leader) in [(0.0, 0), (1.0, 1)] {
            let mut f = east(&[10.0, 20.1], p.clone());
            let before = f.clone();
            on(weight).rank(&lanes, &mut f);
            assert_eq!(f.modes[0], before.modes[leader], "weight {weight}");
        }
        // Weighted 1: 0.5 · (1 + exp(-0.1² / 2w²)) against 0.5.
        let mut f = east(&[10.0, 20.1], p);
        on(1.0).rank(&lanes, &mut f);
        let w = ModeRankingConfig::default().lane_follow_m;
        let near = 1.0 + (-0.01f64 / (2.0 * w * w)).exp();
        assert!((f.probabilities[0] - near / (near + 1.0)).abs() < 1e-12);
    }

    #[test]
    fn nothing_changes_when_off_or_single_and_zeros_stay_zero() {
        let lanes = east(&[0.0], vec![1.0]);
        let f = east(&[15.0, 0.0, 0.2], vec![0.5, 0.25, 0.25]);
        let mut g = f.clone();
        ModeRankingConfig::default().rank(&lanes, &mut g);
        assert_eq!(g, f);
        let mut single = Forecast::single(AgentId(3), f.modes[0].clone());
        let one = single.clone();
        on(1.0).rank(&lanes, &mut single);
        assert_eq!(single, one);
        let mut z = east(&[0.0, 0.1, 5.0], vec![0.0, 0.4, 0.6]);
        on(1.0).rank(&lanes, &mut z);
        assert_eq!(z.probabilities[2], 0.0, "{:?}", z.probabilities);
        assert_eq!(z.modes[2][STEPS - 1].x, 0.0);
    }

    #[test]
    fn a_standing_agent_weighs_lane_follow_by_the_standing_weight() {
        // One mode stays near where the agent is, 0.3 m on; the likeliest
        // drives off 5 m.
        let p = vec![0.6, 0.25, 0.15];
        let standing = east(&[0.0], vec![1.0]);
        let moving = east(&[20.0], vec![1.0]);
        for (lanes, weight, stays_on_top) in [
            (&standing, 1.0, false),
            (&standing, 30.0, true),
            (&moving, 30.0, false),
        ] {
            let mut f = east(&[5.0, 0.3, 12.0], p.clone());
            ModeRankingConfig {
                standing_weight: weight,
                ..on(1.0)
            }
            .rank(lanes, &mut f);
            let top = f.modes[0][STEPS - 1].x;
            assert_eq!(
                top == 0.3,
                stays_on_top,
                "weight {weight}: top ends at {top}"
            );
        }
    }
}
