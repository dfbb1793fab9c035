//! Off-road excursions of forecast modes: how deep and how early the mode
//! trajectories that break drivable-area compliance leave the drivable area.
//! DAC counts a mode as non-compliant whether one point grazes a kerb by
//! 5 cm or the whole tail runs straight off a bend; these sums tell the two
//! apart, which is what decides between a loss tolerance, a decoder that
//! follows curvature better, or a map bug.

use serde::{Deserialize, Serialize};
use trafficloop_core::{Map, P2};

/// Upper edges (m) of the depth bins of [`ExcursionReport::depth_shares`];
/// a last, open bin holds the deeper excursions.
pub const EXCURSION_DEPTH_BINS_M: [f64; 4] = [0.25, 0.5, 1.0, 2.0];

/// How far from a point the drivable area is looked for (m); an excursion
/// with no drivable polygon this close counts as this deep.
pub const EXCURSION_SEARCH_RADIUS_M: f64 = 50.0;

/// Sums over mode trajectories tested against a map.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExcursionStats {
    modes: u64,
    offroad: u64,
    depth_sum: f64,
    first_exit_sum: u64,
    first_exit_depth_sum: f64,
    bins: [u64; EXCURSION_DEPTH_BINS_M.len() + 1],
}

/// One depth bin: the share of off-road modes whose deepest point lies
/// outside the drivable area by more than the previous bin's edge and at
/// most `up_to_m` (`None`: the open last bin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthShare {
    /// Upper edge of the bin (m); `None` for the last, open bin.
    pub up_to_m: Option<f64>,
    /// Share of the off-road modes in this bin.
    pub share: f64,
}

/// The excursion sums as numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExcursionReport {
    /// Mode trajectories tested.
    pub modes: u64,
    /// Those with at least one point outside the drivable area.
    pub offroad_modes: u64,
    /// Mean over off-road modes of their deepest point's distance outside
    /// the drivable area (m).
    pub mean_depth_m: Option<f64>,
    /// The off-road modes by depth ([`EXCURSION_DEPTH_BINS_M`]).
    pub depth_shares: Vec<DepthShare>,
    /// Mean over off-road modes of the first future step (1-based) that is
    /// off the drivable area.
    pub mean_first_exit_step: Option<f64>,
    /// Mean over off-road modes of how far (m) their first off-road point
    /// lies outside the drivable area: small when modes leave by grazing
    /// the edge and only then run deeper, which a hinge loss at the edge
    /// leaves alone.
    #[serde(default)]
    pub mean_first_exit_depth_m: Option<f64>,
}

impl ExcursionStats {
    /// Tests one mode trajectory (`mode[t]`: future step t + 1) against
    /// `map`; true when every point is in the drivable area, the DAC test
    /// of [`crate::DacRule::Exact`].
    pub fn add_mode(&mut self, map: &Map, mode: &[P2]) -> bool {
        self.modes += 1;
        // (future step, depth there) of the first off-road point.
        let mut first_exit = None;
        let mut depth = 0.0f64;
        for (t, p) in mode.iter().enumerate() {
            if map.in_drivable_area(p) {
                continue;
            }
            let d = map
                .distance_outside_drivable(p, EXCURSION_SEARCH_RADIUS_M)
                .unwrap_or(EXCURSION_SEARCH_RADIUS_M);
            first_exit.get_or_insert((t as u64 + 1, d));
            depth = depth.max(d);
        }
        let Some((first_exit, first_exit_depth)) = first_exit else {
            return true;
        };
        self.offroad += 1;
        self.depth_sum += depth;
        self.first_exit_sum += first_exit;
        self.first_exit_depth_sum += first_exit_depth;
        let bin = EXCURSION_DEPTH_BINS_M
            .iter()
            .position(|&edge| depth <= edge)
            .unwrap_or(EXCURSION_DEPTH_BINS_M.len());
        self.bins[bin] += 1;
        false
    }

    /// The means and shares.
    pub fn report(&self) -> ExcursionReport {
        let per_offroad = |v: f64| (self.offroad > 0).then(|| v / self.offroad as f64);
        ExcursionReport {
            modes: self.modes,
            offroad_modes: self.offroad,
            mean_depth_m: per_offroad(self.depth_sum),
            depth_shares: self
                .bins
                .iter()
                .enumerate()
                .map(|(i, &n)| DepthShare {
                    up_to_m: EXCURSION_DEPTH_BINS_M.get(i).copied(),
                    share: per_offroad(n as f64).unwrap_or(0.0),
                })
                .collect(),
            mean_first_exit_step: per_offroad(self.first_exit_sum as f64),
            mean_first_exit_depth_m: per_offroad(self.first_exit_depth_sum),
        }
    }
}
