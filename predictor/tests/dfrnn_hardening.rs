//! DF-RNN inputs a hostile but fair user can hand over: training configs
//! that used to panic in burn or allocate terabytes, checkpoints whose
//! header config was edited and re-sealed, trainings that diverge, `--epochs
//! 0` and validations that score nothing. Each is an error that names the
//! field and the bounds, or a metric that says it has no value, never a
//! panic and never a number that looks perfect.

mod dfrnn_support;

use burn::tensor::Device;
use dfrnn_support::{scene, tiny_config};
use std::path::{Path, PathBuf};
use trafficloop_predictor::dfrnn::checkpoint::{Checkpoint, CheckpointError};
use trafficloop_predictor::dfrnn::train::{
    LAST_CHECKPOINT, Silent, TrainOptions, init_model, prepare, train, validate,
};
use trafficloop_predictor::dfrnn::{DfRnn, DfRnnConfig};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn shipped() -> PathBuf {
    root().join("models/dfrnn-h64r.dfrnn")
}

fn options(dir: &Path, epochs: usize) -> TrainOptions {
    dfrnn_support::train_options(dir, epochs, 3)
}

#[test]
fn out_of_range_training_configs_are_errors_naming_field_and_bounds() {
    let dir = tempfile::tempdir().unwrap();
    // (TOML, field, fragment of the rule)
    let cases = [
        // Was a burn reshape panic.
        (
            "[model]\nenc_conv_channels = 0\n",
            "model.enc_conv_channels",
            "must be 1 to 2048",
        ),
        // Was a 17 TB allocation.
        (
            "[model]\nhidden = 1048576\n",
            "model.hidden",
            "must be 1 to 2048",
        ),
        (
            "[model]\nhead_hidden = 100000\n",
            "model.head_hidden",
            "must be 1 to 2048",
        ),
        (
            "[model]\nmap_hidden = 0\n",
            "model.map_hidden",
            "must be 1 to 2048",
        ),
        (
            "[model]\nsocial_heads = 0\n",
            "model.social_heads",
            "must be 1 to 64",
        ),
        (
            "[model]\npolyline_points = 0\n",
            "model.polyline_points",
            "must be 2 to 100",
        ),
        (
            "[model]\nmax_agents = 0\n",
            "model.max_agents",
            "must be 1 to 1024",
        ),
        (
            "[model]\nmax_polylines = 0\n",
            "model.max_polylines",
            "must be 1 to 2048",
        ),
        ("[model]\nmodes = 0\n", "model.modes", "must be 1 to 64"),
        (
            "[model]\nobs_steps = 1\n",
            "model.obs_steps",
            "must be 2 to 1000",
        ),
        ("[model]\nconv_kernel = 4\n", "model.conv_kernel", "odd"),
        (
            "[model]\nposition_scale_m = 0.0\n",
            "model.position_scale_m",
            "[0.01, 10000]",
        ),
        (
            "[model]\nvelocity_scale = nan\n",
            "model.velocity_scale",
            "got NaN",
        ),
        ("[model]\ndt = -0.1\n", "model.dt", "[0.001, 10]"),
        (
            "[model]\nlog_std_limit = inf\n",
            "model.log_std_limit",
            "got inf",
        ),
        (
            "[model]\npolyline_spacing_m = 1e-9\n",
            "model.polyline_spacing_m",
            "[0.1, 100]",
        ),
        (
            "[model]\nmap_radius_m = inf\n",
            "model.map_radius_m",
            "<= 1000",
        ),
        (
            "[model]\nmap_lookahead_s = -1.0\n",
            "model.map_lookahead_s",
            "[0, 10]",
        ),
        (
            "[model]\nmap_lookahead_s = nan\n",
            "model.map_lookahead_s",
            "got NaN",
        ),
        (
            "[model]\ndiscount_beta = -1.0\n",
            "model.discount_beta",
            "[0, 1000]",
        ),
        (
            "[train]\nepochs = 0\n",
            "train.epochs",
            "must be 1 to 100000",
        ),
        (
            "[train]\nbatch_size = 1000000\n",
            "train.batch_size",
            "must be 1 to 1024",
        ),
        ("[train]\nwta_m = nan\n", "train.wta_m", "got NaN"),
        (
            "[train]\ngrad_clip_norm = inf\n",
            "train.grad_clip_norm",
            "finite",
        ),
        (
            "[train]\naugment_translation_m = 1e9\n",
            "train.augment_translation_m",
            "[0, 1000]",
        ),
        (
            "[train.oversample]\ns_curve = 1000000\n",
            "train.oversample",
            "1 to 100",
        ),
    ];
    for (i, (text, field, rule)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let msg = DfRnnConfig::load(&path).unwrap_err().to_string();
        assert!(
            msg.contains(&format!("bad{i}.toml"))
                && msg.contains(&format!("`{field}`"))
                && msg.contains(rule),
            "{text}: {msg}"
        );
    }
    // Every config the repository ships still loads.
    for entry in std::fs::read_dir(root().join("models")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            DfRnnConfig::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}

/// The shipped checkpoint with `edit` applied to its header config (as JSON)
/// and the checksum recomputed, written to `dir/name`.
fn tampered(dir: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let mut ckpt = Checkpoint::load(&shipped()).unwrap();
    let mut config = serde_json::to_value(&ckpt.header.config).unwrap();
    edit(&mut config);
    ckpt.header.config = serde_json::from_value(config).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, ckpt.to_bytes()).unwrap();
    path
}

#[test]
fn a_checkpoint_whose_config_was_edited_and_resealed_is_a_load_error() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, serde_json::Value, &str); 7] = [
        // Was an index out of range in features.rs.
        ("model", "polyline_points", 0.into(), "must be 2 to 100"),
        // Were loads that forecast 30-61 m off with exit 0.
        ("model", "position_scale_m", 0.0.into(), "[0.01, 10000]"),
        ("model", "dt", (-0.1).into(), "[0.001, 10]"),
        ("model", "max_agents", 0.into(), "must be 1 to 1024"),
        ("model", "hidden", 1_048_576.into(), "must be 1 to 2048"),
        ("model", "social_heads", 0.into(), "must be 1 to 64"),
        ("train", "batch_size", 0.into(), "must be 1 to 1024"),
    ];
    for (table, field, value, rule) in cases {
        let name = format!("{field}.dfrnn");
        let path = tampered(dir.path(), &name, |c| c[table][field] = value.clone());
        let err = Checkpoint::load(&path).unwrap_err();
        assert!(
            matches!(err, CheckpointError::Config { .. }),
            "{field}: {err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains(&name)
                && msg.contains(&format!("`{table}.{field}`"))
                && msg.contains(rule),
            "{field}: {msg}"
        );
        let msg = DfRnn::from_checkpoint(&path).err().unwrap().to_string();
        assert!(
            msg.contains(&format!("`{table}.{field}`")),
            "{field}: {msg}"
        );
    }
    // A config that passes the rules but does not describe the weights
    // (wider layers) is an error too, not a panic.
    let path = tampered(dir.path(), "wider.dfrnn", |c| {
        c["model"]["hidden"] = 128.into()
    });
    let ckpt = Checkpoint::load(&path).unwrap();
    let err = ckpt.model(&Device::flex(), &path).err().unwrap();
    assert!(matches!(err, CheckpointError::Weights { .. }), "{err:?}");
    assert!(DfRnn::from_checkpoint(&path).is_err());
    // The shipped checkpoint itself passes.
    DfRnn::from_checkpoint(&shipped()).unwrap();
}

#[test]
fn a_diverging_training_stops_with_an_error_and_saves_nothing() {
    let mut cfg = tiny_config();
    cfg.train.lr = 1e30;
    cfg.train.batch_size = 2;
    let scenes: Vec<_> = (0..6).map(|k| scene(400 + k, 3)).collect();
    let dir = tempfile::tempdir().unwrap();
    let err = train(&cfg, &scenes, &scenes, &options(dir.path(), 3), &mut Silent)
        .unwrap_err()
        .to_string();
    eprintln!("{err}");
    assert!(
        err.contains("diverged in epoch 1") && err.contains("train.lr"),
        "{err}"
    );
    assert!(
        !dir.path().join(LAST_CHECKPOINT).exists()
            && !dir.path().join("epoch_001.dfrnn").exists()
            && !dir.path().join("metrics.jsonl").exists(),
        "a diverged epoch left files behind"
    );
    // One batch per epoch: the step's own loss is finite, what it did to
    // the weights shows in the validation.
    cfg.train.batch_size = 8;
    let dir = tempfile::tempdir().unwrap();
    let err = train(&cfg, &scenes, &scenes, &options(dir.path(), 3), &mut Silent)
        .unwrap_err()
        .to_string();
    eprintln!("{err}");
    assert!(err.contains("diverged in epoch 1"), "{err}");
    assert!(!dir.path().join(LAST_CHECKPOINT).exists());
}

#[test]
fn zero_epochs_and_a_resume_past_the_end_are_errors() {
    let cfg = tiny_config();
    let scenes: Vec<_> = (0..2).map(|k| scene(500 + k, 3)).collect();
    let dir = tempfile::tempdir().unwrap();
    let err = train(&cfg, &scenes, &[], &options(dir.path(), 0), &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("--epochs 0") && err.contains("must be 1 to"),
        "{err}"
    );
    assert!(!dir.path().join(LAST_CHECKPOINT).exists());

    train(&cfg, &scenes, &[], &options(dir.path(), 1), &mut Silent).unwrap();
    let again = TrainOptions {
        resume: true,
        ..options(dir.path(), 1)
    };
    let err = train(&cfg, &scenes, &[], &again, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("already completed epoch 1 of 1") && err.contains("--epochs"),
        "{err}"
    );
}

#[test]
fn a_validation_that_scores_nothing_has_no_metrics_not_perfect_ones() {
    let cfg = tiny_config();
    let scenes: Vec<_> = (0..2).map(|k| scene(600 + k, 3)).collect();
    let mut inputs = prepare(&scenes, &cfg).unwrap();
    for s in &mut inputs {
        for f in &mut s.future {
            f.iter_mut().for_each(|z| *z = None);
        }
    }
    let device = Device::flex();
    let model = init_model(&cfg.model, &device, 1);
    let v = validate(&model, &inputs, &cfg, &device);
    assert_eq!(v.forecasts, 0);
    for (name, x) in [
        ("minADE6", v.min_ade_k6),
        ("minFDE6", v.min_fde_k6),
        ("MR6", v.miss_rate_k6),
        ("minADE1", v.min_ade_k1),
        ("minFDE1", v.min_fde_k1),
        ("MR1", v.miss_rate_k1),
    ] {
        assert!(x.is_nan(), "{name} is {x} with 0 forecasts");
    }
    // With something to score, the metrics are numbers.
    let inputs = prepare(&scenes, &cfg).unwrap();
    let v = validate(&model, &inputs, &cfg, &device);
    assert!(v.forecasts > 0 && v.min_ade_k6.is_finite(), "{v:?}");
}

#[test]
fn a_setting_the_checkpoint_cannot_serve_is_refused_before_any_forecast() {
    use trafficloop_core::{ForecastSetting, Forecaster, SettingField};
    let model = DfRnn::from_checkpoint(&shipped()).unwrap();
    let cfg = model.model().cfg.clone();
    let fits = ForecastSetting {
        dt: cfg.dt,
        obs_steps: cfg.obs_steps,
        horizon: cfg.fut_steps,
        modes: 6,
    };
    model.check_setting(&fits).unwrap();
    // A longer history than the model reads is fine (it reads the last steps).
    model
        .check_setting(&ForecastSetting {
            obs_steps: cfg.obs_steps + 30,
            horizon: 1,
            ..fits
        })
        .unwrap();
    let refused = |s: ForecastSetting| model.check_setting(&s).unwrap_err();
    let e = refused(ForecastSetting {
        obs_steps: 2,
        ..fits
    });
    assert_eq!(e.field, SettingField::ObsSteps);
    assert!(
        e.message
            .contains(&format!("reads {} observed steps", cfg.obs_steps)),
        "{e}"
    );
    let e = refused(ForecastSetting {
        horizon: cfg.fut_steps + 1,
        ..fits
    });
    assert_eq!(e.field, SettingField::Horizon);
    let e = refused(ForecastSetting {
        dt: cfg.dt / 2.0,
        ..fits
    });
    assert_eq!(e.field, SettingField::Dt);
    assert!(e.message.contains("model.dt"), "{e}");
}
