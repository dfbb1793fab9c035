//! Consistency checks of a lane map: what generators must guarantee and what
//! a user-supplied map is checked against before a scenario runs.

use super::{LaneKind, Map};
use crate::geom::wrap_angle;

/// Successor endpoints must coincide within this distance (metres).
pub const MAX_JOINT_GAP: f64 = 0.01;
/// Headings across a connection must agree within this angle (degrees).
pub const MAX_JOINT_KINK_DEG: f64 = 5.0;

/// One violated invariant.
#[derive(Debug, Clone, PartialEq)]
pub struct MapIssue {
    /// Lane concerned.
    pub lane: u32,
    /// What is wrong, in words.
    pub problem: String,
}

impl std::fmt::Display for MapIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "lane {}: {}", self.lane, self.problem)
    }
}

/// Realistic width range (m) per lane kind.
pub fn width_range(kind: LaneKind) -> (f64, f64) {
    match kind {
        LaneKind::Vehicle | LaneKind::Bus => (2.5, 4.5),
        LaneKind::Bike => (1.0, 2.5),
        LaneKind::Sidewalk => (1.0, 6.0),
    }
}

/// Realistic speed-limit range (m/s) per lane kind.
pub fn speed_range(kind: LaneKind) -> (f64, f64) {
    match kind {
        LaneKind::Vehicle | LaneKind::Bus => (2.0, 42.0),
        LaneKind::Bike => (2.0, 12.0),
        LaneKind::Sidewalk => (0.5, 3.0),
    }
}

/// Checks every invariant and returns all violations (empty = consistent).
pub fn check(map: &Map) -> Vec<MapIssue> {
    let mut issues = Vec::new();
    let lanes = map.lanes();
    for l in lanes {
        let id = l.id.0;
        let mut push = |problem: String| issues.push(MapIssue { lane: id, problem });
        for s in &l.successors {
            let succ = map.lane(*s);
            let end = *l.centerline.points().last().unwrap();
            let start = succ.centerline.points()[0];
            let gap = (end - start).norm();
            if gap > MAX_JOINT_GAP {
                push(format!(
                    "ends {gap:.3} m from the start of successor {s} (max {MAX_JOINT_GAP} m)"
                ));
            }
            let kink = wrap_angle(succ.centerline.start_heading() - l.centerline.end_heading())
                .abs()
                .to_degrees();
            if kink > MAX_JOINT_KINK_DEG {
                push(format!(
                    "heading jumps {kink:.1} deg into successor {s} (max {MAX_JOINT_KINK_DEG})"
                ));
            }
            if !succ.predecessors.contains(&l.id) {
                push(format!(
                    "lists {s} as successor, but {s} does not list it as predecessor"
                ));
            }
        }
        for p in &l.predecessors {
            if !map.lane(*p).successors.contains(&l.id) {
                push(format!(
                    "lists {p} as predecessor, but {p} does not list it as successor"
                ));
            }
        }
        let (wlo, whi) = width_range(l.kind);
        if l.width < wlo || l.width > whi {
            push(format!(
                "width {:.2} m outside the realistic range {wlo}-{whi} m",
                l.width
            ));
        }
        let (vlo, vhi) = speed_range(l.kind);
        if l.speed_limit < vlo || l.speed_limit > vhi {
            push(format!(
                "speed limit {:.1} m/s outside the realistic range {vlo}-{vhi} m/s",
                l.speed_limit
            ));
        }
        if l.kind.is_drivable() {
            let n = (l.length() / 1.0).ceil().max(1.0) as usize;
            let inner = l.width / 2.0 - 0.05;
            // Sample 5 cm inside the lane ends: the end points themselves lie
            // on the boundary of the lane's own strip, where a point-in-polygon
            // test may answer either way.
            let margin = 0.05f64.min(l.length() / 4.0);
            'outer: for i in 0..=n {
                let s = margin + (l.length() - 2.0 * margin) * i as f64 / n as f64;
                let (c, h) = l.centerline.at(s);
                let normal = crate::geom::V2::new(-h.sin(), h.cos());
                for side in [-1.0, 0.0, 1.0] {
                    let p = c + normal * inner * side;
                    if !map.in_drivable_area(&p) {
                        push(format!(
                            "point ({:.2}, {:.2}) of its full width is outside the drivable area",
                            p.x, p.y
                        ));
                        break 'outer;
                    }
                }
            }
        }
    }
    // Reachability: from some entry, and to some exit (per lane class).
    let mut from_entry = vec![false; lanes.len()];
    for e in map.entry_lanes() {
        for (i, r) in map.reachable_from(e.id).into_iter().enumerate() {
            from_entry[i] |= r;
        }
    }
    let exits: Vec<usize> = map.exit_lanes().map(|l| l.id.index()).collect();
    for l in lanes {
        if !from_entry[l.id.index()] {
            issues.push(MapIssue {
                lane: l.id.0,
                problem: "is not reachable from any entry lane".into(),
            });
        }
        let reach = map.reachable_from(l.id);
        if !exits.iter().any(|&x| reach[x]) {
            issues.push(MapIssue {
                lane: l.id.0,
                problem: "cannot reach any exit lane".into(),
            });
        }
    }
    issues
}
