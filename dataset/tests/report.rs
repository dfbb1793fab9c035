//! The dataset report counts what the scenes hold and draws the histograms.

use trafficloop_core::AgentKind;
use trafficloop_dataset::report::Histogram;
use trafficloop_dataset::{DatasetStats, Split, Window, synthetic};

#[test]
fn histogram_bins_mean_and_quantiles() {
    let mut h = Histogram::new("x", 10.0, 10);
    for v in [0.5, 1.5, 1.6, 9.9, 25.0] {
        h.add(v);
    }
    h.add(f64::NAN);
    assert_eq!(h.count(), 5);
    assert_eq!(h.bins[0], 1);
    assert_eq!(h.bins[1], 2);
    assert_eq!(h.bins[9], 2, "values past the range land in the last bin");
    assert!((h.mean() - 38.5 / 5.0).abs() < 1e-12);
    assert_eq!(h.quantile(0.5), 2.0);
    assert_eq!(h.max, 25.0);
}

#[test]
fn report_counts_scenes_agents_and_labels_and_writes_pngs() {
    let scenes = synthetic::synthetic_scenes(4, Window::AV1);
    let mut stats = DatasetStats::default();
    for (i, s) in scenes.iter().enumerate() {
        stats.add(if i == 3 { Split::Test } else { Split::Train }, s);
    }
    assert_eq!(stats.scenes[&Split::Train], 3);
    assert_eq!(stats.scenes[&Split::Test], 1);
    let tracks: usize = scenes.iter().map(|s| s.tracks.len()).sum();
    assert_eq!(stats.agents.values().sum::<usize>(), tracks);
    let peds: usize = scenes
        .iter()
        .map(|s| {
            s.tracks
                .iter()
                .filter(|t| t.kind == AgentKind::Pedestrian)
                .count()
        })
        .sum();
    assert_eq!(
        stats
            .agents
            .get(&AgentKind::Pedestrian)
            .copied()
            .unwrap_or(0),
        peds
    );
    let valid: u64 = scenes
        .iter()
        .flat_map(|s| &s.tracks)
        .map(|t| t.states.iter().filter(|x| x.valid).count() as u64)
        .sum();
    assert_eq!(stats.maneuvers.values().sum::<u64>(), valid);
    assert_eq!(stats.speed.count(), valid);
    let dir = tempfile::tempdir().unwrap();
    stats
        .write_report(dir.path(), "test report", &["a note".into()])
        .unwrap();
    let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(
        md.contains("| train | 3 |") && md.contains("| test | 1 |") && md.contains("a note"),
        "{md}"
    );
    assert!(md.contains(&format!("| pedestrian | {peds} |")), "{md}");
    for png in ["hist_speed.png", "hist_accel.png", "hist_curvature.png"] {
        let bytes = std::fs::read(dir.path().join(png))
            .unwrap_or_else(|e| panic!("{png}: {e} (report: {md})"));
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(md.contains(png));
    }
}
