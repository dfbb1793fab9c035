//! The drivable area: every drivable lane's strip, the junction areas, and
//! a patch at each joint where a lane meets its successor at an angle.
//! Strips end square to their lane, so two strips meeting at a kink leave
//! a wedge on the outside of the bend that no polygon covers: an agent
//! driving exactly along the centerlines would be off the road there (a
//! roundabout exit whose first segment turns 0.2 rad from the ring's last).

use super::lane::Lane;
use crate::geom::{P2, V2, strip_polygon};

/// Headings closer than this (rad) meet without a wedge worth a patch.
const KINK: f64 = 1e-3;

/// The drivable polygons of `lanes` plus `junction_areas`.
pub(super) fn drivable_polygons(lanes: &[Lane], junction_areas: &[Vec<P2>]) -> Vec<Vec<P2>> {
    let drivable = |l: &Lane| l.kind.is_drivable();
    let mut out: Vec<Vec<P2>> = lanes
        .iter()
        .filter(|l| drivable(l))
        .map(|l| strip_polygon(&l.centerline, l.width / 2.0))
        .collect();
    out.extend(junction_areas.iter().cloned());
    for l in lanes.iter().filter(|l| drivable(l)) {
        for n in l.successors.iter().map(|s| &lanes[s.index()]) {
            if drivable(n) {
                out.extend(joint_patch(l, n));
            }
        }
    }
    out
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
