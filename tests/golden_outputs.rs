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
        println!("{} -p {}: {got:#?}", g.suite, g.predictors);
    }
    for ((file, want), got) in FILES.iter().zip(g.hashes).zip(&got) {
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
        hashes: [
            "b8321a294cfc1d91511dc9b7b7e71835cfd8f4ee2cd63b805e595909680b15d8",
            "fb985aa2001290eceab8972f69506e31c6c011f8fff47a19c105c1e25be51d92",
            "a9153c274e922ff49221336b44819f196c8552cc0e1bf8c9a0fbabeb9022706d",
            "0565c72a0cb5235426b2dc57052e418743f9fa5bc8d670529f2f220c44cd9e9e",
        ],
    });
}

#[test]
fn closed_loop_suite_outputs_are_unchanged() {
    check(&Golden {
        suite: "closed-loop",
        predictors: "oracle,lane-follow,cv",
        hashes: [
            "26ea53412db2eb7cc92f8a08f236ab8f8032a208f17a1364bc58bb2f9af185dc",
            "e6377b5ae02ccbbd61f763f0535826f5ec1e3ee5e26a9483ac6323083a43bc90",
            "99f7d562c83d8cf50e5d23fc643e4c4a460b26f06c74be1cfeb3f548b83a4685",
            "113568f26a679a0ec758d32dc8b87eb0005159f2e5f5b26a007eef856e91d200",
        ],
    });
}

#[test]
fn mixed_suite_outputs_are_unchanged() {
    check(&Golden {
        suite: "mixed",
        predictors: "oracle,lane-follow,cv",
        hashes: [
            "cf1e373ef1bacb47e4f76281b3961b167d50954493a776347c381512ec61c5ca",
            "870e7cc251d817fed2364a6d3932630dd781a987d7d5301523c0f2256c9e2d84",
            "2f70f4946f9e30edff56f6dd77ece874094d3f46408d46812fba614187b16ed8",
            "3a9d4ad790a656e51216446faf7ac32c8ae91845e68b99ca06b384c99d5649b5",
        ],
    });
}
