#!/usr/bin/env bash
# Sharded suite runs on Ray, in one run (benches/ray/README.md):
#   1. the wall time of one suite (8 runs of a road scenario, RAY_BENCH_DURATION
#      simulated seconds each, default 600, cv + lane-follow) through `python -m trafficloop.ray --shards 4` on a local
#      Ray cluster with 1 and with 2 worker nodes of 1 CPU each (the head
#      node has no CPUs: it only schedules), the ratio, and for reference the
#      same suite as one `trafficloop run` without Ray, -j 1 and -j <cores>;
#   2. `trafficloop merge` per 1,000 scenario runs: RAY_BENCH_MERGE_RUNS tiny
#      runs (default 500) are run in 4 shards without Ray, and only the merge
#      is timed (best of 3), scaled to 1,000 runs.
# Binary: $TRAFFICLOOP_BIN, else the release build if it has --shard, else the
# debug build. Python: .venv-ref (scripts/bootstrap; needs ray).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
target="${CARGO_TARGET_DIR:-$("$root/scripts/target-dir")}"
bin="${TRAFFICLOOP_BIN:-}"
if [ -z "$bin" ]; then
  if "$target/release/trafficloop" run --help 2>/dev/null | grep -q -- '--shard'; then
    bin="$target/release/trafficloop"
  else
    bin="$target/debug/trafficloop"
  fi
fi
[ -x "$bin" ] || { echo "bench: no trafficloop binary at $bin (cargo build, or set TRAFFICLOOP_BIN)" >&2; exit 1; }
py="$root/.venv-ref/bin/python"
"$py" -c 'import ray' 2>/dev/null || { echo "bench: no ray in .venv-ref (scripts/bootstrap)" >&2; exit 1; }
work="$(mktemp -d /tmp/tlraybench.XXXXXX)"
trap 'rm -rf "$work"' EXIT

"$py" - "$bin" "$work" "${RAY_BENCH_MERGE_RUNS:-500}" "${RAY_BENCH_DURATION:-600}" <<'PY'
import os, subprocess, sys, tempfile, time
from pathlib import Path

from ray.cluster_utils import Cluster

from trafficloop.ray import run_suite

binary, work, merge_runs, duration = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
ROAD = """name = "{name}"
duration_s = {duration}
warmup_s = {warmup}
seeds = [0]
[map]
generator = "road"
length = 300
lanes = 2
[demand]
default_per_hour = {demand}
"""


def suite(folder, name, seeds, duration, warmup, demand=2400):
    folder.mkdir(parents=True)
    (folder / "road.toml").write_text(ROAD.format(name=name, duration=duration, warmup=warmup, demand=demand))
    s = folder / "suite.toml"
    s.write_text(f'name = "{name}"\nseeds = {list(range(seeds))}\nscenario_files = ["{folder / "road.toml"}"]\n')
    return s


def cli(*args):
    t = time.monotonic()
    o = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    if o.returncode != 0:
        sys.exit(f"bench: trafficloop {' '.join(map(str, args))} failed:\n{o.stderr}")
    return time.monotonic() - t


print(f"binary: {binary} ({'release' if '/release/' in binary else 'debug' if '/debug/' in binary else 'given'}), "
      f"{os.cpu_count()} cores")
bench = suite(work / "suite", "ray-bench", 8, duration, 10)
single = cli("run", bench, "-p", "cv,lane-follow", "--out", work / "single", "-q", "-j", 1)
cores = os.cpu_count() or 1
single_all = cli("run", bench, "-p", "cv,lane-follow", "--out", work / "single-all", "-q", "-j", cores)

times, same = {}, {}
for nodes in (1, 2):
    temp = Path(f"/tmp/tlrb{nodes}-{os.getpid()}")
    # Ray records the head's address in <tmp>/ray/ray_current_cluster whatever
    # temp_dir says, and fails when that folder is missing (a fresh machine).
    os.makedirs(os.path.join(tempfile.gettempdir(), "ray"), exist_ok=True)
    c = Cluster(initialize_head=True, head_node_args={"num_cpus": 0, "temp_dir": str(temp)})
    try:
        for _ in range(nodes):
            c.add_node(num_cpus=1, temp_dir=str(temp))
        c.wait_for_nodes()
        t = time.monotonic()
        run_suite(bench, 4, work / f"ray{nodes}", c.address, binary=binary, predictors="cv,lane-follow", quiet=True)
        times[nodes] = time.monotonic() - t
    finally:
        c.shutdown()
        subprocess.run(["rm", "-rf", str(temp)])
    same[nodes] = all((work / f"ray{nodes}" / n).read_bytes() == (work / "single" / n).read_bytes()
                      for n in ("forecasts.parquet", "tracks.parquet"))

print()
print(f"== one suite: 8 scenario runs (road, {duration} s + 10 s warm-up, cv + lane-follow), --shards 4 ==")
print(f"trafficloop run -j 1, no Ray          {single:7.1f} s")
print(f"trafficloop run -j {cores}, no Ray          {single_all:7.1f} s")
print(f"Ray, 1 worker node  (1 CPU)           {times[1]:7.1f} s")
print(f"Ray, 2 worker nodes (1 CPU each)      {times[2]:7.1f} s")
print(f"ratio 1 node / 2 nodes                {times[1] / times[2]:7.2f}x")
merge8 = cli("merge", work / "ray2", *[work / "ray2" / "shards" / str(i) for i in range(4)], "-q", "--overwrite")
print(f"(of a Ray time: the merge of its 4 shards {merge8:5.2f} s)")
for nodes in (1, 2):
    if not same[nodes]:
        print(f"WARNING: the merged tables of the {nodes}-node run differ from the single-machine run's")

tiny = suite(work / "tiny", "merge-bench", merge_runs, 15, 5, demand=1200)
shard_dirs = [work / "tiny-shards" / str(i) for i in range(4)]
t = time.monotonic()
for i, d in enumerate(shard_dirs):
    cli("run", tiny, "-p", "cv", "--shard", f"{i}/4", "--out", d, "-q")
made = time.monotonic() - t
merges = [cli("merge", work / "merged", *shard_dirs, "-q", *(["--overwrite"] if k else [])) for k in range(3)]
best = min(merges)
runs = len(list((work / "merged" / "scenarios").iterdir()))
assert runs == merge_runs, (runs, merge_runs)
print()
print(f"== trafficloop merge: {runs} tiny scenario runs (road, 15 s + 5 s warm-up, cv) in 4 shards (made in {made:.0f} s) ==")
print(f"merge, best of 3                      {best:7.2f} s  (all: {', '.join(f'{m:.2f}' for m in merges)})")
print(f"merge per 1,000 scenario runs         {best * 1000 / runs:7.2f} s")
PY
