//! An agent's route through the lane graph: the lanes it has committed to,
//! extended ahead of it by random choices at every fork.

use super::geo::lane_use;
use rand::Rng;
use trafficloop_core::agent::AgentKind;
use trafficloop_core::map::{LaneId, Map};

/// Lanes in driving order; `lanes[cur]` is the lane the agent is on.
#[derive(Debug, Clone)]
pub(crate) struct Route {
    lanes: Vec<LaneId>,
    cur: usize,
    /// Lanes given up front (the ego's planned route) that are still ahead.
    fixed_until: usize,
}

impl Route {
    /// A route starting on `lane`.
    pub(crate) fn new(lane: LaneId) -> Self {
        Self {
            lanes: vec![lane],
            cur: 0,
            fixed_until: 1,
        }
    }

    /// A route that follows `lanes` first (may include neighbour links).
    pub(crate) fn fixed(lanes: &[LaneId]) -> Self {
        Self {
            lanes: lanes.to_vec(),
            cur: 0,
            fixed_until: lanes.len(),
        }
    }

    /// The current lane.
    pub(crate) fn current(&self) -> LaneId {
        self.lanes[self.cur]
    }

    /// The lane `k` steps ahead (0 = current), if known.
    pub(crate) fn ahead(&self, k: usize) -> Option<LaneId> {
        self.lanes.get(self.cur + k).copied()
    }

    /// Moves on to the next lane; false at the end of the route.
    pub(crate) fn advance(&mut self) -> bool {
        if self.cur + 1 < self.lanes.len() {
            self.cur += 1;
            if self.cur > 16 {
                self.lanes.drain(..self.cur);
                self.fixed_until = self.fixed_until.saturating_sub(self.cur);
                self.cur = 0;
            }
            true
        } else {
            false
        }
    }

    /// Replaces the current lane by `lane` (after a lane change) and drops
    /// the lanes ahead, to be chosen again from the new lane.
    pub(crate) fn switch_to(&mut self, lane: LaneId) {
        self.lanes.truncate(self.cur);
        self.lanes.push(lane);
        self.fixed_until = self.fixed_until.min(self.lanes.len());
    }

    /// Forgets the lanes ahead of the current one (chosen again by [`Route::extend`]).
    pub(crate) fn drop_ahead(&mut self) {
        self.lanes.truncate(self.cur + 1);
        self.fixed_until = self.fixed_until.min(self.lanes.len());
    }

    /// The route's next link is a lane change to a neighbour (fixed routes only).
    pub(crate) fn wants_neighbour(&self, map: &Map) -> Option<LaneId> {
        let next = self.ahead(1)?;
        let lane = map.lane(self.current());
        (lane.left == Some(next) || lane.right == Some(next)).then_some(next)
    }

    /// Extends the route by random successor choices until it reaches at
    /// least `distance` metres past arc length `s` on the current lane (or an exit).
    pub(crate) fn extend(
        &mut self,
        map: &Map,
        kind: AgentKind,
        s: f64,
        distance: f64,
        rng: &mut impl Rng,
    ) {
        let mut ahead = map.lane(self.current()).length() - s;
        let mut k = self.cur;
        while ahead < distance {
            if k + 1 < self.lanes.len() {
                k += 1;
                ahead += map.lane(self.lanes[k]).length();
                continue;
            }
            let last = map.lane(self.lanes[k]);
            if last.successors.is_empty() || self.lanes.len() - self.cur > 24 {
                return;
            }
            let Some(next) = choose(map, kind, &last.successors, rng) else {
                return;
            };
            self.lanes.push(next);
        }
    }
}

/// Picks a successor usable by `kind`, preferring its own lane kind.
fn choose(map: &Map, kind: AgentKind, succ: &[LaneId], rng: &mut impl Rng) -> Option<LaneId> {
    let usable = |pref: bool| {
        succ.iter().copied().filter(move |s| {
            let (ok, preferred) = lane_use(kind, map.lane(*s).kind);
            ok && (preferred || !pref)
        })
    };
    let n_pref = usable(true).count();
    let (pref, n) = if n_pref > 0 {
        (true, n_pref)
    } else {
        (false, usable(false).count())
    };
    if n == 0 {
        return None;
    }
    let pick = if n == 1 { 0 } else { rng.random_range(0..n) };
    usable(pref).nth(pick)
}
