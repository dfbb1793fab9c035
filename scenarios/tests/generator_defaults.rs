//! Every generator's default parameters give a map with zero validation issues.

use trafficloop_core::Map;
use trafficloop_core::map::validate;
use trafficloop_scenarios::generators::*;

fn check(p: MapParams) {
    for seed in 0..3 {
        let g = p
            .generate(seed)
            .unwrap_or_else(|e| panic!("{}: {e:?}", p.generator()));
        let map = Map::build(g.spec).unwrap();
        let issues = validate::check(&map);
        assert!(
            issues.is_empty(),
            "{} seed {seed}: {} issues, first: {:?}",
            p.generator(),
            issues.len(),
            &issues[..issues.len().min(5)]
        );
    }
}

#[test]
fn defaults_are_valid() {
    check(MapParams::Road(Default::default()));
    check(MapParams::SCurve(Default::default()));
    check(MapParams::Merge(Default::default()));
    check(MapParams::LaneDrop(Default::default()));
    check(MapParams::Intersection(Default::default()));
    check(MapParams::TJunction(Default::default()));
    check(MapParams::Roundabout(Default::default()));
    check(MapParams::TownGrid(Default::default()));
}
