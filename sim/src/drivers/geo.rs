//! Per-lane facts the driver models need every step, computed once from the
//! map: curve radius, diverging siblings and how far they overlap, merge
//! partners, crosswalk spans, signal heads and stop positions.

use trafficloop_core::agent::AgentKind;
use trafficloop_core::geom::{P2, point_in_polygon, wrap_angle};
use trafficloop_core::map::{LaneId, LaneKind, Map};

/// Centerlines closer than this (m) are treated as physically overlapping:
/// two buses (2.55 m wide) side by side, with 0.35 m to spare. At 2.2 m a
/// car in a turn pocket still clipped a bus stopped on the lane it leaves
/// (2.23 m between their centres).
const OVERLAP_DISTANCE: f64 = 2.9;

/// Cached facts about one lane.
#[derive(Debug, Clone, Default)]
pub(crate) struct LaneGeo {
    /// Smallest curve radius along the lane (m; infinite for straight lanes).
    pub min_radius: f64,
    /// Lanes leaving the same predecessor, with the arc length over which
    /// their centerline stays within [`OVERLAP_DISTANCE`] of this one.
    pub siblings: Vec<(LaneId, f64)>,
    /// Other lanes ending in a common successor (merges).
    pub merges: Vec<LaneId>,
    /// Crosswalks this lane crosses: (crosswalk index, s where it begins, s where it ends).
    pub crosswalks: Vec<(usize, f64, f64)>,
    /// Signal head controlling the end of the lane.
    pub signal: Option<usize>,
    /// Where vehicles stop for the lane's signal (stop line or lane end).
    pub stop_s: f64,
    /// Movement priority at conflicts (higher goes first, see [`movement_priority`]).
    pub priority: u8,
    /// Junction lanes whose path crosses this one (from `Lane::conflicts`,
    /// without merges, diverges and lanes joined end to end, which touch
    /// at their joints but do not cross).
    pub crossings: Vec<trafficloop_core::map::LaneConflict>,
    /// A lane end without successors that is not an exit: traffic must
    /// change to a neighbour before it (lane drop).
    pub dead_end: bool,
}

/// Priority of a movement at unsignalised conflicts: circulating traffic
/// (a junction lane fed by a junction lane, as in a roundabout) first, then
/// straight, right, left and U-turns.
fn movement_priority(map: &Map, id: LaneId) -> u8 {
    let lane = map.lane(id);
    if lane.is_intersection
        && lane
            .predecessors
            .iter()
            .any(|p| map.lane(*p).is_intersection)
    {
        return 4;
    }
    match lane.turn {
        trafficloop_core::map::TurnKind::Straight => 3,
        trafficloop_core::map::TurnKind::Right => 2,
        trafficloop_core::map::TurnKind::Left => 1,
        trafficloop_core::map::TurnKind::UTurn => 0,
    }
}

fn min_radius(map: &Map, id: LaneId) -> f64 {
    let cl = &map.lane(id).centerline;
    let len = cl.length();
    let window = 4.0f64.min(len);
    if window < 0.5 {
        return f64::INFINITY;
    }
    let mut r = f64::INFINITY;
    let mut s = 0.0;
    while s + window <= len + 1e-9 {
        let h0 = cl.at(s).1;
        let h1 = cl.at(s + window).1;
        let dpsi = wrap_angle(h1 - h0).abs();
        if dpsi > 1e-4 {
            r = r.min(window / dpsi);
        }
        s += 1.0;
    }
    r
}

fn overlap_length(map: &Map, a: LaneId, b: LaneId) -> f64 {
    let (la, lb) = (map.lane(a), map.lane(b));
    let mut s = 0.0;
    while s <= la.length() {
        let p = la.centerline.at(s).0;
        if lb.position_of(&p).distance > OVERLAP_DISTANCE {
            return s;
        }
        s += 0.5;
    }
    la.length()
}

fn crosswalk_spans(map: &Map, id: LaneId) -> Vec<(usize, f64, f64)> {
    let lane = map.lane(id);
    let mut out = Vec::new();
    for (ci, cw) in map.crosswalks().iter().enumerate() {
        if !cw.crossing_lanes.contains(&id) || cw.polygon.len() < 3 {
            continue;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut s = 0.0;
        while s <= lane.length() {
            if point_in_polygon(&lane.centerline.at(s).0, &cw.polygon) {
                lo = lo.min(s);
                hi = hi.max(s);
            }
            s += 0.25;
        }
        if !lo.is_finite() {
            // The centerline misses the polygon: use the projections of its corners.
            let ss: Vec<f64> = cw
                .polygon
                .iter()
                .map(|p: &P2| lane.position_of(p).s)
                .collect();
            lo = ss.iter().copied().fold(f64::INFINITY, f64::min);
            hi = ss.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        }
        out.push((ci, lo, hi));
    }
    out
}

/// Junction lanes whose centerlines pass within this distance (m) without
/// crossing (and not side by side) are treated as crossing at their closest
/// points: the swept paths of long vehicles overlap there.
const NEAR_MISS: f64 = 4.0;

/// Closest approach of two centerlines sampled every metre, when below
/// [`NEAR_MISS`]: (s on `a`, s on `b`).
fn near_miss(map: &Map, a: LaneId, b: LaneId) -> Option<(f64, f64)> {
    let (la, lb) = (map.lane(a), map.lane(b));
    let mut best: Option<(f64, f64, f64)> = None;
    let mut s = 0.0;
    while s <= la.length() {
        let p = la.centerline.at(s).0;
        let pos = lb.position_of(&p);
        // Side-by-side parallel lanes keep their own space: not a conflict.
        let parallel = wrap_angle(la.centerline.at(s).1 - pos.heading).abs() < 0.35;
        if !parallel && pos.distance < NEAR_MISS && best.is_none_or(|(d, _, _)| pos.distance < d) {
            best = Some((pos.distance, s, pos.s));
        }
        s += 1.0;
    }
    best.map(|(_, sa, sb)| (sa, sb))
}

/// Adds near-miss pseudo-conflicts between junction lanes (see [`NEAR_MISS`]).
fn add_near_misses(map: &Map, geo: &mut [LaneGeo]) {
    let junction: Vec<LaneId> = map
        .lanes()
        .iter()
        .filter(|l| l.is_intersection && l.kind != LaneKind::Sidewalk)
        .map(|l| l.id)
        .collect();
    let bounds = |id: LaneId| {
        let pts = map.lane(id).centerline.points();
        pts.iter().fold(
            (
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ),
            |b, p| (b.0.min(p.x), b.1.min(p.y), b.2.max(p.x), b.3.max(p.y)),
        )
    };
    for (k, &a) in junction.iter().enumerate() {
        let ba = bounds(a);
        for &b in &junction[k + 1..] {
            let bb = bounds(b);
            if ba.0 > bb.2 + NEAR_MISS
                || bb.0 > ba.2 + NEAR_MISS
                || ba.1 > bb.3 + NEAR_MISS
                || bb.1 > ba.3 + NEAR_MISS
            {
                continue;
            }
            let (la, lb) = (map.lane(a), map.lane(b));
            let related = la.conflicts.iter().any(|c| c.other == b)
                || la.successors.contains(&b)
                || la.predecessors.contains(&b)
                || la.successors.iter().any(|x| lb.successors.contains(x))
                || la.predecessors.iter().any(|x| lb.predecessors.contains(x));
            if related {
                continue;
            }
            if let Some((sa, sb)) = near_miss(map, a, b) {
                geo[a.index()]
                    .crossings
                    .push(trafficloop_core::map::LaneConflict {
                        other: b,
                        s_self: sa,
                        s_other: sb,
                        merge: false,
                    });
                geo[b.index()]
                    .crossings
                    .push(trafficloop_core::map::LaneConflict {
                        other: a,
                        s_self: sb,
                        s_other: sa,
                        merge: false,
                    });
            }
        }
    }
}

/// Builds the cache for every lane of `map`.
pub(crate) fn build(map: &Map) -> Vec<LaneGeo> {
    let lanes = map.lanes();
    let mut geo: Vec<LaneGeo> = lanes
        .iter()
        .map(|lane| {
            let id = lane.id;
            let mut siblings = Vec::new();
            let mut merges = Vec::new();
            for p in &lane.predecessors {
                for sib in &map.lane(*p).successors {
                    if *sib != id && !siblings.iter().any(|(s, _)| s == sib) {
                        siblings.push((*sib, overlap_length(map, *sib, id)));
                    }
                }
            }
            for succ in &lane.successors {
                for m in &map.lane(*succ).predecessors {
                    if *m != id && !merges.contains(m) {
                        merges.push(*m);
                    }
                }
            }
            let signal = map.signal_heads().iter().position(|h| h.lane == id);
            let stop_s = map
                .stop_lines()
                .iter()
                .filter(|s| s.lane == id)
                .map(|s| s.s)
                .fold(lane.length(), f64::min);
            let dead_end =
                lane.successors.is_empty() && (lane.left.is_some() || lane.right.is_some()) && {
                    // An exit lane ends together with its neighbours; a dropped lane ends first.
                    let longer = |n: Option<LaneId>| {
                        n.is_some_and(|n| {
                            let nl = map.lane(n);
                            !nl.successors.is_empty()
                                || nl.position_of(lane.centerline.points().last().unwrap()).s
                                    < nl.length() - 5.0
                        })
                    };
                    longer(lane.left) || longer(lane.right)
                };
            let crossings = lane
                .conflicts
                .iter()
                .filter(|c| {
                    let o = map.lane(c.other);
                    !c.merge
                        && !lane.successors.contains(&c.other)
                        && !lane.predecessors.contains(&c.other)
                        && !o.successors.iter().any(|x| lane.successors.contains(x))
                        && !o.predecessors.iter().any(|x| lane.predecessors.contains(x))
                })
                .copied()
                .collect();
            LaneGeo {
                crossings,
                min_radius: min_radius(map, id),
                siblings,
                merges,
                crosswalks: crosswalk_spans(map, id),
                signal,
                stop_s,
                priority: movement_priority(map, id),
                dead_end,
            }
        })
        .collect();
    add_near_misses(map, &mut geo);
    geo
}

/// May an agent of `kind` use a lane of `lane`? `preferred` = its own kind of lane.
pub(crate) fn lane_use(kind: AgentKind, lane: LaneKind) -> (bool, bool) {
    match (kind, lane) {
        (AgentKind::Pedestrian, LaneKind::Sidewalk) => (true, true),
        (AgentKind::Pedestrian, _) | (_, LaneKind::Sidewalk) => (false, false),
        (AgentKind::Cyclist, LaneKind::Bike) => (true, true),
        (AgentKind::Cyclist, LaneKind::Vehicle) => (true, false),
        (AgentKind::Bus, LaneKind::Bus) => (true, true),
        (AgentKind::Bus, LaneKind::Vehicle) => (true, true),
        (_, LaneKind::Vehicle) => (true, true),
        _ => (false, false),
    }
}
