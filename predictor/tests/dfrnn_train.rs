//! DF-RNN training, checkpoints and the Forecaster: a tiny model overfits a
//! handful of scenes, checkpoints round-trip exactly and reject corruption
//! and mismatches, and the same seed gives the same weights.

mod dfrnn_support;

use burn::tensor::Device;
use dfrnn_support::{scene, tiny_config, train_options as options};
use trafficloop_core::{AgentId, ForecastError, ForecastRequest, Forecaster};
use trafficloop_predictor::dfrnn::DfRnn;
use trafficloop_predictor::dfrnn::checkpoint::{Checkpoint, CheckpointError};
use trafficloop_predictor::dfrnn::train::{LAST_CHECKPOINT, Silent, init_model, prepare, train};

#[test]
fn a_tiny_model_overfits_a_handful_of_scenes() {
    let mut cfg = tiny_config();
    cfg.train.augment = false;
    cfg.train.lr = 5e-3;
    cfg.train.lr_min = 5e-4;
    let scenes: Vec<_> = (0..4).map(|k| scene(100 + k, 3)).collect();
    let dir = tempfile::tempdir().unwrap();
    let reports = train(
        &cfg,
        &scenes,
        &scenes,
        &options(dir.path(), 250, 1),
        &mut Silent,
    )
    .unwrap();
    let first = &reports[0];
    let last = reports.last().unwrap();
    let (v0, v1) = (first.val.unwrap(), last.val.unwrap());
    eprintln!(
        "nll {} -> {}, minFDE6 {} -> {}, minADE6 {}",
        v0.nll, v1.nll, v0.min_fde_k6, v1.min_fde_k6, v1.min_ade_k6
    );
    assert!(
        v1.nll < v0.nll - 5.0,
        "validation NLL fell only from {} to {}",
        v0.nll,
        v1.nll
    );
    // 250 epochs on 4 scenes take ~15 s in the test profile and bring
    // minFDE(K=6) from ~26 m to ~1.4 m (measured); below the 2 m miss
    // threshold and a tenth of the start is what this test guarantees.
    assert!(
        v1.min_fde_k6 < 2.0,
        "minFDE(K=6) after overfitting is {} m",
        v1.min_fde_k6
    );
    assert!(
        v1.min_fde_k6 < 0.1 * v0.min_fde_k6,
        "minFDE fell only from {} to {}",
        v0.min_fde_k6,
        v1.min_fde_k6
    );
    assert_eq!(v1.forecasts, 12);
    assert!(
        dir.path().join("epoch_250.dfrnn").exists() && dir.path().join("metrics.jsonl").exists()
    );
}

#[test]
fn checkpoints_round_trip_and_reject_corruption_and_mismatch() {
    let cfg = tiny_config();
    let scenes: Vec<_> = (0..3).map(|k| scene(200 + k, 4)).collect();
    let dir = tempfile::tempdir().unwrap();
    train(&cfg, &scenes, &[], &options(dir.path(), 1, 5), &mut Silent).unwrap();
    let path = dir.path().join(LAST_CHECKPOINT);
    let ckpt = Checkpoint::load(&path).unwrap();
    assert_eq!(ckpt.header.config, cfg);
    assert_eq!(ckpt.header.epoch, 1);

    let test_scene = scene(300, 5).without_future();
    let targets: Vec<AgentId> = (0..5).map(AgentId).collect();
    let request = ForecastRequest {
        scene: &test_scene,
        targets: &targets,
        horizon: 30,
        modes: 3,
    };
    let device = Device::flex();
    let mut in_memory = DfRnn::new(ckpt.model(&device, &path).unwrap(), &device);
    let mut loaded = DfRnn::from_checkpoint(&path).unwrap();
    let a = in_memory.forecast(&request).unwrap();
    let b = loaded.forecast(&request).unwrap();
    assert_eq!(a, b, "a loaded checkpoint forecasts differently");
    // Saving the loaded model again and loading that gives the same forecasts.
    let again = Checkpoint::new(loaded.model(), ckpt.header.clone(), Vec::new()).unwrap();
    let path2 = dir.path().join("again.dfrnn");
    again.save(&path2).unwrap();
    assert_eq!(
        DfRnn::from_checkpoint(&path2)
            .unwrap()
            .forecast(&request)
            .unwrap(),
        a
    );

    // Forecast shape and probabilities; pruning to fewer modes renormalises.
    assert_eq!(a.len(), 5);
    for f in &a {
        assert_eq!((f.num_modes(), f.horizon()), (3, 30));
        assert!((f.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-6);
        assert!(f.probabilities.windows(2).all(|w| w[0] >= w[1]));
    }
    let two = loaded
        .forecast(&ForecastRequest {
            modes: 2,
            horizon: 12,
            ..request
        })
        .unwrap();
    assert_eq!((two[0].num_modes(), two[0].horizon()), (2, 12));
    assert_eq!(two[0].modes[0][..12], a[0].modes[0][..12]);
    assert!((two[0].probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-6);

    // A flipped byte is caught by the checksum.
    let mut bytes = std::fs::read(&path).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x5a;
    let bad = dir.path().join("bad.dfrnn");
    std::fs::write(&bad, &bytes).unwrap();
    let err = DfRnn::from_checkpoint(&bad).unwrap_err();
    assert!(matches!(err, CheckpointError::Corrupt { .. }), "{err}");
    assert!(
        err.to_string().contains("bad.dfrnn") && err.to_string().contains("checksum"),
        "{err}"
    );
    // Truncation and foreign files too.
    std::fs::write(&bad, &bytes[..100]).unwrap();
    assert!(matches!(
        Checkpoint::load(&bad),
        Err(CheckpointError::Corrupt { .. })
    ));
    std::fs::write(&bad, b"not a checkpoint at all").unwrap();
    assert!(matches!(
        Checkpoint::load(&bad),
        Err(CheckpointError::Corrupt { .. })
    ));

    // Resuming with another architecture names the field.
    let mut other = cfg.clone();
    other.model.hidden = 32;
    let err = ckpt.check_matches(&other.model, &path).unwrap_err();
    assert!(err.to_string().contains("model.hidden"), "{err}");
    let mut opts = options(dir.path(), 2, 5);
    opts.resume = true;
    assert!(train(&other, &scenes, &[], &opts, &mut Silent).is_err());
    // Resuming with the same config continues at epoch 2.
    let reports = train(&cfg, &scenes, &[], &opts, &mut Silent).unwrap();
    assert_eq!(reports.len(), 1);
    assert_eq!(reports[0].epoch, 2);
}

#[test]
fn the_same_seed_gives_the_same_weights_and_another_seed_does_not() {
    let cfg = tiny_config();
    let device = Device::flex();
    let s = scene(400, 4).without_future();
    let targets = [AgentId(0), AgentId(2)];
    let run = |seed| {
        DfRnn::new(init_model(&cfg.model, &device, seed), &device)
            .predict(&s, &targets, 30, 3)
            .unwrap()
    };
    assert_eq!(run(11), run(11));
    assert_ne!(run(11), run(12));
}

#[test]
fn the_same_seed_writes_the_same_checkpoint_bytes_on_any_thread_count() {
    // Parameter ids included (burn draws those at random; init_model
    // numbers them) and the optimizer state (burn writes its tensors in
    // hash-map order; the checkpoint sorts them). Micro-batches of one
    // scene, so each step's three micro-batches run in parallel and their
    // gradients are summed; the batches are prepared on their own thread.
    let mut cfg = tiny_config();
    cfg.train.micro_batch = 1;
    let scenes: Vec<_> = (0..7).map(|k| scene(600 + k, 2 + k as usize % 3)).collect();
    let run = |seed, threads| {
        let dir = tempfile::tempdir().unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            train(
                &cfg,
                &scenes,
                &[],
                &options(dir.path(), 2, seed),
                &mut Silent,
            )
        })
        .unwrap();
        std::fs::read(dir.path().join(LAST_CHECKPOINT)).unwrap()
    };
    let a = run(3, 1);
    assert!(
        a == run(3, 1),
        "two runs of seed 3 wrote different checkpoint bytes"
    );
    for threads in [2, 3] {
        assert!(
            a == run(3, threads),
            "seed 3 on {threads} threads wrote other checkpoint bytes than on one"
        );
    }
    assert!(run(4, 2) != a, "another seed wrote the same checkpoint");
}

#[test]
fn bad_requests_are_clear_errors() {
    let cfg = tiny_config();
    let device = Device::flex();
    let model = DfRnn::new(init_model(&cfg.model, &device, 1), &device);
    let s = scene(500, 3);
    let err = model.predict(&s, &[AgentId(99)], 30, 3).unwrap_err();
    assert!(err.to_string().contains("99"), "{err}");
    let mut short = s.clone();
    short.obs_steps = 10;
    let err = model.predict(&short, &[AgentId(0)], 30, 3).unwrap_err();
    assert!(err.to_string().contains("obs_steps"), "{err}");
    assert!(model.predict(&s, &[AgentId(0)], 30, 0).is_err());
    // Past the horizon it was trained for: refused, naming both and the fix.
    let trained = cfg.model.fut_steps;
    assert_eq!(model.trained_horizon(), trained);
    let err = model
        .predict(&s, &[AgentId(0)], trained + 1, 3)
        .unwrap_err();
    assert!(matches!(err, ForecastError::BadInput(_)), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains(&format!("trained to forecast {trained} future steps"))
            && msg.contains(&format!("not the {} steps", trained + 1))
            && msg.contains(&format!("--horizon {trained}")),
        "{msg}"
    );
    assert!(model.predict(&s, &[AgentId(0)], trained, 3).is_ok());
}

#[test]
fn the_shipped_config_file_equals_the_defaults_and_typos_are_errors() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/dfrnn.toml");
    let cfg = trafficloop_predictor::dfrnn::DfRnnConfig::load(&path).unwrap();
    assert_eq!(cfg, trafficloop_predictor::dfrnn::DfRnnConfig::default());
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[model]\nhiden = 64\n").unwrap();
    let err = trafficloop_predictor::dfrnn::DfRnnConfig::load(&bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.toml") && err.contains("hiden"), "{err}");
    std::fs::write(&bad, "[model]\nhidden = 100\n").unwrap();
    let err = trafficloop_predictor::dfrnn::DfRnnConfig::load(&bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("model.hidden"), "{err}");
    std::fs::write(&bad, "[train]\nwta_alpha_start = 1.5\n").unwrap();
    let err = trafficloop_predictor::dfrnn::DfRnnConfig::load(&bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("train.wta_alpha_start"), "{err}");
}

#[test]
fn every_shipped_config_loads_and_the_checkpoint_holds_its_last_stages_config() {
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut loaded = 0;
    for entry in std::fs::read_dir(&models).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            // load() validates, so a shipped config out of range fails here too.
            trafficloop_predictor::dfrnn::DfRnnConfig::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            loaded += 1;
        }
    }
    assert!(loaded >= 5, "{loaded} configs");
    // models/README.md's recipe ends with dfrnn-h64r-a4p32-moving2.toml's
    // training, then `trafficloop reconfigure` turns the lane completion on,
    // projects modes that leave the road from up to 10 m and turns the mode
    // ranking on, with its weight for standing agents at 100, and completes
    // 4 modes with speeding-up and slowing-down branches, stops before the
    // junction, branches at the road's speed and lane changes for a
    // driver drifting over.
    let mut last = trafficloop_predictor::dfrnn::DfRnnConfig::load(
        &models.join("dfrnn-h64r-a4p32-moving2.toml"),
    )
    .unwrap();
    last.model.lane_completion.enabled = true;
    last.model.lane_projection.offroad_offset_m = 10.0;
    last.model.mode_ranking.enabled = true;
    last.model.mode_ranking.standing_weight = 100.0;
    last.model.lane_completion.modes = 4;
    last.model.lane_completion.max_acceleration_mps2 = 2.0;
    last.model.lane_completion.max_deceleration_mps2 = 6.0;
    last.model.lane_completion.stop_deceleration_mps2 = 6.0;
    last.model.lane_completion.road_speed_mps2 = 2.0;
    last.model.lane_completion.lane_change_s = 3.0;
    last.model.lane_completion.lane_change_drift_mps = 0.2;
    assert_eq!(last.model.lane_projection.max_offset_m, 3.0);
    let ckpt = Checkpoint::load(&models.join("dfrnn-h64r.dfrnn")).unwrap();
    assert_eq!(ckpt.header.config, last);
    assert_eq!((last.model.max_agents, last.model.max_polylines), (4, 32));
}

#[test]
fn loss_radius_keeps_the_supervision_of_agents_near_the_anchor_only() {
    let s = scene(1, 5);
    let mut cfg = tiny_config();
    let all = prepare(std::slice::from_ref(&s), &cfg).unwrap().remove(0);
    cfg.train.loss_radius_m = 30.0;
    let near = prepare(std::slice::from_ref(&s), &cfg).unwrap().remove(0);
    let present = s.obs_steps - 1;
    let at = |id: AgentId| s.track(id).unwrap().states[present].position;
    let anchor = at(s.focal);
    let (mut kept, mut dropped) = (0, 0);
    for (k, id) in near.agents.iter().enumerate() {
        let supervised = near.future[k].iter().any(Option::is_some);
        assert!(all.future[k].iter().all(Option::is_some), "agent {id:?}");
        if (at(*id) - anchor).norm() <= 30.0 {
            assert!(supervised, "agent {id:?} is within 30 m");
            assert_eq!(near.future[k], all.future[k]);
            kept += 1;
        } else {
            assert!(!supervised, "agent {id:?} is beyond 30 m");
            dropped += 1;
        }
    }
    assert!(kept >= 2 && dropped >= 1, "kept {kept}, dropped {dropped}");
    assert_eq!(near.history, all.history, "inputs do not change");
    cfg.train.loss_radius_m = -1.0;
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("train.loss_radius_m"), "{err}");
}

#[test]
fn init_fine_tunes_from_a_checkpoints_weights_with_a_new_schedule() {
    let mut cfg = tiny_config();
    cfg.train.augment = false;
    cfg.train.lr = 5e-3;
    cfg.train.lr_min = 5e-4;
    let scenes: Vec<_> = (0..4).map(|k| scene(600 + k, 3)).collect();
    let base = tempfile::tempdir().unwrap();
    let trained = train(
        &cfg,
        &scenes,
        &scenes,
        &options(base.path(), 30, 1),
        &mut Silent,
    )
    .unwrap();
    let trained_nll = trained.last().unwrap().val.unwrap().nll;

    // With a vanishing learning rate one epoch leaves the weights where
    // the checkpoint had them; a fresh start is far worse.
    let mut tune = cfg.clone();
    tune.train.lr = 1e-9;
    tune.train.lr_min = 1e-9;
    let fresh_dir = tempfile::tempdir().unwrap();
    let fresh = train(
        &tune,
        &scenes,
        &scenes,
        &options(fresh_dir.path(), 1, 1),
        &mut Silent,
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut opts = options(dir.path(), 1, 1);
    opts.init = Some(base.path().join(LAST_CHECKPOINT));
    let tuned = train(&tune, &scenes, &scenes, &opts, &mut Silent).unwrap();
    assert_eq!((tuned[0].epoch, tuned[0].steps), (1, 1), "a new schedule");
    let (tuned_nll, fresh_nll) = (tuned[0].val.unwrap().nll, fresh[0].val.unwrap().nll);
    assert!(
        (tuned_nll - trained_nll).abs() < 1e-3 && fresh_nll > trained_nll + 5.0,
        "trained {trained_nll}, fine-tuned {tuned_nll}, fresh {fresh_nll}"
    );

    // Input settings may change: the fine-tuned checkpoint carries the new ones.
    let mut wider = tune.clone();
    wider.model.discount_lambda_m = 20.0;
    wider.model.max_polylines = 32;
    let wide_dir = tempfile::tempdir().unwrap();
    let mut wide_opts = options(wide_dir.path(), 1, 1);
    wide_opts.init = opts.init.clone();
    train(&wider, &scenes, &[], &wide_opts, &mut Silent).unwrap();
    let written = Checkpoint::load(&wide_dir.path().join(LAST_CHECKPOINT)).unwrap();
    assert_eq!(written.header.config.model, wider.model);

    // Another architecture, or --init with --resume, is an error.
    let mut other = tune.clone();
    other.model.hidden = 32;
    let err = train(&other, &scenes, &[], &opts, &mut Silent).unwrap_err();
    assert!(err.to_string().contains("model.hidden"), "{err}");
    opts.resume = true;
    let err = train(&tune, &scenes, &[], &opts, &mut Silent).unwrap_err();
    assert!(err.to_string().contains("--resume"), "{err}");
}
