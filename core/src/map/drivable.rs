//! The drivable area: every drivable lane's strip, the junction areas, a
//! patch at each joint where a lane meets its successor at an angle, and a
//! seam between side-by-side lanes whose strips do not touch.
//! Strips end square to their lane, so two strips meeting at a kink leave
//! a wedge on the outside of the bend that no polygon covers: an agent
//! driving exactly along the centerlines would be off the road there (a
//! roundabout exit whose first segment turns 0.2 rad from the ring's last).
//! A strip whose inside edge folds back on itself (a hairpin tighter than
//! half the lane's width: SUMO's turnaround lanes) has an outline that
//! crosses itself and leaves holes in the lane, so it is drawn as a quad
//! per segment with the corners filled.
//! And SUMO networks written before SUMO 0.25 (Braunschweig's `bs3d`, many
//! OSM imports) space an edge's 3.2 m lanes 3.3 m apart: a car changing
//! lanes has its centre on a 0.1 m slit between two strips.

use super::lane::Lane;
use crate::geom::{P2, Polyline, V2, strip_polygon, wrap_angle};

/// Headings closer than this (rad) meet without a wedge worth a patch.
const KINK: f64 = 1e-3;

/// Widest gap (m) between side-by-side lanes that is a seam of one road
/// rather than a median between two.
const MAX_SEAM: f64 = 0.5;

/// Gaps narrower than this (m) are rounding, not a seam (our generators'
/// resampled curves leave 2e-5 m).
const MIN_SEAM: f64 = 1e-3;

/// The drivable polygons of `lanes` plus `junction_areas`.
pub(super) fn drivable_polygons(lanes: &[Lane], junction_areas: &[Vec<P2>]) -> Vec<Vec<P2>> {
    let drivable = |l: &Lane| l.kind.is_drivable();
    let mut out: Vec<Vec<P2>> = lanes
        .iter()
        .filter(|l| drivable(l))
        .flat_map(|l| lane_strip(&l.centerline, l.width / 2.0))
        .collect();
    out.extend(junction_areas.iter().cloned());
    for l in lanes.iter().filter(|l| drivable(l)) {
        for n in l.successors.iter().map(|s| &lanes[s.index()]) {
            if drivable(n) {
                out.extend(joint_patch(l, n));
            }
        }
        if let Some(n) = l.left.map(|n| &lanes[n.index()])
            && drivable(n)
        {
            out.extend(seam_patch(l, n));
        }
    }
    out
}

/// The strip between `right`'s left edge and its left neighbour `left`'s
/// right edge, when the two run side by side with a gap of at most
/// [`MAX_SEAM`] between their strips all along.
fn seam_patch(right: &Lane, left: &Lane) -> Option<Vec<P2>> {
    let reach = (right.width + left.width) / 2.0;
    let gap = |from: &Lane, to: &Lane| {
        from.centerline
            .points()
            .iter()
            .map(|p| to.position_of(p).distance - reach)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let widest = gap(right, left).max(gap(left, right));
    if !(MIN_SEAM..=MAX_SEAM).contains(&widest) {
        return None;
    }
    let mut seam = right.centerline.offset(right.width / 2.0);
    seam.extend(left.centerline.offset(-left.width / 2.0).into_iter().rev());
    Some(seam)
}

/// The polygons covering `center` widened by `half_width` to each side.
fn lane_strip(center: &Polyline, half_width: f64) -> Vec<Vec<P2>> {
    if !inside_edge_folds(center, half_width) {
        return vec![strip_polygon(center, half_width)];
    }
    let pts = center.points();
    let normal = |k: usize| segment_normal(pts, k);
    let mut out = Vec::with_capacity(3 * pts.len());
    for k in 0..pts.len() - 1 {
        let n = normal(k) * half_width;
        out.push(vec![pts[k] - n, pts[k + 1] - n, pts[k + 1] + n, pts[k] + n]);
        if k > 0 {
            let m = normal(k - 1) * half_width;
            out.push(vec![pts[k], pts[k] + m, pts[k] + n]);
            out.push(vec![pts[k], pts[k] - n, pts[k] - m]);
        }
    }
    out
}

/// Unit normal (to the left) of segment `k`.
fn segment_normal(pts: &[P2], k: usize) -> V2 {
    let d = (pts[k + 1] - pts[k]).normalize();
    V2::new(-d.y, d.x)
}

/// Whether an edge of the strip `half_width` either side of `center` runs
/// backwards along some segment: the mitred corners at the segment's two
/// ends eat more than its length on the inside of the turns.
fn inside_edge_folds(center: &Polyline, half_width: f64) -> bool {
    let pts = center.points();
    let n = pts.len();
    // Signed half-turn at vertex i (0 at the ends), clamped as the mitre is.
    let half_turn = |i: usize| {
        if i == 0 || i == n - 1 {
            return 0.0;
        }
        let h = wrap_angle(center.segment_heading(i) - center.segment_heading(i - 1)) / 2.0;
        h.clamp(-1.37, 1.37)
    };
    (0..n - 1).any(|k| {
        let eaten = half_width * (half_turn(k).tan() + half_turn(k + 1).tan());
        eaten.abs() > (pts[k + 1] - pts[k]).norm()
    })
}

/// The quadrilateral between `from`'s end edge and `to`'s start edge, when
/// the two meet at an angle at the same point.
fn joint_patch(from: &Lane, to: &Lane) -> Option<Vec<P2>> {
    let (end, h0) = from.centerline.at(from.length());
    let (start, h1) = to.centerline.at(0.0);
    let turn = crate::geom::wrap_angle(h1 - h0).abs();
    if turn < KINK || (end - start).norm() > 0.5 {
        return None;
    }
    let left = |h: f64| V2::new(-h.sin(), h.cos());
    let (w0, w1) = (from.width / 2.0, to.width / 2.0);
    Some(vec![
        end + left(h0) * w0,
        start + left(h1) * w1,
        start - left(h1) * w1,
        end - left(h0) * w0,
    ])
}

#[cfg(test)]
mod tests {
    use crate::geom::P2;
    use crate::map::{LaneId, LaneKind, LaneSpec, Map, MapSpec};

    fn lane(points: Vec<P2>, successors: Vec<LaneId>, predecessors: Vec<LaneId>) -> LaneSpec {
        LaneSpec {
            centerline: points,
            width: 3.5,
            speed_limit: 10.0,
            kind: LaneKind::Vehicle,
            is_intersection: false,
            predecessors,
            successors,
            left: None,
            right: None,
        }
    }

    #[test]
    fn side_by_side_lanes_spaced_wider_than_their_strips_leave_no_slit_off_the_road() {
        // SUMO before 0.25: 3.2 m lanes whose centerlines are 3.3 m apart.
        let side_by_side = |spacing: f64| {
            let mut right = lane(vec![P2::new(0.0, 0.0), P2::new(30.0, 0.0)], vec![], vec![]);
            let mut left = lane(
                vec![P2::new(0.0, spacing), P2::new(30.0, spacing)],
                vec![],
                vec![],
            );
            (right.width, left.width) = (3.2, 3.2);
            right.left = Some(LaneId(1));
            left.right = Some(LaneId(0));
            let spec = MapSpec {
                name: "seam".into(),
                lanes: vec![right, left],
                ..Default::default()
            };
            Map::build(spec).unwrap()
        };
        let map = side_by_side(3.3);
        assert!(
            map.in_drivable_area(&P2::new(15.0, 1.65)),
            "the slit between the strips"
        );
        assert!(
            map.in_drivable_area(&P2::new(0.01, 1.62))
                && map.in_drivable_area(&P2::new(29.99, 1.68))
        );
        assert!(
            !map.in_drivable_area(&P2::new(15.0, -1.7))
                && !map.in_drivable_area(&P2::new(15.0, 5.0))
        );
        assert!(
            !map.in_drivable_area(&P2::new(-0.01, 1.65))
                && !map.in_drivable_area(&P2::new(30.01, 1.65))
        );
        // A median is not a seam: 1 m between the strips stays off the road.
        let map = side_by_side(4.2);
        assert!(!map.in_drivable_area(&P2::new(15.0, 2.1)));
        assert!(
            map.in_drivable_area(&P2::new(15.0, 1.55))
                && map.in_drivable_area(&P2::new(15.0, 2.65))
        );
        // Touching strips add nothing.
        assert_eq!(side_by_side(3.2).drivable_areas().len(), 2);
        assert_eq!(side_by_side(3.3).drivable_areas().len(), 3);
    }

    #[test]
    fn a_turnaround_tighter_than_half_the_lane_has_no_hole_in_it() {
        // SUMO's turnaround on the A10 (`A10KW`, lane 193): the strip's
        // inside edge folds back, so one outline would cross itself.
        let turnaround = vec![
            P2::new(1619.6, 2908.32),
            P2::new(1616.72, 2910.68),
            P2::new(1615.65, 2910.24),
            P2::new(1616.38, 2906.99),
            P2::new(1618.91, 2900.93),
        ];
        let mut u = lane(turnaround.clone(), vec![], vec![]);
        u.width = 3.2;
        let spec = MapSpec {
            name: "turnaround".into(),
            lanes: vec![u],
            ..Default::default()
        };
        let map = Map::build(spec).unwrap();
        let center = crate::geom::Polyline::new(turnaround).unwrap();
        // Where a SUMO car turning there had its centre: 0.59 m from the
        // centerline, off the single outline.
        let seen = P2::new(1616.57259, 2908.802009);
        assert!(center.project(&seen).distance < 1.6);
        let single = crate::geom::strip_polygon(&center, 1.6);
        assert!(
            !crate::geom::point_in_polygon(&seen, &single),
            "the control: a hole"
        );
        assert!(map.in_drivable_area(&seen));
        // Every point within the half width is on the road, none beyond it.
        for i in 1..400 {
            let s = center.length() * i as f64 / 400.0;
            let (p, h) = center.at(s);
            let left = crate::geom::V2::new(-h.sin(), h.cos());
            for d in [-1.55, -0.8, 0.0, 0.8, 1.55] {
                let q = p + left * d;
                assert!(map.in_drivable_area(&q), "{q:?} at s {s:.2}, offset {d}");
            }
        }
        assert!(!map.in_drivable_area(&P2::new(1625.0, 2908.0)));
        assert!(!map.in_drivable_area(&P2::new(1612.0, 2910.0)));
    }

    #[test]
    fn a_kinked_joint_leaves_no_wedge_off_the_road() {
        // East, then 30 degrees to the right from (10, 0): the outside of
        // the bend is on the left.
        let h = -30f64.to_radians();
        let bent = P2::new(10.0 + 10.0 * h.cos(), 10.0 * h.sin());
        let spec = MapSpec {
            name: "kink".into(),
            lanes: vec![
                lane(
                    vec![P2::new(0.0, 0.0), P2::new(10.0, 0.0)],
                    vec![LaneId(1)],
                    vec![],
                ),
                lane(vec![P2::new(10.0, 0.0), bent], vec![], vec![LaneId(0)]),
            ],
            ..Default::default()
        };
        let map = Map::build(spec).unwrap();
        // On the outside of the bend, 1.5 m from the joint: past the end
        // of the first strip and before the start of the second.
        let wedge = P2::new(10.0, 0.0)
            + crate::geom::V2::new((15f64).to_radians().sin(), (15f64).to_radians().cos()) * 1.5;
        assert!(map.in_drivable_area(&wedge), "{wedge:?}");
        assert!(!map.in_drivable_area(&P2::new(10.5, 2.5)));
        assert!(
            map.in_drivable_area(&P2::new(5.0, 1.7)) && !map.in_drivable_area(&P2::new(5.0, 1.8))
        );
    }
}
