//! Road networks: roads (straight or curved axes) between junction nodes or
//! free map ends. Junction nodes get smooth connector lanes, stop lines,
//! optional fixed-time signals, crosswalks and a junction drivable area.
//! The 4-way intersection, the T-junction, the town grid and the plain road
//! generators are all instances of this one builder.

use super::builder::MapBuilder;
use super::curves::bezier;
use trafficloop_core::geom::{Polyline, segment_intersection, unit, wrap_angle};
use trafficloop_core::map::{
    Crosswalk, SignalController, SignalHead, SignalId, SignalPhase, SignalState, StopLine,
};
use trafficloop_core::{LaneId, LaneKind, P2};

/// Width of a sidewalk lane (m).
pub const SIDEWALK_WIDTH: f64 = 2.0;
/// Gap between the road edge and a sidewalk (kerb and verge, m).
pub const CURB_GAP: f64 = 0.5;
/// Width of a bike lane (m).
pub const BIKE_WIDTH: f64 = 1.5;
/// Width of a crosswalk along the road (m).
pub const CROSSWALK_WIDTH: f64 = 4.0;
/// Length of a left-turn pocket including its taper (m).
pub const POCKET_LEN: f64 = 40.0;
/// Length of the taper into a pocket (m).
pub const TAPER_LEN: f64 = 15.0;
/// Walking speed stored as the sidewalk speed limit (m/s).
pub const WALK_SPEED: f64 = 1.4;
/// Bike lane speed limit (m/s).
pub const BIKE_SPEED: f64 = 6.0;
/// Lateral acceleration that sets the speed limit of turning connectors
/// (v = sqrt(a r)), m/s^2.
pub const TURN_LATERAL_ACCEL: f64 = 2.5;
/// Lowest connector speed limit (m/s), for the tightest turns.
pub const MIN_TURN_SPEED: f64 = 4.0;
/// Junction setback beyond the roads' edges without crosswalks (m): room
/// for the turning curves.
pub const TURN_ROOM: f64 = 6.0;
/// Junction setback beyond the roads' edges with crosswalks (m): the
/// turning room plus a 4 m crosswalk.
pub const CROSSWALK_ROOM: f64 = 10.0;

/// Cross-section of a road.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadStyle {
    /// Vehicle lanes per direction.
    pub lanes: usize,
    /// One carriageway in the axis direction only (lanes centred on the axis).
    pub one_way: bool,
    /// Vehicle lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s).
    pub speed: f64,
    /// Left-turn pockets before junction nodes (adds a painted median).
    pub pockets: bool,
    /// Sidewalks on both sides.
    pub sidewalks: bool,
    /// A bike lane right of the vehicle lanes in each direction.
    pub bike_lanes: bool,
}

impl RoadStyle {
    fn median(&self) -> f64 {
        if self.pockets && !self.one_way {
            self.lane_width
        } else {
            0.0
        }
    }

    fn bike(&self) -> f64 {
        if self.bike_lanes { BIKE_WIDTH } else { 0.0 }
    }

    /// Distance from the axis to the outer edge of the drivable road.
    pub fn half_width(&self) -> f64 {
        if self.one_way {
            self.lanes as f64 * self.lane_width / 2.0 + self.bike()
        } else {
            self.median() / 2.0 + self.lanes as f64 * self.lane_width + self.bike()
        }
    }

    /// Lateral offset (positive = left of the driving direction) of lane `i`
    /// (0 = leftmost).
    fn lane_offset(&self, i: usize) -> f64 {
        let w = self.lane_width;
        if self.one_way {
            ((self.lanes as f64 - 1.0) / 2.0 - i as f64) * w
        } else {
            -(self.median() / 2.0 + (i as f64 + 0.5) * w)
        }
    }

    fn bike_offset(&self) -> f64 {
        self.lane_offset(self.lanes - 1) - self.lane_width / 2.0 - BIKE_WIDTH / 2.0
    }

    fn sidewalk_offset(&self) -> f64 {
        self.half_width() + CURB_GAP + SIDEWALK_WIDTH / 2.0
    }
}

/// Fixed-time signal plan of a node.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalTiming {
    /// Green for through/right (and permissive left) movements (s).
    pub green_s: f64,
    /// Protected left green, used when the node has turn pockets (s).
    pub left_green_s: f64,
    /// Amber (s).
    pub amber_s: f64,
    /// All-red clearance (s).
    pub all_red_s: f64,
    /// Offset into the cycle at t = 0 (s).
    pub offset_s: f64,
}

/// A junction node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Centre.
    pub pos: P2,
    /// Signal plan; `None` = unsignalised (priority / gap acceptance).
    pub signal: Option<SignalTiming>,
    /// Crosswalks across every arm.
    pub crosswalks: bool,
}

/// Where a road ends.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// At junction node `i`.
    Node(usize),
    /// At the map boundary; the name labels its entry/exit groups.
    Free(String),
}

/// A road from `a` to `b` along `axis` (first point at `a`, last at `b`).
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// Reference line; must be straight (2 points) near junction nodes.
    pub axis: Vec<P2>,
    /// Start.
    pub a: End,
    /// End.
    pub b: End,
    /// Cross-section.
    pub style: RoadStyle,
}

/// Nodes and the roads between them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Network {
    /// Junctions.
    pub nodes: Vec<Node>,
    /// Roads.
    pub edges: Vec<Edge>,
}

/// Lanes of one road at one node.
#[derive(Debug, Clone)]
struct Arm {
    theta: f64,
    incoming: Vec<LaneId>,
    pocket: Option<LaneId>,
    outgoing: Vec<LaneId>,
    style: RoadStyle,
}

/// Points of `pl` between arc lengths `s0` and `s1`.
fn slice(pl: &Polyline, s0: f64, s1: f64) -> Vec<P2> {
    let mut pts = vec![pl.at(s0).0];
    for (p, s) in pl.points().iter().zip(pl.cumulative()) {
        if *s > s0 + 1e-6 && *s < s1 - 1e-6 {
            pts.push(*p);
        }
    }
    pts.push(pl.at(s1).0);
    pts
}

/// Distance from a junction centre to where its approach lanes end (stop
/// lines), for arms given as (direction in radians, road half width): far
/// enough that the edges of neighbouring arms do not overlap (half width /
/// tan(half the angle between them), so acute arms get more room), plus
/// room for the turning curves and, with crosswalks, the crosswalk.
pub fn junction_setback(arms: &[(f64, f64)], crosswalks: bool) -> f64 {
    let mut sorted = arms.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut need = sorted.iter().map(|a| a.1).fold(0.0, f64::max);
    for i in 0..sorted.len() {
        let (a, b) = (sorted[i], sorted[(i + 1) % sorted.len()]);
        let gap = (b.0 - a.0).rem_euclid(std::f64::consts::TAU);
        if sorted.len() > 1 && gap > 1e-6 && gap < std::f64::consts::PI {
            need = need.max(a.1.max(b.1) / (gap / 2.0).tan());
        }
    }
    need + if crosswalks {
        CROSSWALK_ROOM
    } else {
        TURN_ROOM
    }
}

impl Network {
    fn setback(&self, node: usize) -> f64 {
        let arms: Vec<(f64, f64)> = self
            .edges
            .iter()
            .filter_map(|e| {
                let (p, q) = if e.a == End::Node(node) {
                    (e.axis[0], e.axis[1])
                } else if e.b == End::Node(node) {
                    (e.axis[e.axis.len() - 1], e.axis[e.axis.len() - 2])
                } else {
                    return None;
                };
                Some(((q.y - p.y).atan2(q.x - p.x), e.style.half_width()))
            })
            .collect();
        junction_setback(&arms, self.nodes[node].crosswalks)
    }

    fn degree(&self, node: usize) -> usize {
        self.edges
            .iter()
            .filter(|e| e.a == End::Node(node) || e.b == End::Node(node))
            .count()
    }

    /// Adds every lane and junction feature to `b`. Fails (with a message
    /// naming the road) when a road is too short for its junction setbacks.
    pub fn build(&self, b: &mut MapBuilder) -> Result<(), String> {
        let setbacks: Vec<f64> = (0..self.nodes.len()).map(|k| self.setback(k)).collect();
        let mut arms: Vec<Vec<Arm>> = vec![Vec::new(); self.nodes.len()];
        for (ei, e) in self.edges.iter().enumerate() {
            let axis = Polyline::new(e.axis.clone()).map_err(|err| format!("road {ei}: {err}"))?;
            let len = axis.length();
            let trim = |end: &End, walk: bool| match end {
                End::Node(k) if walk && self.nodes[*k].crosswalks => setbacks[*k] - 3.0,
                End::Node(k) => setbacks[*k],
                End::Free(_) => 0.0,
            };
            let (s0, s1) = (trim(&e.a, false), len - trim(&e.b, false));
            let pocket_at = |end: &End| {
                e.style.pockets
                    && !e.style.one_way
                    && matches!(end, End::Node(k) if self.degree(*k) >= 3)
            };
            let need = 10.0
                + if pocket_at(&e.a) || pocket_at(&e.b) {
                    POCKET_LEN
                } else {
                    0.0
                };
            if s1 - s0 < need {
                return Err(format!(
                    "a road is {:.0} m long but its junctions need {:.0} m of it; make the roads/blocks longer",
                    len,
                    len - (s1 - s0) + need
                ));
            }
            let fwd =
                Polyline::new(slice(&axis, s0, s1)).map_err(|err| format!("road {ei}: {err}"))?;
            let mut dirs = vec![(fwd.clone(), &e.a, &e.b)];
            if !e.style.one_way {
                let mut rev = fwd.points().to_vec();
                rev.reverse();
                dirs.push((
                    Polyline::new(rev).map_err(|err| format!("road {ei}: {err}"))?,
                    &e.b,
                    &e.a,
                ));
            }
            for (path, from, to) in dirs {
                let lanes = direction_lanes(b, &path, &e.style, pocket_at(to));
                let mut with_bike_in = lanes.start.clone();
                let mut with_bike_out = lanes.end.clone();
                with_bike_in.extend(lanes.bike);
                with_bike_out.extend(lanes.bike);
                let theta_from = path.start_heading();
                let theta_to = path.end_heading() + std::f64::consts::PI;
                match from {
                    End::Free(name) => b.entry(name, &with_bike_in),
                    End::Node(k) => {
                        arm_of(&mut arms[*k], theta_from, &e.style).outgoing = lanes.start
                    }
                }
                match to {
                    End::Free(name) => b.exit(name, &with_bike_out),
                    End::Node(k) => {
                        let arm = arm_of(&mut arms[*k], wrap_angle(theta_to), &e.style);
                        arm.incoming = lanes.end;
                        arm.pocket = lanes.pocket;
                    }
                }
            }
            if e.style.sidewalks {
                let (w0, w1) = (trim(&e.a, true), len - trim(&e.b, true));
                let walk = Polyline::new(slice(&axis, w0, w1))
                    .map_err(|err| format!("road {ei}: {err}"))?;
                let off = e.style.sidewalk_offset();
                b.lane(
                    walk.offset(-off),
                    SIDEWALK_WIDTH,
                    WALK_SPEED,
                    LaneKind::Sidewalk,
                    false,
                );
                let mut back = walk.offset(off);
                back.reverse();
                b.lane(back, SIDEWALK_WIDTH, WALK_SPEED, LaneKind::Sidewalk, false);
            }
        }
        for (k, node_arms) in arms.iter_mut().enumerate() {
            node_arms.sort_by(|x, y| x.theta.total_cmp(&y.theta));
            build_node(b, &self.nodes[k], setbacks[k], node_arms);
        }
        Ok(())
    }
}

fn arm_of<'a>(arms: &'a mut Vec<Arm>, theta: f64, style: &RoadStyle) -> &'a mut Arm {
    let i = match arms
        .iter()
        .position(|a| wrap_angle(a.theta - theta).abs() < 1e-6)
    {
        Some(i) => i,
        None => {
            arms.push(Arm {
                theta,
                incoming: Vec::new(),
                pocket: None,
                outgoing: Vec::new(),
                style: style.clone(),
            });
            arms.len() - 1
        }
    };
    &mut arms[i]
}

/// Lanes of one driving direction of a road.
struct DirectionLanes {
    /// Vehicle lanes where the direction starts, left to right.
    start: Vec<LaneId>,
    /// Vehicle lanes where it ends, left to right (pocket excluded).
    end: Vec<LaneId>,
    /// Left-turn pocket ending at the end node.
    pocket: Option<LaneId>,
    /// Bike lane (full length).
    bike: Option<LaneId>,
}

fn direction_lanes(
    b: &mut MapBuilder,
    path: &Polyline,
    st: &RoadStyle,
    pocket: bool,
) -> DirectionLanes {
    let len = path.length();
    let offsets: Vec<f64> = (0..st.lanes).map(|i| st.lane_offset(i)).collect();
    let add = |b: &mut MapBuilder, pl: &Polyline| -> Vec<LaneId> {
        let ids: Vec<LaneId> = offsets
            .iter()
            .map(|d| {
                b.lane(
                    pl.offset(*d),
                    st.lane_width,
                    st.speed,
                    LaneKind::Vehicle,
                    false,
                )
            })
            .collect();
        b.neighbour_chain(&ids);
        ids
    };
    let (start, end, pocket_id) = if pocket {
        let split = len - POCKET_LEN;
        let up =
            Polyline::new(slice(path, 0.0, split)).expect("a slice of a long road is a polyline");
        let down =
            Polyline::new(slice(path, split, len)).expect("a slice of a long road is a polyline");
        let start = add(b, &up);
        let end = add(b, &down);
        for (u, d) in start.iter().zip(&end) {
            b.link(*u, *d);
        }
        let (p0, h) = b.end_of(start[0]);
        let left = unit(h + std::f64::consts::FRAC_PI_2) * st.lane_width;
        // The pocket sits one lane width left of lane 0, in the median.
        let q = path.at(split + TAPER_LEN).0
            + unit(h + std::f64::consts::FRAC_PI_2) * (offsets[0] + st.lane_width);
        let mut pts = bezier(p0, h, q, h);
        pts.push(b.end_of(end[0]).0 + left);
        let p = b.lane(pts, st.lane_width, st.speed, LaneKind::Vehicle, false);
        b.link(start[0], p);
        b.neighbours(p, end[0]);
        (start, end, Some(p))
    } else {
        let ids = add(b, path);
        (ids.clone(), ids, None)
    };
    let bike = st.bike_lanes.then(|| {
        b.lane(
            path.offset(st.bike_offset()),
            BIKE_WIDTH,
            BIKE_SPEED.min(st.speed),
            LaneKind::Bike,
            false,
        )
    });
    DirectionLanes {
        start,
        end,
        pocket: pocket_id,
        bike,
    }
}

/// Movement of a connector relative to its approach.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Turn {
    Straight,
    Left,
    Right,
}

fn turn_between(from: &Arm, to: &Arm) -> Turn {
    let change = wrap_angle(to.theta - (from.theta + std::f64::consts::PI)).to_degrees();
    if change.abs() <= 35.0 {
        Turn::Straight
    } else if change > 0.0 {
        Turn::Left
    } else {
        Turn::Right
    }
}

/// A connector lane from the end of `from` to the start of `to`.
fn connect(b: &mut MapBuilder, from: LaneId, to: LaneId, speed: f64) -> LaneId {
    let (p0, h0) = b.end_of(from);
    let (p3, h3) = b.start_of(to);
    let dh = wrap_angle(h3 - h0).abs();
    let v = if dh < 0.35 {
        speed
    } else {
        let radius = (p3 - p0).norm() / (2.0 * (dh / 2.0).sin());
        (TURN_LATERAL_ACCEL * radius)
            .sqrt()
            .clamp(MIN_TURN_SPEED, speed)
    };
    let width = b.get(from).width.min(b.get(to).width);
    let id = b.lane(bezier(p0, h0, p3, h3), width, v, LaneKind::Vehicle, true);
    b.link(from, id);
    b.link(id, to);
    id
}

fn build_node(b: &mut MapBuilder, node: &Node, setback: f64, arms: &[Arm]) {
    let mut connectors: Vec<LaneId> = Vec::new();
    for (ai, arm) in arms.iter().enumerate() {
        let n = arm.incoming.len();
        if n == 0 {
            continue;
        }
        let targets: Vec<(usize, Turn)> = arms
            .iter()
            .enumerate()
            .filter(|(bi, t)| *bi != ai && !t.outgoing.is_empty())
            .map(|(bi, t)| (bi, turn_between(arm, t)))
            .collect();
        let has_straight = targets.iter().any(|t| t.1 == Turn::Straight);
        let speed = arm.style.speed;
        for (bi, turn) in &targets {
            let out = &arms[*bi].outgoing;
            let m = out.len();
            let pairs: Vec<(LaneId, LaneId)> = match turn {
                Turn::Straight => (0..n)
                    .map(|i| (arm.incoming[i], out[i.min(m - 1)]))
                    .collect(),
                Turn::Left => {
                    let mut v = vec![(arm.pocket.unwrap_or(arm.incoming[0]), out[0])];
                    if !has_straight {
                        v.extend((1..n.div_ceil(2)).map(|i| (arm.incoming[i], out[i.min(m - 1)])));
                    }
                    v
                }
                Turn::Right => {
                    let mut v = vec![(arm.incoming[n - 1], out[m - 1])];
                    if !has_straight {
                        v.extend(
                            (n.div_ceil(2)..n - 1)
                                .map(|i| (arm.incoming[i], out[(m - (n - i)).min(m - 1)])),
                        );
                    }
                    v
                }
            };
            for (f, t) in pairs {
                connectors.push(connect(b, f, t, speed.min(arms[*bi].style.speed)));
            }
        }
        // A lane that got no movement (e.g. the left lane of a stem with no
        // left arm) takes the first available target so it is never a dead end.
        for &lane in arm.incoming.iter().chain(arm.pocket.iter()) {
            if b.get(lane).successors.is_empty()
                && let Some((bi, _)) = targets.first()
            {
                let to = arms[*bi].outgoing[0];
                connectors.push(connect(b, lane, to, speed));
            }
        }
    }
    stop_lines(b, arms);
    if let Some(timing) = &node.signal {
        signals(b, arms, timing);
    }
    if node.crosswalks {
        crosswalks(b, node, setback, arms, &connectors);
    }
    if arms.len() >= 3 {
        let area: Vec<P2> = arms
            .iter()
            .flat_map(|a| {
                let centre = node.pos + unit(a.theta) * setback;
                let normal = unit(a.theta + std::f64::consts::FRAC_PI_2) * a.style.half_width();
                [centre - normal, centre + normal]
            })
            .collect();
        b.spec_mut().junction_areas.push(area);
    }
}

fn stop_lines(b: &mut MapBuilder, arms: &[Arm]) {
    for arm in arms {
        for &lane in arm.incoming.iter().chain(arm.pocket.iter()) {
            let (p, h) = b.end_of(lane);
            let half = unit(h + std::f64::consts::FRAC_PI_2) * (b.get(lane).width / 2.0);
            let s = Polyline::new(b.get(lane).centerline.clone())
                .map(|pl| pl.length())
                .unwrap_or(0.0);
            b.spec_mut().stop_lines.push(StopLine {
                lane,
                s,
                segment: [p - half, p + half],
            });
        }
    }
}

/// Fixed-time plan: axis 0 (arms aligned with the first arm) and axis 1
/// alternate; groups 0/2 are their through movements (with permissive left
/// turns from shared lanes), groups 1/3 the protected lefts from pockets.
fn signals(b: &mut MapBuilder, arms: &[Arm], t: &SignalTiming) {
    let controller = b.spec_mut().signal_controllers.len();
    let axis_of = |a: &Arm| usize::from(wrap_angle(a.theta - arms[0].theta).cos().abs() < 0.707);
    let has_left = arms.iter().any(|a| a.pocket.is_some());
    let mut phases = Vec::new();
    let phase = |duration: f64, green: Option<usize>, amber: Option<usize>| SignalPhase {
        duration,
        states: (0..4)
            .map(|g| {
                if Some(g) == green {
                    SignalState::Green
                } else if Some(g) == amber {
                    SignalState::Amber
                } else {
                    SignalState::Red
                }
            })
            .collect(),
    };
    for axis in 0..2 {
        let mut groups = vec![(2 * axis, t.green_s)];
        if has_left {
            groups.push((2 * axis + 1, t.left_green_s));
        }
        for (g, green) in groups {
            phases.push(phase(green, Some(g), None));
            phases.push(phase(t.amber_s, None, Some(g)));
            phases.push(phase(t.all_red_s, None, None));
        }
    }
    let mut heads = Vec::new();
    for arm in arms {
        let axis = axis_of(arm);
        for &lane in &arm.incoming {
            heads.push((lane, 2 * axis));
        }
        if let Some(p) = arm.pocket {
            heads.push((p, 2 * axis + 1));
        }
    }
    for (lane, group) in heads {
        let id = SignalId(b.spec_mut().signal_heads.len() as u32);
        let position = b.end_of(lane).0;
        b.spec_mut().signal_heads.push(SignalHead {
            id,
            lane,
            position,
            controller,
            group,
        });
    }
    b.spec_mut().signal_controllers.push(SignalController {
        phases,
        offset: t.offset_s,
    });
}

fn crosswalks(b: &mut MapBuilder, node: &Node, setback: f64, arms: &[Arm], connectors: &[LaneId]) {
    for arm in arms {
        let centre = node.pos + unit(arm.theta) * (setback - 3.0);
        let across = unit(arm.theta + std::f64::consts::FRAC_PI_2) * arm.style.sidewalk_offset();
        let along = unit(arm.theta) * (CROSSWALK_WIDTH / 2.0);
        let (p0, p1) = (centre - across, centre + across);
        let lane = b.lane(
            vec![p0, p1],
            CROSSWALK_WIDTH,
            WALK_SPEED,
            LaneKind::Sidewalk,
            true,
        );
        let crossing_lanes: Vec<LaneId> = connectors
            .iter()
            .copied()
            .filter(|c| {
                b.get(*c)
                    .centerline
                    .windows(2)
                    .any(|w| segment_intersection(&w[0], &w[1], &p0, &p1).is_some())
            })
            .collect();
        b.spec_mut().crosswalks.push(Crosswalk {
            polygon: vec![p0 - along, p1 - along, p1 + along, p0 + along],
            lane: Some(lane),
            crossing_lanes,
        });
    }
}
