//! The outputs of three suites, pinned by hash, so that restructuring the
//! code cannot change behaviour unnoticed.
//!
//! A hash may change only with a commit that says which intended change
//! moved it. To print the current hashes: `GOLDEN_PRINT=1 cargo test --test
//! golden_outputs -- --nocapture`.

mod common;

use common::{ok, root, trafficloop, without_timing};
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

/// Whether `gemm` runs its AVX-512 kernels on this machine.
fn has_avx512() -> bool {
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
            "0c468d0f4d3dbe91256b855c4365c182f4d1f4c4db9c52d28e79f5a5c7690511",
            "9d9972e9a57e91cdc4513d8ec85440b0b88a9a5605fcef98f003c04dece971f2",
            "7e8c5aae74ccd6050856fb9ce98e9617a3bfbb1eb3fea809be52115f6075b7cc",
            "deb9fbe4739da80a44430cd889b118e8d2f8cc54d2890d5ed7d670f26b849e5f",
        ]),
        hashes: [
            "14771c9f622cb4fdbae64cf3b24aad07f431becd759067a58a60633db78a4ea8",
            "2a5c855e19757ce3cb276cf046cc3f5bcd43ecf17a9dfd3c481df3809c71e439",
            "7e8c5aae74ccd6050856fb9ce98e9617a3bfbb1eb3fea809be52115f6075b7cc",
            "43c00dfc01bf5eea9210c08a9724ccf337a3ca46466d4d178b30279a2e589169",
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
