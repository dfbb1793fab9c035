//! `trafficloop reconfigure` through the real binary: the copy holds the
//! same weights and training state under the changed input settings, and
//! DF-RNN loaded from it forecasts with them (the lane projection on: every
//! mode the same as the original's, or redrawn on a lane centerline);
//! settings that shape the weights, unknown fields and bad values are
//! errors that name the field, and nothing is written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use trafficloop_core::{ForecastRequest, Forecaster};
use trafficloop_predictor::dfrnn::{Checkpoint, DfRnn};

#[path = "../predictor/benches/common/town_scene.rs"]
#[allow(dead_code)]
mod town_scene;

const BIN: &str = env!("CARGO_BIN_EXE_trafficloop");

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/dfrnn-h64r.dfrnn")
}

fn reconfigure(from: &Path, sets: &[&str], out: &Path) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.args(["reconfigure", "--checkpoint", from.to_str().unwrap()]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    cmd.args(["--out", out.to_str().unwrap()]).output().unwrap()
}

/// A copy of the shipped checkpoint with the lane projection set to `on`
/// and the refinements after it off (they would work on the projected
/// modes: the completion swaps some, the ranking re-weighs them).
fn with_projection(dir: &Path, on: bool) -> PathBuf {
    let out = dir.join(format!("projection-{on}.dfrnn"));
    let o = reconfigure(
        &shipped(),
        &[
            &format!("model.lane_projection.enabled={on}"),
            "model.lane_completion.enabled=false",
            "model.mode_ranking.enabled=false",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

#[test]
fn the_copy_keeps_weights_and_state_under_the_new_settings() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wide.dfrnn");
    let o = reconfigure(
        &shipped(),
        &[
            "model.max_polylines=64",
            "model.lane_projection.max_offset_m=1.5",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (
        Checkpoint::load(&shipped()).unwrap(),
        Checkpoint::load(&out).unwrap(),
    );
    assert!(a.weights == b.weights && a.optimizer == b.optimizer);
    assert_eq!(
        (
            a.header.epoch,
            a.header.step,
            a.header.seed,
            &a.header.metrics
        ),
        (
            b.header.epoch,
            b.header.step,
            b.header.seed,
            &b.header.metrics
        )
    );
    let (ma, mb) = (&a.header.config.model, &b.header.config.model);
    assert_eq!(
        (mb.max_polylines, mb.lane_projection.max_offset_m),
        (64, 1.5)
    );
    let mut back = mb.clone();
    back.max_polylines = ma.max_polylines;
    back.lane_projection = ma.lane_projection;
    assert_eq!(&back, ma, "only the settings asked for changed");
    assert_eq!(a.header.config.train, b.header.config.train);
}

#[test]
fn with_the_projection_on_every_mode_is_the_original_or_on_a_centerline() {
    let dir = tempfile::tempdir().unwrap();
    let (off, on) = (
        DfRnn::from_checkpoint(&with_projection(dir.path(), false)).unwrap(),
        DfRnn::from_checkpoint(&with_projection(dir.path(), true)).unwrap(),
    );
    let scene = town_scene::scene_with(60);
    let (raw, projected) = (
        off.predict(&scene, &scene.scored, 30, 6).unwrap(),
        on.predict(&scene, &scene.scored, 30, 6).unwrap(),
    );
    let (mut moved, mut kept) = (0, 0);
    for (r, p) in raw.iter().zip(&projected) {
        assert_eq!(r.probabilities, p.probabilities);
        for (rm, pm) in r.modes.iter().zip(&p.modes) {
            if rm == pm {
                kept += 1;
                continue;
            }
            moved += 1;
            // Redrawn: each point within 2 m of where it was, and the final
            // point (lateral offset decayed) near a lane's centerline.
            for (a, b) in rm.iter().zip(pm) {
                assert!((a - b).norm() <= 2.0 + 1e-9, "{a} -> {b}");
            }
            let end = pm.last().unwrap();
            let (_, at) = scene
                .map
                .nearest_lane(end, 5.0)
                .expect("a lane near the end");
            assert!(
                at.distance < 0.5,
                "final point {end} is {} m off its lane",
                at.distance
            );
        }
    }
    assert!(moved > 0 && kept > 0, "{moved} modes moved, {kept} kept");
    // The forecaster trait path gives the same.
    let mut on = on;
    let request = ForecastRequest {
        scene: &scene,
        targets: &scene.scored,
        horizon: 30,
        modes: 6,
    };
    let via_trait = on.forecast(&request).unwrap();
    assert!(
        via_trait
            .iter()
            .zip(&projected)
            .all(|(a, b)| a.modes == b.modes)
    );
}

#[test]
fn weight_shaping_unknown_and_bad_settings_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.dfrnn");
    for (set, says) in [
        ("model.hidden=32", "model.hidden shapes the weights"),
        ("train.epochs=3", "only `model.` input settings"),
        ("model.lane_projection.enabld=true", "has no field `enabld`"),
        (
            "model.lane_projection.max_offset_m=-1",
            "model.lane_projection.max_offset_m",
        ),
        (
            "model.lane_projection.enabled=yes",
            "must be a number, true, false",
        ),
        ("model.lane_projection.max_offset_m", "expected KEY=VALUE"),
        (
            "model.lane_completion.min_separation_m=-1",
            "model.lane_completion.min_separation_m",
        ),
        (
            "model.mode_ranking.spread_m=0",
            "model.mode_ranking.spread_m",
        ),
        (
            "model.mode_ranking.lane_follow_weight=-1",
            "model.mode_ranking.lane_follow_weight",
        ),
        (
            "model.mode_ranking.standing_weight=-1",
            "model.mode_ranking.standing_weight",
        ),
        (
            "model.lane_completion.max_acceleration_mps2=11",
            "model.lane_completion.max_acceleration_mps2",
        ),
        (
            "model.lane_completion.max_deceleration_mps2=-6",
            "model.lane_completion.max_deceleration_mps2",
        ),
        (
            "model.lane_completion.lane_change_s=21",
            "model.lane_completion.lane_change_s",
        ),
        (
            "model.lane_completion.stop_deceleration_mps2=-3",
            "model.lane_completion.stop_deceleration_mps2",
        ),
        (
            "model.lane_completion.road_speed_mps2=11",
            "model.lane_completion.road_speed_mps2",
        ),
        (
            "model.lane_completion.lane_change_drift_mps=6",
            "model.lane_completion.lane_change_drift_mps",
        ),
    ] {
        let o = reconfigure(&shipped(), &[set], &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{set}: {err}");
        assert!(!out.exists(), "{set}: wrote {}", out.display());
    }
    // The completion must leave the most likely of the 6 modes in place.
    let all = [
        "model.lane_completion.enabled=true",
        "model.lane_completion.modes=6",
    ];
    let o = reconfigure(&shipped(), &all, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("model.lane_completion.modes")
            && err.contains("1 to 5"),
        "{err}"
    );
    assert!(!out.exists());
    let o = reconfigure(&shipped(), &["model.max_agents=8"], &shipped());
    assert!(!o.status.success(), "overwrote the checkpoint it read");
    let missing = dir.path().join("missing.dfrnn");
    let o = reconfigure(&missing, &["model.max_agents=8"], &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("cannot read the checkpoint")
            && err.contains("missing.dfrnn"),
        "{err}"
    );
    assert!(!out.exists());
}
