//! The binary copied away from its build tree (as `cargo install` does)
//! still runs its defaults: the smoke suite and the DF-RNN checkpoint are
//! built in and written into the cache folder on first use.

use std::process::Command;

#[test]
fn a_copied_binary_runs_the_default_suite_with_the_built_in_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin/trafficloop");
    std::fs::create_dir_all(bin.parent().unwrap()).unwrap();
    std::fs::copy(env!("CARGO_BIN_EXE_trafficloop"), &bin).unwrap();
    let cache = dir.path().join("cache");
    let out = dir.path().join("out");
    let o = Command::new(&bin)
        .args(["run", "-p", "dfrnn,cv", "--quiet", "--out"])
        .arg(&out)
        .current_dir(dir.path())
        .env("TRAFFICLOOP_NO_BUILD_TREE", "1")
        .env_remove("TRAFFICLOOP_HOME")
        .env("XDG_CACHE_HOME", &cache)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["suite"], "smoke");
    assert!(
        summary["predictors"]["dfrnn"]["metrics"]["forecasts"]
            .as_u64()
            .unwrap()
            > 100
    );
    let shipped = cache.join(format!("trafficloop/shipped-{}", env!("CARGO_PKG_VERSION")));
    let ckpt = shipped.join("models/dfrnn-h64r.dfrnn");
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    assert_eq!(
        std::fs::read(&ckpt).unwrap(),
        std::fs::read(repo.join("models/dfrnn-h64r.dfrnn")).unwrap()
    );
    assert!(
        shipped
            .join("scenarios/scenarios/smoke_roundabout.toml")
            .is_file()
    );
    // TRAFFICLOOP_HOME wins over the built-in copies.
    let home = dir.path().join("home");
    std::fs::create_dir_all(home.join("scenarios/suites")).unwrap();
    std::fs::write(home.join("scenarios/suites/smoke.toml"), "name = 3\n").unwrap();
    let o = Command::new(&bin)
        .args(["run", "-p", "cv", "--quiet", "--out"])
        .arg(dir.path().join("out2"))
        .env("TRAFFICLOOP_NO_BUILD_TREE", "1")
        .env("TRAFFICLOOP_HOME", &home)
        .env("XDG_CACHE_HOME", &cache)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(
            &home
                .join("scenarios/suites/smoke.toml")
                .display()
                .to_string()
        ),
        "{e}"
    );
}
