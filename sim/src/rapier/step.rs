//! One simulation step: signals, route extension, decisions (read-only over
//! the world), motion, despawn, spawn, rapier collision detection, states.

use super::{RapierSim, labels, spawn};
use crate::drivers::drive::{self, Ctx};
use crate::drivers::idm::{Constraint, Limit};
use crate::drivers::junction::{self, JunctionView};
use crate::drivers::mobil::{self, Decision};
use crate::drivers::mover::{LaneChange, Mover};
use crate::drivers::params::{DriverParams, KindLimits};
use crate::drivers::route::Route;
use crate::drivers::{pedestrian, pursuit};
use rand::Rng;
use rand_distr::StandardNormal;
use trafficloop_core::agent::{AgentId, AgentKind, AgentState};
use trafficloop_core::geom::{V2, unit, wrap_angle};
use trafficloop_core::map::LaneId;
use trafficloop_core::simulator::{SimError, SimEvent};

/// Time constant (s) of the acceleration noise (Ornstein-Uhlenbeck).
const NOISE_TAU: f64 = 2.0;
/// Distance (m) from the corner ends of sidewalks where pedestrians enter
/// and leave the map, clear of the inner swept path of turning buses.
const CORNER_CLEARANCE: f64 = 2.5;
/// Seconds between two MOBIL evaluations of one agent.
const MOBIL_PERIOD: f64 = 1.0;

/// Buffers reused from step to step (no per-step allocation).
#[derive(Default, Clone)]
pub(super) struct Scratch {
    jx: Vec<JunctionView>,
    limits: Vec<Limit>,
    walk: Vec<(f64, bool)>,
    changes: Vec<Option<Decision>>,
    busy: Vec<bool>,
    collisions: Vec<(AgentId, AgentId)>,
    claims: Vec<(LaneId, f64)>,
}

impl RapierSim {
    pub(super) fn advance(&mut self) -> Result<(), SimError> {
        self.events.clear();
        self.step += 1;
        let step = self.step;
        let dt = self.traffic.dt;
        let t = step as f64 * dt;
        self.update_signals(t);
        let map = self.map.clone();
        for m in &mut self.agents {
            let look = 60.0 + 3.0 * m.speed + m.speed * m.speed / (2.0 * m.p.decel) + 40.0;
            m.route
                .extend(&map, m.kind, m.s, look, &mut self.rng_routes);
        }
        self.decide();
        self.integrate(dt);
        self.despawn();
        self.occ.rebuild(&map, &self.agents);
        if self.spawn(t) {
            self.occ.rebuild(&map, &self.agents);
        }
        self.detect_collisions();
        self.publish();
        let _ = map;
        Ok(())
    }

    fn update_signals(&mut self, t: f64) {
        let now = self.signal_states_at(t);
        for (i, (old, new)) in self.signals.iter().zip(&now).enumerate() {
            if old != new {
                self.events.push(SimEvent::Signal {
                    step: self.step,
                    signal: self.map.signal_heads()[i].id,
                    state: *new,
                });
            }
        }
        self.signals = now;
    }

    /// Every agent's decision, from the world as it was at the step start.
    fn decide(&mut self) {
        let s = &mut self.scratch;
        let n = self.agents.len();
        let mut ctx = Ctx {
            map: &self.map,
            geo: &self.geo,
            agents: &self.agents,
            occ: &self.occ,
            signals: &self.signals,
            jx: &[],
            crosswalk_busy: &[],
            ego_speed: self.traffic.ego.as_ref().map(|e| e.desired_speed),
            time: (self.step - 1) as f64 * self.traffic.dt,
            dt: self.traffic.dt,
            world: &self.world,
        };
        pedestrian::busy(&ctx, &self.cw_lane, &mut s.busy);
        s.jx.clear();
        s.jx.extend((0..n).map(|i| junction::view(&ctx, i)));
        ctx.jx = &s.jx;
        ctx.crosswalk_busy = &s.busy;
        s.limits.clear();
        s.walk.clear();
        s.changes.clear();
        for (i, m) in self.agents.iter().enumerate() {
            if m.kind == AgentKind::Pedestrian {
                s.walk.push(pedestrian::decide(&ctx, &self.cw_of_lane, i));
                s.limits.push(Limit::free(0.0));
                s.changes.push(None);
                continue;
            }
            s.walk.push((0.0, false));
            s.limits.push(drive::decide(&ctx, i));
            let due = m.mobil_timer <= 0.0;
            s.changes
                .push(if due { mobil::consider(&ctx, i) } else { None });
        }
    }

    /// Moves every agent by its decision.
    fn integrate(&mut self, dt: f64) {
        let map = self.map.clone();
        let ego_cmd = self.ego_command.take();
        let decay = (-dt / NOISE_TAU).exp();
        let kick = (1.0 - decay * decay).sqrt();
        self.scratch.claims.clear();
        for i in 0..self.agents.len() {
            let m = &mut self.agents[i];
            if m.kind == AgentKind::Pedestrian {
                let (v, wait) = self.scratch.walk[i];
                m.waiting = wait;
                let old_v = m.velocity;
                let before = (m.pos, m.heading);
                pursuit::walk(&map, m, v, dt);
                // People do not walk into vehicles.
                let blocked = v > 0.0
                    && self.world.would_touch(
                        m.body, &before.0, before.1, &m.pos, m.heading, m.length, m.width, true,
                    );
                let v = if blocked {
                    (m.pos, m.heading) = before;
                    m.speed = 0.0;
                    0.0
                } else {
                    v
                };
                m.velocity = unit(m.heading) * m.speed;
                m.acc_vec = (m.velocity - old_v) / dt;
                let ds = v * dt;
                m.s += ds;
                if !advance_walker(&map, &self.cw_of_lane, m) {
                    m.gone = true;
                }
                m.since_stop = if m.speed < 0.3 {
                    0.0
                } else {
                    m.since_stop + dt
                };
                m.maneuver = labels::label(&map, m);
                continue;
            }
            let lim = self.scratch.limits[i];
            let z: f64 = self.rng_noise.sample(StandardNormal);
            m.noise = m.noise * decay + kick * m.p.sigma * 0.5 * m.p.accel.min(2.0) * z;
            let mut a = lim.accel;
            let mut ego_lane = None;
            match (m.is_ego, ego_cmd) {
                (true, Some(cmd)) => {
                    a = cmd.acceleration.clamp(-m.lim.max_brake, 4.0);
                    ego_lane = cmd.target_lane;
                }
                _ => {
                    if matches!(lim.why, Constraint::Free | Constraint::Leader)
                        && m.speed > 0.5
                        && !m.is_ego
                    {
                        a += m.noise;
                    }
                }
            }
            a = a.clamp(-m.lim.max_brake, m.p.accel.max(0.5));
            m.why = lim.why;
            m.yielding = lim.yielding;
            let old_v = m.velocity;
            // Never above the lane limit x own desire (the anticipation in
            // `drive::decide` makes this bound rarely active).
            let cap = map.lane(m.route.current()).speed_limit * m.p.desire;
            a = a.min((cap - m.speed) / dt);
            let before = (m.pos, m.heading, m.steer, m.speed, m.accel);
            let mut ds = pursuit::drive(&map, m, a, dt);
            // Inside a junction the lane graph does not describe every swept
            // path: a move that would make the footprint touch someone it
            // does not touch now is not made (emergency stop).
            let lane_now = map.lane(m.route.current());
            let leaving_junction = m.s < m.length
                && lane_now
                    .predecessors
                    .iter()
                    .any(|p| map.lane(*p).is_intersection);
            let entering_junction = m
                .route
                .ahead(1)
                .is_some_and(|n| map.lane(n).is_intersection)
                && lane_now.length() - m.s < m.length + 3.0;
            if (lane_now.is_intersection || leaving_junction || entering_junction)
                && ds > 0.0
                && self.world.would_touch(
                    m.body, &before.0, before.1, &m.pos, m.heading, m.length, m.width, false,
                )
            {
                (m.pos, m.heading, m.steer) = (before.0, before.1, before.2);
                m.speed = 0.0;
                m.accel = -before.3 / dt;
                ds = 0.0;
            }
            let was_inside = map.lane(m.route.current()).is_intersection;
            if !pursuit::progress(&map, m, ds) {
                m.gone = true;
            }
            if !was_inside && map.lane(m.route.current()).is_intersection {
                m.entered_junction = self.step as f64 * dt;
            }
            // Entering a slower lane: the anticipation in `drive::decide`
            // leaves at most a rounding error, which is removed here.
            let cap = map.lane(m.route.current()).speed_limit * m.p.desire;
            if m.speed > cap {
                m.speed = cap;
            }
            m.velocity = unit(m.heading) * m.speed;
            m.acc_vec = (m.velocity - old_v) / dt;
            if let Some(lc) = m.lc.as_mut() {
                lc.elapsed += dt;
                // Done when the time is up and the body has actually arrived
                // (at low speed the bicycle model may lag the offset schedule):
                // its centre on the new lane and its ends too (a 12 m bus
                // stopped 8 degrees askew still has its rear 0.8 m in the
                // lane it left). Until then followers in both lanes see it.
                let lane_heading = map.lane(m.route.current()).centerline.at(m.s).1;
                let skew = (m.length / 2.0) * wrap_angle(m.heading - lane_heading).sin().abs();
                if lc.elapsed >= lc.duration && (m.lateral - m.edge_offset).abs() + skew < 0.4 {
                    let (from, to) = (lc.from, lc.to);
                    m.lc = None;
                    self.events.push(SimEvent::LaneChange {
                        step: self.step,
                        agent: m.id,
                        from,
                        to,
                    });
                }
            }
            if m.mobil_timer <= 0.0 {
                m.mobil_timer = MOBIL_PERIOD;
            }
            m.mobil_timer -= dt;
            let decision = match ego_lane {
                Some(target) if target != m.route.current() && m.lc.is_none() => {
                    let cur = map.lane(m.route.current());
                    Some(Decision {
                        to: target,
                        left: cur.left == Some(target),
                    })
                }
                // A change is decided before the move and made after it: an
                // agent that has just passed onto the next lane drops a
                // change meant for the lane it left (towards a lane that is
                // no neighbour of this one, ended or about to end), and
                // decides again from here.
                _ => self.scratch.changes[i].filter(|d| {
                    let cur = map.lane(m.route.current());
                    Some(d.to) == if d.left { cur.left } else { cur.right }
                }),
            };
            if let Some(d) = decision
                && !m.gone
            {
                let claimed = self
                    .scratch
                    .claims
                    .iter()
                    .any(|(l, s)| *l == d.to && (s - m.s).abs() < 30.0);
                if !claimed {
                    let target = map.lane(d.to);
                    let pr = target.centerline.project(&m.pos);
                    self.scratch.claims.push((d.to, pr.arc_length));
                    m.lc = Some(LaneChange {
                        from: m.route.current(),
                        to: d.to,
                        left: d.left,
                        elapsed: 0.0,
                        // Slow lane changes take the distance a driver needs (~15 m).
                        duration: m.p.lc_duration.max((15.0 / m.speed.max(1.0)).min(12.0)),
                        d0: pr.lateral - m.edge_offset,
                        s_from: m.s,
                    });
                    m.route.switch_to(d.to);
                    m.s = pr.arc_length;
                    m.seg = pr.segment;
                    m.lateral = pr.lateral;
                }
            }
            m.since_stop = if m.speed < 0.3 {
                0.0
            } else {
                m.since_stop + dt
            };
            m.maneuver = labels::label(&map, m);
        }
    }

    fn despawn(&mut self) {
        if !self.agents.iter().any(|a| a.gone) {
            return;
        }
        for a in self.agents.iter().filter(|a| a.gone) {
            self.events.push(SimEvent::Despawn {
                step: self.step,
                agent: a.id,
            });
        }
        for a in &self.agents {
            if a.gone {
                self.world.remove(a.body);
            }
        }
        self.agents.retain(|a| !a.gone);
    }

    /// Admits queued arrivals whose spawn place is free; true if any spawned.
    fn spawn(&mut self, t: f64) -> bool {
        let mut spawned = false;
        let map = self.map.clone();
        for f in 0..self.flows.len() {
            self.flows[f].arrive_until(t);
            let Some(kind) = self.flows[f].queued_kind else {
                continue;
            };
            let lane = self.flows[f].lane;
            if self.try_spawn(kind, Route::new(lane), 0.0, false) {
                self.flows[f].admitted();
                spawned = true;
                self.occ.rebuild(&map, &self.agents);
            }
        }
        for w in 0..self.walkers.len() {
            self.walkers[w].arrive_until(t);
            if self.walkers[w].queued_kind.is_none() {
                continue;
            }
            let lane = self.walkers[w].lane;
            if self.try_spawn(AgentKind::Pedestrian, Route::new(lane), 0.0, false) {
                self.walkers[w].admitted();
                spawned = true;
                self.occ.rebuild(&map, &self.agents);
            }
        }
        if let Some(ego) = self.traffic.ego.clone()
            && !self.ego_spawned
            && t >= ego.start_time
            && self.try_spawn(
                AgentKind::Vehicle,
                Route::fixed(&ego.route),
                ego.start_s,
                true,
            )
        {
            self.ego_spawned = true;
            spawned = true;
        }
        spawned
    }

    fn try_spawn(&mut self, kind: AgentKind, route: Route, s_start: f64, is_ego: bool) -> bool {
        let (length, width) = kind.default_size();
        let lane_id = route.current();
        let lane = self.map.lane(lane_id);
        let mut s = (s_start + length / 2.0).min(lane.length());
        if kind == AgentKind::Pedestrian && self.cw_of_lane[lane_id.index()].is_none() {
            // Sidewalks start at junction corners too (see `CORNER_CLEARANCE`).
            s = CORNER_CLEARANCE.min(lane.length() * 0.5);
        }
        let ped = kind == AgentKind::Pedestrian;
        let Some(leader) = spawn::room(&self.occ, &self.agents, lane_id, s, length, ped) else {
            return false;
        };
        // Pedestrians are also kept from appearing under a vehicle (on
        // standalone crosswalk lanes, vehicles are on other lanes).
        if ped && self.world.occupied(&lane.centerline.at(s).0, 1.5) {
            return false;
        }
        // Driver parameters are drawn only for admitted agents, in admission order.
        let p = DriverParams::sample(&self.traffic.drivers, &mut self.rng_drivers);
        let lim = KindLimits::of(kind, length);
        let limit = lane.speed_limit * p.desire;
        let mut v = match (is_ego, &self.traffic.ego) {
            // Pedestrians start from standing (they may be at a kerb).
            _ if ped => 0.0,
            (true, Some(e)) => e.desired_speed.min(limit),
            _ => limit.min(lim.top_speed * p.desire),
        };
        if let Some((gap, vl)) = leader
            && !ped
        {
            if gap < p.min_gap + 0.5 {
                return false;
            }
            v = v
                .min(((gap - p.min_gap) / p.headway).max(0.0))
                .min(vl + (gap - p.min_gap) * 0.2);
        }
        let (pos, heading) = lane.centerline.at(s);
        let edge_offset = match (kind, lane.kind) {
            (AgentKind::Cyclist, trafficloop_core::map::LaneKind::Vehicle) => {
                -(lane.width / 2.0 - width / 2.0 - 0.3).max(0.0)
            }
            (AgentKind::Pedestrian, _) => {
                (self.rng_drivers.random::<f64>() - 0.5) * (lane.width - width).max(0.0) * 0.6
            }
            _ => 0.0,
        };
        let pos = pos + V2::new(-heading.sin(), heading.cos()) * edge_offset;
        let id = AgentId(self.next_id);
        self.next_id += 1;
        let body = self.world.insert(id, kind, &pos, heading, length, width);
        let velocity = unit(heading) * v;
        let mut seg = 0;
        let (s_on, lateral) = pursuit::project(&lane.centerline, &pos, &mut seg);
        self.agents.push(Mover {
            id,
            kind,
            is_ego,
            length,
            width,
            p,
            lim,
            pos,
            heading,
            speed: v,
            accel: 0.0,
            steer: 0.0,
            velocity,
            acc_vec: V2::zeros(),
            route,
            s: s_on,
            seg,
            lateral,
            edge_offset,
            lc: None,
            noise: 0.0,
            since_stop: 100.0,
            why: Constraint::Free,
            yielding: false,
            mobil_timer: MOBIL_PERIOD * (id.0 % 10) as f64 / 10.0,
            body,
            off_road: false,
            maneuver: trafficloop_core::agent::Maneuver::Straight,
            waiting: false,
            gone: false,
            entered_junction: self.step as f64 * self.traffic.dt,
        });
        self.events.push(SimEvent::Spawn {
            step: self.step,
            agent: id,
            kind,
        });
        true
    }

    fn detect_collisions(&mut self) {
        for a in &self.agents {
            self.world.set_pose(a.body, &a.pos, a.heading);
        }
        let mut pairs = std::mem::take(&mut self.scratch.collisions);
        self.world.detect(&mut pairs);
        for &(a, b) in &pairs {
            let find = |id: AgentId| {
                self.agents
                    .binary_search_by_key(&id, |m| m.id)
                    .ok()
                    .map(|i| &self.agents[i])
            };
            if let (Some(ma), Some(mb)) = (find(a), find(b)) {
                self.events.push(SimEvent::Collision {
                    step: self.step,
                    a,
                    b,
                    kinds: (ma.kind, mb.kind),
                    relative_speed: (ma.velocity - mb.velocity).norm(),
                });
            }
        }
        self.scratch.collisions = pairs;
    }

    /// Writes the public agent states (sorted by id) and off-road events.
    fn publish(&mut self) {
        self.states.clear();
        for m in &mut self.agents {
            if m.kind.is_on_road() {
                let lane = self.map.lane(m.route.current());
                let inside_lane =
                    m.lateral.abs() <= lane.width / 2.0 - 0.05 && lane.kind.is_drivable();
                let off = !inside_lane && !self.map.in_drivable_area(&m.pos);
                if off && !m.off_road {
                    self.events.push(SimEvent::OffRoad {
                        step: self.step,
                        agent: m.id,
                    });
                }
                m.off_road = off;
            }
            self.states.push(AgentState {
                id: m.id,
                kind: m.kind,
                position: m.pos,
                heading: m.heading,
                velocity: m.velocity,
                acceleration: m.acc_vec,
                length: m.length,
                width: m.width,
                lane: Some(m.route.current()),
                valid: true,
                maneuver: m.maneuver,
                is_ego: m.is_ego,
            });
        }
    }
}

/// Moves a pedestrian on to its next lane when it walked past the end of
/// the current one; false when it left the map.
fn advance_walker(
    map: &trafficloop_core::map::Map,
    cw_of_lane: &[Option<usize>],
    m: &mut Mover,
) -> bool {
    loop {
        let lane = map.lane(m.route.current());
        let len = lane.length();
        // Sidewalks ending at a junction corner end inside the swept path of
        // turning vehicles: pedestrians leave the map a little before.
        let corner = lane.successors.is_empty() && cw_of_lane[lane.id.index()].is_none();
        let end = if corner {
            (len - CORNER_CLEARANCE).max(len * 0.5)
        } else {
            len
        };
        if m.s <= end {
            return true;
        }
        if lane.successors.is_empty() {
            return false;
        }
        if !m.route.advance() {
            return false;
        }
        m.s -= len;
    }
}
