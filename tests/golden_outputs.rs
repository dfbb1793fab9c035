//! The outputs of three suites, pinned by hash, so that restructuring the
//! code cannot change behaviour unnoticed.
//!
//! A hash may change only with a commit that says which intended change
//! moved it. To print the current hashes: `GOLDEN_PRINT=1 cargo test --test
//! golden_outputs -- --nocapture`. On an AVX-512 machine the AVX2 hashes
//! come from the same test under an emulated AVX2 CPU:
//! `GOLDEN_EMULATOR="qemu-x86_64 -cpu Haswell-v4"` runs the binary through
//! that command and checks the AVX2 hashes, and `GOLDEN_BIN` names the
//! binary to run instead of the test build's (a release build: the same
//! bits, fifty times faster under the emulator; `scripts/golden-avx2`).

mod common;

use common::{BIN, ok, root, without_timing};
use sha2::{Digest, Sha256};
use std::path::Path;

/// The files whose bytes are pinned, in the order of [`Golden::hashes`].
const FILES: [&str; 4] = [
    "summary.json",
    "forecasts.parquet",
    "tracks.parquet",
    "recording.rrd",
];

/// One suite run and the hashes its outputs must have.
struct Golden {
    suite: &'static str,
    predictors: &'static str,
    /// On a CPU with AVX-512, where they differ from `hashes`: DF-RNN's
    /// products run `gemm`'s AVX-512 kernels there, which round in
    /// another order (README, DF-RNN speed), so its forecasts move in the
    /// last bits. `None` for suites without DF-RNN.
    avx512: Option<[&'static str; 4]>,
    hashes: [&'static str; 4],
}

fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The hash of `file` in `out`; summary.json without its timing fields.
fn hash_of(out: &Path, file: &str) -> String {
    let bytes = std::fs::read(out.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    if file == "summary.json" {
        let v: serde_json::Value = serde_json::from_slice(&bytes).expect("summary.json is JSON");
        return sha256(
            serde_json::to_string(&without_timing(v))
                .unwrap()
                .as_bytes(),
        );
    }
    sha256(&bytes)
}

/// The emulator command the binary runs under (`GOLDEN_EMULATOR`), if any.
fn emulator() -> Option<Vec<String>> {
    let cmd = std::env::var("GOLDEN_EMULATOR").ok()?;
    let words: Vec<String> = cmd.split_whitespace().map(String::from).collect();
    (!words.is_empty()).then_some(words)
}

/// Runs the binary (`GOLDEN_BIN`, else the test build's), under the
/// emulator when there is one.
fn trafficloop(args: &[&str]) -> std::process::Output {
    let bin = std::env::var("GOLDEN_BIN").unwrap_or_else(|_| BIN.to_string());
    let mut cmd = match emulator() {
        Some(words) => {
            let mut c = std::process::Command::new(&words[0]);
            c.args(&words[1..]).arg(bin);
            c
        }
        None => std::process::Command::new(bin),
    };
    cmd.args(args)
        .output()
        .expect("the trafficloop binary runs")
}

/// Whether `gemm` runs its AVX-512 kernels where the binary runs (never
/// under the emulator, an AVX2 CPU).
fn has_avx512() -> bool {
    if emulator().is_some() {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn check(g: &Golden) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(g.suite);
    let suite = root().join(format!("scenarios/suites/{}.toml", g.suite));
    let o = trafficloop(&[
        "run",
        suite.to_str().unwrap(),
        "-p",
        g.predictors,
        "--rrd",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o, g.suite);
    let got: Vec<String> = FILES.iter().map(|f| hash_of(&out, f)).collect();
    if std::env::var_os("GOLDEN_PRINT").is_some() {
        println!(
            "{} -p {} (AVX-512: {}): {got:#?}",
            g.suite,
            g.predictors,
            has_avx512()
        );
    }
    let want = match g.avx512 {
        Some(h) if has_avx512() => h,
        _ => g.hashes,
    };
    for ((file, want), got) in FILES.iter().zip(want).zip(&got) {
        assert_eq!(
            got, want,
            "{} -p {}: {file} changed; if a change meant it, update the hash in this file and say why in the commit",
            g.suite, g.predictors
        );
    }
}

#[test]
fn smoke_suite_outputs_are_unchanged() {
    check(&Golden {
        suite: "smoke",
        predictors: "dfrnn,lane-follow,cv",
        avx512: Some([
            "76f558232e3eda3ffc5334ac8d0afae5986c710e1f3d471fbf23349ec08e13b9",
            "7f795bad093388be2bf7aa2fc55cbb473ed4794c741814eebf75cdad51788727",
            "87d8c7c035e42f326c9f107babebba5db26a290ec1359aeee7e41a00f951590d",
            "6967cbd1a4895d50ca488a06d7d61ec285a44b571c8f53507f44c03e8505abc7",
        ]),
        hashes: [
            "9edc75b88fed03c975f2c438d722b68ebd342e95183c009b74b0f61b06560e97",
            "2dfab40ef9b2563945e9740e47092d0bccbba913330d3a8c9680b8ebdc17ced0",
            "87d8c7c035e42f326c9f107babebba5db26a290ec1359aeee7e41a00f951590d",
            "2224bf509a886e2a37248a358b619f4f7049541c7eb28980f2ebc436fb84b5ca",
        ],
    });
}

#[test]
fn closed_loop_suite_outputs_are_unchanged() {
    check(&Golden {
        suite: "closed-loop",
        predictors: "oracle,lane-follow,cv",
        avx512: None,
        hashes: [
            "06b72ea8551b7cf9332bf7b59a933e0af5363277626d78c922fa41baf37560b0",
            "12495cdf1471a38b3414f16201a89b29299b449e25d99772123a9e36396fa664",
            "050a55c9f2fdf40adce09aed1555ff08c4945477184361976ee93fc8dad232ce",
            "ccae605b1b48152304d69ea1626a62a026495461e6873a9362e1efe0a1908cd9",
        ],
    });
}

#[test]
fn mixed_suite_outputs_are_unchanged() {
    check(&Golden {
        suite: "mixed",
        predictors: "oracle,lane-follow,cv",
        avx512: None,
        hashes: [
            "978d833cdc71be77b446bb62ad21671bd5e770702f7da246a43b0b4ed225635f",
            "786195d84653ecca7988782ee9c7cb133bea8b88d25150b0d864dcaa2092fce8",
            "56ae5ef05b5500b05c62dd48374f6901d927beb337a199ec15fff3d40b4fc8c7",
            "14c7f6dc67419967df5145046dbbfbd8aed477dd7ec47d851fa171a7b59fb99b",
        ],
    });
}
