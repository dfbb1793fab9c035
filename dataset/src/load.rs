//! Loading a dataset folder of any format, optionally skipping bad files.
//!
//! Found by walking the folder (sorted, so the scene order is
//! deterministic): `*.tlshard` native shards, Argoverse 2 scenario folders
//! (holding `scenario_*.parquet`), and Argoverse 1 `*.csv` files. A folder
//! may mix them.

use crate::error::{DatasetError, Result};
use crate::{av1, av2, native};
use std::path::{Path, PathBuf};
use trafficloop_core::Scene;

/// How to load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadOptions {
    /// Skip files that fail to load (they are listed in
    /// [`Loaded::skipped`]) instead of failing on the first.
    pub skip_bad: bool,
    /// Observed steps of Argoverse 1 CSVs (which do not store it): 20.
    pub av1_obs_steps: usize,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            skip_bad: false,
            av1_obs_steps: av1::AV1_OBS_STEPS,
        }
    }
}

/// A file that was skipped, and why.
#[derive(Debug)]
pub struct Skipped {
    /// File or scenario folder.
    pub path: PathBuf,
    /// What was wrong with it.
    pub error: DatasetError,
}

/// The result of loading a folder.
#[derive(Debug, Default)]
pub struct Loaded {
    /// Every scene loaded, in file order.
    pub scenes: Vec<Scene>,
    /// Files skipped with `skip_bad`.
    pub skipped: Vec<Skipped>,
}

enum Item {
    Shard(PathBuf),
    Av2Dir(PathBuf),
    Av1Csv(PathBuf),
}

fn collect(dir: &Path, out: &mut Vec<Item>) -> Result<()> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| DatasetError::io(dir, e))?
        .map(|e| e.map(|e| e.path()).map_err(|e| DatasetError::io(dir, e)))
        .collect::<Result<_>>()?;
    entries.sort();
    let name = |p: &Path| {
        p.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string()
    };
    if entries.iter().any(|p| {
        let n = name(p);
        n.starts_with("scenario_") && n.ends_with(".parquet")
    }) {
        out.push(Item::Av2Dir(dir.to_path_buf()));
        return Ok(());
    }
    for p in entries {
        let n = name(&p);
        if n.starts_with('.') {
            continue;
        }
        if p.is_dir() {
            collect(&p, out)?;
        } else if n.ends_with(&format!(".{}", native::EXTENSION)) {
            out.push(Item::Shard(p));
        } else if n.ends_with(".csv") {
            out.push(Item::Av1Csv(p));
        }
    }
    Ok(())
}

/// Loads every scene under `path` (a folder, or a single shard / CSV file).
/// Without `skip_bad` the first bad file is the error; with it, bad files
/// are skipped and reported. Finding nothing to load is an error.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    let mut items = Vec::new();
    if path.is_dir() {
        collect(path, &mut items)?;
    } else if path.extension().is_some_and(|e| e == "csv") {
        items.push(Item::Av1Csv(path.to_path_buf()));
    } else if path.exists() {
        items.push(Item::Shard(path.to_path_buf()));
    } else {
        return Err(DatasetError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
        ));
    }
    if items.is_empty() {
        return Err(DatasetError::format(
            path,
            "no dataset files here (looked for *.tlshard, Argoverse 2 scenario folders and Argoverse 1 *.csv)",
        ));
    }
    let mut loaded = Loaded::default();
    for item in items {
        let (p, got) = match item {
            Item::Shard(p) => {
                let r = native::read_shard(&p);
                (p, r)
            }
            Item::Av2Dir(p) => {
                let r = av2::read_scenario_dir(&p).map(|s| vec![s]);
                (p, r)
            }
            Item::Av1Csv(p) => {
                let r = av1::read_csv(&p, opts.av1_obs_steps).map(|s| vec![s]);
                (p, r)
            }
        };
        match got {
            Ok(mut scenes) => loaded.scenes.append(&mut scenes),
            Err(error) if opts.skip_bad => loaded.skipped.push(Skipped { path: p, error }),
            Err(error) => return Err(error),
        }
    }
    Ok(loaded)
}
