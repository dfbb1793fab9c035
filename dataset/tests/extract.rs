//! Scene extraction: window alignment, the focal-selection rule, scored
//! agents, the map crop and its lane remapping, determinism.

use std::sync::Arc;
use trafficloop_core::{AgentId, Maneuver};
use trafficloop_dataset::{ExtractConfig, Window, extract_scenes, synthetic};

fn setup() -> (Arc<trafficloop_core::Map>, Vec<trafficloop_core::Track>) {
    (
        Arc::new(synthetic::synthetic_map()),
        synthetic::synthetic_tracks(300, 0.1),
    )
}

#[test]
fn a_turning_agent_is_chosen_over_straight_and_braking_ones() {
    let (map, tracks) = setup();
    let mut cfg = ExtractConfig::new(Window::AV1);
    cfg.first_step = 120;
    let scenes = extract_scenes("t", &map, &tracks, 0.1, &cfg);
    let first = &scenes[0];
    assert_eq!(first.id, "t_000120");
    let turner = first.track(first.focal).unwrap();
    assert!(
        turner
            .states
            .iter()
            .any(|s| s.maneuver == Maneuver::RightTurn),
        "focal {} does not turn",
        first.focal
    );
    assert_eq!(first.focal, AgentId(1));
    // Before the turn, the braking bus (a stop label) wins over plain driving.
    cfg.first_step = 0;
    let scenes = extract_scenes("t", &map, &tracks, 0.1, &cfg);
    assert_eq!(scenes[0].focal, AgentId(3));
}

#[test]
fn scenes_are_aligned_windows_with_consistent_roles() {
    let (map, tracks) = setup();
    let cfg = ExtractConfig::new(Window::AV2);
    let scenes = extract_scenes("run a/b", &map, &tracks, 0.1, &cfg);
    assert!(scenes.len() >= 3, "{} scenes", scenes.len());
    let mut focal_windows: Vec<(AgentId, u64)> = Vec::new();
    for s in &scenes {
        assert!(
            s.id.starts_with("run_a_b_"),
            "ids are file-name safe: {}",
            s.id
        );
        let from = s.tracks[0].start_step;
        assert_eq!((s.obs_steps, s.fut_steps), (50, 60));
        for t in &s.tracks {
            assert_eq!(t.start_step, from);
            assert_eq!(t.states.len(), 110);
            let orig = tracks.iter().find(|o| o.id == t.id).unwrap();
            for (k, st) in t.states.iter().enumerate() {
                let o = orig.at(from + k as u64);
                assert_eq!(st.valid, o.is_some(), "validity follows the recording");
                if let (Some(o), true) = (o, st.valid) {
                    assert_eq!(st.position, o.position);
                    // Lane ids point at the same lane in the crop.
                    match (o.lane, st.lane) {
                        (Some(a), Some(b)) => {
                            assert_eq!(
                                map.lane(a).centerline.points(),
                                s.map.lane(b).centerline.points()
                            )
                        }
                        (Some(a), None) => assert!(
                            s.map
                                .lanes()
                                .iter()
                                .all(|l| l.centerline.points() != map.lane(a).centerline.points()),
                            "lane {a} is in the crop but was dropped"
                        ),
                        (None, b) => assert_eq!(b, None),
                    }
                }
            }
        }
        let focal = s.track(s.focal).unwrap();
        assert!(
            focal.states.iter().all(|x| x.valid && !x.is_ego),
            "focal is fully observed and not the ego"
        );
        assert_eq!(s.scored[0], s.focal);
        assert!(
            s.scored
                .iter()
                .all(|id| s.track(*id).unwrap().states.iter().all(|x| x.valid))
        );
        assert!(s.ego.is_none_or(|e| !s.scored.contains(&e)));
        assert!(s.map.lanes().len() <= map.lanes().len() && !s.map.lanes().is_empty());
        for (id, start) in &focal_windows {
            assert!(
                !(*id == s.focal && start + 110 > from),
                "agent {id} focal in overlapping windows"
            );
        }
        focal_windows.push((s.focal, from));
    }
    // Determinism: the same input gives the same scenes.
    let again = extract_scenes("run a/b", &map, &tracks, 0.1, &cfg);
    assert_eq!(again.len(), scenes.len());
    for (a, b) in scenes.iter().zip(&again) {
        assert_eq!(
            (&a.id, a.focal, &a.scored, a.ego, &a.tracks),
            (&b.id, b.focal, &b.scored, b.ego, &b.tracks)
        );
    }
}

/// Straight-driving tracks on the synthetic map's road: agents 1..=10 at
/// 10 m/s, agent 11 labelled as turning, agent 12 parked (never moves).
fn straight_traffic(steps: u64) -> Vec<trafficloop_core::Track> {
    use trafficloop_core::{AgentKind, AgentState, P2, Track, V2};
    let track = |id: u32, speed: f64, maneuver: Maneuver| Track {
        id: AgentId(id),
        kind: AgentKind::Vehicle,
        start_step: 0,
        states: (0..steps)
            .map(|k| AgentState {
                id: AgentId(id),
                kind: AgentKind::Vehicle,
                position: P2::new(5.0 * id as f64 + speed * k as f64 * 0.1, 1.75),
                heading: 0.0,
                velocity: V2::new(speed, 0.0),
                acceleration: V2::zeros(),
                length: 4.5,
                width: 1.8,
                lane: None,
                valid: true,
                maneuver,
                is_ego: false,
            })
            .collect(),
    };
    let mut v: Vec<Track> = (1..=10)
        .map(|id| track(id, 10.0, Maneuver::Straight))
        .collect();
    v.push(track(11, 10.0, Maneuver::RightTurn));
    v.push(track(12, 0.0, Maneuver::Stationary));
    v
}

#[test]
fn the_moving_rule_draws_focal_agents_evenly_among_the_moving() {
    use trafficloop_dataset::FocalRule;
    let map = Arc::new(synthetic::synthetic_map());
    let tracks = straight_traffic(20_000);
    let mut cfg = ExtractConfig::new(Window::AV1);
    cfg.stride = Window::AV1.len();
    let count = |scenes: &[trafficloop_core::Scene]| {
        let mut n = [0usize; 13];
        for s in scenes {
            n[s.focal.0 as usize] += 1;
        }
        n
    };
    // Control: by interest, the turner is focal in every window (they do
    // not overlap).
    let by_interest = count(&extract_scenes("t", &map, &tracks, 0.1, &cfg));
    cfg.focal = FocalRule::Moving;
    let scenes = extract_scenes("t", &map, &tracks, 0.1, &cfg);
    let by_draw = count(&scenes);
    let windows = scenes.len();
    assert_eq!(
        by_interest[11], windows,
        "the interest rule picks the turner: {by_interest:?}"
    );
    assert_eq!(by_draw[12], 0, "a parked agent is never drawn: {by_draw:?}");
    // Eleven moving agents, each drawn about windows / 11 times.
    let mean = windows as f64 / 11.0;
    for id in 1..=11 {
        let share = by_draw[id] as f64 / mean;
        assert!(
            (0.5..1.5).contains(&share),
            "agent {id} drawn {} times of {windows}: {by_draw:?}",
            by_draw[id]
        );
    }
    let again = extract_scenes("t", &map, &tracks, 0.1, &cfg);
    let focal = |s: &[trafficloop_core::Scene]| s.iter().map(|s| s.focal).collect::<Vec<_>>();
    assert_eq!(
        focal(&again),
        focal(&scenes),
        "the same tracks, the same draws"
    );
}
