//! Lanes: identity, geometry along the centerline, and junction conflicts.

use super::LaneSpec;
use crate::geom::{P2, Polyline, segment_intersection, wrap_angle};
use serde::{Deserialize, Serialize};

/// Index of a lane in its map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct LaneId(pub u32);

impl LaneId {
    /// Position in `Map::lanes()`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for LaneId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// What a lane is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LaneKind {
    /// General traffic.
    Vehicle,
    /// Bicycles.
    Bike,
    /// Buses only.
    Bus,
    /// Pedestrians (sidewalks and crossings); not part of the drivable area.
    Sidewalk,
}

impl LaneKind {
    /// Part of the drivable area (everything but sidewalks).
    pub fn is_drivable(self) -> bool {
        !matches!(self, LaneKind::Sidewalk)
    }
}

/// Turn made by a junction lane, from the heading change along it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnKind {
    /// |heading change| < 30 degrees.
    Straight,
    /// Heading change > 30 degrees counter-clockwise.
    Left,
    /// Heading change > 30 degrees clockwise.
    Right,
    /// |heading change| > 150 degrees.
    UTurn,
}

/// Another lane whose path crosses or merges with this one inside a junction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LaneConflict {
    /// The other lane.
    pub other: LaneId,
    /// Arc length along this lane where the paths meet.
    pub s_self: f64,
    /// Arc length along the other lane where the paths meet.
    pub s_other: f64,
    /// The two lanes end in the same successor (a merge, not a crossing).
    pub merge: bool,
}

/// Where a point lies relative to a lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LanePosition {
    /// Arc length along the centerline.
    pub s: f64,
    /// Signed lateral offset, positive to the left.
    pub lateral: f64,
    /// Distance to the centerline.
    pub distance: f64,
    /// Centerline heading at the closest point.
    pub heading: f64,
}

/// A lane of the map.
#[derive(Debug, Clone)]
pub struct Lane {
    /// Its id.
    pub id: LaneId,
    /// Centerline in driving direction.
    pub centerline: Polyline,
    /// Width in metres.
    pub width: f64,
    /// Speed limit in m/s.
    pub speed_limit: f64,
    /// What uses it.
    pub kind: LaneKind,
    /// Inside a junction.
    pub is_intersection: bool,
    /// Turn made along the lane.
    pub turn: TurnKind,
    /// Lanes leading into it.
    pub predecessors: Vec<LaneId>,
    /// Lanes it leads to.
    pub successors: Vec<LaneId>,
    /// Same-direction neighbour on the left.
    pub left: Option<LaneId>,
    /// Same-direction neighbour on the right.
    pub right: Option<LaneId>,
    /// Junction lanes it crosses or merges with.
    pub conflicts: Vec<LaneConflict>,
}

impl Lane {
    pub(super) fn new(id: LaneId, spec: &LaneSpec, centerline: Polyline) -> Self {
        let change = wrap_angle(centerline.end_heading() - centerline.start_heading());
        let deg = change.to_degrees();
        let turn = if deg.abs() > 150.0 {
            TurnKind::UTurn
        } else if deg > 30.0 {
            TurnKind::Left
        } else if deg < -30.0 {
            TurnKind::Right
        } else {
            TurnKind::Straight
        };
        Self {
            id,
            centerline,
            width: spec.width,
            speed_limit: spec.speed_limit,
            kind: spec.kind,
            is_intersection: spec.is_intersection,
            turn,
            predecessors: spec.predecessors.clone(),
            successors: spec.successors.clone(),
            left: spec.left,
            right: spec.right,
            conflicts: Vec::new(),
        }
    }

    /// Centerline length.
    pub fn length(&self) -> f64 {
        self.centerline.length()
    }

    /// Projects a point onto the lane.
    pub fn position_of(&self, p: &P2) -> LanePosition {
        let pr = self.centerline.project(p);
        LanePosition {
            s: pr.arc_length,
            lateral: pr.lateral,
            distance: pr.distance,
            heading: pr.heading,
        }
    }

    /// Left and right boundaries (offset centerline by half the width).
    pub fn boundaries(&self) -> (Vec<P2>, Vec<P2>) {
        (
            self.centerline.offset(self.width / 2.0),
            self.centerline.offset(-self.width / 2.0),
        )
    }
}

/// Finds where junction lanes of the same kind class cross or merge.
pub(super) fn compute_conflicts(lanes: &mut [Lane]) {
    let junction: Vec<usize> = lanes
        .iter()
        .filter(|l| l.is_intersection && l.kind != super::LaneKind::Sidewalk)
        .map(|l| l.id.index())
        .collect();
    let mut found: Vec<(usize, LaneConflict)> = Vec::new();
    for (ai, &a) in junction.iter().enumerate() {
        for &b in &junction[ai + 1..] {
            let (la, lb) = (&lanes[a], &lanes[b]);
            if la.predecessors.iter().any(|p| lb.predecessors.contains(p)) {
                continue; // diverging from the same lane: no conflict
            }
            let merge = la.successors.iter().any(|s| lb.successors.contains(s));
            let hit = if merge {
                Some((la.length(), lb.length()))
            } else {
                first_crossing(&la.centerline, &lb.centerline)
            };
            if let Some((sa, sb)) = hit {
                found.push((
                    a,
                    LaneConflict {
                        other: LaneId(b as u32),
                        s_self: sa,
                        s_other: sb,
                        merge,
                    },
                ));
                found.push((
                    b,
                    LaneConflict {
                        other: LaneId(a as u32),
                        s_self: sb,
                        s_other: sa,
                        merge,
                    },
                ));
            }
        }
    }
    for (lane, c) in found {
        lanes[lane].conflicts.push(c);
    }
}

/// Axis-aligned bounds (min, max) of a polyline's points.
fn bounds(points: &[P2]) -> (P2, P2) {
    points.iter().fold((points[0], points[0]), |(lo, hi), p| {
        (
            P2::new(lo.x.min(p.x), lo.y.min(p.y)),
            P2::new(hi.x.max(p.x), hi.y.max(p.y)),
        )
    })
}

fn first_crossing(a: &Polyline, b: &Polyline) -> Option<(f64, f64)> {
    let (pa, pb) = (a.points(), b.points());
    // Lanes whose bounding boxes are apart cannot cross (most pairs in a map
    // with several junctions): skip the segment-by-segment test.
    let ((alo, ahi), (blo, bhi)) = (bounds(pa), bounds(pb));
    if alo.x > bhi.x || blo.x > ahi.x || alo.y > bhi.y || blo.y > ahi.y {
        return None;
    }
    let (ca, cb) = (a.cumulative(), b.cumulative());
    let mut best: Option<(f64, f64)> = None;
    for i in 0..pa.len() - 1 {
        for j in 0..pb.len() - 1 {
            if let Some((_, t, u)) = segment_intersection(&pa[i], &pa[i + 1], &pb[j], &pb[j + 1]) {
                let sa = ca[i] + t * (ca[i + 1] - ca[i]);
                let sb = cb[j] + u * (cb[j + 1] - cb[j]);
                if best.is_none_or(|(s, _)| sa < s) {
                    best = Some((sa, sb));
                }
            }
        }
    }
    best
}
