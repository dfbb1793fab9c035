//! Mergeable closed-loop statistics: the ego's and the background traffic's.
//! Counts are integers, distances [`ExactSum`]s and extremes min/max, so a
//! merge in any order gives the same bits.

use super::collisions::{CollisionRecord, CollisionType};
use super::comfort::ComfortStats;
use crate::exact::ExactSum;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use trafficloop_core::AgentKind;

/// The ego vehicle over one or more episodes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EgoStats {
    /// Episodes in which an ego was present.
    pub episodes: u64,
    /// Steps the ego was observed.
    pub steps: u64,
    /// Distance driven (m).
    pub distance_m: ExactSum,
    /// Collisions involving the ego.
    pub collisions: u64,
    /// Of those, the ego at fault.
    pub at_fault_collisions: u64,
    /// By the partner's kind.
    pub collisions_by_partner: BTreeMap<AgentKind, u64>,
    /// By collision type.
    pub collisions_by_type: BTreeMap<CollisionType, u64>,
    /// Steps with the ego's centre outside the drivable area.
    pub offroad_steps: u64,
    /// `SimEvent::OffRoad` events of the ego.
    pub offroad_events: u64,
    /// Steps with some agent's time to collision below the threshold.
    pub ttc_violations: u64,
    /// Smallest time to collision seen within the threshold (s).
    pub min_ttc_s: Option<f64>,
    /// Episodes with a route (progress is measured for these).
    pub route_episodes: u64,
    /// Progress along the route, summed over episodes (m).
    pub progress_m: ExactSum,
    /// Route length ahead of the ego's start, summed over episodes (m).
    pub route_remaining_m: ExactSum,
    /// Ride comfort.
    pub comfort: ComfortStats,
}

impl EgoStats {
    /// Counts one collision of the ego (`ego_at_fault` from the geometry).
    pub fn add_collision(
        &mut self,
        partner: AgentKind,
        record: &CollisionRecord,
        ego_at_fault: bool,
    ) {
        self.collisions += 1;
        self.at_fault_collisions += u64::from(ego_at_fault);
        *self.collisions_by_partner.entry(partner).or_default() += 1;
        *self
            .collisions_by_type
            .entry(record.collision_type)
            .or_default() += 1;
    }

    /// Adds another (exact).
    pub fn merge(&mut self, o: &EgoStats) {
        self.episodes += o.episodes;
        self.steps += o.steps;
        self.distance_m.merge(&o.distance_m);
        self.collisions += o.collisions;
        self.at_fault_collisions += o.at_fault_collisions;
        merge_counts(&mut self.collisions_by_partner, &o.collisions_by_partner);
        merge_counts(&mut self.collisions_by_type, &o.collisions_by_type);
        self.offroad_steps += o.offroad_steps;
        self.offroad_events += o.offroad_events;
        self.ttc_violations += o.ttc_violations;
        self.min_ttc_s = min_opt(self.min_ttc_s, o.min_ttc_s);
        self.route_episodes += o.route_episodes;
        self.progress_m.merge(&o.progress_m);
        self.route_remaining_m.merge(&o.route_remaining_m);
        self.comfort.merge(&o.comfort);
    }
}

/// Background agents (everyone but the ego).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrafficStats {
    /// Agent-steps observed.
    pub agent_steps: u64,
    /// Agent-steps of on-road kinds with the centre outside the drivable area.
    pub offroad_agent_steps: u64,
    /// `SimEvent::OffRoad` events of background agents.
    pub offroad_events: u64,
    /// Collisions between two background agents.
    pub background_collisions: u64,
    /// Of those, by kind pair (`"bus-vehicle"`, names in sorted order).
    pub collisions_by_kinds: BTreeMap<String, u64>,
    /// Of those, by collision type.
    pub collisions_by_type: BTreeMap<CollisionType, u64>,
    /// Distance driven by background agents (m).
    pub distance_m: ExactSum,
}

impl TrafficStats {
    /// Counts one collision between background agents.
    pub fn add_collision(&mut self, record: &CollisionRecord) {
        self.background_collisions += 1;
        let (a, b) = (record.kinds.0.as_str(), record.kinds.1.as_str());
        let pair = if a <= b {
            format!("{a}-{b}")
        } else {
            format!("{b}-{a}")
        };
        *self.collisions_by_kinds.entry(pair).or_default() += 1;
        *self
            .collisions_by_type
            .entry(record.collision_type)
            .or_default() += 1;
    }

    /// Adds another (exact).
    pub fn merge(&mut self, o: &TrafficStats) {
        self.agent_steps += o.agent_steps;
        self.offroad_agent_steps += o.offroad_agent_steps;
        self.offroad_events += o.offroad_events;
        self.background_collisions += o.background_collisions;
        merge_counts(&mut self.collisions_by_kinds, &o.collisions_by_kinds);
        merge_counts(&mut self.collisions_by_type, &o.collisions_by_type);
        self.distance_m.merge(&o.distance_m);
    }
}

/// Ego and traffic together: what one run (or a merged suite) produced.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoopStats {
    /// The ego.
    pub ego: EgoStats,
    /// Everyone else.
    pub traffic: TrafficStats,
}

impl ClosedLoopStats {
    /// Adds another (exact).
    pub fn merge(&mut self, o: &ClosedLoopStats) {
        self.ego.merge(&o.ego);
        self.traffic.merge(&o.traffic);
    }
}

fn merge_counts<K: Ord + Clone>(into: &mut BTreeMap<K, u64>, from: &BTreeMap<K, u64>) {
    for (k, v) in from {
        *into.entry(k.clone()).or_default() += v;
    }
}

pub(crate) fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}
