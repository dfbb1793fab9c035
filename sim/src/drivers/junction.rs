//! Junction behaviour: each agent's right-of-way key, signal compliance,
//! and giving way at crossing and merging conflicts with gap acceptance.
//!
//! Right of way is a total order over agents (see [`Priority`]), so for
//! any pair exactly one may be asked to give way: no two agents can wait
//! for each other. An agent already occupying a conflict area is always
//! given way to, whatever its rank.

use super::drive::Ctx;
use super::idm::{self, Constraint, Limit};
use std::cmp::Reverse;
use trafficloop_core::map::{LaneId, SignalState};

/// How far (m) along other lanes agents approaching a conflict are looked for.
const APPROACH_HORIZON: f64 = 100.0;
/// Conflicts further ahead than this (m) are not considered yet.
const CONFLICT_HORIZON: f64 = 90.0;

/// Right-of-way rank: committed (inside the junction, or too close to stop)
/// first, ordered by junction entry time; then the movement priority, then
/// earlier arrival, then lower id.
pub(crate) type Priority = (bool, u8, Reverse<i64>, Reverse<u32>);

/// What other agents need to know about an agent's junction approach.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JunctionView {
    /// Right-of-way rank.
    pub key: Priority,
    /// It is stopping for a red (or amber) signal before the junction.
    pub signal_stop: bool,
}

/// Time (s) to cover `d` metres from speed `v` accelerating at `a`.
pub(crate) fn time_to(d: f64, v: f64, a: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let a = a.max(0.3);
    (-v + (v * v + 2.0 * a * d).sqrt()) / a
}

/// Computes an agent's [`JunctionView`] from its own state.
pub(crate) fn view(ctx: &Ctx, i: usize) -> JunctionView {
    let m = &ctx.agents[i];
    let (map, v) = (ctx.map, m.speed);
    let look = ctx.look(i);
    let cur = m.route.current();
    let mut in_junction = map.lane(cur).is_intersection;
    let mut entry = if in_junction { Some((0.0, cur)) } else { None };
    let mut signal_stop = false;
    let mut signal_seen = false;
    let mut base = -m.s;
    let mut k = 0;
    while let Some(lane) = m.route.ahead(k) {
        let l = map.lane(lane);
        if entry.is_none() && l.is_intersection && k > 0 {
            entry = Some((base, lane));
        }
        // Only a signal before the next junction entry matters here.
        if !signal_seen
            && !in_junction
            && entry.is_none()
            && let Some(h) = ctx.geo[lane.index()].signal
        {
            let gap = base + ctx.geo[lane.index()].stop_s - m.length / 2.0;
            if gap > -0.3 {
                signal_seen = true;
                signal_stop = match ctx.signals[h] {
                    SignalState::Green => false,
                    SignalState::Red => true,
                    SignalState::Amber => gap > v * v / (2.0 * m.p.decel),
                };
            }
        }
        base += l.length();
        if base > look || entry.is_some() {
            break;
        }
        k += 1;
    }
    let (t_arr, prio) = match entry {
        Some((d, lane)) => (
            time_to(d - m.length / 2.0, v, m.p.accel),
            ctx.geo[lane.index()].priority,
        ),
        None => (1e3, ctx.geo[cur.index()].priority),
    };
    if let Some((d, _)) = entry
        && !in_junction
        && !signal_stop
    {
        let front = d - m.length / 2.0;
        in_junction = v > 1.0 && front < v * v / (2.0 * m.p.decel) + 0.5;
    }
    // Committed agents rank by when they entered (or will enter) the
    // junction, first come first served, so a rank never flips under an
    // agent that can no longer stop; the others by movement, then arrival.
    let key = if map.lane(cur).is_intersection {
        (
            true,
            0,
            Reverse((m.entered_junction * 1000.0) as i64),
            Reverse(m.id.0),
        )
    } else if in_junction {
        (
            true,
            0,
            Reverse(((ctx.time + t_arr) * 1000.0) as i64),
            Reverse(m.id.0),
        )
    } else {
        (
            false,
            prio,
            Reverse((t_arr * 1000.0) as i64),
            Reverse(m.id.0),
        )
    };
    JunctionView { key, signal_stop }
}

/// Calls `f(agent, distance to the point)` for agents on `lane` before arc
/// length `s_point` (or just past it) and for agents on its predecessors
/// (two levels; the front agent of each) whose route leads into `lane`.
pub(crate) fn approaching(
    ctx: &Ctx,
    lane: LaneId,
    s_point: f64,
    clear: f64,
    mut f: impl FnMut(usize, f64),
) {
    for e in ctx.occ.on(lane) {
        if e.s <= s_point + clear {
            f(e.agent as usize, s_point - e.s);
        }
    }
    for &p in &ctx.map.lane(lane).predecessors {
        let plen = ctx.map.lane(p).length();
        // Only the front agent of each approach: those queued behind it
        // cannot reach the conflict before it has gone.
        if let Some(e) = ctx.occ.on(p).last() {
            let d = plen - e.s + s_point;
            let r = &ctx.agents[e.agent as usize].route;
            if d <= APPROACH_HORIZON && r.current() == p && r.ahead(1) == Some(lane) {
                f(e.agent as usize, d);
            }
            continue;
        }
        if plen + s_point >= APPROACH_HORIZON {
            continue;
        }
        for &pp in &ctx.map.lane(p).predecessors {
            let pplen = ctx.map.lane(pp).length();
            if let Some(e) = ctx.occ.on(pp).last() {
                let d = pplen - e.s + plen + s_point;
                let r = &ctx.agents[e.agent as usize].route;
                if d <= APPROACH_HORIZON
                    && r.current() == pp
                    && r.ahead(1) == Some(p)
                    && r.ahead(2) == Some(lane)
                {
                    f(e.agent as usize, d);
                }
            }
        }
    }
}

/// Must agent `a` (at `d_a` from a conflict point, arriving in `t_a`) give
/// way to agent `b` (at `d_b`)? `area` is the half-extent of the conflict area.
fn must_yield(ctx: &Ctx, a: usize, d_a: f64, t_a: f64, b: usize, d_b: f64, ranked: bool) -> bool {
    let (ma, mb) = (&ctx.agents[a], &ctx.agents[b]);
    let area_b = mb.length / 2.0 + ma.width / 2.0 + 1.0;
    let area_a = ma.length / 2.0 + mb.width / 2.0 + 0.5;
    if d_b.abs() < area_b {
        // b stands in the conflict area: wait unless a is in it too.
        return d_a > area_a;
    }
    if d_b < -area_b || ctx.jx[b].signal_stop || (ranked && ctx.jx[b].key < ctx.jx[a].key) {
        return false;
    }
    let t_b = if mb.speed > 0.1 || d_b < 30.0 {
        time_to(d_b, mb.speed, mb.p.accel)
    } else {
        f64::INFINITY
    };
    t_b < (t_a + 1.5).max(ma.p.gap)
}

/// Applies the give-way constraints of junction lane `lane` (route index
/// `k`, starting `base` metres ahead of agent `i`) to `lim`.
pub(crate) fn conflicts(
    ctx: &Ctx,
    i: usize,
    k: usize,
    lane: LaneId,
    base: f64,
    v0: f64,
    lim: &mut Limit,
) {
    let m = &ctx.agents[i];
    let l = ctx.map.lane(lane);
    let v = m.speed;
    for c in &ctx.geo[lane.index()].crossings {
        let d_a = base + c.s_self;
        if d_a < -(m.length / 2.0 + 1.0) || d_a > CONFLICT_HORIZON {
            continue;
        }
        let t_a = time_to(d_a, v, m.p.accel);
        let mut width = 0.0f64;
        let mut yield_ = false;
        approaching(ctx, c.other, c.s_other, 15.0, |b, d_b| {
            if b != i && !yield_ && must_yield(ctx, i, d_a, t_a, b, d_b, true) {
                yield_ = true;
                width = ctx.agents[b].width;
            }
        });
        if yield_ {
            // Stop with the front corners clear of the other path: at an
            // oblique crossing the footprints need more room along the path.
            let h_self = l.centerline.at(c.s_self).1;
            let h_other = ctx.map.lane(c.other).centerline.at(c.s_other).1;
            let sin = trafficloop_core::geom::wrap_angle(h_other - h_self)
                .sin()
                .abs()
                .max(0.4);
            let clear = (width / 2.0 + m.width / 2.0) / sin;
            stop_for(m, k, base, d_a - m.length / 2.0 - clear - 1.0, v0, lim);
        }
    }
}

/// Applies merge constraints of `lane` (ending in a successor shared with
/// other lanes): follow whoever is closer to the merge point, give way to
/// higher-ranked agents arriving within the accepted gap.
pub(crate) fn merges(
    ctx: &Ctx,
    i: usize,
    k: usize,
    lane: LaneId,
    base: f64,
    v0: f64,
    lim: &mut Limit,
) {
    let m = &ctx.agents[i];
    let v = m.speed;
    let d_a = base + ctx.map.lane(lane).length();
    if !(0.0..=CONFLICT_HORIZON).contains(&d_a) {
        return;
    }
    let t_a = time_to(d_a, v, m.p.accel);
    let Some(next) = m.route.ahead(k + 1) else {
        return;
    };
    for &other in &ctx.geo[lane.index()].merges {
        if !ctx.map.lane(other).successors.contains(&next) {
            continue;
        }
        let olen = ctx.map.lane(other).length();
        let mut lead: Option<(f64, usize)> = None;
        let mut yield_ = false;
        approaching(ctx, other, olen, 0.0, |b, d_b| {
            if b == i {
                return;
            }
            // Agents already on their merging lanes go by distance to the
            // merge (zip); an agent on its merging lane has right of way over
            // one still approaching; two approaching agents go by rank.
            let (a_on, b_on) = (k == 0, d_b <= olen);
            let follow = b_on && d_b < d_a;
            if follow {
                if lead.is_none_or(|(d, _)| d_b > d) {
                    lead = Some((d_b, b));
                }
            } else if !a_on && !yield_ && must_yield(ctx, i, d_a, t_a, b, d_b, !b_on) {
                yield_ = true;
            }
        });
        if let Some((d_b, b)) = lead {
            let mb = &ctx.agents[b];
            let gap = d_a - d_b - (m.length + mb.length) / 2.0;
            lim.bound(
                idm::accel(&m.p, v, v0, gap, v - mb.speed),
                Constraint::Leader,
            );
        }
        if yield_ {
            stop_for(m, k, base, d_a - m.length / 2.0 - 1.5, v0, lim);
        }
    }
}

/// Stops agent `m` for a give-way: before entering lane `k` of its route
/// if it is still outside, else at `inner_gap` (bumper distance) inside.
fn stop_for(
    m: &super::mover::Mover,
    k: usize,
    base: f64,
    inner_gap: f64,
    v0: f64,
    lim: &mut Limit,
) {
    let entry_gap = base - m.length / 2.0 - 0.5;
    let gap = if k > 0 && entry_gap > -0.2 {
        entry_gap
    } else {
        inner_gap
    };
    if gap > -0.2 {
        lim.bound(
            idm::accel(&m.p, m.speed, v0, gap.max(0.05), m.speed),
            Constraint::Yield,
        );
    }
}
