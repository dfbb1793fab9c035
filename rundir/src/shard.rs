//! Splitting a suite (or a dataset) over machines: which shard runs which
//! unit of work, the `shard.json` each shard folder carries, and the checks
//! that a set of shard folders is whole before it is merged.
//!
//! The split is a pure function of the ordered units and their estimated
//! costs, so every machine computes the same one: units are taken from the
//! most to the least costly (ties in suite order) and each goes to the shard
//! with the least cost so far (ties to the lowest index), the classic
//! longest-processing-time rule. A shard knows every unit of the suite and
//! the suite's fingerprint, so `merge` can tell a missing, doubled or foreign
//! shard from a whole set without the suite file.

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize, de::DeserializeOwned};
use std::fmt;
use std::path::{Path, PathBuf};

/// The manifest file of a shard folder.
pub const MANIFEST: &str = "shard.json";

/// Version of `shard.json`; a merge refuses manifests of another version.
pub const MANIFEST_VERSION: u32 = 1;

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// How many shards the work is split into.
    pub count: usize,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Where a shard came from, for messages.
const SHARD_HELP: &str = "write it as I/N with 0 <= I < N (e.g. 0/4), or `auto` to read it from \
     TRAFFICLOOP_SHARD, SLURM_ARRAY_TASK_ID + SLURM_ARRAY_TASK_COUNT, or \
     JOB_COMPLETION_INDEX + TRAFFICLOOP_SHARD_COUNT";

impl Shard {
    /// Shard `index` of `count`; `what` names the source in the error.
    pub fn new(index: usize, count: usize, what: &str) -> Result<Shard> {
        if count == 0 || index >= count {
            bail!("{what}: shard {index}/{count} does not exist; {SHARD_HELP}");
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N`.
    pub fn parse(text: &str, what: &str) -> Result<Shard> {
        let (i, n) = text
            .split_once('/')
            .with_context(|| format!("{what} = `{text}`: {SHARD_HELP}"))?;
        let num = |s: &str| {
            s.trim()
                .parse::<usize>()
                .with_context(|| format!("{what} = `{text}`: `{s}` is not a number; {SHARD_HELP}"))
        };
        Shard::new(num(i)?, num(n)?, what)
    }

    /// `--shard` as given: `I/N`, or `auto` for [`Shard::from_env`].
    pub fn from_arg(arg: &str) -> Result<Shard> {
        if arg == "auto" {
            Shard::from_env(&|k| std::env::var(k).ok())
        } else {
            Shard::parse(arg, "--shard")
        }
    }

    /// The shard a cluster scheduler gave this process, read through `var`
    /// (the process environment in use): `TRAFFICLOOP_SHARD=I/N`; a Slurm
    /// job array's `SLURM_ARRAY_TASK_ID` (less `SLURM_ARRAY_TASK_MIN`, so
    /// `--array=1-N` works too) of `SLURM_ARRAY_TASK_COUNT`; or a Kubernetes
    /// Indexed Job's `JOB_COMPLETION_INDEX` of `TRAFFICLOOP_SHARD_COUNT`
    /// (Kubernetes does not pass the completion count, so the manifest sets it).
    pub fn from_env(var: &dyn Fn(&str) -> Option<String>) -> Result<Shard> {
        let num = |k: &str| -> Result<Option<usize>> {
            var(k)
                .map(|v| {
                    v.trim().parse::<usize>().with_context(|| {
                        format!("--shard auto: ${k} = `{v}` is not a non-negative integer")
                    })
                })
                .transpose()
        };
        if let Some(s) = var("TRAFFICLOOP_SHARD") {
            return Shard::parse(&s, "--shard auto: $TRAFFICLOOP_SHARD");
        }
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let count = num("SLURM_ARRAY_TASK_COUNT")?.context(
                "--shard auto: $SLURM_ARRAY_TASK_ID is set but $SLURM_ARRAY_TASK_COUNT is not; \
                 run under `sbatch --array` (Slurm sets both) or pass --shard I/N",
            )?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            if id < min {
                bail!(
                    "--shard auto: $SLURM_ARRAY_TASK_ID {id} is below $SLURM_ARRAY_TASK_MIN {min}"
                );
            }
            return Shard::new(id - min, count, "--shard auto (Slurm array)");
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = num("TRAFFICLOOP_SHARD_COUNT")?.context(
                "--shard auto: $JOB_COMPLETION_INDEX is set but $TRAFFICLOOP_SHARD_COUNT is not; \
                 set it in the Job's env to the Job's `completions` (docs/kubernetes/)",
            )?;
            return Shard::new(index, count, "--shard auto (Kubernetes Indexed Job)");
        }
        bail!(
            "--shard auto: none of TRAFFICLOOP_SHARD, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set; pass --shard I/N"
        )
    }
}

/// The shard of each unit, by the rule in the module docs. `costs` are the
/// units' estimated costs in suite order (any non-finite or negative cost
/// counts as 0).
pub fn assign(costs: &[f64], count: usize) -> Vec<usize> {
    let count = count.max(1);
    let cost = |i: usize| {
        let c = costs[i];
        if c.is_finite() && c > 0.0 { c } else { 0.0 }
    };
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| cost(b).total_cmp(&cost(a)).then(a.cmp(&b)));
    let mut load = vec![0.0f64; count];
    let mut out = vec![0; costs.len()];
    for i in order {
        let (best, _) = load
            .iter()
            .enumerate()
            .min_by(|(ia, a), (ib, b)| a.total_cmp(b).then(ia.cmp(ib)))
            .expect("count >= 1");
        out[i] = best;
        load[best] += cost(i);
    }
    out
}

/// The `shard.json` of a shard folder: which shard of what, and the
/// folder's own details (`T`: the run or dataset specifics a merge needs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardManifest<T> {
    /// [`MANIFEST_VERSION`].
    pub version: u32,
    /// What is sharded: `suite` or `dataset`.
    pub kind: String,
    /// The trafficloop version that wrote it.
    pub trafficloop: String,
    /// The suite's name.
    pub suite: String,
    /// Fingerprint of the whole work: every unit and what decides its
    /// result. Shards of one split share it.
    pub fingerprint: String,
    /// This shard.
    pub shard: Shard,
    /// Every unit of the work, in suite order (all shards list the same).
    pub units: Vec<String>,
    /// The shard of each unit of `units` ([`assign`]): every shard knows
    /// the whole split, so a merge can name what a missing shard holds.
    pub split: Vec<usize>,
    /// Wall-clock seconds the shard took (timing, not deterministic).
    pub wall_s: f64,
    /// What a merge needs besides.
    pub detail: T,
}

impl<T> ShardManifest<T> {
    /// The units of shard `index`, in suite order.
    pub fn units_of(&self, index: usize) -> Vec<String> {
        self.units
            .iter()
            .zip(&self.split)
            .filter(|(_, s)| **s == index)
            .map(|(u, _)| u.clone())
            .collect()
    }

    /// The units of this shard, in suite order.
    pub fn assigned(&self) -> Vec<String> {
        self.units_of(self.shard.index)
    }
}

impl<T: Serialize + DeserializeOwned> ShardManifest<T> {
    /// Writes `dir/shard.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self).context("encoding shard.json")?;
        trafficloop_dataset::atomic::write_bytes_atomic(&dir.join(MANIFEST), json.as_bytes())?;
        Ok(())
    }

    /// Reads `dir/shard.json`, naming the folder when it is not a shard.
    pub fn read(dir: &Path, kind: &str) -> Result<ShardManifest<T>> {
        let (path, text) = manifest_text(dir)?;
        let m: ShardManifest<T> = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a trafficloop shard manifest", path.display()))?;
        if m.split.len() != m.units.len() || m.split.iter().any(|&s| s >= m.shard.count) {
            bail!(
                "{}: its split does not match its units; the manifest was edited, rerun the shard",
                path.display()
            );
        }
        if m.version != MANIFEST_VERSION {
            bail!(
                "{}: shard manifest version {} (this trafficloop merges version {MANIFEST_VERSION}); merge with the trafficloop that made it",
                path.display(),
                m.version
            );
        }
        if m.kind != kind {
            bail!(
                "{}: a {} shard, not a {kind} shard; merge {kind} shards with {kind} shards",
                path.display(),
                m.kind
            );
        }
        Ok(m)
    }
}

/// The path and text of `dir/shard.json`, naming the folder when it has none.
fn manifest_text(dir: &Path) -> Result<(PathBuf, String)> {
    let path = dir.join(MANIFEST);
    if !dir.is_dir() {
        bail!(
            "{}: not a folder (merge takes shard folders)",
            dir.display()
        );
    }
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{}: no {MANIFEST}; it is not a shard folder (made with --shard I/N) or its shard did not finish",
            dir.display()
        )
    })?;
    Ok((path, text))
}

/// What a shard folder holds (`kind` of its `shard.json`: `suite` or
/// `dataset`), so that `merge` can pick its reader.
pub fn kind_of(dir: &Path) -> Result<String> {
    #[derive(Deserialize)]
    struct Kind {
        kind: String,
    }
    let (path, text) = manifest_text(dir)?;
    let k: Kind = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a trafficloop shard manifest", path.display()))?;
    Ok(k.kind)
}

/// Checks that `shards` (folder, manifest) are exactly the shards `0..N` of
/// one split of one work, and returns them ordered by shard index. A
/// foreign shard (another suite, seed set, predictor set, checkpoint or
/// version), a shard given twice and missing shards are errors that name
/// the folders and, for missing ones, the units they hold.
pub fn check_set<T>(
    shards: Vec<(PathBuf, ShardManifest<T>)>,
) -> Result<Vec<(PathBuf, ShardManifest<T>)>> {
    let Some((first_dir, first)) = shards.first() else {
        bail!("merge needs at least one shard folder");
    };
    for (dir, m) in &shards[1..] {
        if m.fingerprint != first.fingerprint
            || m.trafficloop != first.trafficloop
            || m.units != first.units
            || m.split != first.split
        {
            bail!(
                "{} is a shard of other work than {}: suite `{}` (fingerprint {}, trafficloop {}) against suite `{}` (fingerprint {}, trafficloop {}); \
                 merge shards made by the same suite, seeds, predictors, checkpoint and trafficloop",
                dir.display(),
                first_dir.display(),
                m.suite,
                m.fingerprint,
                m.trafficloop,
                first.suite,
                first.fingerprint,
                first.trafficloop
            );
        }
        if m.shard.count != first.shard.count {
            bail!(
                "{} is shard {} but {} is shard {}: the suite was split two ways; merge the shards of one split",
                dir.display(),
                m.shard,
                first_dir.display(),
                first.shard
            );
        }
    }
    let count = first.shard.count;
    let (units, split) = (first.units.clone(), first.split.clone());
    let mut by_index: Vec<Option<(PathBuf, ShardManifest<T>)>> = (0..count).map(|_| None).collect();
    for (dir, m) in shards {
        let slot = &mut by_index[m.shard.index];
        if let Some((other, _)) = slot {
            bail!(
                "shard {} is given twice: {} and {}; give each shard folder once",
                m.shard,
                other.display(),
                dir.display()
            );
        }
        *slot = Some((dir, m));
    }
    let missing: Vec<usize> = (0..count).filter(|&i| by_index[i].is_none()).collect();
    if !missing.is_empty() {
        let lines: Vec<String> = missing
            .iter()
            .map(|&i| {
                let held: Vec<&str> = units
                    .iter()
                    .zip(&split)
                    .filter(|(_, s)| **s == i)
                    .map(|(u, _)| u.as_str())
                    .collect();
                let shown = &held[..held.len().min(5)];
                let more = if held.len() > 5 {
                    format!(" and {} more", held.len() - 5)
                } else {
                    String::new()
                };
                format!(
                    "  shard {i}/{count}: {} ({}{more})",
                    held.len(),
                    shown.join(", ")
                )
            })
            .collect();
        bail!(
            "{} of {count} shards are missing, so the merge would lack their units:\n{}\nrun them (--shard I/{count}) and merge again with every shard folder",
            missing.len(),
            lines.join("\n")
        );
    }
    Ok(by_index.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| pairs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone())
    }

    #[test]
    fn shards_parse_from_flags_and_schedulers() {
        assert_eq!(
            Shard::parse("2/7", "--shard").unwrap(),
            Shard { index: 2, count: 7 }
        );
        for bad in ["7/7", "1/0", "x/3", "3", "-1/3"] {
            let e = Shard::parse(bad, "--shard").unwrap_err().to_string();
            assert!(e.contains("--shard"), "{bad}: {e}");
        }
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]);
        assert_eq!(
            Shard::from_env(&slurm).unwrap(),
            Shard { index: 4, count: 5 }
        );
        let k8s = env(&[
            ("JOB_COMPLETION_INDEX", "0"),
            ("TRAFFICLOOP_SHARD_COUNT", "3"),
        ]);
        assert_eq!(Shard::from_env(&k8s).unwrap(), Shard { index: 0, count: 3 });
        let ours = env(&[("TRAFFICLOOP_SHARD", "1/2"), ("JOB_COMPLETION_INDEX", "0")]);
        assert_eq!(
            Shard::from_env(&ours).unwrap(),
            Shard { index: 1, count: 2 }
        );
        let e = Shard::from_env(&env(&[("JOB_COMPLETION_INDEX", "0")])).unwrap_err();
        assert!(e.to_string().contains("TRAFFICLOOP_SHARD_COUNT"), "{e}");
        let e = Shard::from_env(&env(&[])).unwrap_err();
        assert!(e.to_string().contains("--shard I/N"), "{e}");
    }

    #[test]
    fn the_split_balances_cost_and_is_fixed() {
        // LPT by hand: 8 -> s0, 7 -> s1, 6 -> s2, 5 -> s2 (6 < 7 < 8),
        // 4 -> s1 (7 < 8 < 11), 1 -> s0 (8 < 11 = 11).
        let costs = [1.0, 8.0, 4.0, 7.0, 6.0, 5.0];
        assert_eq!(assign(&costs, 3), vec![0, 0, 1, 1, 2, 2]);
        assert_eq!(assign(&costs, 1), vec![0; 6]);
        // Equal costs go round-robin in suite order.
        assert_eq!(assign(&[1.0; 5], 2), vec![0, 1, 0, 1, 0]);
        // More shards than units leaves shards empty, never fails.
        assert_eq!(assign(&[2.0, f64::NAN], 4), vec![0, 1]);
    }

    fn manifest(index: usize, count: usize, fingerprint: &str) -> (PathBuf, ShardManifest<()>) {
        let units: Vec<String> = (0..5).map(|i| format!("road__seed{i}")).collect();
        (
            PathBuf::from(format!("shards/{index}")),
            ShardManifest {
                version: MANIFEST_VERSION,
                kind: "suite".into(),
                trafficloop: "0.1.0".into(),
                suite: "s".into(),
                fingerprint: fingerprint.into(),
                shard: Shard { index, count },
                split: assign(&vec![1.0; units.len()], count),
                units,
                wall_s: 0.0,
                detail: (),
            },
        )
    }

    #[test]
    fn a_set_must_be_whole_single_and_of_one_work() {
        let set = vec![
            manifest(2, 3, "f"),
            manifest(0, 3, "f"),
            manifest(1, 3, "f"),
        ];
        let ordered = check_set(set).unwrap();
        let idx: Vec<usize> = ordered.iter().map(|(_, m)| m.shard.index).collect();
        assert_eq!(idx, vec![0, 1, 2]);
        assert_eq!(ordered[1].1.assigned(), vec!["road__seed1", "road__seed4"]);

        let e = check_set(vec![manifest(0, 3, "f"), manifest(2, 3, "f")]).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("1 of 3 shards are missing")
                && e.contains("shard 1/3: 2 (road__seed1, road__seed4)"),
            "{e}"
        );

        let e = check_set(vec![
            manifest(0, 2, "f"),
            manifest(0, 2, "f"),
            manifest(1, 2, "f"),
        ])
        .unwrap_err();
        assert!(e.to_string().contains("shard 0/2 is given twice"), "{e}");

        let e = check_set(vec![manifest(0, 2, "f"), manifest(1, 2, "other")]).unwrap_err();
        assert!(
            e.to_string().contains("shards/1 is a shard of other work"),
            "{e}"
        );

        let e = check_set(vec![manifest(0, 2, "f"), manifest(1, 3, "f")]).unwrap_err();
        assert!(
            e.to_string().contains("other work") || e.to_string().contains("split two ways"),
            "{e}"
        );
    }
}
