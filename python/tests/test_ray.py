"""``python -m trafficloop.ray`` on a real two-node Ray cluster on this
machine: the merged result of a sharded run is the single-machine run (timings
aside), with shared and node-local storage, with a Ray worker killed mid-run,
and the errors are clear.

Needs the trafficloop binary (``cargo build``; ``$TRAFFICLOOP_BIN`` to name
another) and Ray (``scripts/bootstrap``)."""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from trafficloop.ray import RayRunError, node_shard_dir, run_suite

TARGET = os.environ.get("CARGO_TARGET_DIR") or os.path.join(os.path.expanduser("~"), ".cache", "trafficloop", "target")
BIN = os.environ.get("TRAFFICLOOP_BIN") or os.path.join(TARGET, "debug", "trafficloop")
PREDICTORS = "cv,lane-follow"
SEEDS = 8
TIMING = {"wall_s", "latency_ms_per_scene"}
# A run's result.json also times its predictors (`latency.seconds`).
RUN_TIMING = TIMING | {"seconds"}

# A short single-road scenario (rapier backend), about a second a run with
# the debug build; the suite runs it for SEEDS seeds.
ROAD = """\
name = "ray_road"
description = "short busy straight road for the Ray tests"
duration_s = {duration}
warmup_s = 10
seeds = [0]

[map]
generator = "road"
length = 300
lanes = 2

[demand]
default_per_hour = 2400
"""


def write_suite(folder: Path, duration: int = 90, seeds: int = SEEDS) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    road = folder / "road.toml"
    road.write_text(ROAD.format(duration=duration))
    suite = folder / "suite.toml"
    suite.write_text(
        f'name = "ray-test"\nseeds = {list(range(seeds))}\nscenario_files = [{json.dumps(str(road))}]\n'
    )
    return suite


def without_timing(x, timing=TIMING):
    if isinstance(x, dict):
        return {k: without_timing(v, timing) for k, v in x.items() if k not in timing}
    if isinstance(x, list):
        return [without_timing(v, timing) for v in x]
    return x


def first_difference(a, b, path="$"):
    """Where two JSON values first differ (None if they do not)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if list(a) != list(b):
            return f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            d = first_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} items != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


def scenario_order(table_path: Path):
    """The scenario runs of a joined table in the order they appear."""
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    t = pq.read_table(table_path, columns=["scenario"])
    return pc.unique(t["scenario"]).to_pylist()


def finished(shard: Path) -> dict:
    """``{run: (inode, mtime_ns)}`` of the finished runs of a run folder."""
    out = {}
    for r in sorted((shard / "scenarios").glob("*/result.json")):
        st = r.stat()
        out[r.parent.name] = (st.st_ino, st.st_mtime_ns)
    return out


def assert_same_run(merged: Path, reference: Path) -> None:
    """``merged`` holds what the single-machine run ``reference`` wrote,
    timings aside: summary.json, the joined tables, and every file of every
    scenario run."""
    ref = without_timing(json.loads((reference / "summary.json").read_text()))
    got = without_timing(json.loads((merged / "summary.json").read_text()))
    assert got == ref, f"{merged}/summary.json differs from the single-machine one at {first_difference(got, ref)}"
    for name in ("forecasts.parquet", "tracks.parquet"):
        a, b = (merged / name).read_bytes(), (reference / name).read_bytes()
        if name == "tracks.parquet" and a != b:
            assert scenario_order(merged / name) == scenario_order(reference / name), f"{merged / name}: runs out of order"
        assert a == b, f"{merged / name} ({len(a)} bytes) differs from the single-machine {name} ({len(b)} bytes)"
    runs = sorted(p.name for p in (reference / "scenarios").iterdir())
    assert sorted(p.name for p in (merged / "scenarios").iterdir()) == runs
    for run in runs:
        files = sorted(p.name for p in (reference / "scenarios" / run).iterdir())
        assert sorted(p.name for p in (merged / "scenarios" / run).iterdir()) == files, run
        for f in files:
            a, b = merged / "scenarios" / run / f, reference / "scenarios" / run / f
            if f == "result.json":
                x = without_timing(json.loads(a.read_text()), RUN_TIMING)
                y = without_timing(json.loads(b.read_text()), RUN_TIMING)
                assert x == y, f"{a} differs from the single-machine one at {first_difference(x, y)}"
            else:
                assert a.read_bytes() == b.read_bytes(), f"{a} differs from the single-machine run's"


def launcher(suite: Path, shards: int, out: Path, cluster, *extra: str, wait: bool = True):
    cmd = [sys.executable, "-m", "trafficloop.ray", str(suite), "--shards", str(shards), "--out", str(out),
           "--address", cluster.address, "--binary", BIN, "-p", PREDICTORS, *extra]
    if not wait:
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=240)


@pytest.fixture(scope="module")
def binary():
    if not os.path.isfile(BIN):
        pytest.fail(f"no trafficloop binary at {BIN}: run `cargo build` (or set TRAFFICLOOP_BIN)")
    return BIN


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    return write_suite(tmp_path_factory.mktemp("suite"))


@pytest.fixture(scope="module")
def reference(binary, suite, tmp_path_factory):
    """The single-machine run of ``suite``."""
    out = tmp_path_factory.mktemp("reference") / "run"
    o = subprocess.run([binary, "run", str(suite), "-p", PREDICTORS, "--out", str(out), "-q"],
                       capture_output=True, text=True, timeout=240)
    assert o.returncode == 0, o.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert not summary.get("failed"), summary.get("failed")
    assert len(list((out / "scenarios").iterdir())) == SEEDS
    import pyarrow.parquet as pq

    # Something to compare: scored forecasts and simulated tracks.
    assert pq.read_metadata(out / "forecasts.parquet").num_rows > 0
    assert pq.read_metadata(out / "tracks.parquet").num_rows > 0
    return out


@pytest.fixture(scope="module")
def cluster():
    """A Ray cluster of two nodes (head + one worker, one CPU each) on this
    machine, with a private temp dir; shut down at the end.

    Its raylets do not kill the process group of a dead worker (Ray's own
    cleanup), so only the launcher's PR_SET_PDEATHSIG keeps a killed
    worker's trafficloop child from living on."""
    from ray.cluster_utils import Cluster

    temp = tempfile.mkdtemp(prefix="tlray-", dir="/tmp")  # short: Ray puts sockets in it
    saved = os.environ.get("RAY_process_group_cleanup_enabled")
    os.environ["RAY_process_group_cleanup_enabled"] = "0"  # read by the raylets at start
    c = None
    try:
        try:
            # Ray records the head's address in <tmp>/ray/ray_current_cluster whatever
            # temp_dir says, and fails when that folder is missing (a fresh machine).
            os.makedirs(os.path.join(tempfile.gettempdir(), "ray"), exist_ok=True)
            c = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "temp_dir": temp},
                        shutdown_at_exit=True)
            c.add_node(num_cpus=1, temp_dir=temp)
            c.wait_for_nodes()
        finally:
            if saved is None:
                os.environ.pop("RAY_process_group_cleanup_enabled", None)
            else:
                os.environ["RAY_process_group_cleanup_enabled"] = saved
        yield c
    finally:
        if c is not None:
            c.shutdown()
        shutil.rmtree(temp, ignore_errors=True)


def test_two_and_three_shards_merge_to_the_single_machine_run(binary, suite, reference, cluster, tmp_path):
    out2 = tmp_path / "n2"
    o = launcher(suite, 2, out2, cluster)
    assert o.returncode == 0, o.stderr
    assert o.stdout.strip() == str(out2 / "summary.json")
    assert "Traceback" not in o.stderr, o.stderr
    assert f"{SEEDS} scenario runs in 2 shards (0 resumed)" in o.stderr, o.stderr
    # Each node ran one shard (SPREAD over two one-CPU nodes).
    nodes = re.findall(r"shard (\d)/2 done on \S+ \(node (\w+)\)", o.stderr)
    assert sorted(i for i, _ in nodes) == ["0", "1"] and len({n for _, n in nodes}) == 2, o.stderr
    assert_same_run(out2, reference)
    assert {p.name for p in (out2 / "shards").iterdir()} == {"0", "1"}

    # A second run into the same folder is refused before anything runs...
    o = launcher(suite, 2, out2, cluster, "-q")
    assert o.returncode == 1 and "already holds merged results" in o.stderr, o.stderr
    assert "Traceback" not in o.stderr, o.stderr

    out3 = tmp_path / "n3"
    assert run_suite(suite, 3, out3, cluster.address, binary=binary, predictors=PREDICTORS,
                     quiet=True) == out3 / "summary.json"
    assert_same_run(out3, reference)
    before = {i: finished(out3 / "shards" / str(i)) for i in range(3)}
    assert sum(len(b) for b in before.values()) == SEEDS and all(before.values())
    # ... and with --overwrite it resumes every run (none is recomputed) and merges again.
    assert run_suite(suite, 3, out3, cluster.address, binary=binary, predictors=PREDICTORS,
                     overwrite=True, quiet=True) == out3 / "summary.json"
    assert {i: finished(out3 / "shards" / str(i)) for i in range(3)} == before
    assert_same_run(out3, reference)


def proc_args(pid: str):
    with open(f"/proc/{pid}/cmdline", "rb") as f:
        return [a.decode(errors="replace") for a in f.read().split(b"\0") if a]


def parent_of(pid: int) -> int:
    with open(f"/proc/{pid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[1])


def is_dead(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except FileNotFoundError:
        return True


def shard_child(binary: str, shard_dir: Path, index: int, shards: int):
    """The pid of the ``trafficloop run --shard index/shards`` writing ``shard_dir``."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            args = proc_args(pid)
        except OSError:
            continue
        if (binary in args and "run" in args and "--shard" in args and f"{index}/{shards}" in args
                and str(shard_dir) in args):
            return int(pid)
    return None


def test_a_killed_worker_is_retried_and_keeps_the_finished_runs(binary, suite, reference, cluster, tmp_path):
    out = tmp_path / "killed"
    p = launcher(suite, 2, out, cluster, wait=False)
    try:
        dirs = [out / "shards" / str(i) for i in range(2)]
        deadline = time.monotonic() + 120
        victim = None
        while victim is None:
            assert p.poll() is None, f"the launcher ended before a shard finished a run: {p.communicate()}"
            assert time.monotonic() < deadline, "no shard finished a run in 120 s"
            for i, d in enumerate(dirs):
                if finished(d) and not (d / "shard.json").exists():
                    victim = i
                    break
            else:
                time.sleep(0.01)
        child = shard_child(binary, dirs[victim], victim, 2)
        assert child is not None, f"no `trafficloop run --shard {victim}/2` process"
        worker = parent_of(child)
        assert " ".join(proc_args(str(worker))).startswith("ray::"), proc_args(str(worker))
        os.kill(worker, signal.SIGKILL)
        # The CLI child dies with its worker (PR_SET_PDEATHSIG: at once), so
        # no orphan keeps writing the shard while Ray retries it.
        t = time.monotonic()
        while not is_dead(child):
            assert time.monotonic() - t < 1, f"trafficloop {child} outlived its Ray worker {worker}"
            time.sleep(0.005)
        kept = finished(dirs[victim])
        stdout, stderr = p.communicate(timeout=240)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 0, stderr
    assert_same_run(out, reference)
    after = finished(dirs[victim])
    # Killed mid-shard: it had runs left, and the retry resumed the finished ones...
    assert 0 < len(kept) < len(after), (kept, after)
    m = re.search(rf"shard {victim}/2 done on \S+ \(node \w+\): (\d+) scenario runs \((\d+) resumed\)", stderr)
    assert m, stderr
    assert int(m.group(1)) == len(after) and int(m.group(2)) >= len(kept), stderr
    # ... without recomputing them.
    assert {r: after[r] for r in kept} == kept


def test_node_local_storage_merges_to_the_single_machine_run(binary, suite, reference, cluster, tmp_path):
    out = tmp_path / "node"
    summary = run_suite(suite, 2, out, cluster.address, binary=binary, predictors=PREDICTORS,
                        storage="node", quiet=True)
    assert summary == out / "summary.json"
    assert_same_run(out, reference)
    for i in range(2):
        assert (out / "shards" / str(i) / "shard.json").is_file()
        # The node-local folder is gone once its shard is back.
        assert not os.path.exists(node_shard_dir(out, 2, i))


def test_a_failing_shard_is_reported_with_the_cli_message(binary, suite, cluster, tmp_path):
    o = launcher(suite, 2, tmp_path / "bad", cluster, "-q", "--", "--no-such-flag")
    assert o.returncode == 1, o.stderr
    assert "2 of 2 shards failed" in o.stderr and "--no-such-flag" in o.stderr, o.stderr
    assert "exited with status" in o.stderr and "Traceback" not in o.stderr, o.stderr
    assert not (tmp_path / "bad" / "summary.json").exists()
    with pytest.raises(RayRunError, match="no-such-predictor"):
        run_suite(suite, 2, tmp_path / "bad2", cluster.address, binary=binary,
                  predictors="cv,no-such-predictor", quiet=True)


def test_a_missing_binary_or_ray_is_a_clear_error(suite, tmp_path):
    o = subprocess.run([sys.executable, "-m", "trafficloop.ray", str(suite), "--shards", "2", "--out",
                        str(tmp_path / "x"), "--binary", str(tmp_path / "nope")], capture_output=True, text=True)
    assert o.returncode == 1 and "no such executable" in o.stderr and "cargo build" in o.stderr, o.stderr
    assert "Traceback" not in o.stderr, o.stderr
    code = ("import sys; sys.modules['ray'] = None\n"
            "from trafficloop.ray import main\n"
            f"sys.exit(main([{str(suite)!r}, '--shards', '2', '--out', {str(tmp_path / 'y')!r}, '--binary', {sys.executable!r}]))")
    o = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert o.returncode == 1 and "pip install ray==2.60.0" in o.stderr, o.stderr
    assert "Traceback" not in o.stderr, o.stderr
    # import trafficloop does not import ray.
    o = subprocess.run([sys.executable, "-c", "import sys, trafficloop; print('ray' in sys.modules)"],
                       capture_output=True, text=True)
    assert o.stdout.strip() == "False", o.stderr


def test_the_cli_child_dies_with_its_parent(tmp_path):
    """``_die_with_parent``: killing the process that started the child kills the child."""
    code = ("import subprocess, sys, time\n"
            "from trafficloop.ray import _die_with_parent\n"
            "p = subprocess.Popen(['sleep', '60'], preexec_fn=_die_with_parent())\n"
            "print(p.pid, flush=True)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        child = int(parent.stdout.readline())
        assert not is_dead(child)
        parent.kill()
        parent.wait()
        t = time.monotonic()
        while not is_dead(child):
            assert time.monotonic() - t < 5, "the child outlived its parent"
            time.sleep(0.01)
    finally:
        parent.kill()
        parent.wait()
