//! The longitudinal decision of one agent for one step: IDM towards the
//! desired speed, bounded by every constraint found along its route ahead
//! (leaders across lane ends, diverging and merging lanes, signals, speed
//! limits and curves, junction conflicts, crosswalks, lane drops).

use super::geo::LaneGeo;
use super::idm::{self, Constraint, Limit};
use super::junction::{self, JunctionView};
use super::mover::Mover;
use super::occupancy::Occupancy;
use rapier2d::prelude::RigidBodyHandle;
use trafficloop_core::agent::AgentId;
use trafficloop_core::geom::P2;
use trafficloop_core::map::{LaneId, Map, SignalState};

/// Read-only view of the world that every decision of a step sees.
pub(crate) struct Ctx<'a> {
    pub map: &'a Map,
    pub geo: &'a [LaneGeo],
    pub agents: &'a [Mover],
    pub occ: &'a Occupancy,
    pub signals: &'a [SignalState],
    pub jx: &'a [JunctionView],
    /// Per crosswalk: a pedestrian is on it or stepping onto it.
    pub crosswalk_busy: &'a [bool],
    /// Desired speed of the ego (m/s), if any.
    pub ego_speed: Option<f64>,
    /// Simulation time at the start of the step (s).
    pub time: f64,
    /// Step length (s).
    pub dt: f64,
    /// The physics engine's view of the bodies (for sweeping the entry of
    /// a junction).
    pub world: &'a dyn Sweep,
}

/// The one question a driver asks the physics engine: which other agent a
/// thin box of half-width `half_width`, swept from `from` along `heading` for
/// up to `range` metres, meets first, and at what distance.
pub(crate) trait Sweep {
    /// The first agent other than `me` the swept box meets, and how far.
    fn sweep(
        &self,
        me: RigidBodyHandle,
        from: &P2,
        heading: f64,
        half_width: f64,
        range: f64,
    ) -> Option<(AgentId, f64)>;
}

impl Ctx<'_> {
    /// How far ahead (m) agent `i` looks for constraints.
    pub(crate) fn look(&self, i: usize) -> f64 {
        let m = &self.agents[i];
        let v = m.speed;
        40.0 + 3.0 * v + v * v / (2.0 * m.p.decel)
    }

    /// Desired speed of agent `i` on `lane`: the lane limit times its
    /// desire factor, capped by its own top speed and the lane's curves.
    pub(crate) fn desired_speed(&self, i: usize, lane: LaneId) -> f64 {
        let m = &self.agents[i];
        let l = self.map.lane(lane);
        let limit = l.speed_limit * m.p.desire;
        let own = match (m.is_ego, self.ego_speed) {
            (true, Some(v)) => v.min(limit),
            _ => limit.min(m.lim.top_speed * m.p.desire),
        };
        let curve = (m.lim.max_lateral * self.geo[lane.index()].min_radius).sqrt();
        own.min(curve).max(0.5)
    }
}

/// Acceleration bound and its reason for agent `i` this step.
pub(crate) fn decide(ctx: &Ctx, i: usize) -> Limit {
    let m = &ctx.agents[i];
    let v = m.speed;
    let cur = m.route.current();
    let v0 = ctx.desired_speed(i, cur);
    let mut lim = Limit::free(idm::free(&m.p, v, v0));
    if v > v0 {
        lim.bound((v0 - v) / 1.0, Constraint::Stop);
    }
    let look = ctx.look(i);
    let me = i as u32;
    lane_being_left(ctx, i, v0, look, &mut lim);
    junction_entry_sweep(ctx, i, v0, &mut lim);
    let mut base = -m.s;
    let mut leader_found = false;
    let mut k = 0;
    while let Some(lane) = m.route.ahead(k) {
        let l = ctx.map.lane(lane);
        let g = &ctx.geo[lane.index()];
        let len = l.length();
        if k > 0 {
            // Slow down in time for a lower limit or a curve on the next lane.
            let vk = ctx.desired_speed(i, lane);
            let d = base - 0.3;
            if v > vk {
                // Reach the next lane's speed by its start (within this step if it is that close).
                let a = if d > v * ctx.dt {
                    (vk * vk - v * v) / (2.0 * d)
                } else {
                    (vk - v) / ctx.dt
                };
                lim.bound(a, Constraint::Stop);
            }
        }
        if !leader_found {
            let ahead = if k == 0 {
                ctx.occ.first_after(lane, m.s, me)
            } else {
                ctx.occ.on(lane).iter().find(|e| e.agent != me).copied()
            };
            if let Some(e) = ahead {
                leader_found = true;
                follow(ctx, m, v0, base + e.s, e.agent as usize, &mut lim);
            }
        }
        for &(sib, overlap) in &g.siblings {
            for e in ctx.occ.on(sib) {
                let other = &ctx.agents[e.agent as usize];
                if e.s > overlap + other.length / 2.0 {
                    break;
                }
                // On the sibling, or still in it while changing away (a bus
                // leaving it just past the fork still blocks the fork).
                let in_sib =
                    other.route.current() == sib || other.lc.is_some_and(|lc| lc.from == sib);
                if e.agent != me && (k > 0 || e.s > m.s) && in_sib {
                    follow(ctx, m, v0, base + e.s, e.agent as usize, &mut lim);
                    break;
                }
            }
        }
        if !g.merges.is_empty() {
            junction::merges(ctx, i, k, lane, base, v0, &mut lim);
        }
        if !g.crossings.is_empty() {
            junction::conflicts(ctx, i, k, lane, base, v0, &mut lim);
        }
        if let Some(h) = g.signal {
            let gap = base + g.stop_s - m.length / 2.0 - 0.5;
            let stop = match ctx.signals[h] {
                SignalState::Green => false,
                SignalState::Red => gap > -0.8,
                SignalState::Amber => gap > v * v / (2.0 * m.p.decel),
            };
            if stop {
                lim.bound(idm::accel(&m.p, v, v0, gap.max(0.05), v), Constraint::Stop);
            }
        }
        for &(cw, s0, _) in &g.crosswalks {
            let gap = base + s0 - m.length / 2.0 - 1.0;
            if ctx.crosswalk_busy[cw] && gap > -0.5 && gap > v * v / (2.0 * m.p.safe_decel) - 1.0 {
                lim.bound(idm::accel(&m.p, v, v0, gap.max(0.05), v), Constraint::Yield);
            }
        }
        let continues = m
            .route
            .ahead(k + 1)
            .is_some_and(|n| l.successors.contains(&n));
        if !continues {
            if g.dead_end || (m.route.ahead(k + 1).is_some() && l.successors.is_empty()) {
                let gap = base + len - m.length / 2.0 - 1.0;
                lim.bound(idm::accel(&m.p, v, v0, gap.max(0.05), v), Constraint::Stop);
            }
            break;
        }
        base += len;
        if base > look {
            break;
        }
        k += 1;
    }
    lim
}

/// Still partly in the lane being left: keep the gap to its leader there
/// too (on it, or near its end on what follows it), and to agents on a lane
/// forking off it where the two still overlap (a car stopped at the start
/// of a turn pocket), until the bodies no longer overlap sideways (where the
/// lane being left diverges from the new one, that is long after the change).
fn lane_being_left(ctx: &Ctx, i: usize, v0: f64, look: f64, lim: &mut Limit) {
    let m = &ctx.agents[i];
    let Some(lc) = m.lc else { return };
    let me = i as u32;
    let from = ctx.map.lane(lc.from);
    let apart = from.position_of(&m.pos).distance;
    let overlaps = |o: &Mover| {
        lc.progress() < 0.6 || apart - o.lateral.abs() < (m.width + o.width) / 2.0 + 0.3
    };
    let rest = from.length() - lc.s_from;
    let leader = ctx
        .occ
        .first_after(lc.from, lc.s_from, me)
        .map(|e| (e.s - lc.s_from, e.agent))
        .or_else(|| {
            if rest >= look {
                return None;
            }
            from.successors
                .iter()
                .filter_map(|&n| ctx.occ.on(n).iter().find(|e| e.agent != me))
                .map(|e| (rest + e.s, e.agent))
                .min_by(|a, b| a.0.total_cmp(&b.0))
        });
    if let Some((dist, j)) = leader
        && overlaps(&ctx.agents[j as usize])
    {
        follow(ctx, m, v0, dist, j as usize, lim);
    }
    for &(sib, overlap) in &ctx.geo[lc.from.index()].siblings {
        if let Some(e) = ctx.occ.first_after(sib, lc.s_from, me)
            && e.s <= overlap + ctx.agents[e.agent as usize].length / 2.0
            && overlaps(&ctx.agents[e.agent as usize])
        {
            follow(ctx, m, v0, e.s - lc.s_from, e.agent as usize, lim);
        }
    }
}

/// Just before entering a junction, sweep the entry with rapier for
/// anything inside the junction that the lane graph does not report (the
/// swept path of a long vehicle turning close by) and treat it as a leader.
fn junction_entry_sweep(ctx: &Ctx, i: usize, v0: f64, lim: &mut Limit) {
    let m = &ctx.agents[i];
    let cur = ctx.map.lane(m.route.current());
    if cur.is_intersection
        || !m
            .route
            .ahead(1)
            .is_some_and(|n| ctx.map.lane(n).is_intersection)
    {
        return;
    }
    let to_entry = cur.length() - m.s - m.length / 2.0;
    if !(-0.5..=12.0).contains(&to_entry) {
        return;
    }
    let front = m.pos + trafficloop_core::geom::unit(m.heading) * (m.length / 2.0 + 0.05);
    let Some((id, d)) = ctx.world.sweep(
        m.body,
        &front,
        m.heading,
        m.width / 2.0,
        to_entry.max(0.0) + 3.0,
    ) else {
        return;
    };
    let Ok(j) = ctx.agents.binary_search_by_key(&id, |a| a.id) else {
        return;
    };
    let o = &ctx.agents[j];
    if !ctx.map.lane(o.route.current()).is_intersection {
        return;
    }
    let dv = m.speed - (o.velocity.x * m.heading.cos() + o.velocity.y * m.heading.sin()).max(0.0);
    lim.bound(idm::accel(&m.p, m.speed, v0, d, dv), Constraint::Leader);
}

/// Bounds `lim` by car-following agent `j`, whose centre is `dist` metres
/// ahead of `m`'s centre along `m`'s path.
fn follow(ctx: &Ctx, m: &Mover, v0: f64, dist: f64, j: usize, lim: &mut Limit) {
    let o = &ctx.agents[j];
    let gap = dist - (m.length + o.length) / 2.0;
    // A leader driving away at an angle closes in more slowly.
    let dv = m.speed - o.speed * (o.heading - m.heading).cos().max(0.0);
    lim.bound(idm::accel(&m.p, m.speed, v0, gap, dv), Constraint::Leader);
}
