//! MOBIL lane-change decisions (Kesting, Treiber, Helbing 2007): change when
//! the own gain plus `politeness` x the followers' gains exceeds a threshold
//! and the new follower would not have to brake harder than `b_safe`.
//! A lane that ends (lane drop) or a planned route link to a neighbour adds
//! a growing bias towards the lane that continues.

use super::drive::Ctx;
use super::geo::lane_use;
use super::idm;
use trafficloop_core::agent::AgentKind;
use trafficloop_core::map::LaneId;

/// A decided lane change.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Decision {
    /// Target lane.
    pub to: LaneId,
    /// Towards the left neighbour.
    pub left: bool,
}

/// The nearest agent ahead of arc length `s` on `lane` (or on its
/// successors), as (centre distance, agent index).
fn leader(ctx: &Ctx, lane: LaneId, s: f64, me: u32) -> Option<(f64, usize)> {
    if let Some(e) = ctx.occ.first_after(lane, s, me) {
        return Some((e.s - s, e.agent as usize));
    }
    let base = ctx.map.lane(lane).length() - s;
    ctx.map
        .lane(lane)
        .successors
        .iter()
        .filter_map(|n| {
            ctx.occ
                .on(*n)
                .iter()
                .find(|e| e.agent != me)
                .map(|e| (base + e.s, e.agent as usize))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The nearest agent behind arc length `s` on `lane` (or on its predecessors).
fn follower(ctx: &Ctx, lane: LaneId, s: f64, me: u32) -> Option<(f64, usize)> {
    if let Some(e) = ctx.occ.last_before(lane, s, me) {
        return Some((s - e.s, e.agent as usize));
    }
    ctx.map
        .lane(lane)
        .predecessors
        .iter()
        .filter_map(|p| {
            let plen = ctx.map.lane(*p).length();
            ctx.occ
                .on(*p)
                .iter()
                .rev()
                .find(|e| e.agent != me)
                .map(|e| (s + plen - e.s, e.agent as usize))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// IDM acceleration of agent `f` behind agent `l` at centre distance `d`
/// (free road when `l` is `None`).
fn accel_behind(ctx: &Ctx, f: usize, lead: Option<(f64, usize)>, lane: LaneId) -> f64 {
    let a = &ctx.agents[f];
    let v0 = ctx.desired_speed(f, lane);
    match lead {
        Some((d, l)) => {
            let o = &ctx.agents[l];
            idm::accel(
                &a.p,
                a.speed,
                v0,
                d - (a.length + o.length) / 2.0,
                a.speed - o.speed,
            )
        }
        None => idm::free(&a.p, a.speed, v0),
    }
}

/// Whether agent `i` should start a lane change now, and to where.
pub(crate) fn consider(ctx: &Ctx, i: usize) -> Option<Decision> {
    let m = &ctx.agents[i];
    if m.kind == AgentKind::Pedestrian || m.lc.is_some() {
        return None;
    }
    let cur = m.route.current();
    let lane = ctx.map.lane(cur);
    if lane.is_intersection {
        return None;
    }
    let planned = if m.is_ego {
        m.route.wants_neighbour(ctx.map)
    } else {
        None
    };
    let dead_end = ctx.geo[cur.index()].dead_end;
    let mandatory = dead_end || planned.is_some();
    if m.speed < 1.0 && !mandatory {
        return None;
    }
    let remaining = lane.length() - m.s;
    let me = i as u32;
    let own_lead = leader(ctx, cur, m.s, me);
    // Pulling out needs room behind the current leader for the front corner
    // (less when the lane ends and the change is forced).
    let room = if mandatory {
        1.5 + 0.2 * m.speed
    } else {
        3.0 + 0.5 * m.speed
    };
    if let Some((d, l)) = own_lead
        && d - (m.length + ctx.agents[l].length) / 2.0 < room
    {
        return None;
    }
    let a_cur = accel_behind(ctx, i, own_lead, cur);
    let old_f = follower(ctx, cur, m.s, me);
    let (a_o, a_o_new) = match old_f {
        Some((d, f)) => (
            accel_behind(ctx, f, Some((d, i)), cur),
            accel_behind(ctx, f, own_lead.map(|(dl, l)| (dl + d, l)), cur),
        ),
        None => (0.0, 0.0),
    };
    let mut best: Option<(f64, Decision)> = None;
    for (n, left) in [(lane.left, true), (lane.right, false)] {
        let Some(n) = n else { continue };
        let nl = ctx.map.lane(n);
        if nl.is_intersection || !lane_use(m.kind, nl.kind).0 || planned.is_some_and(|p| p != n) {
            continue;
        }
        let pos = nl.position_of(&m.pos);
        if pos.distance > lane.width.max(nl.width) * 1.5 {
            continue;
        }
        let n_dead = ctx.geo[n.index()].dead_end;
        if nl.successors.is_empty() && nl.length() - pos.s < m.speed * m.p.lc_duration + 5.0 {
            continue;
        }
        let lead = leader(ctx, n, pos.s, me);
        let fol = follower(ctx, n, pos.s, me);
        if let Some((d, l)) = lead
            && d - (m.length + ctx.agents[l].length) / 2.0 < 1.0 + m.speed * 0.3
        {
            continue;
        }
        let a_new = accel_behind(ctx, i, lead, n);
        let (a_n, a_n_new) = match fol {
            Some((d, f)) => {
                let fa = &ctx.agents[f];
                if d - (m.length + fa.length) / 2.0 < 1.0 + fa.speed * 0.3 {
                    continue;
                }
                let after = accel_behind(ctx, f, Some((d, i)), n);
                if after < -m.p.safe_decel {
                    continue;
                }
                (
                    accel_behind(ctx, f, lead.map(|(dl, l)| (dl + d, l)), n),
                    after,
                )
            }
            None => (0.0, 0.0),
        };
        let mut gain = a_new - a_cur + m.p.politeness * (a_n_new - a_n + a_o_new - a_o);
        if mandatory && !n_dead {
            gain += 1.0 + 4.0 * (1.0 - remaining / 300.0).max(0.0);
        }
        if n_dead && !dead_end {
            gain -= 1.0 + 4.0 * (1.0 - (nl.length() - pos.s) / 300.0).max(0.0);
        }
        if gain > m.p.threshold && best.is_none_or(|(g, _)| gain > g) {
            best = Some((gain, Decision { to: n, left }));
        }
    }
    best.map(|(_, d)| d)
}
