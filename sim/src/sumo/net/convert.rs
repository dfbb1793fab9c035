//! Turns a parsed SUMO network into our [`MapSpec`] plus the lookup tables
//! the backend needs to translate SUMO ids.
//!
//! - every `<lane>` becomes a lane (centerline = SUMO shape, width, speed);
//!   its kind comes from the edge function and the allowed vehicle classes;
//!   internal, crossing and walking-area lanes are intersection lanes;
//! - a connection `from -> to via v` links `from -> v` (and SUMO lists the
//!   internal connection `v -> to` itself); without `via`, `from -> to`;
//! - left/right neighbours are the lanes of index +1/-1 on the same normal
//!   edge, when both have the same kind;
//! - junction shapes become drivable area, crossings become crosswalks;
//! - each signalised link (`tl`, `linkIndex`) becomes a signal head on its
//!   approach lane (vehicles stop at the lane end; a lane with several
//!   movements has one head per movement), programs become fixed-time
//!   controllers (SUMO's offset o means phase 0 starts at t = o, ours is
//!   `t + offset`, so ours is -o).
//!
//! Lanes whose shape has fewer than two distinct points cannot be lanes of
//! a [`Map`](trafficloop_core::Map); they are left out and their predecessors linked straight to
//! their successors (listed in [`NetIndex::dropped`]).

use super::xml::{EdgeFunction, NetFile, NetLane};
use std::collections::HashMap;
use trafficloop_core::geom::{P2, Polyline};
use trafficloop_core::map::{
    Crosswalk, LaneId, LaneKind, LaneSpec, MapSpec, NamedLanes, SignalController, SignalHead,
    SignalId, SignalPhase, SignalState, StopLine,
};

/// One traffic light: its id and which heads show which of its links.
#[derive(Debug, Clone, PartialEq)]
pub struct TlInfo {
    /// SUMO traffic-light id.
    pub id: String,
    /// (head, link index into SUMO's state string).
    pub heads: Vec<(SignalId, usize)>,
}

/// SUMO id <-> our id tables for one network.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NetIndex {
    /// SUMO lane id of `LaneId(i)`.
    pub lane_ids: Vec<String>,
    /// SUMO edge id of `LaneId(i)`.
    pub lane_edges: Vec<String>,
    /// Index within its edge of `LaneId(i)`.
    pub lane_index: Vec<usize>,
    /// Length SUMO gives `LaneId(i)` (may differ from the shape's length
    /// where the network overrides it).
    pub sumo_lengths: Vec<f64>,
    /// Traffic lights, in program order (= `SignalController` index).
    pub tls: Vec<TlInfo>,
    /// SUMO lanes left out (degenerate shape).
    pub dropped: Vec<String>,
    by_sumo: HashMap<String, LaneId>,
}

impl NetIndex {
    /// Our lane for a SUMO lane id.
    pub fn lane(&self, sumo_id: &str) -> Option<LaneId> {
        self.by_sumo.get(sumo_id).copied()
    }
}

/// Lane kind from the edge function and SUMO's allow/disallow lists.
pub fn lane_kind(function: EdgeFunction, lane: &NetLane) -> LaneKind {
    if matches!(function, EdgeFunction::Crossing | EdgeFunction::WalkingArea) {
        return LaneKind::Sidewalk;
    }
    fn list(s: &Option<String>) -> Option<Vec<&str>> {
        s.as_deref().map(|v| v.split_whitespace().collect())
    }
    let (allow, disallow) = (list(&lane.allow), list(&lane.disallow));
    let allows = |class: &str| match (&allow, &disallow) {
        (Some(a), _) => a.contains(&"all") || a.contains(&class),
        (None, Some(d)) => !d.contains(&"all") && !d.contains(&class),
        (None, None) => true,
    };
    if [
        "passenger",
        "private",
        "taxi",
        "delivery",
        "truck",
        "motorcycle",
    ]
    .iter()
    .any(|c| allows(c))
    {
        LaneKind::Vehicle
    } else if allows("bus") || allows("coach") {
        LaneKind::Bus
    } else if allows("bicycle") {
        LaneKind::Bike
    } else if allows("pedestrian") {
        LaneKind::Sidewalk
    } else {
        LaneKind::Vehicle
    }
}

fn signal_state(c: char) -> SignalState {
    match c {
        'G' | 'g' | 'o' | 'O' => SignalState::Green,
        'y' | 'Y' | 'u' => SignalState::Amber,
        _ => SignalState::Red,
    }
}

/// The state strings of a SUMO light, one [`SignalState`] per link.
pub fn signal_states(state: &str) -> Vec<SignalState> {
    state.chars().map(signal_state).collect()
}

/// Builds the map description and id tables; `name` becomes the map name.
pub fn to_map_spec(net: &NetFile, name: &str) -> Result<(MapSpec, NetIndex), String> {
    let mut idx = NetIndex::default();
    let mut raw_ids: HashMap<(&str, usize), &str> = HashMap::new();
    let mut lanes: Vec<LaneSpec> = Vec::new();
    for e in &net.edges {
        // A lane's index is its place in the edge, as SUMO loads it: some
        // real networks repeat `index="0"` on an internal edge's lanes.
        for (place, l) in e.lanes.iter().enumerate() {
            raw_ids.insert((e.id.as_str(), place), l.id.as_str());
            if Polyline::new(l.shape.clone()).is_err() {
                idx.dropped.push(l.id.clone());
                continue;
            }
            if !(l.speed > 0.0 && l.speed.is_finite()) {
                return Err(format!("lane `{}`: speed {} m/s is not > 0", l.id, l.speed));
            }
            if !(l.width > 0.0 && l.width.is_finite()) {
                return Err(format!("lane `{}`: width {} m is not > 0", l.id, l.width));
            }
            idx.by_sumo.insert(l.id.clone(), LaneId(lanes.len() as u32));
            idx.lane_ids.push(l.id.clone());
            idx.lane_edges.push(e.id.clone());
            idx.lane_index.push(place);
            idx.sumo_lengths.push(l.length);
            lanes.push(LaneSpec {
                centerline: l.shape.clone(),
                width: l.width,
                speed_limit: l.speed,
                kind: lane_kind(e.function, l),
                is_intersection: e.function != EdgeFunction::Normal,
                predecessors: Vec::new(),
                successors: Vec::new(),
                left: None,
                right: None,
            });
        }
    }
    // Raw links between SUMO lane ids, then resolved through dropped lanes.
    let mut raw: HashMap<&str, Vec<&str>> = HashMap::new();
    for c in &net.connections {
        let (Some(&from), Some(&to)) = (
            raw_ids.get(&(c.from.as_str(), c.from_lane)),
            raw_ids.get(&(c.to.as_str(), c.to_lane)),
        ) else {
            return Err(format!(
                "connection {}_{} -> {}_{} names a lane the network does not have",
                c.from, c.from_lane, c.to, c.to_lane
            ));
        };
        let target = c.via.as_deref().unwrap_or(to);
        let v = raw.entry(from).or_default();
        if !v.contains(&target) {
            v.push(target);
        }
    }
    fn resolve<'a>(
        id: &'a str,
        raw: &HashMap<&'a str, Vec<&'a str>>,
        idx: &NetIndex,
        depth: usize,
        out: &mut Vec<LaneId>,
    ) {
        if let Some(l) = idx.lane(id) {
            if !out.contains(&l) {
                out.push(l);
            }
        } else if depth < 8 {
            for next in raw.get(id).into_iter().flatten() {
                resolve(next, raw, idx, depth + 1, out);
            }
        }
    }
    for (i, sumo) in idx.lane_ids.iter().enumerate() {
        let mut succ = Vec::new();
        for next in raw.get(sumo.as_str()).into_iter().flatten() {
            resolve(next, &raw, &idx, 0, &mut succ);
        }
        lanes[i].successors = succ;
    }
    for i in 0..lanes.len() {
        for s in lanes[i].successors.clone() {
            lanes[s.index()].predecessors.push(LaneId(i as u32));
        }
    }
    // Neighbours within normal edges.
    for e in net
        .edges
        .iter()
        .filter(|e| e.function == EdgeFunction::Normal)
    {
        for (place, l) in e.lanes.iter().enumerate() {
            let Some(me) = idx.lane(&l.id) else { continue };
            let other = |index: usize| {
                raw_ids
                    .get(&(e.id.as_str(), index))
                    .and_then(|s| idx.lane(s))
                    .filter(|o| lanes[o.index()].kind == lanes[me.index()].kind)
            };
            let left = other(place + 1);
            let right = place.checked_sub(1).and_then(other);
            lanes[me.index()].left = left;
            lanes[me.index()].right = right;
        }
    }
    let junction_areas = net
        .junctions
        .iter()
        .filter(|j| j.kind != "internal")
        .filter_map(|j| {
            let mut pts: Vec<P2> = Vec::new();
            for p in &j.shape {
                if pts.last().is_none_or(|q| (p - q).norm() > 1e-9) {
                    pts.push(*p);
                }
            }
            if pts.len() > 1 && (pts[0] - pts[pts.len() - 1]).norm() <= 1e-9 {
                pts.pop();
            }
            (pts.len() >= 3).then_some(pts)
        })
        .collect();
    let mut crosswalks = Vec::new();
    for e in net
        .edges
        .iter()
        .filter(|e| e.function == EdgeFunction::Crossing)
    {
        for l in &e.lanes {
            let Some(id) = idx.lane(&l.id) else { continue };
            let (a, b) = (l.shape[0], l.shape[l.shape.len() - 1]);
            let d = (b - a).normalize() * (l.width / 2.0);
            let n = trafficloop_core::geom::V2::new(-d.y, d.x);
            let crossing_lanes = e
                .crossing_edges
                .iter()
                .flat_map(|ce| net.edges.iter().filter(move |x| &x.id == ce))
                .flat_map(|x| x.lanes.iter())
                .filter_map(|x| idx.lane(&x.id))
                .filter(|x| lanes[x.index()].kind.is_drivable())
                .collect();
            crosswalks.push(Crosswalk {
                polygon: vec![a + n, b + n, b - n, a - n],
                lane: Some(id),
                crossing_lanes,
            });
        }
    }
    let mut signal_controllers = Vec::new();
    let mut signal_heads: Vec<SignalHead> = Vec::new();
    let mut stop_lines: Vec<StopLine> = Vec::new();
    for (ci, t) in net.tl_logics.iter().enumerate() {
        signal_controllers.push(SignalController {
            phases: t
                .phases
                .iter()
                .map(|p| SignalPhase {
                    duration: p.duration,
                    states: signal_states(&p.state),
                })
                .collect(),
            offset: -t.offset,
        });
        let mut info = TlInfo {
            id: t.id.clone(),
            heads: Vec::new(),
        };
        for c in net
            .connections
            .iter()
            .filter(|c| c.tl.as_deref() == Some(t.id.as_str()))
        {
            let (Some(link), Some(lane)) = (
                c.link_index,
                raw_ids
                    .get(&(c.from.as_str(), c.from_lane))
                    .and_then(|s| idx.lane(s)),
            ) else {
                continue;
            };
            if lanes[lane.index()].is_intersection
                || signal_heads
                    .iter()
                    .any(|h| h.lane == lane && h.controller == ci && h.group == link)
            {
                continue;
            }
            let cl = &lanes[lane.index()].centerline;
            let end = cl[cl.len() - 1];
            let id = SignalId(signal_heads.len() as u32);
            signal_heads.push(SignalHead {
                id,
                lane,
                position: end,
                controller: ci,
                group: link,
            });
            info.heads.push((id, link));
            if !stop_lines.iter().any(|s| s.lane == lane) {
                let pl = Polyline::new(cl.clone())
                    .map_err(|e| format!("lane `{}`: {e}", idx.lane_ids[lane.index()]))?;
                let (p, h) = pl.at(pl.length());
                let n = trafficloop_core::geom::V2::new(-h.sin(), h.cos())
                    * (lanes[lane.index()].width / 2.0);
                stop_lines.push(StopLine {
                    lane,
                    s: pl.length(),
                    segment: [p + n, p - n],
                });
            }
        }
        idx.tls.push(info);
    }
    // Entries, as sumolib's `is_fringe`: normal edges that nothing flows
    // into except U-turns from their own reverse edge.
    let edge_of: HashMap<&str, &super::xml::NetEdge> =
        net.edges.iter().map(|e| (e.id.as_str(), e)).collect();
    let lane_edge = |l: LaneId| edge_of[idx.lane_edges[l.index()].as_str()];
    let mut entries = Vec::new();
    for e in net
        .edges
        .iter()
        .filter(|e| e.function == EdgeFunction::Normal)
    {
        let ls: Vec<LaneId> = e
            .lanes
            .iter()
            .filter_map(|l| idx.lane(&l.id))
            .filter(|l| lanes[l.index()].kind.is_drivable())
            .collect();
        let from_elsewhere = |p: LaneId| {
            let pe = lane_edge(p);
            let sources: Vec<LaneId> = if pe.function == EdgeFunction::Normal {
                vec![p]
            } else {
                lanes[p.index()].predecessors.clone()
            };
            sources.iter().any(|s| {
                let se = lane_edge(*s);
                !(se.from == e.to && se.to == e.from)
            })
        };
        if !ls.is_empty()
            && !ls
                .iter()
                .flat_map(|l| lanes[l.index()].predecessors.iter())
                .any(|p| from_elsewhere(*p))
        {
            entries.push(NamedLanes {
                name: e.id.clone(),
                lanes: ls,
            });
        }
    }
    let spec = MapSpec {
        name: name.to_string(),
        lanes,
        junction_areas,
        crosswalks,
        stop_lines,
        signal_heads,
        signal_controllers,
        entries,
    };
    Ok((spec, idx))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sumo::net::xml::parse_net;

    const NET: &str = r#"<net>
  <edge id=":J_0" function="internal">
    <lane id=":J_0_0" index="0" speed="8.00" length="5.00" shape="10.00,-1.60 15.00,-1.60"/>
  </edge>
  <edge id=":J_1" function="internal">
    <lane id=":J_1_0" index="0" speed="8.00" length="0.00" shape="10.00,1.60 10.00,1.60"/>
  </edge>
  <edge id="a" from="X" to="J">
    <lane id="a_0" index="0" speed="13.90" length="10.00" shape="0.00,-1.60 10.00,-1.60"/>
    <lane id="a_1" index="1" speed="13.90" length="10.00" shape="0.00,1.60 10.00,1.60"/>
    <lane id="a_2" index="2" allow="bus" speed="13.90" length="10.00" shape="0.00,4.80 10.00,4.80"/>
  </edge>
  <edge id="b" from="J" to="Y">
    <lane id="b_0" index="0" speed="13.90" length="10.00" shape="15.00,-1.60 25.00,-1.60"/>
    <lane id="b_1" index="1" speed="13.90" length="10.00" shape="15.00,1.60 25.00,1.60"/>
  </edge>
  <junction id="J" type="traffic_light" x="12" y="0" shape="10,-3 15,-3 15,3 10,3 10,-3"/>
  <tlLogic id="J" type="static" programID="0" offset="5">
    <phase duration="30" state="Gr"/>
    <phase duration="3" state="yr"/>
  </tlLogic>
  <connection from="a" to="b" fromLane="0" toLane="0" via=":J_0_0" tl="J" linkIndex="0" dir="s" state="O"/>
  <connection from="a" to="b" fromLane="1" toLane="1" via=":J_1_0" tl="J" linkIndex="1" dir="s" state="O"/>
  <connection from=":J_0" to="b" fromLane="0" toLane="0" dir="s" state="M"/>
  <connection from=":J_1" to="b" fromLane="0" toLane="1" dir="s" state="M"/>
</net>"#;

    #[test]
    fn links_through_internal_lanes_and_bypasses_degenerate_ones() {
        let (spec, idx) = to_map_spec(&parse_net("t", NET).unwrap(), "t").unwrap();
        assert_eq!(idx.dropped, vec![":J_1_0".to_string()]);
        let id = |s: &str| idx.lane(s).unwrap();
        assert_eq!(spec.lanes[id("a_0").index()].successors, vec![id(":J_0_0")]);
        assert_eq!(spec.lanes[id(":J_0_0").index()].successors, vec![id("b_0")]);
        assert_eq!(
            spec.lanes[id("a_1").index()].successors,
            vec![id("b_1")],
            "bypass of the dropped lane"
        );
        assert_eq!(spec.lanes[id("b_1").index()].predecessors, vec![id("a_1")]);
        assert!(spec.lanes[id(":J_0_0").index()].is_intersection);
        assert_eq!(spec.lanes[id("a_0").index()].left, Some(id("a_1")));
        assert_eq!(
            spec.lanes[id("a_1").index()].left,
            None,
            "bus lane is not a neighbour of a car lane"
        );
        assert_eq!(spec.lanes[id("a_2").index()].kind, LaneKind::Bus);
        assert_eq!(
            spec.junction_areas,
            vec![vec![
                P2::new(10., -3.),
                P2::new(15., -3.),
                P2::new(15., 3.),
                P2::new(10., 3.)
            ]]
        );
        assert_eq!(spec.signal_heads.len(), 2);
        assert_eq!(spec.signal_controllers[0].offset, -5.0);
        assert_eq!(
            spec.entries
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>(),
            vec!["a"]
        );
        trafficloop_core::map::Map::build(spec).unwrap();
    }

    #[test]
    fn controller_follows_sumo_offset_semantics() {
        // SUMO: phase 0 starts at t = offset (5 s); before that the cycle's tail shows.
        let (spec, _) = to_map_spec(&parse_net("t", NET).unwrap(), "t").unwrap();
        let c = &spec.signal_controllers[0];
        assert_eq!(c.state_at(5.0, 0), SignalState::Green);
        assert_eq!(c.state_at(4.0, 0), SignalState::Amber);
        assert_eq!(c.state_at(35.5, 0), SignalState::Amber);
    }
}
