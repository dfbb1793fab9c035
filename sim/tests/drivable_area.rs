//! The drivable-area queries against a brute-force reference: the hinted
//! lookup the SUMO tracker uses gives the answer of testing every polygon,
//! whatever the hint (right, stale, out of range or none).

mod common;

use proptest::prelude::*;
use trafficloop_sim::P2;
use trafficloop_sim::geom::point_in_polygon;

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
