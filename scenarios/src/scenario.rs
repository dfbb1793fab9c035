//! A scenario instantiated for one seed: the map built, demand resolved to
//! entry lanes and the ego route resolved to lanes — everything a backend
//! needs (`RapierSim::new(scenario.map, scenario.traffic, scenario.seed)`).

use crate::error::ScenarioError;
use crate::file::RouteFile;
use crate::spec::{Backend, ScenarioSpec};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use trafficloop_core::map::NamedLanes;
use trafficloop_core::traffic::{AgentMix, EgoSpec, Flow};
use trafficloop_core::{AgentKind, LaneId, LaneKind, Map, TrafficConfig};

/// When and how the runner forecasts (`[forecasting]`; defaults are the
/// Argoverse 1 setting: 20 observed + 30 future steps, once a second, 6 modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForecastSettings {
    /// Observed history steps.
    pub obs_steps: usize,
    /// Forecast horizon in steps.
    pub fut_steps: usize,
    /// Forecast every N steps.
    pub every: usize,
    /// Modes K.
    pub modes: usize,
}

impl Default for ForecastSettings {
    fn default() -> Self {
        Self {
            obs_steps: 20,
            fut_steps: 30,
            every: 10,
            modes: 6,
        }
    }
}

/// One runnable scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Scenario name.
    pub name: String,
    /// Run seed.
    pub seed: u64,
    /// Backend.
    pub backend: Backend,
    /// The built map. Empty for SUMO scenarios: their backend parses the
    /// network (the runner reads it from `Simulator::map`).
    pub map: Arc<Map>,
    /// Named exit groups of the map (entries are in `map.entries()`).
    pub exits: Vec<NamedLanes>,
    /// Demand, drivers and ego, resolved to lanes (SUMO scenarios: only the
    /// step length; their demand is in `backend`).
    pub traffic: TrafficConfig,
    /// Scored time after the warm-up (s).
    pub duration_s: f64,
    /// Warm-up (s).
    pub warmup_s: f64,
    /// Forecasting settings.
    pub forecasting: ForecastSettings,
}

impl Scenario {
    /// Total steps to simulate (warm-up + duration).
    pub fn total_steps(&self) -> u64 {
        ((self.warmup_s + self.duration_s) / self.traffic.dt).round() as u64
    }

    /// Steps of warm-up before scoring.
    pub fn warmup_steps(&self) -> u64 {
        (self.warmup_s / self.traffic.dt).round() as u64
    }
}

impl ScenarioSpec {
    /// Builds the map for `seed` and resolves demand and the ego route.
    /// SUMO scenarios have no generated map: their backend reads `[sumo]`.
    pub fn instantiate(&self, seed: u64) -> Result<Scenario, ScenarioError> {
        if let Some(r) = &self.randomize {
            return crate::randomize::member_of(self, r, seed)?.instantiate(seed);
        }
        let Some(params) = &self.map else {
            return self.instantiate_sumo(seed);
        };
        let generated = params
            .generate(seed)
            .map_err(|p| self.error(&format!("map.{}", p.field), p.message))?;
        let exits = generated.exits.clone();
        let map = Map::build(generated.spec)
            .map_err(|e| self.error("map", format!("the generated map is invalid: {e}")))?;
        let flows = self.flows(&map)?;
        let ego = self
            .ego
            .as_ref()
            .map(|_| self.ego_spec(&map, &exits))
            .transpose()?;
        let traffic = TrafficConfig {
            dt: self.dt,
            flows,
            pedestrians_per_hour: self.demand.pedestrians_per_hour,
            drivers: self.drivers.clone(),
            ego,
        };
        Ok(Scenario {
            name: self.name.clone(),
            seed,
            backend: self.backend.clone(),
            map: Arc::new(map),
            exits,
            traffic,
            duration_s: self.duration_s,
            warmup_s: self.warmup_s,
            forecasting: self.forecasting,
        })
    }

    /// A SUMO scenario: network and demand stay in `[sumo]` (the backend
    /// builds them from the seed), so the map here is empty.
    fn instantiate_sumo(&self, seed: u64) -> Result<Scenario, ScenarioError> {
        if self.ego.is_some() {
            return Err(self.error(
                "ego",
                "is not supported with backend = \"sumo\" yet (an ego route names rapier map entries and exits); remove [ego] or use a rapier scenario",
            ));
        }
        let map = Map::build(Default::default())
            .map_err(|e| self.error("backend", format!("empty map: {e}")))?;
        Ok(Scenario {
            name: self.name.clone(),
            seed,
            backend: self.backend.clone(),
            map: Arc::new(map),
            exits: Vec::new(),
            traffic: TrafficConfig {
                dt: self.dt,
                flows: Vec::new(),
                pedestrians_per_hour: 0.0,
                drivers: self.drivers.clone(),
                ego: None,
            },
            duration_s: self.duration_s,
            warmup_s: self.warmup_s,
            forecasting: self.forecasting,
        })
    }

    /// Splits each entry group's veh/h evenly over its vehicle lanes; the
    /// cyclist share goes to the group's bike lanes, or into the vehicle
    /// lanes' mix when it has none.
    fn flows(&self, map: &Map) -> Result<Vec<Flow>, ScenarioError> {
        let names: Vec<&str> = map.entries().iter().map(|e| e.name.as_str()).collect();
        let wants_vehicles = self.demand.default_per_hour > 0.0
            || self
                .demand
                .flows
                .iter()
                .any(|(_, per_hour)| *per_hour > 0.0);
        if names.is_empty() && wants_vehicles && self.ego.is_none() {
            return Err(self.error(
                "map",
                "has no entries, so no vehicle can enter and the run would have no traffic: \
                 give a custom map [[map.entries]] (name and lanes), or set demand to 0",
            ));
        }
        for (i, (entry, _)) in self.demand.flows.iter().enumerate() {
            if !names.contains(&entry.as_str()) {
                return Err(self.error(
                    &format!("demand.flows[{i}].entry"),
                    format!(
                        "unknown entry `{entry}`; this map's entries are: {}",
                        names.join(", ")
                    ),
                ));
            }
        }
        let share = self.demand.cyclist_share;
        let mut flows = Vec::new();
        for group in map.entries() {
            let per_hour = self
                .demand
                .flows
                .iter()
                .find(|(e, _)| *e == group.name)
                .map(|(_, v)| *v)
                .unwrap_or(self.demand.default_per_hour);
            let of_kind = |k: LaneKind| -> Vec<LaneId> {
                group
                    .lanes
                    .iter()
                    .copied()
                    .filter(|l| map.lane(*l).kind == k)
                    .collect()
            };
            let (vehicle, bike) = (of_kind(LaneKind::Vehicle), of_kind(LaneKind::Bike));
            let mut mix = self.mix.clone();
            let mut vehicle_rate = per_hour;
            if bike.is_empty() {
                if share > 0.0 {
                    let total: f64 = mix.weights.iter().map(|(_, w)| w).sum();
                    for (_, w) in &mut mix.weights {
                        *w *= (1.0 - share) / total;
                    }
                    mix.weights.push((AgentKind::Cyclist, share));
                }
            } else {
                vehicle_rate = per_hour * (1.0 - share);
                for lane in &bike {
                    let rate = per_hour * share / bike.len() as f64;
                    if rate > 0.0 {
                        let mix = AgentMix {
                            weights: vec![(AgentKind::Cyclist, 1.0)],
                        };
                        flows.push(Flow {
                            lane: *lane,
                            per_hour: rate,
                            mix,
                        });
                    }
                }
            }
            for lane in &vehicle {
                let rate = vehicle_rate / vehicle.len() as f64;
                if rate > 0.0 {
                    flows.push(Flow {
                        lane: *lane,
                        per_hour: rate,
                        mix: mix.clone(),
                    });
                }
            }
        }
        flows.sort_by_key(|f| f.lane);
        Ok(flows)
    }

    fn ego_spec(&self, map: &Map, exits: &[NamedLanes]) -> Result<EgoSpec, ScenarioError> {
        let ego = self.ego.as_ref().expect("called only with an ego");
        let route = match &ego.route {
            RouteFile::Lanes(ids) => {
                let n = map.lanes().len() as u32;
                for (i, id) in ids.iter().enumerate() {
                    if *id >= n {
                        return Err(self.error(
                            &format!("ego.route[{i}]"),
                            format!("lane {id} does not exist (the map has lanes 0..{})", n - 1),
                        ));
                    }
                    if i > 0 {
                        let prev = map.lane(LaneId(ids[i - 1]));
                        let to = LaneId(*id);
                        if !prev.successors.contains(&to)
                            && prev.left != Some(to)
                            && prev.right != Some(to)
                        {
                            return Err(self.error(
                                &format!("ego.route[{i}]"),
                                format!(
                                    "lane {id} is neither a successor nor a neighbour of lane {}",
                                    ids[i - 1]
                                ),
                            ));
                        }
                    }
                }
                ids.iter().map(|i| LaneId(*i)).collect()
            }
            RouteFile::Named { from, to } => {
                let group = |list: &[NamedLanes],
                             name: &str,
                             what: &str|
                 -> Result<Vec<LaneId>, ScenarioError> {
                    list.iter()
                        .find(|g| g.name == name)
                        .map(|g| {
                            g.lanes
                                .iter()
                                .copied()
                                .filter(|l| map.lane(*l).kind == LaneKind::Vehicle)
                                .collect()
                        })
                        .ok_or_else(|| {
                            let known: Vec<&str> = list.iter().map(|g| g.name.as_str()).collect();
                            self.error(
                                &format!("ego.route.{what}"),
                                format!("unknown {what} `{name}`; known: {}", known.join(", ")),
                            )
                        })
                };
                let starts = group(map.entries(), from, "from")?;
                let goals = group(exits, to, "to")?;
                let length = |r: &[LaneId]| r.iter().map(|l| map.lane(*l).length()).sum::<f64>();
                let mut best: Option<Vec<LaneId>> = None;
                for s in &starts {
                    for g in &goals {
                        if let Ok(r) = map.route(*s, *g)
                            && best.as_ref().is_none_or(|b| length(&r) < length(b) - 1e-9)
                        {
                            best = Some(r);
                        }
                    }
                }
                best.ok_or_else(|| {
                    self.error(
                        "ego.route",
                        format!("no route through the lane graph from `{from}` to `{to}`"),
                    )
                })?
            }
        };
        let first = map.lane(route[0]);
        if ego.start_s > first.length() {
            return Err(self.error(
                "ego.start_s",
                format!(
                    "must be <= {:.1} m, the length of the route's first lane, got {}",
                    first.length(),
                    ego.start_s
                ),
            ));
        }
        Ok(EgoSpec {
            route,
            start_s: ego.start_s,
            start_time: ego.start_time,
            desired_speed: ego.desired_speed.unwrap_or(first.speed_limit),
        })
    }
}
