//! The lane graph: shortest routes and reachable lane sequences.

use super::{LaneId, Map};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Cost of a lane change in a route search, in metres of driving.
const LANE_CHANGE_COST: f64 = 30.0;

/// A path through the lane graph, starting at arc length `start_s` on the first lane.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneSequence {
    /// Lanes in driving order (successor links only).
    pub lanes: Vec<LaneId>,
    /// Start position on the first lane.
    pub start_s: f64,
    /// Length from `start_s` to the end of the last lane (or the distance cap).
    pub length: f64,
}

/// No route exists.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("no route from lane {from} to lane {to} in the lane graph")]
pub struct RouteError {
    /// Start lane.
    pub from: LaneId,
    /// Goal lane.
    pub to: LaneId,
}

#[derive(PartialEq)]
struct Cost(f64);
impl Eq for Cost {}
impl PartialOrd for Cost {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cost {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

impl Map {
    /// Shortest route (Dijkstra on lane lengths; lane changes to a neighbour
    /// cost a fixed penalty) from `from` to `to`, both lanes included.
    pub fn route(&self, from: LaneId, to: LaneId) -> Result<Vec<LaneId>, RouteError> {
        let n = self.lanes().len();
        let mut dist = vec![f64::INFINITY; n];
        let mut prev: Vec<Option<LaneId>> = vec![None; n];
        let mut heap = BinaryHeap::new();
        dist[from.index()] = 0.0;
        heap.push(Reverse((Cost(0.0), from)));
        while let Some(Reverse((Cost(d), id))) = heap.pop() {
            if id == to {
                break;
            }
            if d > dist[id.index()] {
                continue;
            }
            let lane = self.lane(id);
            let moves = lane.successors.iter().map(|s| (*s, lane.length())).chain(
                lane.left
                    .iter()
                    .chain(lane.right.iter())
                    .map(|s| (*s, LANE_CHANGE_COST)),
            );
            for (next, w) in moves {
                let nd = d + w;
                if nd < dist[next.index()] {
                    dist[next.index()] = nd;
                    prev[next.index()] = Some(id);
                    heap.push(Reverse((Cost(nd), next)));
                }
            }
        }
        if !dist[to.index()].is_finite() {
            return Err(RouteError { from, to });
        }
        let mut path = vec![to];
        while let Some(p) = prev[path.last().unwrap().index()] {
            path.push(p);
        }
        path.reverse();
        Ok(path)
    }

    /// Every lane sequence reachable by successor links from arc length `s`
    /// on `start`, cut at `max_distance` metres (one sequence per branch).
    pub fn reachable_sequences(
        &self,
        start: LaneId,
        s: f64,
        max_distance: f64,
    ) -> Vec<LaneSequence> {
        let mut out = Vec::new();
        let first = self.lane(start).length() - s.clamp(0.0, self.lane(start).length());
        let mut stack = vec![(vec![start], first)];
        while let Some((lanes, len)) = stack.pop() {
            let last = self.lane(*lanes.last().unwrap());
            if len >= max_distance || last.successors.is_empty() || lanes.len() > 64 {
                out.push(LaneSequence {
                    lanes,
                    start_s: s,
                    length: len.min(max_distance),
                });
                continue;
            }
            for succ in last.successors.iter().rev() {
                if lanes.contains(succ) {
                    continue;
                }
                let mut next = lanes.clone();
                next.push(*succ);
                stack.push((next, len + self.lane(*succ).length()));
            }
        }
        out
    }

    /// Lanes reachable from `start` by successor and neighbour links.
    pub fn reachable_from(&self, start: LaneId) -> Vec<bool> {
        let mut seen = vec![false; self.lanes().len()];
        let mut stack = vec![start];
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            let l = self.lane(id);
            stack.extend(
                l.successors
                    .iter()
                    .chain(l.left.iter())
                    .chain(l.right.iter())
                    .copied(),
            );
        }
        seen
    }
}
