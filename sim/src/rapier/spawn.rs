//! Demand: Poisson arrivals per entry lane (one random stream per flow), and
//! the footprint check that admits a queued arrival only when its spawn
//! place is free.

use crate::drivers::mover::Mover;
use crate::drivers::occupancy::Occupancy;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use trafficloop_core::agent::AgentKind;
use trafficloop_core::map::LaneId;

/// Arrivals at one entry lane.
#[derive(Debug, Clone)]
pub(super) struct Arrivals {
    /// Entry lane.
    pub lane: LaneId,
    /// Mean arrivals per second.
    rate: f64,
    /// (kind, weight) mix.
    mix: Vec<(AgentKind, f64)>,
    /// Time of the next arrival (s).
    next: f64,
    /// Arrived but not yet admitted.
    pub pending: u32,
    /// Kind of the first queued arrival (drawn when it arrives).
    pub queued_kind: Option<AgentKind>,
    /// This flow's random stream.
    pub rng: ChaCha8Rng,
}

impl Arrivals {
    /// A Poisson process of `per_hour` arrivals at `lane`.
    pub(super) fn new(
        lane: LaneId,
        per_hour: f64,
        mix: Vec<(AgentKind, f64)>,
        rng: ChaCha8Rng,
    ) -> Self {
        let mut a = Self {
            lane,
            rate: per_hour / 3600.0,
            mix,
            next: 0.0,
            pending: 0,
            queued_kind: None,
            rng,
        };
        a.next = a.gap();
        a
    }

    fn gap(&mut self) -> f64 {
        if self.rate <= 0.0 {
            return f64::INFINITY;
        }
        let u: f64 = self.rng.random();
        -(1.0 - u).ln() / self.rate
    }

    /// Registers every arrival up to time `t`.
    pub(super) fn arrive_until(&mut self, t: f64) {
        while self.next <= t {
            self.pending += 1;
            self.next += self.gap();
        }
        if self.pending > 0 && self.queued_kind.is_none() {
            self.queued_kind = Some(self.draw_kind());
        }
    }

    fn draw_kind(&mut self) -> AgentKind {
        let total: f64 = self.mix.iter().map(|(_, w)| w).sum();
        let mut u = self.rng.random::<f64>() * total;
        for (k, w) in &self.mix {
            if u < *w {
                return *k;
            }
            u -= w;
        }
        self.mix.last().map_or(AgentKind::Vehicle, |(k, _)| *k)
    }

    /// No more arrivals; queued ones are dropped.
    pub(super) fn stop(&mut self) {
        self.rate = 0.0;
        self.next = f64::INFINITY;
        self.pending = 0;
        self.queued_kind = None;
    }

    /// The queued arrival was admitted.
    pub(super) fn admitted(&mut self) {
        self.pending -= 1;
        self.queued_kind = None;
        if self.pending > 0 {
            self.queued_kind = Some(self.draw_kind());
        }
    }
}

/// Room at arc length `s` on `lane` for a footprint of `length`: `None` when
/// it overlaps someone (or cuts in too close ahead of a follower), else
/// the bumper gap to the leader and the leader's speed.
pub(super) fn room(
    occ: &Occupancy,
    agents: &[Mover],
    lane: LaneId,
    s: f64,
    length: f64,
    ped: bool,
) -> Option<Option<(f64, f64)>> {
    let mut leader = None;
    for e in occ.on(lane) {
        let o = &agents[e.agent as usize];
        if ped != (o.kind == AgentKind::Pedestrian) {
            continue;
        }
        let gap_ahead = (e.s - o.length / 2.0) - (s + length / 2.0);
        let gap_behind = (s - length / 2.0) - (e.s + o.length / 2.0);
        let margin = if ped { 0.3 } else { 1.0 };
        if gap_ahead < margin && gap_behind < margin + o.speed * 1.0 {
            return None;
        }
        if gap_ahead >= margin && leader.is_none() {
            leader = Some((gap_ahead, o.speed));
        }
    }
    Some(leader)
}
