//! A `predict` request: the scenes of one or more forecast requests as
//! protocol tables (python/README.md documents every table and column).

use super::PROTOCOL_VERSION;
use super::columns::{bools, f64_lists, f64s, i8s, i32_lists, i32s, strs, table, u32s, xy_pairs};
use super::frame::Frame;
use super::wire::Message;
use crate::kalman::{KalmanConfig, smooth_states};
use std::sync::Arc;
use trafficloop_core::map::SignalState;
use trafficloop_core::{ForecastRequest, Map};

/// Maps the Python side holds, so each is sent once per server session.
#[derive(Debug, Default)]
pub struct MapCache {
    // (address, the map kept alive so the address stays its own, id)
    entries: Vec<(usize, Arc<Map>, u32)>,
    next_id: u32,
}

/// Most maps a server session keeps; the oldest is dropped beyond it.
pub const MAP_CACHE_LEN: usize = 64;

impl MapCache {
    /// The id of `map` on the Python side, and whether it must be sent now.
    fn id_of(&mut self, map: &Arc<Map>, evicted: &mut Vec<u32>) -> (u32, bool) {
        let key = Arc::as_ptr(map) as usize;
        if let Some(e) = self.entries.iter().find(|e| e.0 == key) {
            return (e.2, false);
        }
        if self.entries.len() >= MAP_CACHE_LEN {
            evicted.push(self.entries.remove(0).2);
        }
        let id = self.next_id;
        self.next_id += 1;
        self.entries.push((key, map.clone(), id));
        (id, true)
    }
}

/// One scene of a request, with the frame its tables are expressed in.
pub struct FramedRequest<'a> {
    /// The forecast request.
    pub request: &'a ForecastRequest<'a>,
    /// Its scene frame.
    pub frame: Frame,
}

/// Encodes a `predict` message for `scenes` (maps the server lacks included).
pub fn encode_predict(
    scenes: &[FramedRequest<'_>],
    maps: &mut MapCache,
    kalman: &KalmanConfig,
) -> Message {
    let mut evicted = Vec::new();
    let mut new_maps: Vec<(u32, Arc<Map>)> = Vec::new();
    let mut map_ids = Vec::new();
    for s in scenes {
        let (id, new) = maps.id_of(&s.request.scene.map, &mut evicted);
        if new {
            new_maps.push((id, s.request.scene.map.clone()));
        }
        map_ids.push(id);
    }
    let mut msg = Message::new(
        "predict",
        &[
            ("protocol_version", PROTOCOL_VERSION.to_string()),
            ("num_scenes", scenes.len().to_string()),
            (
                "smoother_measurement_std",
                kalman.measurement_std.to_string(),
            ),
            ("smoother_jerk_psd", kalman.jerk_psd.to_string()),
            (
                "smoother_initial_velocity_std",
                kalman.initial_velocity_std.to_string(),
            ),
            (
                "smoother_initial_acceleration_std",
                kalman.initial_acceleration_std.to_string(),
            ),
        ],
    );
    msg.push("scenes", scenes_table(scenes, &map_ids));
    let (agents, history) = agent_tables(scenes, kalman);
    msg.push("agents", agents);
    msg.push("history", history);
    let signals = signals_table(scenes);
    if signals.num_rows() > 0 {
        msg.push("signals", signals);
    }
    if !evicted.is_empty() {
        msg.push("evicted_maps", table(vec![("map_id", u32s(evicted))]));
    }
    if !new_maps.is_empty() {
        msg.push("maps", maps_table(&new_maps));
        msg.push("map_lanes", lanes_table(&new_maps));
        msg.push("map_polygons", polygons_table(&new_maps));
    }
    msg
}

fn scenes_table(scenes: &[FramedRequest<'_>], map_ids: &[u32]) -> arrow::array::RecordBatch {
    let col = |f: &dyn Fn(&FramedRequest<'_>) -> f64| f64s(scenes.iter().map(f).collect());
    let ucol = |f: &dyn Fn(&FramedRequest<'_>) -> u32| u32s(scenes.iter().map(f).collect());
    let index_of = |s: &FramedRequest<'_>, id| {
        s.request
            .scene
            .tracks
            .iter()
            .position(|t| Some(t.id) == id)
            .map_or(-1, |i| i as i32)
    };
    let ids: Vec<&str> = scenes.iter().map(|s| s.request.scene.id.as_str()).collect();
    table(vec![
        ("scene_id", strs(&ids)),
        ("map_id", u32s(map_ids.to_vec())),
        ("origin_x", col(&|s| s.frame.origin.x)),
        ("origin_y", col(&|s| s.frame.origin.y)),
        ("rotation", col(&|s| s.frame.rotation)),
        ("dt", col(&|s| s.request.scene.dt)),
        (
            "time_s",
            col(&|s| s.request.scene.present_step() as f64 * s.request.scene.dt),
        ),
        ("obs_steps", ucol(&|s| s.request.scene.obs_steps as u32)),
        ("horizon", ucol(&|s| s.request.horizon as u32)),
        ("modes", ucol(&|s| s.request.modes as u32)),
        ("num_agents", ucol(&|s| s.request.scene.tracks.len() as u32)),
        ("num_targets", ucol(&|s| s.request.targets.len() as u32)),
        (
            "focal",
            i32s(
                scenes
                    .iter()
                    .map(|s| index_of(s, Some(s.request.scene.focal)))
                    .collect(),
            ),
        ),
        (
            "ego",
            i32s(
                scenes
                    .iter()
                    .map(|s| index_of(s, s.request.scene.ego))
                    .collect(),
            ),
        ),
    ])
}

/// Columns of the `history` table, one row per agent per observed step;
/// 2-vectors are (x, y) pairs.
#[derive(Default)]
struct History {
    valid: Vec<bool>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    heading: Vec<f64>,
    lane: Vec<i32>,
    smoothed: [Vec<f64>; 3],
}

fn agent_tables(
    scenes: &[FramedRequest<'_>],
    kalman: &KalmanConfig,
) -> (arrow::array::RecordBatch, arrow::array::RecordBatch) {
    let (mut scene_ix, mut track_id, mut kind, mut target) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut length, mut width, mut is_ego, mut has_smoothed) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut h = History::default();
    for (si, s) in scenes.iter().enumerate() {
        let scene = s.request.scene;
        let f = &s.frame;
        let order = target_order(s);
        for (ai, t) in scene.tracks.iter().enumerate() {
            target.push(order[ai]);
            let obs = &t.states[..scene.obs_steps.min(t.states.len())];
            let last = obs.iter().rev().find(|st| st.valid);
            scene_ix.push(si as u32);
            track_id.push(t.id.0);
            kind.push(kind_code(t.kind));
            length.push(last.map_or(t.kind.default_size().0, |st| st.length));
            width.push(last.map_or(t.kind.default_size().1, |st| st.width));
            is_ego.push(Some(t.id) == scene.ego);
            let sm = smooth_states(obs, scene.dt, kalman).ok();
            has_smoothed.push(sm.is_some());
            for (i, st) in obs.iter().enumerate() {
                let p = f.point_to_local(&st.position);
                let v = f.vector_to_local(&st.velocity);
                h.valid.push(st.valid);
                h.position.extend([p.x, p.y]);
                h.velocity.extend([v.x, v.y]);
                h.heading.push(st.heading - f.rotation);
                h.lane.push(st.lane.map_or(-1, |l| l.0 as i32));
                let row = sm.as_ref().map(|sm| {
                    let (p, v, a) = (
                        f.point_to_local(&sm.position[i]),
                        f.vector_to_local(&sm.velocity[i]),
                        f.vector_to_local(&sm.acceleration[i]),
                    );
                    [[p.x, p.y], [v.x, v.y], [a.x, a.y]]
                });
                for (c, xy) in h.smoothed.iter_mut().zip(row.unwrap_or([[f64::NAN; 2]; 3])) {
                    c.extend(xy);
                }
            }
        }
    }
    let agents = table(vec![
        ("scene", u32s(scene_ix)),
        ("track_id", u32s(track_id)),
        ("kind", i8s(kind)),
        ("target", i32s(target)),
        ("length", f64s(length)),
        ("width", f64s(width)),
        ("is_ego", bools(is_ego)),
        ("has_smoothed", bools(has_smoothed)),
    ]);
    let [sp, sv, sa] = h.smoothed;
    let history = table(vec![
        ("valid", bools(h.valid)),
        ("position", xy_pairs(h.position)),
        ("velocity", xy_pairs(h.velocity)),
        ("heading", f64s(h.heading)),
        ("lane", i32s(h.lane)),
        ("smoothed_position", xy_pairs(sp)),
        ("smoothed_velocity", xy_pairs(sv)),
        ("smoothed_acceleration", xy_pairs(sa)),
    ]);
    (agents, history)
}

/// Per agent of the scene: its position in the request's target list, or -1.
fn target_order(s: &FramedRequest<'_>) -> Vec<i32> {
    let mut order = vec![-1; s.request.scene.tracks.len()];
    for (k, id) in s.request.targets.iter().enumerate() {
        if let Some(i) = s.request.scene.tracks.iter().position(|t| t.id == *id) {
            order[i] = k as i32;
        }
    }
    order
}

/// Agent kinds on the wire: the index in `trafficloop.AGENT_KINDS`.
fn kind_code(k: trafficloop_core::AgentKind) -> i8 {
    trafficloop_core::AgentKind::ALL
        .iter()
        .position(|x| *x == k)
        .expect("every kind is in ALL") as i8
}

fn signals_table(scenes: &[FramedRequest<'_>]) -> arrow::array::RecordBatch {
    let (mut scene_ix, mut lane, mut state) = (Vec::new(), Vec::new(), Vec::new());
    for (si, s) in scenes.iter().enumerate() {
        let scene = s.request.scene;
        let t = scene.present_step() as f64 * scene.dt;
        for head in scene.map.signal_heads() {
            scene_ix.push(si as u32);
            lane.push(head.lane.0 as i32);
            state.push(match scene.map.signal_state(head, t) {
                SignalState::Green => "green",
                SignalState::Amber => "amber",
                SignalState::Red => "red",
            });
        }
    }
    table(vec![
        ("scene", u32s(scene_ix)),
        ("lane", i32s(lane)),
        ("state", strs(&state)),
    ])
}

fn maps_table(maps: &[(u32, Arc<Map>)]) -> arrow::array::RecordBatch {
    let names: Vec<&str> = maps.iter().map(|(_, m)| m.name()).collect();
    table(vec![
        ("map_id", u32s(maps.iter().map(|(id, _)| *id).collect())),
        ("name", strs(&names)),
    ])
}

fn lanes_table(maps: &[(u32, Arc<Map>)]) -> arrow::array::RecordBatch {
    let mut map_id = Vec::new();
    let (mut kind, mut width, mut speed, mut inter) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut left, mut right) = (Vec::new(), Vec::new());
    let (mut succ, mut pred) = (Vec::new(), Vec::new());
    let mut lines: [Vec<Vec<f64>>; 6] = Default::default();
    for (id, map) in maps {
        for lane in map.lanes() {
            map_id.push(*id);
            kind.push(lane_kind(lane.kind));
            width.push(lane.width);
            speed.push(lane.speed_limit);
            inter.push(lane.is_intersection);
            left.push(lane.left.map_or(-1, |l| l.0 as i32));
            right.push(lane.right.map_or(-1, |l| l.0 as i32));
            succ.push(lane.successors.iter().map(|l| l.0 as i32).collect());
            pred.push(lane.predecessors.iter().map(|l| l.0 as i32).collect());
            let (lb, rb) = lane.boundaries();
            for (k, pts) in [lane.centerline.points(), &lb[..], &rb[..]]
                .into_iter()
                .enumerate()
            {
                lines[2 * k].push(pts.iter().map(|p| p.x).collect());
                lines[2 * k + 1].push(pts.iter().map(|p| p.y).collect());
            }
        }
    }
    let [cx, cy, lx, ly, rx, ry] = lines;
    table(vec![
        ("map_id", u32s(map_id)),
        ("kind", strs(&kind)),
        ("width", f64s(width)),
        ("speed_limit", f64s(speed)),
        ("is_intersection", bools(inter)),
        ("left", i32s(left)),
        ("right", i32s(right)),
        ("successors", i32_lists(&succ)),
        ("predecessors", i32_lists(&pred)),
        ("centerline_x", f64_lists(&cx)),
        ("centerline_y", f64_lists(&cy)),
        ("left_boundary_x", f64_lists(&lx)),
        ("left_boundary_y", f64_lists(&ly)),
        ("right_boundary_x", f64_lists(&rx)),
        ("right_boundary_y", f64_lists(&ry)),
    ])
}

fn lane_kind(k: trafficloop_core::LaneKind) -> &'static str {
    use trafficloop_core::LaneKind::*;
    match k {
        Vehicle => "vehicle",
        Bike => "bike",
        Bus => "bus",
        Sidewalk => "sidewalk",
    }
}

fn polygons_table(maps: &[(u32, Arc<Map>)]) -> arrow::array::RecordBatch {
    let (mut map_id, mut kind, mut xs, mut ys) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (id, map) in maps {
        let drivable = map.drivable_areas().iter().map(|p| ("drivable", p));
        let crossings = map.crosswalks().iter().map(|c| ("crosswalk", &c.polygon));
        for (k, poly) in drivable.chain(crossings) {
            map_id.push(*id);
            kind.push(k);
            xs.push(poly.iter().map(|p| p.x).collect::<Vec<_>>());
            ys.push(poly.iter().map(|p| p.y).collect::<Vec<_>>());
        }
    }
    table(vec![
        ("map_id", u32s(map_id)),
        ("kind", strs(&kind)),
        ("x", f64_lists(&xs)),
        ("y", f64_lists(&ys)),
    ])
}
