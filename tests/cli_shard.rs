//! Sharded suites and datasets: `--shard I/N` on every shard, then `merge`,
//! gives the bytes one machine gives (timings aside) whatever N and the
//! order of the folders; Slurm arrays and Kubernetes Indexed Jobs reach the
//! same split through their environment variables, with the scripts and
//! manifests of docs/; and `merge` refuses sets that are not whole.

mod common;

use common::{BIN, fails, ok, root, smoke_road, without_timing};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const PREDICTORS: &str = "oracle,lane-follow,cv";

/// A suite of two short road scenarios of different lengths (so shards
/// differ in cost), four seeds each.
fn suite(dir: &Path, seeds: &str) -> PathBuf {
    let mut files = Vec::new();
    for (name, duration) in [("short_road", 12), ("long_road", 20)] {
        let path = smoke_road(dir, name, duration, "");
        files.push(format!("{:?}", path.display().to_string()));
    }
    let path = dir.join(format!("suite-{}.toml", seeds.replace([',', ' '], "")));
    std::fs::write(
        &path,
        format!(
            "name = \"sharded\"\nseeds = [{seeds}]\nscenario_files = [{}]\n",
            files.join(", ")
        ),
    )
    .unwrap();
    path
}

fn run(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(BIN);
    c.args(args);
    for k in [
        "TRAFFICLOOP_SHARD",
        "TRAFFICLOOP_SHARD_COUNT",
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied());
    c.output().unwrap()
}

fn run_suite(suite: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        suite.to_str().unwrap(),
        "-p",
        PREDICTORS,
        "--rrd",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args, &[])
}

fn merge(out: &Path, shards: &[PathBuf]) -> std::process::Output {
    let mut args = vec!["merge".to_string(), out.display().to_string(), "-q".into()];
    args.extend(shards.iter().map(|s| s.display().to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&args, &[])
}

/// summary.md without its timings (the wall seconds and the ms/scene column).
fn md_without_timing(text: &str) -> String {
    let mut out = Vec::new();
    let mut in_overall = false;
    for line in text.lines() {
        if line.starts_with("## ") {
            in_overall = line == "## Overall";
        }
        let line = if line.starts_with("Backend ") {
            line.rsplit_once(", ")
                .map(|(a, _)| a)
                .unwrap_or(line)
                .to_string()
        } else if in_overall && line.starts_with('|') {
            let cells: Vec<&str> = line.trim_end_matches('|').split('|').collect();
            cells[..cells.len() - 1].join("|")
        } else {
            line.to_string()
        };
        out.push(line);
    }
    out.join("\n")
}

/// Every file under `dir` (but the `shards/` folder and `shard.json`) by
/// relative path, timings removed from the summaries.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(base).unwrap().display().to_string();
            if rel == "shards" || rel == "shard.json" {
                continue;
            }
            if p.is_dir() {
                walk(base, &p, out);
                continue;
            }
            let bytes = std::fs::read(&p).unwrap();
            let bytes = match p.file_name().unwrap().to_str().unwrap() {
                "summary.json" if !rel.contains('/') => {
                    let v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                    serde_json::to_vec(&without_timing(v)).unwrap()
                }
                "summary.md" if p.parent() == Some(base) => {
                    md_without_timing(std::str::from_utf8(&bytes).unwrap()).into_bytes()
                }
                "result.json" => {
                    let v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                    let mut v = without_timing(v);
                    for p in v["predictors"].as_array_mut().unwrap() {
                        p.as_object_mut().unwrap().remove("latency");
                    }
                    serde_json::to_vec(&v).unwrap()
                }
                _ => bytes,
            };
            out.insert(rel, bytes);
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn assert_same_tree(want: &Path, got: &Path, what: &str) {
    let (a, b) = (tree(want), tree(got));
    let names = |t: &BTreeMap<String, Vec<u8>>| t.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "{what}: different files");
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{what}: {name} differs");
    }
}

#[test]
fn shards_of_a_suite_merge_into_the_single_machine_run() {
    let dir = tempfile::tempdir().unwrap();
    let suite = suite(dir.path(), "0, 1, 2, 3");
    let single = dir.path().join("single");
    ok(&run_suite(&suite, &single, &[]), "single-machine run");
    assert!(tree(&single).contains_key("recording.rrd"));
    for n in [1usize, 2, 3, 7] {
        let shards: Vec<PathBuf> = (0..n)
            .map(|i| dir.path().join(format!("n{n}/shards/{i}")))
            .collect();
        for (i, s) in shards.iter().enumerate() {
            let shard = format!("{i}/{n}");
            ok(&run_suite(&suite, s, &["--shard", &shard]), &shard);
        }
        // Every run is in exactly one shard.
        let mut runs: Vec<String> = shards
            .iter()
            .flat_map(|s| std::fs::read_dir(s.join("scenarios")).unwrap())
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        runs.sort();
        assert_eq!(runs.len(), 8, "N = {n}: {runs:?}");
        runs.dedup();
        assert_eq!(runs.len(), 8, "N = {n}: a run in two shards");
        let out = dir.path().join(format!("n{n}"));
        let mut reversed = shards.clone();
        reversed.reverse();
        ok(&merge(&out, &reversed), &format!("merge of {n} shards"));
        assert_same_tree(&single, &out, &format!("{n} shards"));
    }
}

#[test]
fn merge_refuses_missing_doubled_foreign_and_unfinished_shards() {
    let dir = tempfile::tempdir().unwrap();
    let suite_a = suite(dir.path(), "0, 1");
    let suite_b = suite(dir.path(), "0, 2");
    let shard = |suite: &Path, name: &str, s: &str| {
        let out = dir.path().join(name);
        ok(&run_suite(suite, &out, &["--shard", s]), name);
        out
    };
    let a0 = shard(&suite_a, "a0", "0/3");
    let a1 = shard(&suite_a, "a1", "1/3");
    let a2 = shard(&suite_a, "a2", "2/3");
    let b1 = shard(&suite_b, "b1", "1/3");
    let out = dir.path().join("merged");

    let e = fails(&merge(&out, &[a0.clone(), a2.clone()]), "missing shard");
    assert!(
        e.contains("1 of 3 shards are missing") && e.contains("shard 1/3"),
        "{e}"
    );
    let e = fails(
        &merge(&out, &[a0.clone(), a1.clone(), a1.clone(), a2.clone()]),
        "doubled shard",
    );
    assert!(e.contains("shard 1/3 is given twice"), "{e}");
    let e = fails(
        &merge(&out, &[a0.clone(), b1.clone(), a2.clone()]),
        "foreign shard",
    );
    assert!(e.contains("b1 is a shard of other work"), "{e}");
    let no_rrd = dir.path().join("a2-no-rrd");
    let args = [
        "run",
        suite_a.to_str().unwrap(),
        "-p",
        PREDICTORS,
        "-q",
        "--shard",
        "2/3",
        "--out",
        no_rrd.to_str().unwrap(),
    ];
    ok(&run(&args, &[]), "shard without --rrd");
    let e = fails(
        &merge(&out, &[a0.clone(), a1.clone(), no_rrd]),
        "mixed --rrd",
    );
    assert!(e.contains("a2-no-rrd was run without --rrd"), "{e}");
    let plain = dir.path().join("plain");
    ok(&run_suite(&suite_a, &plain, &[]), "unsharded run");
    let e = fails(
        &merge(&out, &[a0.clone(), plain.clone()]),
        "unsharded folder",
    );
    assert!(e.contains("plain: no shard.json"), "{e}");
    assert!(
        !out.join("summary.json").exists(),
        "a refused merge wrote a summary"
    );

    // A shard whose run folder went missing after it finished.
    let run = std::fs::read_dir(a1.join("scenarios"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::remove_dir_all(&run).unwrap();
    let e = fails(
        &merge(&out, &[a0.clone(), a1.clone(), a2.clone()]),
        "lost run",
    );
    assert!(e.contains("lacks run") && e.contains("--resume"), "{e}");
    ok(
        &run_suite(&suite_a, &a1, &["--shard", "1/3", "--resume"]),
        "resumed shard",
    );
    ok(
        &merge(&out, &[a0.clone(), a1.clone(), a2.clone()]),
        "whole set",
    );
    assert_same_tree(&plain, &out, "3 shards");
    let e = fails(&merge(&out, &[a0, a1, a2]), "merge again");
    assert!(e.contains("--overwrite"), "{e}");

    let e = fails(
        &run_suite(&suite_a, &dir.path().join("x"), &["--shard", "3/3"]),
        "bad shard",
    );
    assert!(e.contains("shard 3/3 does not exist"), "{e}");
}

/// The shard of the environment: `--shard auto` under Slurm, Kubernetes
/// and our own variable gives the same folders as `--shard I/N`.
#[test]
fn schedulers_reach_the_split_through_their_environment() {
    let dir = tempfile::tempdir().unwrap();
    let suite = suite(dir.path(), "0, 1");
    let single = dir.path().join("single");
    ok(&run_suite(&suite, &single, &[]), "single-machine run");

    // Slurm: docs/slurm/suite.sbatch, one array task per shard, then
    // docs/slurm/merge.sbatch, run as Slurm would run them (bash, with the
    // array variables; --array=1-2, so the IDs start at 1).
    let slurm_out = dir.path().join("slurm");
    for id in 1..=2 {
        let id = id.to_string();
        let env = [
            ("SLURM_ARRAY_TASK_ID", id.as_str()),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_CPUS_PER_TASK", "1"),
        ];
        shell(
            &root().join("docs/slurm/suite.sbatch"),
            &suite,
            &slurm_out,
            &env,
        );
    }
    shell(
        &root().join("docs/slurm/merge.sbatch"),
        &suite,
        &slurm_out,
        &[],
    );
    assert_same_tree(&single, &slurm_out, "Slurm array");

    // Kubernetes: the container of docs/kubernetes/suite-job.json for each
    // completion index, then the merge Job's container.
    let k8s_out = dir.path().join("k8s");
    let job = kube_job("suite-job.json");
    let completions = job["spec"]["completions"].as_u64().unwrap();
    assert_eq!(job["spec"]["completionMode"], "Indexed");
    let mut count_env = None;
    for e in job["spec"]["template"]["spec"]["containers"][0]["env"]
        .as_array()
        .unwrap()
    {
        if e["name"] == "TRAFFICLOOP_SHARD_COUNT" {
            count_env = e["value"].as_str().map(str::to_string);
        }
    }
    assert_eq!(
        count_env.as_deref(),
        Some(completions.to_string().as_str()),
        "the manifest's TRAFFICLOOP_SHARD_COUNT must equal its completions"
    );
    // This test splits two ways, as a user would set `completions: 2`.
    for index in 0..2 {
        kube_container(&job, &suite, &k8s_out, Some(index), 2);
    }
    kube_container(&kube_job("merge-job.json"), &suite, &k8s_out, None, 2);
    assert_same_tree(&single, &k8s_out, "Kubernetes Indexed Job");

    // Our own variable.
    let own = dir.path().join("own");
    for i in 0..2 {
        let s = format!("{i}/2");
        let out = own.join(format!("shards/{i}"));
        let args = [
            "run",
            suite.to_str().unwrap(),
            "-p",
            PREDICTORS,
            "--rrd",
            "-q",
            "--shard",
            "auto",
            "--out",
            out.to_str().unwrap(),
        ];
        ok(&run(&args, &[("TRAFFICLOOP_SHARD", &s)]), &s);
    }
    let shards: Vec<PathBuf> = (0..2).map(|i| own.join(format!("shards/{i}"))).collect();
    ok(&merge(&own, &shards), "merge");
    assert_same_tree(&single, &own, "TRAFFICLOOP_SHARD");

    let args = [
        "run",
        suite.to_str().unwrap(),
        "-q",
        "--shard",
        "auto",
        "--out",
        "x",
    ];
    let e = fails(&run(&args, &[("JOB_COMPLETION_INDEX", "0")]), "no count");
    assert!(e.contains("TRAFFICLOOP_SHARD_COUNT"), "{e}");
}

/// Runs a docs/slurm script with bash, as a Slurm task would.
fn shell(script: &Path, suite: &Path, out: &Path, env: &[(&str, &str)]) {
    let mut c = Command::new("bash");
    c.arg(script)
        .env("TRAFFICLOOP", BIN)
        .env("SUITE", suite)
        .env("OUT", out)
        .env("PREDICTORS", PREDICTORS)
        .env("TRAFFICLOOP_ARGS", "--rrd");
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "TRAFFICLOOP_SHARD",
    ] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied());
    let o = c.output().unwrap();
    ok(&o, &script.display().to_string());
}

fn kube_job(name: &str) -> serde_json::Value {
    let path = root().join("docs/kubernetes").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs the manifest's container command as the kubelet would: its env
/// (SUITE, OUT and the shard count set as a user sets them), `$(VAR)`
/// references expanded, and the completion index of an Indexed Job.
fn kube_container(
    job: &serde_json::Value,
    suite: &Path,
    out: &Path,
    index: Option<u64>,
    count: u64,
) {
    let c = &job["spec"]["template"]["spec"]["containers"][0];
    let mut env: BTreeMap<String, String> = BTreeMap::new();
    for e in c["env"].as_array().into_iter().flatten() {
        if let Some(v) = e["value"].as_str() {
            env.insert(e["name"].as_str().unwrap().into(), v.into());
        }
    }
    env.insert("SUITE".into(), suite.display().to_string());
    env.insert("OUT".into(), out.display().to_string());
    env.insert("PREDICTORS".into(), PREDICTORS.into());
    env.insert("EXTRA".into(), "--rrd".into());
    if env.contains_key("TRAFFICLOOP_SHARD_COUNT") {
        env.insert("TRAFFICLOOP_SHARD_COUNT".into(), count.to_string());
    }
    if let Some(i) = index {
        env.insert("JOB_COMPLETION_INDEX".into(), i.to_string());
    }
    let mut argv: Vec<String> = c["command"]
        .as_array()
        .into_iter()
        .flatten()
        .chain(c["args"].as_array().into_iter().flatten())
        .map(|a| a.as_str().unwrap().to_string())
        .collect();
    for a in &mut argv {
        for (k, v) in &env {
            *a = a.replace(&format!("$({k})"), v);
        }
    }
    assert_eq!(
        argv[0], "/bin/sh",
        "the manifests run their command through sh -c"
    );
    let script = argv[2].replace("trafficloop ", &format!("{BIN} "));
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(&script)
        .env_clear()
        .env("PATH", std::env::var("PATH").unwrap());
    cmd.envs(&env);
    let o = cmd.output().unwrap();
    ok(&o, &script);
}

fn generate(suite: &Path, out: &Path, format: &str, shard: Option<&str>) -> std::process::Output {
    let mut args = vec![
        "generate",
        "--suite",
        suite.to_str().unwrap(),
        "--format",
        format,
        "--out",
        out.to_str().unwrap(),
        "--shard-size",
        "3",
        "--quiet",
    ];
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    }
    run(&args, &[])
}

#[test]
fn shards_of_a_dataset_merge_into_the_single_machine_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("suite.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"sharded-data\"\nseeds = [0, 1, 2, 8, 9]\nscenario_files = [{:?}]\n",
            root()
                .join("scenarios/scenarios/smoke_road.toml")
                .display()
                .to_string()
        ),
    )
    .unwrap();
    for (format, counts) in [("av2", &[1usize, 2, 3, 7][..]), ("native", &[3][..])] {
        let single = dir.path().join(format!("{format}-single"));
        ok(
            &generate(&path, &single, format, None),
            "single-machine generate",
        );
        let files = tree(&single);
        assert!(
            files.keys().any(|k| k.starts_with("test/")),
            "{format}: {:?}",
            files.keys()
        );
        for &n in counts {
            let base = dir.path().join(format!("{format}-n{n}"));
            let shards: Vec<PathBuf> = (0..n).map(|i| base.join(format!("{i}"))).collect();
            for (i, s) in shards.iter().enumerate() {
                ok(
                    &generate(&path, s, format, Some(&format!("{i}/{n}"))),
                    "generate shard",
                );
            }
            let out = dir.path().join(format!("{format}-merged-{n}"));
            let mut order = shards.clone();
            order.rotate_left(n / 2);
            ok(&merge(&out, &order), &format!("{format}: merge of {n}"));
            assert_same_tree(&single, &out, &format!("{format}, {n} shards"));
        }
    }
    let e = fails(
        &run(
            &[
                "generate",
                "--suite",
                path.to_str().unwrap(),
                "--out",
                "x",
                "--scenes",
                "3",
                "--shard",
                "0/2",
            ],
            &[],
        ),
        "--scenes with --shard",
    );
    assert!(e.contains("--scenes with --shard"), "{e}");
}
