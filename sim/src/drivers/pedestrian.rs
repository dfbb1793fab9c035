//! Pedestrians: walking their sidewalk lanes and crossing at crosswalks when
//! no vehicle is too close to stop; and which crosswalks vehicles must
//! currently give way at.

use super::drive::Ctx;
use trafficloop_core::agent::AgentKind;
use trafficloop_core::map::SignalState;

/// Where pedestrians stand to wait (m before the end of the sidewalk lane),
/// clear of the swept path of turning vehicles.
const KERB_DISTANCE: f64 = 1.0;

/// Per crosswalk: someone is on it or stepping onto it. `cw_lane[c]` is the
/// sidewalk lane of crosswalk `c`.
pub(crate) fn busy(
    ctx: &Ctx,
    cw_lane: &[Option<trafficloop_core::map::LaneId>],
    out: &mut Vec<bool>,
) {
    out.clear();
    for lane in cw_lane {
        let Some(lane) = *lane else {
            out.push(false);
            continue;
        };
        let mut b = !ctx.occ.on(lane).is_empty();
        if !b {
            for &p in &ctx.map.lane(lane).predecessors {
                let plen = ctx.map.lane(p).length();
                b |= ctx
                    .occ
                    .on(p)
                    .iter()
                    .rev()
                    .take_while(|e| e.s > plen - KERB_DISTANCE - 1.5)
                    .any(|e| {
                        let a = &ctx.agents[e.agent as usize];
                        a.kind == AgentKind::Pedestrian
                            && !a.waiting
                            && a.route.ahead(1) == Some(lane)
                    });
            }
        }
        out.push(b);
    }
}

/// Would a vehicle on `cw`'s crossing lanes be unable to stop before it?
fn vehicles_close(ctx: &Ctx, cw: usize) -> bool {
    let c = &ctx.map.crosswalks()[cw];
    for &x in &c.crossing_lanes {
        let Some(&(_, s0, s1)) = ctx.geo[x.index()]
            .crosswalks
            .iter()
            .find(|(ci, _, _)| *ci == cw)
        else {
            continue;
        };
        let danger = |d_front: f64, d_rear: f64, j: usize| {
            let a = &ctx.agents[j];
            if a.kind == AgentKind::Pedestrian {
                return false;
            }
            let v = a.speed;
            let inside = d_front < 0.0 && d_rear > -(s1 - s0) - 0.5;
            inside || (d_front >= 0.0 && d_front < v * v / (2.0 * 2.5) + v * 1.0 + 1.0)
        };
        for e in ctx.occ.on(x) {
            let a = &ctx.agents[e.agent as usize];
            if danger(
                s0 - e.s - a.length / 2.0,
                s0 - e.s + a.length / 2.0,
                e.agent as usize,
            ) {
                return true;
            }
        }
        for &p in &ctx.map.lane(x).predecessors {
            let plen = ctx.map.lane(p).length();
            for e in ctx.occ.on(p).iter().rev() {
                let a = &ctx.agents[e.agent as usize];
                let d = plen - e.s + s0 - a.length / 2.0;
                if d > 60.0 {
                    break;
                }
                if danger(d, d + a.length, e.agent as usize) {
                    return true;
                }
            }
        }
    }
    false
}

/// Is a vehicle on one of `cw`'s crossing lanes within a step or two of
/// pedestrian `i`'s path ahead?
fn vehicle_in_path(ctx: &Ctx, cw: usize, i: usize) -> bool {
    let m = &ctx.agents[i];
    let lane = ctx.map.lane(m.route.current());
    let ahead = lane.centerline.at(m.s + 1.2).0;
    ctx.map.crosswalks()[cw].crossing_lanes.iter().any(|&x| {
        ctx.occ.on(x).iter().any(|e| {
            let a = &ctx.agents[e.agent as usize];
            a.kind != AgentKind::Pedestrian && (a.pos - ahead).norm() < a.length / 2.0 + 1.0
        })
    })
}

/// Walking speed of pedestrian `i` this step, and whether it waits at the
/// kerb (for a gap in traffic or a red signal).
pub(crate) fn decide(ctx: &Ctx, cw_of_lane: &[Option<usize>], i: usize) -> (f64, bool) {
    let m = &ctx.agents[i];
    let lane = m.route.current();
    let len = ctx.map.lane(lane).length();
    let v0 = m.lim.top_speed * m.p.desire;
    if let Some(cw) = cw_of_lane[lane.index()] {
        // At the start of a crosswalk (where standalone crosswalk lanes put
        // new pedestrians): step out only into a safe gap and on green.
        if m.s < 0.5 && (m.waiting || m.speed < 0.1) {
            let red = ctx.geo[lane.index()]
                .signal
                .is_some_and(|h| ctx.signals[h] != SignalState::Green);
            if red || vehicles_close(ctx, cw) {
                return (0.0, true);
            }
        }
        // On a crosswalk: stop short of a vehicle standing in the way.
        if vehicle_in_path(ctx, cw, i) {
            return (0.0, false);
        }
    }
    let Some(next) = m.route.ahead(1) else {
        return (v0, false);
    };
    let Some(cw) = cw_of_lane[next.index()] else {
        return (v0, false);
    };
    let to_kerb = len - m.s;
    if to_kerb > KERB_DISTANCE + 1.0 {
        return (v0, false);
    }
    let red = ctx.geo[lane.index()]
        .signal
        .is_some_and(|h| ctx.signals[h] != SignalState::Green);
    let wait = red || (m.waiting || to_kerb > KERB_DISTANCE + 0.2) && vehicles_close(ctx, cw);
    if wait {
        // Walk up to the kerb and stand.
        let v = (to_kerb - KERB_DISTANCE).max(0.0) / 0.1;
        return (v.min(v0), true);
    }
    (v0, false)
}
