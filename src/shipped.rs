//! What the binary ships with: the default DF-RNN checkpoint and the smoke
//! suite that a bare `trafficloop run` uses, found on disk or, for a binary
//! copied away from its build tree (`cargo install`), built in.
//!
//! A shipped file `rel` (a path relative to the repository root) is looked
//! up in `$TRAFFICLOOP_HOME/rel`, beside the binary (`<exe dir>/rel`,
//! `<exe dir>/../share/trafficloop/rel`), in the build tree, and else the
//! copy built into the binary is written once into the user's cache folder
//! (`$XDG_CACHE_HOME`, else `~/.cache`, `/trafficloop/shipped-<version>/`).

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The DF-RNN checkpoint `dfrnn` uses without `--checkpoint`.
pub const DEFAULT_CHECKPOINT: &str = "models/dfrnn-h64r.dfrnn";

/// The suite `trafficloop run` runs without arguments.
pub const DEFAULT_SUITE: &str = "scenarios/suites/smoke.toml";

/// Every built-in file, by its path relative to the repository root: the
/// defaults above and the scenario files the smoke suite names.
const BUILT_IN: &[(&str, &[u8])] = &[
    (
        DEFAULT_CHECKPOINT,
        include_bytes!("../models/dfrnn-h64r.dfrnn"),
    ),
    (
        DEFAULT_SUITE,
        include_bytes!("../scenarios/suites/smoke.toml"),
    ),
    (
        "scenarios/scenarios/smoke_intersection.toml",
        include_bytes!("../scenarios/scenarios/smoke_intersection.toml"),
    ),
    (
        "scenarios/scenarios/smoke_road.toml",
        include_bytes!("../scenarios/scenarios/smoke_road.toml"),
    ),
    (
        "scenarios/scenarios/smoke_roundabout.toml",
        include_bytes!("../scenarios/scenarios/smoke_roundabout.toml"),
    ),
];

/// Where shipped file `rel` is: the first of the places in the module docs.
pub fn path(rel: &str) -> Result<PathBuf> {
    if let Some(found) = candidates(rel).into_iter().find(|p| p.is_file()) {
        return Ok(found);
    }
    extract(rel)
}

fn candidates(rel: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Some(home) = std::env::var_os("TRAFFICLOOP_HOME").filter(|h| !h.is_empty()) {
        out.push(Path::new(&home).join(rel));
    }
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        out.push(dir.join(rel));
        out.push(dir.join("../share/trafficloop").join(rel));
    }
    // Packagers and tests set TRAFFICLOOP_NO_BUILD_TREE to check that a
    // binary works without the tree it was built in.
    if std::env::var_os("TRAFFICLOOP_NO_BUILD_TREE").is_none() {
        out.push(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel));
    }
    out
}

/// Writes every built-in file into the cache folder (once; each file
/// through a temporary name, so a concurrent or interrupted run never sees
/// half a file) and returns the path of `rel`.
fn extract(rel: &str) -> Result<PathBuf> {
    anyhow::ensure!(
        BUILT_IN.iter().any(|(r, _)| *r == rel),
        "`{rel}` is not shipped with this binary; set TRAFFICLOOP_HOME to a trafficloop checkout"
    );
    let cache = std::env::var_os("XDG_CACHE_HOME")
        .filter(|c| !c.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache")))
        .context(
            "no cache folder for the built-in files ($XDG_CACHE_HOME and $HOME are unset); \
             set TRAFFICLOOP_HOME to a trafficloop checkout",
        )?;
    let root = cache
        .join("trafficloop")
        .join(format!("shipped-{}", env!("CARGO_PKG_VERSION")));
    for (r, bytes) in BUILT_IN {
        let dest = root.join(r);
        if std::fs::read(&dest).is_ok_and(|b| b == *bytes) {
            continue;
        }
        let dir = dest.parent().expect("shipped paths have folders");
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let tmp = dir.join(format!(
            ".{}.{}",
            std::process::id(),
            dest.file_name().unwrap().to_string_lossy()
        ));
        std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, &dest).with_context(|| format!("writing {}", dest.display()))?;
    }
    Ok(root.join(rel))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_files_are_the_repository_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for (rel, bytes) in BUILT_IN {
            assert_eq!(std::fs::read(root.join(rel)).unwrap(), *bytes, "{rel}");
        }
        // The suite's scenario files are all built in.
        let suite = std::str::from_utf8(BUILT_IN[1].1).unwrap();
        for line in suite.lines().filter(|l| l.contains(".toml\"")) {
            let name = line.trim().trim_matches(|c| c == '"' || c == ',');
            let rel = Path::new("scenarios/suites").join(name);
            let rel = rel.components().collect::<PathBuf>();
            let normal: PathBuf = Path::new("scenarios/scenarios").join(rel.file_name().unwrap());
            assert!(
                BUILT_IN.iter().any(|(r, _)| Path::new(r) == normal),
                "{} is not built in",
                normal.display()
            );
        }
    }
}
