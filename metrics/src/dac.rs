//! Drivable-area compliance (DAC): the fraction of the first K submitted
//! trajectories whose every point lies in the drivable area.

use serde::{Deserialize, Serialize};
use trafficloop_core::{Map, P2};

/// How a point is tested against the drivable area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DacRule {
    /// The point itself against the exact drivable polygons (our default).
    #[default]
    Exact,
    /// The Argoverse-1 rule: the point is rounded to the 1 m raster (round
    /// half to even, like `np.round`) and that raster point is tested.
    Raster1m,
}

impl DacRule {
    /// Is `p` drivable under this rule?
    pub fn in_drivable_area(self, map: &Map, p: &P2) -> bool {
        match self {
            DacRule::Exact => map.in_drivable_area(p),
            DacRule::Raster1m => {
                map.in_drivable_area(&P2::new(p.x.round_ties_even(), p.y.round_ties_even()))
            }
        }
    }
}

/// DAC of one forecast: of the first `k` trajectories in submitted order
/// (AV1 `get_drivable_area_compliance` takes `trajectories[:k]`, not the
/// probability order), the fraction entirely inside the drivable area.
pub fn drivable_area_compliance(map: &Map, modes: &[Vec<P2>], k: usize, rule: DacRule) -> f64 {
    let used = &modes[..k.min(modes.len())];
    let compliant = used
        .iter()
        .filter(|m| m.iter().all(|p| rule.in_drivable_area(map, p)))
        .count();
    compliant as f64 / used.len() as f64
}
