//! Closed-loop driving metrics (defined in README, Metrics): collisions
//! (count, rate per km, partner kind, at fault), off-road time, time to
//! collision under a threshold, progress along the route and comfort — for
//! the ego — and collisions and off-road agent-steps for the background
//! traffic.
//!
//! Feed a [`ClosedLoopRecorder`] every step's agents and events, then
//! [`ClosedLoopRecorder::finish`] gives [`ClosedLoopStats`], which merge
//! exactly across runs and summarise to [`ClosedLoopSummary`] and
//! [`TrafficSummary`] (summary.json names: README, Outputs of
//! `trafficloop run`).

pub mod collisions;
pub mod comfort;
pub mod progress;
pub mod stats;
pub mod summary;
pub mod ttc;

pub use collisions::{CollisionRecord, CollisionType, classify_collision};
pub use comfort::{ComfortLimits, ComfortStats, ComfortTracker};
pub use progress::RouteTracker;
pub use stats::{ClosedLoopStats, EgoStats, TrafficStats};
pub use summary::{ClosedLoopSummary, TrafficSummary};
pub use ttc::time_to_collision;

use crate::error::MetricsError;
use crate::validate::MAX_COORDINATE_M;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
use trafficloop_core::{AgentId, AgentState, LaneId, Map, P2, SimEvent};

/// Settings of the closed-loop metrics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoopConfig {
    /// Step length (s).
    pub dt: f64,
    /// A step is a TTC violation when the ego's time to collision with some
    /// agent is below this (s); default 0.95 (nuPlan).
    pub ttc_threshold_s: f64,
    /// Ignore agents whose centre is behind the ego (a tailgater closing in
    /// is not the ego's risk), as nuPlan does. Default true.
    pub ttc_ignore_behind: bool,
    /// Speed under which an agent counts as stopped (m/s), for at-fault rules.
    pub stopped_speed_mps: f64,
    /// Comfort thresholds.
    pub comfort: ComfortLimits,
}

impl Default for ClosedLoopConfig {
    fn default() -> Self {
        Self {
            dt: 0.1,
            ttc_threshold_s: 0.95,
            ttc_ignore_behind: true,
            stopped_speed_mps: 0.05,
            comfort: ComfortLimits::default(),
        }
    }
}

impl ClosedLoopConfig {
    fn check(&self) -> Result<(), MetricsError> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(MetricsError::Config {
                    field,
                    detail: format!("must be a positive number, got {v}"),
                })
            }
        };
        positive("dt", self.dt)?;
        positive("ttc_threshold_s", self.ttc_threshold_s)?;
        positive("stopped_speed_mps", self.stopped_speed_mps)
    }
}

/// Watches one run step by step.
#[derive(Debug)]
pub struct ClosedLoopRecorder {
    cfg: ClosedLoopConfig,
    map: Arc<Map>,
    route: Option<RouteTracker>,
    route_start: Option<f64>,
    route_last: f64,
    last_step: Option<u64>,
    previous: BTreeMap<AgentId, (u64, P2)>,
    comfort: ComfortTracker,
    collisions: Vec<CollisionRecord>,
    ego_id: Option<AgentId>,
    stats: ClosedLoopStats,
}

impl ClosedLoopRecorder {
    /// A recorder for a run on `map`; `ego_route` (the ego's lanes) enables
    /// the progress metric.
    pub fn new(
        map: Arc<Map>,
        ego_route: Option<&[LaneId]>,
        cfg: ClosedLoopConfig,
    ) -> Result<Self, MetricsError> {
        cfg.check()?;
        let route = ego_route.map(|r| RouteTracker::new(&map, r)).transpose()?;
        Ok(Self {
            cfg,
            map,
            route,
            route_start: None,
            route_last: 0.0,
            last_step: None,
            previous: BTreeMap::new(),
            comfort: ComfortTracker::default(),
            collisions: Vec::new(),
            ego_id: None,
            stats: ClosedLoopStats::default(),
        })
    }

    /// Every collision seen so far, classified.
    pub fn collisions(&self) -> &[CollisionRecord] {
        &self.collisions
    }

    /// Observes the agents present at `step` (as `Simulator::agents`, the
    /// ego marked `is_ego`) and the events of that step.
    pub fn observe(
        &mut self,
        step: u64,
        agents: &[AgentState],
        events: &[SimEvent],
    ) -> Result<(), MetricsError> {
        if let Some(prev) = self.last_step
            && step <= prev
        {
            return Err(MetricsError::StepOrder {
                step,
                previous: prev,
            });
        }
        for a in agents.iter().filter(|a| a.valid) {
            check_state(step, a)?;
        }
        self.last_step = Some(step);
        let ego = agents.iter().find(|a| a.valid && a.is_ego).copied();
        let mut ego_moved = 0.0;
        for a in agents.iter().filter(|a| a.valid) {
            let moved = match self.previous.insert(a.id, (step, a.position)) {
                Some((s, p)) if s + 1 == step => (a.position - p).norm(),
                _ => 0.0,
            };
            if a.is_ego {
                ego_moved = moved;
                continue;
            }
            let t = &mut self.stats.traffic;
            t.agent_steps += 1;
            t.distance_m.add(moved);
            if a.kind.is_on_road() && !self.map.in_drivable_area(&a.position) {
                t.offroad_agent_steps += 1;
            }
        }
        self.previous.retain(|_, (s, _)| *s == step);
        if let Some(e) = ego {
            self.observe_ego(step, &e, agents, ego_moved);
        }
        for ev in events {
            self.observe_event(ev, agents, ego.map(|e| e.id));
        }
        Ok(())
    }

    fn observe_ego(&mut self, step: u64, e: &AgentState, agents: &[AgentState], moved: f64) {
        self.ego_id = Some(e.id);
        let st = &mut self.stats.ego;
        if st.steps == 0 {
            st.episodes = 1;
        }
        st.steps += 1;
        st.distance_m.add(moved);
        if !self.map.in_drivable_area(&e.position) {
            st.offroad_steps += 1;
        }
        let mut min_ttc: Option<f64> = None;
        for o in agents.iter().filter(|o| o.valid && o.id != e.id) {
            if self.cfg.ttc_ignore_behind
                && (o.position - e.position).dot(&trafficloop_core::geom::unit(e.heading)) < 0.0
            {
                continue;
            }
            if let Some(t) = time_to_collision(e, o, self.cfg.ttc_threshold_s) {
                min_ttc = stats::min_opt(min_ttc, Some(t));
            }
        }
        if let Some(t) = min_ttc {
            if t < self.cfg.ttc_threshold_s {
                st.ttc_violations += 1;
            }
            st.min_ttc_s = stats::min_opt(st.min_ttc_s, Some(t));
        }
        if let Some(route) = &mut self.route {
            let s = route.locate(&self.map, &e.position);
            if self.route_start.is_none() {
                self.route_start = Some(s);
            }
            self.route_last = s;
        }
        self.comfort
            .observe(step, e, self.cfg.dt, &self.cfg.comfort);
    }

    fn observe_event(&mut self, ev: &SimEvent, agents: &[AgentState], ego: Option<AgentId>) {
        match ev {
            SimEvent::Collision {
                step,
                a,
                b,
                kinds,
                relative_speed,
            } => {
                let state = |id: &AgentId| agents.iter().find(|s| s.id == *id && s.valid);
                let (collision_type, at_fault) = match (state(a), state(b)) {
                    (Some(sa), Some(sb)) => classify_collision(sa, sb, self.cfg.stopped_speed_mps),
                    _ => (CollisionType::Unknown, None),
                };
                let record = CollisionRecord {
                    step: *step,
                    a: *a,
                    b: *b,
                    kinds: *kinds,
                    relative_speed: *relative_speed,
                    collision_type,
                    at_fault,
                };
                let ego_id = ego.or(self.ego_id);
                if ego_id == Some(*a) || ego_id == Some(*b) {
                    let partner = if ego_id == Some(*a) { kinds.1 } else { kinds.0 };
                    self.stats.ego.add_collision(
                        partner,
                        &record,
                        at_fault.is_some() && at_fault == ego_id,
                    );
                } else {
                    self.stats.traffic.add_collision(&record);
                }
                self.collisions.push(record);
            }
            SimEvent::OffRoad { agent, .. } => {
                if ego.or(self.ego_id) == Some(*agent) {
                    self.stats.ego.offroad_events += 1;
                } else {
                    self.stats.traffic.offroad_events += 1;
                }
            }
            _ => {}
        }
    }

    /// Ends the run: adds the route progress and the comfort counts.
    pub fn finish(mut self) -> ClosedLoopStats {
        let ego = &mut self.stats.ego;
        if let (Some(route), Some(start)) = (&self.route, self.route_start) {
            ego.route_episodes = 1;
            ego.progress_m.add(self.route_last - start);
            ego.route_remaining_m.add(route.length() - start);
        }
        ego.comfort = self.comfort.stats;
        self.stats
    }
}

/// Rejects NaN/infinite states and absurd coordinates, naming agent and step.
fn check_state(step: u64, a: &AgentState) -> Result<(), MetricsError> {
    let fields = [
        ("position", a.position.x, a.position.y),
        ("velocity", a.velocity.x, a.velocity.y),
        ("acceleration", a.acceleration.x, a.acceleration.y),
        ("heading/size", a.heading, a.length + a.width),
    ];
    for (what, x, y) in fields {
        if !x.is_finite() || !y.is_finite() {
            return Err(MetricsError::NonFinite {
                agent: a.id,
                what: what.to_string(),
                step,
            });
        }
    }
    for v in [a.position.x, a.position.y] {
        if v.abs() > MAX_COORDINATE_M {
            return Err(MetricsError::OutOfRange {
                agent: a.id,
                what: "position".into(),
                step,
                value: v,
            });
        }
    }
    Ok(())
}
