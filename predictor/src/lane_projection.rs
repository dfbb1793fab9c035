//! Lane projection: a forecast's modes moved onto the lane centerlines they
//! follow. A learned predictor decides where along the road an agent gets
//! to (its speed profile, which branch it takes); the map knows the road's
//! geometry to the centimetre. Each mode that stays within
//! [`LaneProjectionConfig::max_offset_m`] of one of the centerline paths the
//! agent can reach from its lane (`lane-follow`'s branches) is redrawn on
//! that path: every point at its own arc length along it, at the agent's
//! present lateral offset decaying as `lane-follow`'s does. A mode that
//! leaves every path by more (a lane change, a turn into a driveway, an
//! agent off the lane graph) keeps its points, as do pedestrians and agents
//! that no lane fits; unless it leaves the drivable area the agent is in
//! and fits a path within [`LaneProjectionConfig::offroad_offset_m`]: a
//! mode off the road is wrong where it is, and the lane it was heading for
//! is the nearest place it can be right. Probabilities and standard
//! deviations are kept.
//!
//! DF-RNN turns it on with `model.lane_projection`; a Python predictor with
//! its class attribute `lane_projection` (the largest offset in m). Both
//! run it through [`crate::refinement::Refinements`].

use crate::baselines::LaneFollowConfig;
use crate::baselines::history::Present;
use serde::{Deserialize, Serialize};
use trafficloop_core::{AgentKind, Forecast, Map, P2, Polyline, V2};

/// Settings of the lane projection (off by default: a checkpoint turns it on).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LaneProjectionConfig {
    /// Project the modes (ours: off).
    pub enabled: bool,
    /// A mode is projected onto a path only if none of its points is
    /// farther than this (m) from where the projection puts it (ours: 2 m,
    /// past half of a 3.5 m lane, short of a lane change's 3.5 m).
    pub max_offset_m: f64,
    /// A mode that leaves the drivable area the agent is in is projected
    /// if none of its points is farther than this (m) from where the
    /// projection puts it; at most `max_offset_m` turns it off (ours: 0,
    /// off).
    pub offroad_offset_m: f64,
}

impl LaneProjectionConfig {
    /// The largest `max_offset_m` a checkpoint or a Python predictor may
    /// ask for (m): beyond it a mode two lanes over would be pulled in.
    pub const MAX_OFFSET_LIMIT_M: f64 = 10.0;
}

impl Default for LaneProjectionConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            max_offset_m: 2.0,
            offroad_offset_m: 0.0,
        }
    }
}

/// Where a mode lands on one path, and how far its points moved in all.
struct Fit {
    points: Vec<P2>,
    total: f64,
}

impl LaneProjectionConfig {
    /// Projects every mode of `forecast` (of the agent whose present state
    /// is `now`, with steps `dt` apart) that fits a path of `map`;
    /// `lanes` says which lanes the agent is on (`lane-follow`'s rules).
    pub fn project(
        &self,
        map: &Map,
        lanes: &LaneFollowConfig,
        now: &Present,
        dt: f64,
        forecast: &mut Forecast,
    ) {
        if !self.enabled || now.kind == AgentKind::Pedestrian {
            return;
        }
        // The paths reach as far as the farthest mode, plus the offset.
        let farthest = (forecast.modes.iter())
            .map(|m| travelled(now.position, m))
            .fold(0.0, f64::max);
        let paths = |offset: f64| lanes.lane_paths(map, now, farthest + offset);
        let fits = Fits {
            decay: lanes.lateral_decay_rate(now.speed),
            dt,
        };
        let modes = forecast.modes.iter_mut().collect();
        let unfitted = fits.apply(&paths(self.max_offset_m), modes, self.max_offset_m);
        if self.offroad_offset_m <= self.max_offset_m || !map.in_drivable_area(&now.position) {
            return;
        }
        let off: Vec<_> = (unfitted.into_iter())
            .filter(|m| leaves_road(map, m))
            .collect();
        if !off.is_empty() {
            fits.apply(&paths(self.offroad_offset_m), off, self.offroad_offset_m);
        }
    }
}

/// How modes are redrawn on paths: the agent's lateral offset decays at
/// `decay` (1/s), the modes' steps are `dt` apart.
struct Fits {
    decay: f64,
    dt: f64,
}

impl Fits {
    /// Redraws each of `modes` on the path of `paths` it fits best within
    /// `max_offset`; returns those that fit none, unchanged.
    fn apply<'m>(
        &self,
        paths: &[crate::baselines::LanePath],
        modes: Vec<&'m mut Vec<P2>>,
        max_offset: f64,
    ) -> Vec<&'m mut Vec<P2>> {
        let corners: Vec<Corners> = paths.iter().map(|l| Corners::of(&l.path)).collect();
        let mut unfitted = Vec::new();
        for mode in modes {
            let best = paths
                .iter()
                .zip(&corners)
                .filter_map(|(lane, c)| fit(mode, lane, c, self.decay, self.dt, max_offset))
                .min_by(|a, b| a.total.total_cmp(&b.total));
            match best {
                Some(best) => *mode = best.points,
                None => unfitted.push(mode),
            }
        }
        unfitted
    }
}

/// A path with the normal at each of its vertices, computed once for all
/// the mode points measured along it.
struct Corners<'a> {
    path: &'a Polyline,
    normals: Vec<V2>,
}

impl<'a> Corners<'a> {
    fn of(path: &'a Polyline) -> Self {
        let normals = (0..path.points().len())
            .map(|i| path.vertex_normal(i))
            .collect();
        Self { path, normals }
    }
}

/// Where `p` is along `path` (m), measured between the lines that bisect
/// the path's corners: unlike the closest point's, this arc length moves
/// continuously with `p` on the inside of a bend too, so forecasts a
/// hair apart stay a hair apart once projected. Past the path's end the
/// road is taken to go straight on; before its start, it starts there.
fn arc_length(corners: &Corners, p: &P2) -> f64 {
    let path = corners.path;
    let hint = path.project(p);
    let pts = path.points();
    let last = pts.len() - 2;
    let lo = hint.segment.saturating_sub(1);
    let hi = (hint.segment + 1).min(last);
    let mut best: Option<(f64, f64)> = None;
    for i in lo..=hi {
        let Some((t, off)) = between_bisectors(corners, i, p) else {
            continue;
        };
        let (start, len) = (
            path.cumulative()[i],
            path.cumulative()[i + 1] - path.cumulative()[i],
        );
        let s = if (t > 1.0 && i == last) || (t < 0.0 && i == 0) {
            // Beyond an end, along the straight line the end segment continues.
            let dir = (pts[i + 1] - pts[i]) / len;
            start + (p - pts[i]).dot(&dir)
        } else if (0.0..=1.0).contains(&t) {
            start + t * len
        } else {
            continue;
        };
        if best.is_none_or(|(_, d)| off < d) {
            best = Some((s, off));
        }
    }
    best.map_or(hint.arc_length, |(s, _)| s.max(0.0))
}

/// On segment `i` of `path`, the parameter `t` (0 at its start, 1 at its
/// end) of the line through `p` that interpolates the corner bisectors at
/// the segment's two ends, and `p`'s distance from the segment along it.
fn between_bisectors(corners: &Corners, i: usize, p: &P2) -> Option<(f64, f64)> {
    let pts = corners.path.points();
    let (a, d) = (pts[i], pts[i + 1] - pts[i]);
    let (na, nb) = (corners.normals[i], corners.normals[i + 1]);
    let cross = |u: V2, v: V2| u.x * v.y - u.y * v.x;
    let q = p - a;
    let dn = nb - na;
    // cross(q - t d, na + t dn) = 0: a quadratic in t.
    let (qa, qb, qc) = (-cross(d, dn), cross(q, dn) - cross(d, na), cross(q, na));
    let t = if qa.abs() < 1e-12 * qb.abs().max(1e-300) {
        -qc / qb
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let r = disc.sqrt();
        // Of the two roots, the one nearer the segment.
        let (t1, t2) = ((-qb + r) / (2.0 * qa), (-qb - r) / (2.0 * qa));
        if (t1 - 0.5).abs() <= (t2 - 0.5).abs() {
            t1
        } else {
            t2
        }
    };
    t.is_finite().then(|| (t, (q - d * t).norm()))
}

/// Whether a point of `mode` is outside `map`'s drivable area.
fn leaves_road(map: &Map, mode: &[P2]) -> bool {
    !mode.iter().all(|p| map.in_drivable_area(p))
}

/// Length (m) of the polyline from `start` through `mode`'s points.
fn travelled(start: P2, mode: &[P2]) -> f64 {
    let mut at = start;
    let mut sum = 0.0;
    for p in mode {
        sum += (p - at).norm();
        at = *p;
    }
    sum
}

/// `mode` redrawn on `lane` (`corners` are its path's): each point at its
/// projection's arc length, at the agent's lateral offset decayed to that
/// step; `None` when a point would move by more than `max_offset` (the
/// final point, which tells the branches apart, is tried first).
fn fit(
    mode: &[P2],
    lane: &crate::baselines::LanePath,
    corners: &Corners,
    decay: f64,
    dt: f64,
    max_offset: f64,
) -> Option<Fit> {
    let redraw = |t: usize| {
        let lateral = lane.lateral * (-((t + 1) as f64) * dt * decay).exp();
        let q = crate::baselines::along(&lane.path, arc_length(corners, &mode[t]), lateral);
        let moved = (mode[t] - q).norm();
        (moved <= max_offset).then_some((q, moved))
    };
    let last = redraw(mode.len().checked_sub(1)?)?;
    let mut out = Fit {
        points: Vec::with_capacity(mode.len()),
        total: 0.0,
    };
    for t in 0..mode.len() {
        let (q, moved) = if t + 1 == mode.len() {
            last
        } else {
            redraw(t)?
        };
        out.total += moved;
        out.points.push(q);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::geom::unit;
    use trafficloop_core::map::LaneSpec;
    use trafficloop_core::{AgentId, LaneId, MapSpec, Polyline};

    const DT: f64 = 0.1;

    fn lane(points: Vec<P2>, successors: Vec<u32>, predecessors: Vec<u32>) -> LaneSpec {
        LaneSpec {
            predecessors: predecessors.into_iter().map(LaneId).collect(),
            successors: successors.into_iter().map(LaneId).collect(),
            ..LaneSpec::vehicle(points)
        }
    }

    /// From (50, 0) eastwards: a 40 m arc turning `sign` * 30 degrees, then 40 m straight.
    fn branch(sign: f64) -> Vec<P2> {
        let centre = P2::new(50.0, sign * 40.0);
        let mut pts: Vec<P2> = (0..=24)
            .map(|i| {
                let a = 30f64.to_radians() * i as f64 / 24.0;
                centre + V2::new(a.sin(), -sign * a.cos()) * 40.0
            })
            .collect();
        let end = *pts.last().unwrap();
        pts.push(end + unit(sign * 30f64.to_radians()) * 40.0);
        pts
    }

    /// Lane 0 from (0, 0) to (50, 0), then lane 1 bending left, lane 2 right.
    fn y_junction() -> Map {
        Map::build(MapSpec {
            name: "y".into(),
            lanes: vec![
                lane(
                    vec![P2::new(0.0, 0.0), P2::new(50.0, 0.0)],
                    vec![1, 2],
                    vec![],
                ),
                lane(branch(1.0), vec![], vec![0]),
                lane(branch(-1.0), vec![], vec![0]),
            ],
            ..MapSpec::default()
        })
        .unwrap()
    }

    fn present(kind: AgentKind, position: P2, speed: f64) -> Present {
        Present {
            id: AgentId(1),
            kind,
            position,
            velocity: V2::new(speed, 0.0),
            acceleration: V2::zeros(),
            heading: 0.0,
            speed,
        }
    }

    /// The centerline of lane 0 followed by lane `then`.
    fn path(map: &Map, then: u32) -> Polyline {
        let mut pts = map.lane(LaneId(0)).centerline.points().to_vec();
        pts.extend_from_slice(map.lane(LaneId(then)).centerline.points());
        Polyline::new(pts).unwrap()
    }

    /// 30 steps along `path` from arc length `s0` at `speed`, `lateral` to its left.
    fn along_path(path: &Polyline, s0: f64, speed: f64, lateral: impl Fn(usize) -> f64) -> Vec<P2> {
        (1..=30)
            .map(|t| crate::baselines::along(path, s0 + speed * t as f64 * DT, lateral(t)))
            .collect()
    }

    fn projected(kind: AgentKind, start: P2, mode: Vec<P2>) -> Vec<P2> {
        let map = y_junction();
        let cfg = LaneProjectionConfig {
            enabled: true,
            ..Default::default()
        };
        let mut f = Forecast::single(AgentId(1), mode);
        let now = present(kind, start, 12.0);
        cfg.project(&map, &LaneFollowConfig::default(), &now, DT, &mut f);
        f.modes.pop().unwrap()
    }

    fn largest_offset(path: &Polyline, mode: &[P2]) -> f64 {
        mode.iter()
            .map(|p| path.project(p).distance)
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_mode_near_a_branch_is_redrawn_on_its_centerline_where_it_was_along_it() {
        let map = y_junction();
        for then in [1, 2] {
            let road = path(&map, then);
            // Wobbling up to 1.2 m off the branch it takes.
            let mode = along_path(&road, 30.0, 12.0, |t| 1.2 * (t as f64 * 0.7).sin());
            let out = projected(AgentKind::Vehicle, P2::new(30.0, 0.0), mode.clone());
            assert!(largest_offset(&road, &out) < 1e-9, "branch {then}: {out:?}");
            // Drawn 1.2 m off segments that turn 1.25 degrees at each corner,
            // a point's arc length moves by at most 1.2 m x 1.25 degrees.
            for (t, p) in out.iter().enumerate() {
                let want = 30.0 + 12.0 * (t + 1) as f64 * DT;
                let got = road.project(p).arc_length;
                assert!(
                    (got - want).abs() < 0.03,
                    "branch {then} step {t}: {got} against {want}"
                );
            }
        }
    }

    #[test]
    fn a_present_offset_from_the_lane_decays_as_lane_follow_s() {
        let map = y_junction();
        let road = path(&map, 1);
        let mode = along_path(&road, 30.0, 12.0, |_| 0.0);
        let out = projected(AgentKind::Vehicle, P2::new(30.0, 1.0), mode);
        let rate = LaneFollowConfig::default().lateral_decay_rate(12.0);
        for (t, p) in out.iter().enumerate() {
            let want = (-((t + 1) as f64) * DT * rate).exp();
            let got = road.project(p).lateral;
            assert!(
                (got - want).abs() < 1e-9,
                "step {t}: lateral {got}, want {want}"
            );
        }
    }

    #[test]
    fn a_mode_off_the_road_is_drawn_onto_a_path_from_farther_if_the_agent_is_on_it() {
        let map = y_junction();
        let road = path(&map, 1);
        // Drifting 3.5 m to the right, off the one-lane road.
        let off = along_path(&road, 30.0, 12.0, |t| -3.5 * t as f64 / 30.0);
        assert!(!off.iter().all(|p| map.in_drivable_area(p)));
        let run = |offroad_offset_m: f64, start: P2| {
            let cfg = LaneProjectionConfig {
                enabled: true,
                max_offset_m: 2.0,
                offroad_offset_m,
            };
            let mut f = Forecast::single(AgentId(1), off.clone());
            let now = present(AgentKind::Vehicle, start, 12.0);
            cfg.project(&map, &LaneFollowConfig::default(), &now, DT, &mut f);
            f.modes.pop().unwrap()
        };
        let on_lane = P2::new(30.0, 0.0);
        assert_eq!(run(0.0, on_lane), off, "off: 3.5 m is past 2 m");
        assert_eq!(run(3.0, on_lane), off, "3.5 m is past 3 m too");
        let moved = run(5.0, on_lane);
        let offset = largest_offset(&road, &moved).min(largest_offset(&path(&map, 2), &moved));
        assert!(offset < 1e-9, "on a branch's centerline: {offset}");
        // An agent already off the road keeps its modes where they are.
        let beside = P2::new(30.0, -2.5);
        assert!(!map.in_drivable_area(&beside));
        assert_eq!(run(5.0, beside), off);
    }

    #[test]
    fn a_mode_that_leaves_every_path_keeps_its_points() {
        let map = y_junction();
        let road = path(&map, 1);
        // A lane change: 3.5 m to the left over the horizon.
        let change = along_path(&road, 30.0, 12.0, |t| 3.5 * t as f64 / 30.0);
        assert_eq!(
            projected(AgentKind::Vehicle, P2::new(30.0, 0.0), change.clone()),
            change
        );
        // Straight on between the two branches: 3 m from each at the end.
        let between: Vec<P2> = (1..=30)
            .map(|t| P2::new(30.0 + 1.2 * t as f64, 0.0))
            .collect();
        assert_eq!(
            projected(AgentKind::Vehicle, P2::new(30.0, 0.0), between.clone()),
            between
        );
    }

    #[test]
    fn pedestrians_agents_off_the_lanes_and_a_disabled_projection_change_nothing() {
        let map = y_junction();
        let road = path(&map, 1);
        let mode = along_path(&road, 30.0, 12.0, |_| 0.5);
        for (kind, at) in [
            (AgentKind::Pedestrian, P2::new(30.0, 0.0)),
            (AgentKind::Vehicle, P2::new(30.0, 20.0)),
        ] {
            assert_eq!(projected(kind, at, mode.clone()), mode, "{kind:?} at {at}");
        }
        let mut f = Forecast::single(AgentId(1), mode.clone());
        let now = present(AgentKind::Vehicle, P2::new(30.0, 0.0), 12.0);
        LaneProjectionConfig::default().project(
            &map,
            &LaneFollowConfig::default(),
            &now,
            DT,
            &mut f,
        );
        assert_eq!(f.modes[0], mode);
    }

    #[test]
    fn the_arc_length_moves_continuously_on_the_inside_of_a_corner() {
        // A right-angle left turn at (10, 0); (9, 1) lies on its bisector.
        let path = Polyline::new(vec![
            P2::new(0.0, 0.0),
            P2::new(5.0, 0.0),
            P2::new(10.0, 0.0),
            P2::new(10.0, 10.0),
        ])
        .unwrap();
        let (a, b) = (P2::new(9.0 - 1e-4, 1.0), P2::new(9.0, 1.0 + 1e-4));
        let closest = (path.project(&a).arc_length - path.project(&b).arc_length).abs();
        assert!(
            closest > 1.9,
            "the closest point jumps across the bisector ({closest} m)"
        );
        let corners = Corners::of(&path);
        let (sa, sb) = (arc_length(&corners, &a), arc_length(&corners, &b));
        assert!((sa - sb).abs() < 3e-4, "{sa} against {sb}");
        assert!(
            (sa - 10.0).abs() < 3e-4,
            "{sa}: near the bisector, at the corner"
        );
        // Mid-segment, on the outside and past either end.
        let corners = Corners::of(&path);
        assert!((arc_length(&corners, &P2::new(3.0, -1.5)) - 3.0).abs() < 1e-9);
        assert!((arc_length(&corners, &P2::new(11.0, 13.0)) - 23.0).abs() < 1e-9);
        assert_eq!(arc_length(&corners, &P2::new(-3.0, 0.5)), 0.0);
    }

    #[test]
    fn past_a_dead_end_the_road_goes_straight_on() {
        let map = y_junction();
        let road = path(&map, 1);
        // Starts 20 m before the end of lane 1 and runs 36 m.
        let s0 = road.length() - 20.0;
        let (start, heading) = road.at(s0);
        let mode = along_path(&road, s0, 12.0, |_| 0.6);
        let out = projected(AgentKind::Vehicle, start, mode);
        let last = out.last().unwrap();
        let want = road.at(road.length()).0 + unit(heading) * 16.0;
        assert!((last - want).norm() < 1e-9, "{last} against {want}");
    }
}
