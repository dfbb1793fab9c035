//! Who is on which lane, sorted by arc length: the index that makes leader
//! and follower look-ups O(1) instead of a scan over every agent.

use super::mover::Mover;
use trafficloop_core::map::{LaneId, Map};

/// One agent on one lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Entry {
    /// Arc length of its centre on the lane.
    pub s: f64,
    /// Index into the simulation's agent vector.
    pub agent: u32,
}

/// Agents per lane, sorted by arc length (ties by agent index).
#[derive(Debug, Default, Clone)]
pub(crate) struct Occupancy {
    lists: Vec<Vec<Entry>>,
    used: Vec<u32>,
    /// For each agent, its position in the list of its current lane.
    pub slot: Vec<u32>,
}

impl Occupancy {
    /// An empty index for `lanes` lanes.
    pub(crate) fn new(lanes: usize) -> Self {
        Self {
            lists: vec![Vec::new(); lanes],
            used: Vec::new(),
            slot: Vec::new(),
        }
    }

    /// Agents on `lane`, by arc length.
    pub(crate) fn on(&self, lane: LaneId) -> &[Entry] {
        &self.lists[lane.index()]
    }

    fn push(&mut self, lane: LaneId, e: Entry) {
        let l = &mut self.lists[lane.index()];
        if l.is_empty() {
            self.used.push(lane.0);
        }
        l.push(e);
    }

    /// Rebuilds the index from the agents' current positions. Agents
    /// changing lanes are listed on both lanes until the change is done.
    pub(crate) fn rebuild(&mut self, map: &Map, agents: &[Mover]) {
        for &l in &self.used {
            self.lists[l as usize].clear();
        }
        self.used.clear();
        for (i, a) in agents.iter().enumerate() {
            if a.gone {
                continue;
            }
            self.push(
                a.route.current(),
                Entry {
                    s: a.s,
                    agent: i as u32,
                },
            );
            if let Some(lc) = a.lc
                && lc.s_from <= map.lane(lc.from).length()
            {
                self.push(
                    lc.from,
                    Entry {
                        s: lc.s_from,
                        agent: i as u32,
                    },
                );
            }
        }
        self.slot.clear();
        self.slot.resize(agents.len(), u32::MAX);
        for &l in &self.used {
            let list = &mut self.lists[l as usize];
            list.sort_unstable_by(|a, b| a.s.total_cmp(&b.s).then(a.agent.cmp(&b.agent)));
            for (k, e) in list.iter().enumerate() {
                if agents[e.agent as usize].route.current().0 == l {
                    self.slot[e.agent as usize] = k as u32;
                }
            }
        }
    }

    /// First entry on `lane` strictly ahead of arc length `s` (skipping `me`).
    pub(crate) fn first_after(&self, lane: LaneId, s: f64, me: u32) -> Option<Entry> {
        let l = self.on(lane);
        let k = l.partition_point(|e| e.s <= s);
        l[k..].iter().find(|e| e.agent != me).copied()
    }

    /// Last entry on `lane` at or behind arc length `s` (skipping `me`).
    pub(crate) fn last_before(&self, lane: LaneId, s: f64, me: u32) -> Option<Entry> {
        let l = self.on(lane);
        let k = l.partition_point(|e| e.s <= s);
        l[..k].iter().rev().find(|e| e.agent != me).copied()
    }
}
