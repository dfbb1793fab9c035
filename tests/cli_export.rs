//! `trafficloop export-weights` through the real binary: the safetensors
//! file it writes holds every parameter of the shipped DF-RNN checkpoint
//! under its module path, with its shape and values, and the model config
//! in its metadata; a missing checkpoint is an error naming the file.

use std::path::{Path, PathBuf};
use std::process::Command;
use trafficloop_predictor::dfrnn::export::parameters;
use trafficloop_predictor::dfrnn::{Checkpoint, Device, ModelConfig};

const BIN: &str = env!("CARGO_BIN_EXE_trafficloop");

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/dfrnn-h64r.dfrnn")
}

#[test]
fn export_writes_every_parameter_and_the_config() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.safetensors");
    let o = Command::new(BIN)
        .args(["export-weights", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&out).unwrap();
    // The same checkpoint exports to the same bytes.
    let again = dir.path().join("again.safetensors");
    let o = Command::new(BIN)
        .args(["export-weights", "--out", again.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read(&again).unwrap() == bytes,
        "two exports differ"
    );

    // The header, read by hand: 8-byte little-endian length, then JSON.
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    let header = header.as_object().unwrap();

    let ckpt = Checkpoint::load(&shipped()).unwrap();
    let model = ckpt.model(&Device::flex(), &shipped()).unwrap();
    let params = parameters(&model);
    assert!(params.len() > 20, "{} parameters", params.len());
    assert_eq!(
        header.len(),
        params.len() + 1,
        "one entry per parameter plus __metadata__"
    );
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    assert_eq!(st.len(), params.len());
    for p in &params {
        let info = &header[&p.name];
        assert_eq!(info["dtype"], "F32", "{}", p.name);
        let shape: Vec<usize> = serde_json::from_value(info["shape"].clone()).unwrap();
        assert_eq!(shape, p.shape, "{}", p.name);
        let view = st.tensor(&p.name).unwrap();
        let values: Vec<f32> = view
            .data()
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(values, p.values, "{}", p.name);
    }
    // Module paths, burn's layouts.
    let shape = |name: &str| -> Vec<usize> {
        serde_json::from_value(header[name]["shape"].clone())
            .unwrap_or_else(|_| panic!("no tensor {name}"))
    };
    let cfg = &model.cfg;
    assert_eq!(
        shape("encoder.conv1.weight"),
        [cfg.enc_conv_channels, 8, cfg.conv_kernel]
    );
    assert_eq!(
        shape("decoder.trc.h_proj.weight"),
        [cfg.hidden, 5 * cfg.hidden]
    );
    assert_eq!(shape("decoder.head.fc3.bias"), [7 * cfg.modes]);
    let total: usize = params
        .iter()
        .map(|p| p.shape.iter().product::<usize>())
        .sum();
    let stored: usize = st.tensors().iter().map(|(_, v)| v.data().len() / 4).sum();
    assert_eq!(total, stored);

    let meta = header["__metadata__"].as_object().unwrap();
    assert_eq!(meta["trafficloop.format"], "trafficloop-dfrnn-weights");
    let config: ModelConfig =
        serde_json::from_str(meta["trafficloop.config"].as_str().unwrap()).unwrap();
    assert_eq!(&config, cfg);
    assert_eq!(config, ckpt.header.config.model);
    let features: serde_json::Value =
        serde_json::from_str(meta["trafficloop.features"].as_str().unwrap()).unwrap();
    assert_eq!(features["group_radius_m"], 15.0);
    assert_eq!(features["agent_features"], 8);
}

#[test]
fn a_missing_checkpoint_names_the_file_and_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.dfrnn");
    let out = dir.path().join("w.safetensors");
    let o = Command::new(BIN)
        .args([
            "export-weights",
            "--checkpoint",
            missing.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("nope.dfrnn") && err.contains("--checkpoint"),
        "{err}"
    );
    assert!(!out.exists());
    let o = Command::new(BIN)
        .args([
            "export-weights",
            "--out",
            dir.path()
                .join("no/such/dir/w.safetensors")
                .to_str()
                .unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no/such/dir") && err.contains("--out"),
        "{err}"
    );
}
