//! Progress along a route: the ego's arc length along the route's lanes at
//! the end of the run minus at its start.

use crate::error::MetricsError;
use trafficloop_core::{LaneId, Map, P2};

/// How many route lanes ahead of the current one are searched each step.
const LOOKAHEAD_LANES: usize = 3;

/// Locates positions along a route of lanes (successor links and lane
/// changes to a left/right neighbour, as `EgoSpec::route` allows).
#[derive(Debug, Clone)]
pub struct RouteTracker {
    lanes: Vec<LaneId>,
    /// Route arc length at the start of each lane.
    base: Vec<f64>,
    total: f64,
    current: usize,
}

impl RouteTracker {
    /// Checks the route against the map and lays out its arc length. A lane
    /// reached by a lane change starts where its first point projects onto
    /// the previous lane, so parallel lanes are not counted twice.
    pub fn new(map: &Map, route: &[LaneId]) -> Result<Self, MetricsError> {
        if route.is_empty() {
            return Err(MetricsError::Config {
                field: "route",
                detail: "the ego route has no lanes".into(),
            });
        }
        let n = map.lanes().len();
        let mut base = Vec::with_capacity(route.len());
        for (i, &id) in route.iter().enumerate() {
            if id.index() >= n {
                return Err(MetricsError::Route {
                    lane: id,
                    index: i,
                    detail: format!("the map has only {n} lanes"),
                });
            }
            if i == 0 {
                base.push(0.0);
                continue;
            }
            let prev = map.lane(route[i - 1]);
            let b = if prev.successors.contains(&id) {
                base[i - 1] + prev.length()
            } else if prev.left == Some(id) || prev.right == Some(id) {
                base[i - 1] + prev.position_of(&map.lane(id).centerline.points()[0]).s
            } else {
                return Err(MetricsError::Route {
                    lane: id,
                    index: i,
                    detail: format!(
                        "is neither a successor nor a neighbour of lane {}",
                        route[i - 1]
                    ),
                });
            };
            base.push(b);
        }
        let last = route.len() - 1;
        let total = base[last] + map.lane(route[last]).length();
        Ok(Self {
            lanes: route.to_vec(),
            base,
            total,
            current: 0,
        })
    }

    /// Route length from its start (m).
    pub fn length(&self) -> f64 {
        self.total
    }

    /// Arc length along the route of `p`: projected onto the nearest of the
    /// current lane and the next few (never going back to earlier lanes).
    pub fn locate(&mut self, map: &Map, p: &P2) -> f64 {
        let end = (self.current + 1 + LOOKAHEAD_LANES).min(self.lanes.len());
        let first = map.lane(self.lanes[self.current]).position_of(p);
        let (mut i, mut dist, mut s) = (self.current, first.distance, first.s);
        for j in self.current + 1..end {
            let pos = map.lane(self.lanes[j]).position_of(p);
            if pos.distance < dist {
                (i, dist, s) = (j, pos.distance, pos.s);
            }
        }
        self.current = i;
        self.base[i] + s
    }
}
