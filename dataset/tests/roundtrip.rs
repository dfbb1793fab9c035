//! Our readers give back what our writers wrote: exactly for the native
//! shards, and for every field the Argoverse formats store for AV2 / AV1.

use trafficloop_core::{AgentKind, LaneKind, Map, Scene};
use trafficloop_dataset::{Format, LoadOptions, Window, av1, av2, load, native, synthetic};

fn scenes() -> Vec<Scene> {
    let s = synthetic::synthetic_scenes(3, Window::AV2);
    assert!(
        s.iter().all(|s| s.tracks.len() >= 5),
        "scenes hold several agents"
    );
    s
}

fn assert_same_scene(a: &Scene, b: &Scene) {
    assert_eq!(a.id, b.id);
    assert_eq!(a.dt, b.dt);
    assert_eq!((a.obs_steps, a.fut_steps), (b.obs_steps, b.fut_steps));
    assert_eq!(a.tracks, b.tracks, "tracks of {}", a.id);
    assert_eq!((a.focal, &a.scored, a.ego), (b.focal, &b.scored, b.ego));
}

#[test]
fn native_shard_round_trips_every_field_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.tlshard");
    let written = scenes();
    native::write_shard(&path, &written).unwrap();
    let read = native::read_shard(&path).unwrap();
    assert_eq!(read.len(), written.len());
    for (a, b) in written.iter().zip(&read) {
        assert_same_scene(a, b);
        assert_eq!(a.map.spec().lanes, b.map.spec().lanes);
        assert_eq!(a.map.spec().junction_areas, b.map.spec().junction_areas);
        assert_eq!(a.map.spec().crosswalks, b.map.spec().crosswalks);
        assert_eq!(a.map.name(), b.map.name());
    }
    // Determinism: the same scenes give the same bytes.
    let again = dir.path().join("t.tlshard");
    native::write_shard(&again, &written).unwrap();
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

/// One state as AV2 stores it: (valid, x, y, heading, vx, vy).
type Av2State = (bool, f64, f64, f64, f64, f64);

/// The fields AV2 stores, per track: its id, kind and states.
fn av2_view(s: &Scene) -> Vec<(u32, String, Vec<Av2State>)> {
    let mut v: Vec<_> = s
        .tracks
        .iter()
        .filter(|t| Some(t.id) != s.ego)
        .map(|t| {
            let states = t
                .states
                .iter()
                .map(|x| {
                    if x.valid {
                        (
                            true,
                            x.position.x,
                            x.position.y,
                            x.heading,
                            x.velocity.x,
                            x.velocity.y,
                        )
                    } else {
                        (false, 0.0, 0.0, 0.0, 0.0, 0.0)
                    }
                })
                .collect();
            (t.id.0, t.kind.as_str().to_string(), states)
        })
        .collect();
    v.sort_by_key(|x| x.0);
    v
}

#[test]
fn av2_round_trips_tracks_and_map() {
    let dir = tempfile::tempdir().unwrap();
    for s in scenes() {
        let folder = av2::write_scene(dir.path(), &s).unwrap();
        let r = av2::read_scenario_dir(&folder).unwrap();
        assert_eq!(r.id, s.id);
        assert!((r.dt - s.dt).abs() < 1e-12);
        assert_eq!((r.obs_steps, r.fut_steps), (s.obs_steps, s.fut_steps));
        assert_eq!(r.tracks[0].start_step, s.tracks[0].start_step);
        assert_eq!(av2_view(&r), av2_view(&s), "scene {}", s.id);
        assert_eq!(r.focal, s.focal);
        let mut scored_w = s.scored.clone();
        let mut scored_r = r.scored.clone();
        scored_w.sort();
        scored_r.sort();
        assert_eq!(scored_r, scored_w);
        // The ego comes back as the ego, with its states.
        let ego_w = s
            .track(s.ego.expect("synthetic scenes have an ego"))
            .unwrap();
        let ego_r = r.track(r.ego.expect("AV track read as ego")).unwrap();
        assert!(
            ego_r
                .states
                .iter()
                .zip(&ego_w.states)
                .all(|(a, b)| a.valid == b.valid && a.position == b.position)
        );
        assert!(ego_r.states.iter().filter(|x| x.valid).all(|x| x.is_ego));
        assert_same_map(&s.map, &r.map);
    }
}

/// Lanes (sidewalks are not an AV2 lane type), graph, drivable areas and crosswalks.
fn assert_same_map(w: &Map, r: &Map) {
    let kept: Vec<_> = w
        .lanes()
        .iter()
        .filter(|l| l.kind != LaneKind::Sidewalk)
        .collect();
    assert_eq!(r.lanes().len(), kept.len());
    for (a, b) in kept.iter().zip(r.lanes()) {
        assert_eq!(a.kind, b.kind);
        assert_eq!(a.is_intersection, b.is_intersection);
        assert_eq!(a.centerline.points().len(), b.centerline.points().len());
        for (p, q) in a.centerline.points().iter().zip(b.centerline.points()) {
            assert!((p - q).norm() < 1e-9, "centerline {p} vs {q}");
        }
        assert!(
            (a.width - b.width).abs() < 1e-6,
            "width {} vs {}",
            a.width,
            b.width
        );
        assert_eq!(a.successors, b.successors);
        assert_eq!(a.predecessors, b.predecessors);
        assert_eq!((a.left, a.right), (b.left, b.right));
    }
    assert_eq!(w.spec().junction_areas, r.spec().junction_areas);
    assert_eq!(w.crosswalks().len(), r.crosswalks().len());
    for (a, b) in w.crosswalks().iter().zip(r.crosswalks()) {
        assert_eq!(a.polygon, b.polygon);
        assert_eq!(a.crossing_lanes, b.crossing_lanes);
    }
    assert_eq!(w.name(), r.name());
}

#[test]
fn av1_round_trips_positions_and_estimates_motion() {
    let dir = tempfile::tempdir().unwrap();
    for s in synthetic::synthetic_scenes(2, Window::AV1) {
        let csv = av1::write_scene(dir.path(), &s).unwrap();
        let r = av1::read_csv(&csv, 20).unwrap();
        assert_eq!((r.obs_steps, r.fut_steps), (20, 30));
        assert!((r.dt - 0.1).abs() < 1e-9);
        assert_eq!(r.focal, s.focal);
        assert_eq!(r.scored, vec![s.focal]);
        assert_eq!(r.tracks.len(), s.tracks.len());
        let mut ids_w: Vec<_> = s.tracks.iter().map(|t| t.id).collect();
        let mut ids_r: Vec<_> = r.tracks.iter().map(|t| t.id).collect();
        ids_w.sort();
        ids_r.sort();
        assert_eq!(ids_r, ids_w);
        for t in &s.tracks {
            let rt = r.track(t.id).unwrap();
            assert_eq!(rt.start_step, t.start_step);
            for (a, b) in t.states.iter().zip(&rt.states) {
                assert_eq!(a.valid, b.valid);
                if a.valid {
                    assert_eq!(a.position, b.position, "positions are written exactly");
                }
            }
        }
        // Straight constant-speed motion: the estimated velocity matches
        // inside the track (central differences are exact there).
        let orig = s
            .tracks
            .iter()
            .find(|t| {
                t.states.iter().all(|x| x.valid)
                    && t.states.windows(2).all(|w| w[0].velocity == w[1].velocity)
            })
            .expect("a constant-velocity agent in the scene");
        let follower = r.track(orig.id).unwrap();
        for k in 1..follower.states.len() - 1 {
            if follower.states[k - 1].valid && follower.states[k + 1].valid {
                assert!((follower.states[k].velocity - orig.states[k].velocity).norm() < 1e-6);
                assert!((follower.states[k].heading - orig.states[k].heading).abs() < 1e-6);
            }
        }
        assert_same_map(&s.map, &r.map);
    }
}

#[test]
fn av1_writes_a_stand_in_av_for_a_scene_without_an_ego() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = synthetic::synthetic_scenes(1, Window::AV1).remove(0);
    let ego = s.ego.take().expect("the synthetic scene has an ego");
    for t in s.tracks.iter_mut().filter(|t| t.id == ego) {
        t.states.iter_mut().for_each(|st| st.is_ego = false);
    }
    let present = s.obs_steps - 1;
    let focal_at = s.track(s.focal).unwrap().states[present].position;
    // The rule by hand: vehicles valid at every step, nearest the focal.
    let expected = s
        .tracks
        .iter()
        .filter(|t| t.id != s.focal && t.kind == AgentKind::Vehicle)
        .filter(|t| t.states.iter().all(|x| x.valid))
        .min_by(|a, b| {
            let d = |t: &trafficloop_core::Track| (t.states[present].position - focal_at).norm();
            d(a).total_cmp(&d(b))
        })
        .expect("a fully observed vehicle besides the focal agent")
        .id;
    let csv = av1::write_scene(dir.path(), &s).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let av_rows = text.lines().filter(|l| l.contains(",AV,")).count();
    assert_eq!(av_rows, 50, "the stand-in AV is written at every timestamp");
    assert_eq!(text.lines().filter(|l| l.contains(",AGENT,")).count(), 50);
    let back = av1::read_csv(&csv, 20).unwrap();
    assert_eq!(back.ego, Some(expected));
    assert_eq!(back.focal, s.focal);
    // A scene of the focal agent alone has no AV to write.
    s.tracks.retain(|t| t.id == s.focal);
    s.scored = vec![s.focal];
    let csv = av1::write_scene(dir.path(), &s).unwrap();
    let back = av1::read_csv(&csv, 20).unwrap();
    assert_eq!(back.ego, None);
}

#[test]
fn load_finds_every_format_and_skips_bad_files_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let all = scenes();
    for (format, sub) in [
        (Format::Native, "native"),
        (Format::Av2, "av2"),
        (Format::Av1, "av1"),
    ] {
        let mut w = trafficloop_dataset::DatasetWriter::new(&dir.path().join(sub), format);
        w.shard_size = 2;
        for s in &all {
            w.push(trafficloop_dataset::Split::Train, s.clone())
                .unwrap();
        }
        let counts = w.finish().unwrap();
        assert_eq!(counts[&trafficloop_dataset::Split::Train], all.len());
        let opts = LoadOptions {
            av1_obs_steps: 50,
            ..Default::default()
        };
        let got = load(&dir.path().join(sub), &opts).unwrap();
        assert_eq!(got.scenes.len(), all.len(), "{sub}");
        assert!(got.skipped.is_empty());
    }
    // A foreign file among the shards: an error naming it, or skipped with `skip_bad`.
    let bad = dir.path().join("native/train/zz_bad.tlshard");
    std::fs::write(&bad, b"hello, not a shard").unwrap();
    let err = load(&dir.path().join("native"), &LoadOptions::default()).unwrap_err();
    assert!(err.to_string().contains("zz_bad.tlshard"), "{err}");
    assert!(
        err.to_string().contains("not a trafficloop native shard"),
        "{err}"
    );
    let got = load(
        &dir.path().join("native"),
        &LoadOptions {
            skip_bad: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(got.scenes.len(), all.len());
    assert_eq!(got.skipped.len(), 1);
    assert_eq!(got.skipped[0].path, bad);
}
