//! PNG snapshots: the file decodes, has the requested size, shows agents
//! where they are and leaves the background elsewhere.

mod common;

use common::fixture;
use trafficloop_viz::{Snapshot, snapshot_png, snapshot_scenario, style};

fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>, png::ColorType) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf, info.color_type)
}

#[test]
fn snapshot_shows_agents_on_a_background() {
    let fx = fixture(0);
    let step = 20;
    let set = fx
        .forecasts
        .iter()
        .find(|s| s.made_at_step == step)
        .unwrap();
    let mut snap = Snapshot::new(&fx.map, &fx.tracks, step, &set.forecasts);
    snap.width = 640;
    snap.height = 480;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snap.png");
    snapshot_png(&path, &snap).unwrap();
    let (w, h, px, color) = decode(&path);
    assert_eq!((w, h), (640, 480));
    let channels = match color {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        c => panic!("unexpected colour type {c:?}"),
    };
    let at = |x: u32, y: u32| {
        let i = ((y * w + x) as usize) * channels;
        [px[i], px[i + 1], px[i + 2]]
    };
    let bg = [
        style::BACKGROUND[0],
        style::BACKGROUND[1],
        style::BACKGROUND[2],
    ];
    for t in &fx.tracks {
        let s = t.at(step).expect("fixture agents are present at step 20");
        let (x, y) = snap
            .pixel_of(&s.position)
            .expect("agent inside the picture");
        let c = style::agent_color(s.kind, s.is_ego);
        let seen = at(x, y);
        assert_ne!(seen, bg, "agent {} at pixel ({x}, {y}) is background", t.id);
        // The box centre is the agent's colour or the black heading line.
        assert!(
            seen == [c[0], c[1], c[2]] || seen == [0, 0, 0],
            "agent {} pixel {seen:?}",
            t.id
        );
    }
    // The top-left corner is 8 m beyond everything drawn: background.
    assert_eq!(at(0, 0), bg);
    let non_bg = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| at(x, y) != bg)
        .count();
    assert!(non_bg > 1000, "only {non_bg} drawn pixels");
}

#[test]
fn scenario_snapshot_picks_a_forecast_step_and_bad_paths_fail() {
    let fx = fixture(0);
    let dir = tempfile::tempdir().unwrap();
    let step = snapshot_scenario(&dir.path().join("s.png"), &fx.log(), None).unwrap();
    assert_eq!(
        step, 20,
        "step 20 has the most cv forecasts (3, step 30 has 2)"
    );
    let err = snapshot_scenario(&dir.path().join("s.jpg"), &fx.log(), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains(".png"), "{err}");
}

#[test]
fn scenario_snapshots_have_a_title_a_legend_and_a_scale_bar() {
    let fx = fixture(0);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.png");
    snapshot_scenario(&path, &fx.log(), None).unwrap();
    let (w, h, px, color) = decode(&path);
    let channels = if color == png::ColorType::Rgba { 4 } else { 3 };
    let at = |x: u32, y: u32| {
        let i = ((y * w + x) as usize) * channels;
        [px[i], px[i + 1], px[i + 2]]
    };
    let bg = [
        style::BACKGROUND[0],
        style::BACKGROUND[1],
        style::BACKGROUND[2],
    ];
    let dark = |x0: u32, y0: u32, x1: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| at(x, y).iter().all(|&c| c < 80))
            .count()
    };
    // Without the annotations these corners are 8 m beyond everything drawn.
    assert!(dark(0, 0, 400, 34) > 100, "no title text top left");
    assert!(dark(w - 320, 40, w, 160) > 100, "no legend top right");
    // The scale bar: a black line 16 px above the bottom, from x = 16.
    assert!((16..48).all(|x| at(x, h - 16) == [0, 0, 0]), "no scale bar");
    assert!(dark(0, h - 50, 200, h - 20) > 20, "no scale label");
    // A plain snapshot of the same step has none of them.
    let mut plain = trafficloop_viz::Snapshot::new(&fx.map, &fx.tracks, 20, &[]);
    plain.title = None;
    let p2 = dir.path().join("plain.png");
    snapshot_png(&p2, &plain).unwrap();
    let (w2, _, px2, _) = decode(&p2);
    let i = (2 * w2 as usize + 2) * channels;
    assert_eq!([px2[i], px2[i + 1], px2[i + 2]], bg);
}
