//! Non-lane map features: pedestrian crossings and stop lines.

use super::LaneId;
use crate::geom::P2;
use serde::{Deserialize, Serialize};

/// A pedestrian crossing: a quadrilateral across the road, with the two
/// edges AV2 calls `edge1`/`edge2` (the long sides, along the walking direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Crosswalk {
    /// Outline, 4 corners in order: edge1 = corners 0->1, edge2 = corners 3->2.
    pub polygon: Vec<P2>,
    /// The sidewalk lane pedestrians follow across, if the map has one.
    pub lane: Option<LaneId>,
    /// Vehicle lanes that cross it (vehicles on them yield to pedestrians).
    pub crossing_lanes: Vec<LaneId>,
}

impl Crosswalk {
    /// First long edge.
    pub fn edge1(&self) -> [P2; 2] {
        [self.polygon[0], self.polygon[1]]
    }

    /// Second long edge.
    pub fn edge2(&self) -> [P2; 2] {
        [self.polygon[3], self.polygon[2]]
    }
}

/// A stop line on a lane, at arc length `s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StopLine {
    /// Lane it belongs to.
    pub lane: LaneId,
    /// Arc length along the lane.
    pub s: f64,
    /// Line endpoints across the lane.
    pub segment: [P2; 2],
}
