//! Scenario oversampling (`train.oversample`): which scenes an epoch visits
//! and how often, the errors for a factor of 0 and for a scenario with no
//! training scene, and that an oversampled epoch takes the extra steps.

mod dfrnn_support;

use burn::tensor::Device;
use dfrnn_support::{scene, tiny_config};
use std::collections::BTreeMap;
use trafficloop_core::Scene;
use trafficloop_predictor::dfrnn::DfRnnConfig;
use trafficloop_predictor::dfrnn::data::oversample::epoch_pool;
use trafficloop_predictor::dfrnn::train::{Silent, TrainOptions, train};

/// Scenes of the named scenarios, ids as `trafficloop generate` writes them.
fn scenes_of(scenarios: &[&str]) -> Vec<Scene> {
    scenarios
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let mut s = scene(900 + k as u64, 3);
            s.id = format!("{name}__seed{k}_w{k}");
            s
        })
        .collect()
}

fn factors(pairs: &[(&str, usize)]) -> BTreeMap<String, usize> {
    pairs.iter().map(|&(n, f)| (n.to_owned(), f)).collect()
}

#[test]
fn each_named_scenarios_scenes_enter_the_epoch_factor_times_the_rest_once() {
    let scenes = scenes_of(&["road", "s_curve", "roundabout", "s_curve", "road"]);
    assert_eq!(
        epoch_pool(&scenes, &BTreeMap::new()).unwrap(),
        vec![0, 1, 2, 3, 4]
    );
    assert_eq!(
        epoch_pool(&scenes, &factors(&[("s_curve", 3), ("roundabout", 2)])).unwrap(),
        vec![0, 1, 1, 1, 2, 2, 3, 3, 3, 4]
    );
    // A factor of 1 is the plain epoch; names match whole scenario names.
    assert_eq!(
        epoch_pool(&scenes, &factors(&[("road", 1)])).unwrap(),
        vec![0, 1, 2, 3, 4]
    );
    let err = epoch_pool(&scenes, &factors(&[("s-curve", 3)])).unwrap_err();
    assert!(
        err.contains("train.oversample")
            && err.contains("\"s-curve\"")
            && err.contains("road, roundabout, s_curve"),
        "{err}"
    );
}

#[test]
fn a_factor_of_zero_is_a_config_error_that_names_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("over.toml");
    std::fs::write(&path, "[train.oversample]\ns_curve = 3\nroundabout = 0\n").unwrap();
    let err = DfRnnConfig::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("train.oversample") && err.contains("roundabout") && err.contains("over.toml"),
        "{err}"
    );
    std::fs::write(&path, "[train.oversample]\ns_curve = 3\n").unwrap();
    let cfg = DfRnnConfig::load(&path).unwrap();
    assert_eq!(cfg.train.oversample, factors(&[("s_curve", 3)]));
}

#[test]
fn an_oversampled_epoch_takes_the_extra_steps_and_a_typo_stops_training() {
    let scenes = scenes_of(&["road", "s_curve", "road", "road"]);
    let mut cfg = tiny_config();
    cfg.train.batch_size = 2;
    let run = |cfg: &DfRnnConfig| {
        let dir = tempfile::tempdir().unwrap();
        let opts = TrainOptions {
            seed: 3,
            epochs: Some(1),
            out_dir: dir.path().to_path_buf(),
            resume: false,
            init: None,
            device: Device::flex(),
        };
        train(cfg, &scenes, &[], &opts, &mut Silent).map(|r| r[0].steps)
    };
    assert_eq!(run(&cfg).unwrap(), 2, "4 scenes in batches of 2");
    cfg.train.oversample = factors(&[("s_curve", 5)]);
    assert_eq!(run(&cfg).unwrap(), 4, "8 scene visits in batches of 2");
    cfg.train.oversample = factors(&[("scurve", 5)]);
    let err = run(&cfg).unwrap_err().to_string();
    assert!(err.contains("scurve"), "{err}");
}
