//! Turns one step of libsumo subscription results into our agent states and
//! events, keeping the bookkeeping across steps: stable ids, spawns and
//! despawns, lane changes, off-road transitions, new collisions and signal
//! changes.
//!
//! Conventions:
//! - SUMO reports the centre of the *front bumper* and a compass angle
//!   (degrees, clockwise from north); we store the footprint centre
//!   `front - length/2 * (cos h, sin h)` and the math heading
//!   `h = (90 - angle)` in radians. Persons are converted the same way.
//! - Ids: each SUMO vehicle or person id gets the next `AgentId` when it
//!   first appears; a vehicle appears once its centre is on the drivable
//!   area (SUMO inserts vehicles with the front at the lane's start, so
//!   their centre starts behind the network). A vehicle that teleports leaves (a `Despawn`) and comes
//!   back under a new id, so no track jumps across the map.
//! - Velocity and acceleration point along the heading (SUMO's lane changes
//!   are instantaneous, its speed and acceleration longitudinal). The
//!   acceleration is the difference of the speeds over one step (what SUMO
//!   itself reports for a vehicle, `(v_t - v_{t-1}) / dt`; not subscribed,
//!   since each subscribed variable costs ~0.8 us per vehicle-step), 0 at an
//!   agent's first step.
//! - Maneuver labels, first match wins: speed < 0.1 m/s `Stationary`; within
//!   1 s after a change to the left/right neighbour lane `LaneChangeLeft`/
//!   `Right`; on a junction lane that turns left (or U-turns) / right
//!   `LeftTurn`/`RightTurn`; decelerating (a <= -0.5 m/s^2) with a stop due
//!   within 3 s `Stopping`; accelerating (a >= 0.5) below 3 m/s `Starting`;
//!   else `Straight`. SUMO does not expose yielding, so `Yielding` is not used.

use super::net::NetIndex;
use std::collections::{HashMap, HashSet};
use trafficloop_core::agent::{AgentId, AgentKind, AgentState, Maneuver};
use trafficloop_core::geom::{P2, unit, wrap_angle};
use trafficloop_core::map::{LaneId, Map, SignalId, SignalState, TurnKind};
use trafficloop_core::simulator::SimEvent;

/// A vehicle seen for the first time: handle, SUMO id, length, width,
/// vehicle class (these do not change during a trip).
pub type NewVehicle = (u32, String, f64, f64, String);
/// A vehicle at this step: handle, front x, front y, angle, speed, our
/// lane index (-1 = not a lane of our map).
pub type VehicleRow = (u32, f64, f64, f64, f64, i64);
/// A person seen for the first time: handle, SUMO id, length, width.
pub type NewPerson = (u32, String, f64, f64);
/// A walking person at this step: handle, x, y, angle, speed, lane index.
pub type PersonRow = (u32, f64, f64, f64, f64, i64);
/// A collision: (is person, handle) of the collider and of the victim.
pub type CollisionRow = (bool, u32, bool, u32);

/// One step of libsumo results. Vehicles and persons are named by small
/// integer handles the driver hands out (SUMO ids are sent once, in the
/// `new_*` lists), so the per-step rows hold numbers only.
pub struct StepRows {
    /// Vehicles that departed this step.
    pub new_vehicles: Vec<NewVehicle>,
    /// Vehicles on the network.
    pub vehicles: Vec<VehicleRow>,
    /// Persons that departed this step.
    pub new_persons: Vec<NewPerson>,
    /// Persons walking (not riding).
    pub persons: Vec<PersonRow>,
    /// Vehicle handles that arrived (left the simulation) this step.
    pub arrived_vehicles: Vec<u32>,
    /// Person handles that arrived this step.
    pub arrived_persons: Vec<u32>,
    /// Vehicle handles that started teleporting this step.
    pub teleport_start: Vec<u32>,
    /// Vehicle handles that ended teleporting this step.
    pub teleport_end: Vec<u32>,
    /// (traffic-light id, state string).
    pub signals: Vec<(String, String)>,
    /// Collisions SUMO detected this step.
    pub collisions: Vec<CollisionRow>,
}

/// How long a lane change keeps its label (steps of 0.1 s).
const LANE_CHANGE_LABEL_STEPS: u32 = 10;

/// SUMO vehicle class -> our kind.
pub fn kind_of_class(class: &str) -> AgentKind {
    match class {
        "bus" | "coach" | "truck" | "trailer" | "tram" | "rail_urban" | "rail"
        | "rail_electric" | "rail_fast" => AgentKind::Bus,
        "bicycle" | "scooter" => AgentKind::Cyclist,
        "motorcycle" | "moped" => AgentKind::Motorcyclist,
        "pedestrian" => AgentKind::Pedestrian,
        _ => AgentKind::Vehicle,
    }
}

/// SUMO front-bumper position and compass angle -> (centre, math heading).
pub fn centre_and_heading(front: (f64, f64), angle_deg: f64, length: f64) -> (P2, f64) {
    let heading = wrap_angle((90.0 - angle_deg).to_radians());
    (
        P2::new(front.0, front.1) - unit(heading) * (length / 2.0),
        heading,
    )
}

#[derive(Debug, Clone, Copy)]
struct Live {
    id: AgentId,
    seen: u64,
    lane: Option<LaneId>,
    speed: f64,
    lane_change: Option<(Maneuver, u32)>,
    offroad: bool,
    /// The drivable polygon that held the agent at its last step (a hint
    /// for the next drivable-area test).
    drivable: Option<usize>,
}

/// What never changes about a vehicle or person during its trip.
#[derive(Debug, Clone)]
struct Static {
    sumo_id: String,
    length: f64,
    width: f64,
    kind: AgentKind,
    is_ego: bool,
}

/// Bookkeeping across steps.
#[derive(Debug, Default)]
pub struct Tracker {
    /// Static facts by handle, vehicles and persons.
    veh_static: HashMap<u32, Static>,
    per_static: HashMap<u32, Static>,
    /// Agents present at the last step, by handle.
    vehicles: HashMap<u32, Live>,
    persons: HashMap<u32, Live>,
    teleporting: HashSet<u32>,
    collisions: HashSet<(AgentId, AgentId)>,
    signals: Vec<Option<SignalState>>,
    tl_pos: HashMap<String, usize>,
    /// (head, link index) of each traffic light, by `tl_pos`.
    tl_heads: Vec<Vec<(SignalId, usize)>>,
    /// SUMO id of each `AgentId` handed out.
    sumo_ids: Vec<String>,
}

/// The outcome of one step.
pub struct StepOutput {
    /// Agents, sorted by id.
    pub states: Vec<AgentState>,
    /// Events, in a fixed order (spawns, lane changes, off-road, despawns,
    /// collisions, signals; each sorted).
    pub events: Vec<SimEvent>,
}

impl Tracker {
    /// A fresh tracker for one run on the network of `index`.
    pub fn new(index: &NetIndex, heads: usize) -> Self {
        Self {
            signals: vec![None; heads],
            tl_pos: index
                .tls
                .iter()
                .enumerate()
                .map(|(i, t)| (t.id.clone(), i))
                .collect(),
            tl_heads: index.tls.iter().map(|t| t.heads.clone()).collect(),
            ..Self::default()
        }
    }

    /// The SUMO vehicle or person id behind `id`.
    pub fn sumo_id(&self, id: AgentId) -> Option<&str> {
        self.sumo_ids.get(id.0 as usize).map(String::as_str)
    }

    /// Current state of every signal head (green before the first report).
    pub fn signal_states(&self) -> Vec<SignalState> {
        self.signals
            .iter()
            .map(|s| s.unwrap_or(SignalState::Green))
            .collect()
    }

    /// Processes the rows of step `step`; `ego` is the ego's SUMO id.
    pub fn update(
        &mut self,
        step: u64,
        dt: f64,
        rows: StepRows,
        map: &Map,
        ego: &str,
    ) -> StepOutput {
        let mut states = Vec::with_capacity(rows.vehicles.len() + rows.persons.len());
        let mut events = Vec::new();
        for (h, sumo_id, length, width, class) in rows.new_vehicles {
            let is_ego = sumo_id == ego;
            let kind = kind_of_class(&class);
            self.veh_static.insert(
                h,
                Static {
                    sumo_id,
                    length,
                    width,
                    kind,
                    is_ego,
                },
            );
        }
        for (h, sumo_id, length, width) in rows.new_persons {
            let st = Static {
                sumo_id,
                length,
                width,
                kind: AgentKind::Pedestrian,
                is_ego: false,
            };
            self.per_static.insert(h, st);
        }
        for h in &rows.teleport_start {
            self.vehicles.remove(h);
            self.teleporting.insert(*h);
        }
        for h in &rows.teleport_end {
            self.teleporting.remove(h);
        }
        let lane_of = |i: i64| (i >= 0).then_some(LaneId(i as u32));
        for &(h, x, y, angle, speed, lane) in &rows.vehicles {
            let Some(st) = self.veh_static.get(&h) else {
                continue;
            };
            if self.teleporting.contains(&h) {
                continue;
            }
            let (pos, heading) = centre_and_heading((x, y), angle, st.length);
            if !st.is_ego && !self.vehicles.contains_key(&h) && !map.in_drivable_area(&pos) {
                // Not yet entered: SUMO inserts a vehicle with its front at
                // the lane's start, its centre still behind the network.
                continue;
            }
            let live = Self::live(
                &mut self.vehicles,
                &mut self.sumo_ids,
                h,
                st,
                step,
                &mut events,
            );
            let accel = Self::acceleration(live, speed, dt);
            let mut s = Self::state(
                live,
                st,
                pos,
                heading,
                speed,
                accel,
                lane_of(lane),
                map,
                step,
                &mut events,
            );
            s.is_ego = st.is_ego;
            states.push(s);
        }
        for &(h, x, y, angle, speed, lane) in &rows.persons {
            let Some(st) = self.per_static.get(&h) else {
                continue;
            };
            let live = Self::live(
                &mut self.persons,
                &mut self.sumo_ids,
                h,
                st,
                step,
                &mut events,
            );
            let accel = Self::acceleration(live, speed, dt);
            let (pos, heading) = centre_and_heading((x, y), angle, st.length);
            states.push(Self::state(
                live,
                st,
                pos,
                heading,
                speed,
                accel,
                lane_of(lane),
                map,
                step,
                &mut events,
            ));
        }
        let mut gone: Vec<AgentId> = Vec::new();
        for m in [&mut self.vehicles, &mut self.persons] {
            m.retain(|_, l| {
                let keep = l.seen == step;
                if !keep {
                    gone.push(l.id);
                }
                keep
            });
        }
        // Forget the static facts of vehicles and persons that arrived.
        for h in &rows.arrived_vehicles {
            self.veh_static.remove(h);
            self.teleporting.remove(h);
        }
        for h in &rows.arrived_persons {
            self.per_static.remove(h);
        }
        gone.sort();
        events.extend(
            gone.into_iter()
                .map(|agent| SimEvent::Despawn { step, agent }),
        );
        states.sort_by_key(|s| s.id);
        self.collisions_of(step, &rows.collisions, &states, &mut events);
        self.signals_of(step, &rows.signals, &mut events);
        StepOutput { states, events }
    }

    /// `(speed - previous speed) / dt`, 0 without a previous step.
    fn acceleration(live: &Live, speed: f64, dt: f64) -> f64 {
        if live.speed.is_nan() {
            0.0
        } else {
            (speed - live.speed) / dt
        }
    }

    fn live<'a>(
        map: &'a mut HashMap<u32, Live>,
        sumo_ids: &mut Vec<String>,
        handle: u32,
        st: &Static,
        step: u64,
        events: &mut Vec<SimEvent>,
    ) -> &'a mut Live {
        map.entry(handle).or_insert_with(|| {
            let id = AgentId(sumo_ids.len() as u32);
            sumo_ids.push(st.sumo_id.clone());
            events.push(SimEvent::Spawn {
                step,
                agent: id,
                kind: st.kind,
            });
            // speed NaN = no previous step (a person's first acceleration is 0).
            Live {
                id,
                seen: step,
                lane: None,
                speed: f64::NAN,
                lane_change: None,
                offroad: false,
                drivable: None,
            }
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn state(
        live: &mut Live,
        st: &Static,
        position: P2,
        heading: f64,
        speed: f64,
        accel: f64,
        lane: Option<LaneId>,
        map: &Map,
        step: u64,
        events: &mut Vec<SimEvent>,
    ) -> AgentState {
        let (kind, length, width) = (st.kind, st.length, st.width);
        live.seen = step;
        if let (Some(from), Some(to)) = (live.lane, lane)
            && from != to
        {
            let l = map.lane(from);
            let dir = if l.left == Some(to) {
                Some(Maneuver::LaneChangeLeft)
            } else if l.right == Some(to) {
                Some(Maneuver::LaneChangeRight)
            } else {
                None
            };
            if let Some(m) = dir {
                events.push(SimEvent::LaneChange {
                    step,
                    agent: live.id,
                    from,
                    to,
                });
                live.lane_change = Some((m, LANE_CHANGE_LABEL_STEPS));
            }
        }
        let lane_change = live.lane_change.map(|(m, _)| m);
        live.lane_change = live
            .lane_change
            .and_then(|(m, n)| (n > 1).then_some((m, n - 1)));
        live.lane = lane;
        live.speed = speed;
        if kind.is_on_road() {
            live.drivable = map.drivable_polygon_at(&position, live.drivable);
            let off = live.drivable.is_none();
            if off && !live.offroad {
                events.push(SimEvent::OffRoad {
                    step,
                    agent: live.id,
                });
            }
            live.offroad = off;
        }
        let maneuver = if speed < 0.1 {
            Maneuver::Stationary
        } else if let Some(m) = lane_change {
            m
        } else {
            let turn = lane
                .map(|l| map.lane(l))
                .filter(|l| l.is_intersection)
                .map(|l| l.turn);
            match turn {
                Some(TurnKind::Left | TurnKind::UTurn) => Maneuver::LeftTurn,
                Some(TurnKind::Right) => Maneuver::RightTurn,
                _ if accel <= -0.5 && speed / -accel <= 3.0 => Maneuver::Stopping,
                _ if accel >= 0.5 && speed <= 3.0 => Maneuver::Starting,
                _ => Maneuver::Straight,
            }
        };
        let dir = unit(heading);
        AgentState {
            id: live.id,
            kind,
            position,
            heading,
            velocity: dir * speed,
            acceleration: dir * accel,
            length,
            width,
            lane,
            valid: true,
            maneuver,
            is_ego: false,
        }
    }

    fn collisions_of(
        &mut self,
        step: u64,
        rows: &[CollisionRow],
        states: &[AgentState],
        events: &mut Vec<SimEvent>,
    ) {
        let find = |person: bool, h: u32| {
            if person {
                self.persons.get(&h)
            } else {
                self.vehicles.get(&h)
            }
            .map(|l| l.id)
        };
        let mut now: Vec<(AgentId, AgentId)> = rows
            .iter()
            .filter_map(|&(pa, a, pb, b)| Some((find(pa, a)?, find(pb, b)?)))
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        now.sort();
        now.dedup();
        for &(a, b) in &now {
            if self.collisions.contains(&(a, b)) {
                continue;
            }
            let get = |id: AgentId| {
                states
                    .binary_search_by_key(&id, |s| s.id)
                    .ok()
                    .map(|i| &states[i])
            };
            if let (Some(sa), Some(sb)) = (get(a), get(b)) {
                events.push(SimEvent::Collision {
                    step,
                    a,
                    b,
                    kinds: (sa.kind, sb.kind),
                    relative_speed: (sa.velocity - sb.velocity).norm(),
                });
            }
        }
        self.collisions = now.into_iter().collect();
    }

    fn signals_of(&mut self, step: u64, rows: &[(String, String)], events: &mut Vec<SimEvent>) {
        let mut rows: Vec<&(String, String)> = rows.iter().collect();
        rows.sort();
        for (tl, state) in rows {
            let Some(&i) = self.tl_pos.get(tl) else {
                continue;
            };
            let chars: Vec<char> = state.chars().collect();
            for &(head, link) in &self.tl_heads[i] {
                let Some(&c) = chars.get(link) else { continue };
                let new = super::net::convert::signal_states(&c.to_string())[0];
                let slot = &mut self.signals[head.0 as usize];
                if slot.is_some_and(|old| old != new) {
                    events.push(SimEvent::Signal {
                        step,
                        signal: head,
                        state: new,
                    });
                }
                *slot = Some(new);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_bumper_and_compass_angle_become_centre_and_math_heading() {
        // Heading north (compass 0): centre lies length/2 south of the front.
        let (c, h) = centre_and_heading((10.0, 20.0), 0.0, 4.0);
        assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((c - P2::new(10.0, 18.0)).norm() < 1e-12);
        // Compass 90 = east = math 0.
        let (c, h) = centre_and_heading((10.0, 20.0), 90.0, 4.0);
        assert!(h.abs() < 1e-12 && (c - P2::new(8.0, 20.0)).norm() < 1e-12);
        // Compass 225 = south-west = math -135 degrees.
        let (_, h) = centre_and_heading((0.0, 0.0), 225.0, 4.0);
        assert!((h.to_degrees() + 135.0).abs() < 1e-9, "{}", h.to_degrees());
    }

    #[test]
    fn vehicle_classes_map_to_kinds() {
        assert_eq!(kind_of_class("passenger"), AgentKind::Vehicle);
        assert_eq!(kind_of_class("bus"), AgentKind::Bus);
        assert_eq!(kind_of_class("bicycle"), AgentKind::Cyclist);
        assert_eq!(kind_of_class("motorcycle"), AgentKind::Motorcyclist);
    }
}
