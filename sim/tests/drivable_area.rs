//! The drivable-area queries against a brute-force reference: the hinted
//! lookup the SUMO tracker uses gives the answer of testing every polygon,
//! whatever the hint (right, stale, out of range or none); the distance
//! outside the drivable area is the nearest polygon edge's.

mod common;

use proptest::prelude::*;
use trafficloop_core::P2;
use trafficloop_core::geom::{point_in_polygon, segment_distance};

proptest! {
    #[test]
    fn hinted_lookup_matches_every_polygon_test(
        x in -20.0f64..420.0,
        y in -12.0f64..15.0,
        hint in proptest::option::of(0usize..12),
    ) {
        let map = common::two_lane_road();
        let p = P2::new(x, y);
        let areas = map.drivable_areas();
        let reference = areas.iter().any(|poly| point_in_polygon(&p, poly));
        let found = map.drivable_polygon_at(&p, hint);
        prop_assert_eq!(found.is_some(), reference);
        prop_assert_eq!(map.in_drivable_area(&p), reference);
        if let Some(i) = found {
            prop_assert!(point_in_polygon(&p, &areas[i]), "polygon {} does not hold {:?}", i, p);
        }
        // The answer is a good hint for the same point.
        prop_assert_eq!(map.drivable_polygon_at(&p, found), found);
    }
}

proptest! {
    #[test]
    fn distance_outside_matches_every_edge(
        x in -40.0f64..440.0,
        y in -30.0f64..35.0,
        max_radius in 1.0f64..60.0,
    ) {
        let map = common::two_lane_road();
        let p = P2::new(x, y);
        let areas = map.drivable_areas();
        let reference = if areas.iter().any(|poly| point_in_polygon(&p, poly)) {
            Some(0.0)
        } else {
            let d = areas
                .iter()
                .flat_map(|poly| (0..poly.len()).map(|i| segment_distance(&p, &poly[i], &poly[(i + 1) % poly.len()])))
                .fold(f64::INFINITY, f64::min);
            (d <= max_radius).then_some(d)
        };
        let found = map.distance_outside_drivable(&p, max_radius);
        match (found, reference) {
            (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-9, "{} vs {}", a, b),
            (a, b) => prop_assert_eq!(a, b),
        }
    }
}

#[test]
fn distance_outside_the_two_lane_road() {
    // The carriageway is y in [-1.75, 5.25] (two 3.5 m lanes), x in [0, 400].
    let map = common::two_lane_road();
    let d = |x: f64, y: f64, r: f64| map.distance_outside_drivable(&P2::new(x, y), r);
    assert_eq!(d(100.0, 1.0, 5.0), Some(0.0));
    assert!((d(100.0, 7.25, 5.0).unwrap() - 2.0).abs() < 1e-9);
    assert!((d(100.0, -2.25, 5.0).unwrap() - 0.5).abs() < 1e-9);
    // Past the end of the road, diagonally off its corner.
    assert!((d(403.0, 9.25, 10.0).unwrap() - 5.0).abs() < 1e-9);
    // Nothing drivable within the radius.
    assert_eq!(d(100.0, 30.0, 10.0), None);
}
