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
//!   first appears. A vehicle that teleports leaves (a `Despawn`) and comes
//!   back under a new id, so no track jumps across the map.
//! - Velocity and acceleration point along the heading (SUMO's lane changes
//!   are instantaneous, its speed and acceleration longitudinal); a person's
//!   acceleration is the difference of its speeds over one step.
//! - Maneuver labels, first match wins: speed < 0.1 m/s `Stationary`; within
//!   1 s after a change to the left/right neighbour lane `LaneChangeLeft`/
//!   `Right`; on a junction lane that turns left (or U-turns) / right
//!   `LeftTurn`/`RightTurn`; decelerating (a <= -0.5 m/s^2) with a stop due
//!   within 3 s `Stopping`; accelerating (a >= 0.5) below 3 m/s `Starting`;
//!   else `Straight`. SUMO does not expose yielding, so `Yielding` is not used.

use super::net::NetIndex;
use crate::agent::{AgentId, AgentKind, AgentState, Maneuver};
use crate::geom::{P2, unit, wrap_angle};
use crate::map::{LaneId, Map, SignalState, TurnKind};
use crate::simulator::SimEvent;
use std::collections::{HashMap, HashSet};

/// A vehicle row: id, front position, angle, speed, acceleration, length,
/// width, vehicle class, lane id.
pub type VehicleRow = (String, (f64, f64), f64, f64, f64, f64, f64, String, String);
/// A person row: id, position, angle, speed, length, width, lane id.
pub type PersonRow = (String, (f64, f64), f64, f64, f64, f64, String);
/// A collision: collider, victim, their speeds.
pub type CollisionRow = (String, String, f64, f64);

/// One step of libsumo results.
pub struct StepRows {
    /// Vehicles on the network.
    pub vehicles: Vec<VehicleRow>,
    /// Persons walking (not riding).
    pub persons: Vec<PersonRow>,
    /// Vehicles that started teleporting this step.
    pub teleport_start: Vec<String>,
    /// Vehicles that ended teleporting this step.
    pub teleport_end: Vec<String>,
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
}

/// Bookkeeping across steps.
#[derive(Debug, Default)]
pub struct Tracker {
    vehicles: HashMap<String, Live>,
    persons: HashMap<String, Live>,
    teleporting: HashSet<String>,
    collisions: HashSet<(AgentId, AgentId)>,
    signals: Vec<Option<SignalState>>,
    tl_pos: HashMap<String, usize>,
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

    /// Processes the rows of step `step`.
    pub fn update(
        &mut self,
        step: u64,
        dt: f64,
        rows: StepRows,
        map: &Map,
        index: &NetIndex,
        ego: &str,
    ) -> StepOutput {
        let mut states = Vec::with_capacity(rows.vehicles.len() + rows.persons.len());
        let mut events = Vec::new();
        for v in &rows.teleport_start {
            self.vehicles.remove(v);
            self.teleporting.insert(v.clone());
        }
        for v in &rows.teleport_end {
            self.teleporting.remove(v);
        }
        for (sid, front, angle, speed, accel, length, width, class, lane) in &rows.vehicles {
            if self.teleporting.contains(sid) {
                continue;
            }
            let kind = kind_of_class(class);
            let lane = index.lane(lane);
            let live = Self::live(
                &mut self.vehicles,
                &mut self.sumo_ids,
                sid,
                step,
                &mut events,
                kind,
            );
            let (pos, heading) = centre_and_heading(*front, *angle, *length);
            let mut s = Self::state(
                live,
                kind,
                pos,
                heading,
                *speed,
                *accel,
                *length,
                *width,
                lane,
                map,
                step,
                &mut events,
            );
            s.is_ego = sid == ego;
            states.push(s);
        }
        for (sid, front, angle, speed, length, width, lane) in &rows.persons {
            let kind = AgentKind::Pedestrian;
            let lane = index.lane(lane);
            let live = Self::live(
                &mut self.persons,
                &mut self.sumo_ids,
                sid,
                step,
                &mut events,
                kind,
            );
            let accel = if live.speed.is_nan() {
                0.0
            } else {
                (speed - live.speed) / dt
            };
            let (pos, heading) = centre_and_heading(*front, *angle, *length);
            states.push(Self::state(
                live,
                kind,
                pos,
                heading,
                *speed,
                accel,
                *length,
                *width,
                lane,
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
        gone.sort();
        events.extend(
            gone.into_iter()
                .map(|agent| SimEvent::Despawn { step, agent }),
        );
        states.sort_by_key(|s| s.id);
        self.collisions_of(step, &rows.collisions, &states, &mut events);
        self.signals_of(step, &rows.signals, index, &mut events);
        StepOutput { states, events }
    }

    fn live<'a>(
        map: &'a mut HashMap<String, Live>,
        sumo_ids: &mut Vec<String>,
        sid: &str,
        step: u64,
        events: &mut Vec<SimEvent>,
        kind: AgentKind,
    ) -> &'a mut Live {
        if !map.contains_key(sid) {
            let id = AgentId(sumo_ids.len() as u32);
            sumo_ids.push(sid.to_string());
            events.push(SimEvent::Spawn {
                step,
                agent: id,
                kind,
            });
            // speed NaN = no previous step (a person's first acceleration is 0).
            map.insert(
                sid.to_string(),
                Live {
                    id,
                    seen: step,
                    lane: None,
                    speed: f64::NAN,
                    lane_change: None,
                    offroad: false,
                },
            );
        }
        map.get_mut(sid).expect("inserted above")
    }

    #[allow(clippy::too_many_arguments)]
    fn state(
        live: &mut Live,
        kind: AgentKind,
        position: P2,
        heading: f64,
        speed: f64,
        accel: f64,
        length: f64,
        width: f64,
        lane: Option<LaneId>,
        map: &Map,
        step: u64,
        events: &mut Vec<SimEvent>,
    ) -> AgentState {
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
            let off = !map.in_drivable_area(&position);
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
        let find = |sid: &str| {
            self.vehicles
                .get(sid)
                .or_else(|| self.persons.get(sid))
                .map(|l| l.id)
        };
        let mut now: Vec<(AgentId, AgentId)> = rows
            .iter()
            .filter_map(|(a, b, _, _)| Some((find(a)?, find(b)?)))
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

    fn signals_of(
        &mut self,
        step: u64,
        rows: &[(String, String)],
        index: &NetIndex,
        events: &mut Vec<SimEvent>,
    ) {
        let mut rows: Vec<&(String, String)> = rows.iter().collect();
        rows.sort();
        for (tl, state) in rows {
            let Some(&i) = self.tl_pos.get(tl) else {
                continue;
            };
            let chars: Vec<char> = state.chars().collect();
            for &(head, link) in &index.tls[i].heads {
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
