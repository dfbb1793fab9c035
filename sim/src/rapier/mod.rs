//! The rapier2d backend: an embedded traffic simulation where every agent is
//! a kinematic rigid body (collisions from rapier's narrow phase) driven by
//! its own driver model from [`crate::drivers`] (IDM car following along its
//! route, MOBIL lane changes, pure pursuit + kinematic bicycle steering, gap
//! acceptance at unsignalised conflicts, pedestrians at crosswalks), with
//! fixed-time signals. This module owns the physics world, spawning and the
//! order of one step; the drivers own every decision.
//!
//! Determinism: all randomness comes from ChaCha8 streams derived from the
//! seed, one per purpose (driver parameters, route choices, noise, each
//! flow's arrivals, each pedestrian entry), and agents are processed in id
//! order, so one seed gives bit-identical tracks.

mod labels;
mod spawn;
mod step;
pub(crate) mod world;

use crate::drivers::geo::LaneGeo;
use crate::drivers::mover::Mover;
use crate::drivers::occupancy::Occupancy;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use spawn::Arrivals;
use std::sync::Arc;
use trafficloop_core::agent::{AgentId, AgentKind, AgentState};
use trafficloop_core::map::{Lane, LaneId, LaneKind, Map, SignalId, SignalState};
use trafficloop_core::simulator::{EgoCommand, SimError, SimEvent, Simulator};
use trafficloop_core::traffic::TrafficConfig;
use world::PhysicsWorld;

/// Random stream ids (ChaCha stream numbers) per purpose.
mod stream {
    pub const DRIVERS: u64 = 1;
    pub const ROUTES: u64 = 2;
    pub const NOISE: u64 = 3;
    /// Flow `i` uses `FLOWS + i`.
    pub const FLOWS: u64 = 1 << 20;
    /// Pedestrian entry `i` uses `PEDESTRIANS + i`.
    pub const PEDESTRIANS: u64 = 1 << 30;
}

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// The embedded rapier2d traffic simulator (see the module docs).
#[derive(Clone)]
pub struct RapierSim {
    map: Arc<Map>,
    traffic: TrafficConfig,
    geo: Vec<LaneGeo>,
    /// Crosswalk index of each sidewalk lane that is a crosswalk.
    cw_of_lane: Vec<Option<usize>>,
    /// Sidewalk lane of each crosswalk.
    cw_lane: Vec<Option<trafficloop_core::map::LaneId>>,
    step: u64,
    agents: Vec<Mover>,
    states: Vec<AgentState>,
    events: Vec<SimEvent>,
    world: PhysicsWorld,
    occ: Occupancy,
    flows: Vec<Arrivals>,
    walkers: Vec<Arrivals>,
    rng_drivers: ChaCha8Rng,
    rng_routes: ChaCha8Rng,
    rng_noise: ChaCha8Rng,
    next_id: u32,
    signals: Vec<SignalState>,
    ego_command: Option<EgoCommand>,
    ego_spawned: bool,
    scratch: step::Scratch,
}

impl RapierSim {
    /// The lane `target` means for an ego on `cur` (`Some(None)`: keep the
    /// lane): the lane itself or a neighbour; or, for a plan made on the
    /// state of a step that ended on `cur`'s predecessor (a neighbour of
    /// that predecessor), the neighbour of `cur` continuing it, or no lane
    /// change when `cur` has none (a junction lane). `None`: `target` is
    /// nowhere near the ego.
    fn target_on(&self, cur: &Lane, target: LaneId) -> Option<Option<LaneId>> {
        if target == cur.id || cur.left == Some(target) || cur.right == Some(target) {
            return Some(Some(target));
        }
        let continuing = [cur.left, cur.right].into_iter().flatten().find(|&n| {
            let n = self.map.lane(n);
            n.predecessors.contains(&target) || n.successors.contains(&target)
        });
        if continuing.is_some() {
            return Some(continuing);
        }
        let beside_previous = cur.predecessors.iter().any(|&p| {
            let p = self.map.lane(p);
            p.left == Some(target) || p.right == Some(target)
        });
        beside_previous.then_some(None)
    }
    /// Sets up a simulation of `traffic` on `map`, seeded with `seed`.
    /// Fails with a message naming the bad field when the traffic does not
    /// fit the map (unknown lanes, sidewalk entries, bad rates or mixes).
    pub fn new(map: Arc<Map>, traffic: TrafficConfig, seed: u64) -> Result<Self, SimError> {
        validate(&map, &traffic)?;
        let geo = crate::drivers::geo::build(&map);
        let mut cw_of_lane = vec![None; map.lanes().len()];
        let mut cw_lane = Vec::new();
        for (i, c) in map.crosswalks().iter().enumerate() {
            if let Some(l) = c.lane {
                cw_of_lane[l.index()] = Some(i);
            }
            cw_lane.push(c.lane);
        }
        let mut sim = Self {
            occ: Occupancy::new(map.lanes().len()),
            map,
            traffic,
            geo,
            cw_of_lane,
            cw_lane,
            step: 0,
            agents: Vec::new(),
            states: Vec::new(),
            events: Vec::new(),
            world: PhysicsWorld::new(),
            flows: Vec::new(),
            walkers: Vec::new(),
            rng_drivers: rng(seed, stream::DRIVERS),
            rng_routes: rng(seed, stream::ROUTES),
            rng_noise: rng(seed, stream::NOISE),
            next_id: 0,
            signals: Vec::new(),
            ego_command: None,
            ego_spawned: false,
            scratch: step::Scratch::default(),
        };
        sim.reset(seed)?;
        Ok(sim)
    }

    /// Agents waiting at the entries because their spawn place is occupied.
    pub fn queued_arrivals(&self) -> u32 {
        self.flows.iter().map(|f| f.pending).sum()
    }

    /// Stops all further arrivals (and drops queued ones), e.g. to watch a
    /// jam dissolve or to let a scenario drain at its end.
    pub fn stop_demand(&mut self) {
        for f in self.flows.iter_mut().chain(self.walkers.iter_mut()) {
            f.stop();
        }
    }

    fn signal_states_at(&self, t: f64) -> Vec<SignalState> {
        self.map
            .signal_heads()
            .iter()
            .map(|h| self.map.signal_state(h, t))
            .collect()
    }
}

fn validate(map: &Map, traffic: &TrafficConfig) -> Result<(), SimError> {
    let bad = |what: String| Err(SimError::Setup(what));
    if !(traffic.dt > 0.0 && traffic.dt.is_finite()) {
        return bad(format!(
            "traffic.dt must be a positive number of seconds, got {}",
            traffic.dt
        ));
    }
    let n = map.lanes().len();
    for (i, f) in traffic.flows.iter().enumerate() {
        if f.lane.index() >= n {
            return bad(format!(
                "flows[{i}].lane {} does not exist: map `{}` has {n} lanes",
                f.lane,
                map.name()
            ));
        }
        if map.lane(f.lane).kind == LaneKind::Sidewalk {
            return bad(format!(
                "flows[{i}].lane {} is a sidewalk; pedestrians come from pedestrians_per_hour",
                f.lane
            ));
        }
        if !(f.per_hour >= 0.0 && f.per_hour.is_finite()) {
            return bad(format!(
                "flows[{i}].per_hour must be >= 0, got {}",
                f.per_hour
            ));
        }
        let total: f64 = f.mix.weights.iter().map(|(_, w)| *w).sum();
        if f.mix
            .weights
            .iter()
            .any(|(_, w)| !(*w >= 0.0 && w.is_finite()))
            || total.is_nan()
            || total <= 0.0
        {
            return bad(format!(
                "flows[{i}].mix needs non-negative weights with a positive sum"
            ));
        }
        if f.mix
            .weights
            .iter()
            .any(|(k, w)| *k == AgentKind::Pedestrian && *w > 0.0)
        {
            return bad(format!(
                "flows[{i}].mix has pedestrians; use pedestrians_per_hour instead"
            ));
        }
    }
    if !(traffic.pedestrians_per_hour >= 0.0 && traffic.pedestrians_per_hour.is_finite()) {
        return bad(format!(
            "pedestrians_per_hour must be >= 0, got {}",
            traffic.pedestrians_per_hour
        ));
    }
    if let Some(ego) = &traffic.ego {
        if ego.route.is_empty() {
            return bad("ego.route is empty: give at least the start lane".into());
        }
        for (k, l) in ego.route.iter().enumerate() {
            if l.index() >= n {
                return bad(format!(
                    "ego.route[{k}] = lane {l} does not exist (map has {n} lanes)"
                ));
            }
            if k > 0 {
                let prev = map.lane(ego.route[k - 1]);
                if !(prev.successors.contains(l) || prev.left == Some(*l) || prev.right == Some(*l))
                {
                    return bad(format!(
                        "ego.route[{k}] = lane {l} is neither a successor nor a neighbour of lane {}",
                        prev.id
                    ));
                }
            }
        }
        if !(ego.desired_speed > 0.0 && ego.desired_speed.is_finite()) {
            return bad(format!(
                "ego.desired_speed must be > 0 m/s, got {}",
                ego.desired_speed
            ));
        }
    }
    Ok(())
}

impl Simulator for RapierSim {
    fn backend(&self) -> &'static str {
        "rapier"
    }

    fn reset(&mut self, seed: u64) -> Result<(), SimError> {
        self.step = 0;
        self.agents.clear();
        self.states.clear();
        self.events.clear();
        self.world = PhysicsWorld::new();
        self.occ = Occupancy::new(self.map.lanes().len());
        self.rng_drivers = rng(seed, stream::DRIVERS);
        self.rng_routes = rng(seed, stream::ROUTES);
        self.rng_noise = rng(seed, stream::NOISE);
        self.flows = self
            .traffic
            .flows
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let mix = if self.map.lane(f.lane).kind == LaneKind::Bike {
                    vec![(AgentKind::Cyclist, 1.0)]
                } else {
                    f.mix.weights.clone()
                };
                Arrivals::new(f.lane, f.per_hour, mix, rng(seed, stream::FLOWS + i as u64))
            })
            .collect();
        self.walkers = self
            .map
            .entry_lanes()
            .filter(|l| l.kind == LaneKind::Sidewalk)
            .enumerate()
            .map(|(i, l)| {
                Arrivals::new(
                    l.id,
                    self.traffic.pedestrians_per_hour,
                    vec![(AgentKind::Pedestrian, 1.0)],
                    rng(seed, stream::PEDESTRIANS + i as u64),
                )
            })
            .collect();
        self.next_id = 0;
        self.signals = self.signal_states_at(0.0);
        self.ego_command = None;
        self.ego_spawned = false;
        Ok(())
    }

    fn step(&mut self) -> Result<(), SimError> {
        self.advance()
    }

    fn step_index(&self) -> u64 {
        self.step
    }

    fn dt(&self) -> f64 {
        self.traffic.dt
    }

    fn agents(&self) -> &[AgentState] {
        &self.states
    }

    fn map(&self) -> &Arc<Map> {
        &self.map
    }

    fn set_ego_command(&mut self, command: EgoCommand) -> Result<(), SimError> {
        if self.traffic.ego.is_none() {
            return Err(SimError::NoEgo);
        }
        if !command.acceleration.is_finite() {
            return Err(SimError::Step {
                step: self.step,
                reason: "ego acceleration is not finite".into(),
            });
        }
        let mut command = command;
        if let Some(t) = command.target_lane
            && let Some(ego) = self.agents.iter().find(|a| a.is_ego)
        {
            let cur = self.map.lane(ego.route.current());
            let Some(resolved) = self.target_on(cur, t) else {
                return Err(SimError::Step {
                    step: self.step,
                    reason: format!(
                        "ego target_lane {t} is not the current lane {} or one of its neighbours",
                        cur.id
                    ),
                });
            };
            command.target_lane = resolved;
        }
        self.ego_command = Some(command);
        Ok(())
    }

    fn ego(&self) -> Option<AgentId> {
        self.agents.iter().find(|a| a.is_ego).map(|a| a.id)
    }

    fn events(&self) -> &[SimEvent] {
        &self.events
    }

    fn signal_states(&self) -> Vec<(SignalId, SignalState)> {
        self.map
            .signal_heads()
            .iter()
            .zip(&self.signals)
            .map(|(h, s)| (h.id, *s))
            .collect()
    }

    fn fork(&self) -> Option<Box<dyn Simulator>> {
        Some(Box::new(self.clone()))
    }
}
