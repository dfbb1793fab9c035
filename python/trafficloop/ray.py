"""``python -m trafficloop.ray SUITE --shards N --out DIR``: one suite, sharded
over a Ray cluster.

Each of the N shards is one Ray task that runs ``trafficloop run SUITE
--shard i/N --out DIR/shards/<i> --resume -q`` as a subprocess; when all
have finished, ``trafficloop merge`` writes ``DIR`` exactly as one
``trafficloop run`` of the whole suite would have (timings aside).

- **Paths**: the ``trafficloop`` binary, the suite (and its scenario files)
  and any ``--checkpoint`` must be at the same absolute path on every node
  and on the driver, which runs the merge. The nodes need Ray (the driver's
  version and Python), not this package: the task code travels with the task.
- **Storage**: ``shared`` (default): ``DIR`` is on storage every node and the
  driver see, and each shard writes ``DIR/shards/<i>`` directly. ``node``:
  each task writes a node-local folder (``<tmp>/trafficloop-ray/...``) and
  sends the finished shard back as a tar archive, which the driver unpacks
  into ``DIR/shards/<i>``.
- **Retries**: a task whose worker or node dies is run again by Ray (up to
  ``--max-retries`` times). Every attempt passes ``--resume``, so the
  scenario runs the shard had finished are kept and only the others run
  again; the CLI child dies with its worker, so an attempt never races an
  orphan of the one before. A CLI that exits non-zero is not retried: the
  shard fails with the CLI's message. Running the same command again
  resumes every shard the same way.

The Python API is :func:`run_suite`. Ray is imported only when it is used.
"""
from __future__ import annotations

import argparse
import ctypes
import hashlib
import io
import os
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Union

RAY_VERSION = "2.60.0"
STORAGE_MODES = ("shared", "node")
# How long a shard waits for the lock of its folder (held, e.g., by the CLI
# child of an attempt that is still dying) before it gives up.
LOCK_WAIT_S = 60.0
STDERR_TAIL_LINES = 40

PathLike = Union[str, "os.PathLike[str]"]


class RayRunError(RuntimeError):
    """A sharded run that could not start or could not finish; the message
    says why and what to do."""


class ShardFailed(RuntimeError):
    """Raised in a Ray task when its shard cannot finish (not retried)."""


# --------------------------------------------------------------------------
# What runs on the nodes. Self-contained: standard library only, plus ray.
# --------------------------------------------------------------------------


def _finished_runs(shard_dir: str) -> List[str]:
    """The finished scenario runs of a run folder (``scenarios/*/result.json``)."""
    scenarios = os.path.join(shard_dir, "scenarios")
    try:
        names = os.listdir(scenarios)
    except OSError:
        return []
    return sorted(n for n in names if os.path.isfile(os.path.join(scenarios, n, "result.json")))


def node_shard_dir(out: PathLike, shards: int, index: int, base: Optional[str] = None) -> str:
    """The node-local folder of shard ``index`` of ``shards`` for ``--storage
    node``: ``<tmp>/trafficloop-ray/<hash of DIR and N>/<index>``. Stable, so
    a retry on the same node resumes what the attempt before it finished."""
    key = hashlib.sha256(f"{os.path.abspath(out)}\0{shards}".encode()).hexdigest()[:16]
    root = base if base is not None else tempfile.gettempdir()
    return os.path.join(root, "trafficloop-ray", key, str(index))


def _die_with_parent():
    """A ``preexec_fn`` that makes the child get SIGKILL when this process
    (the Ray worker) dies (Linux ``PR_SET_PDEATHSIG``); None elsewhere."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong]
    prctl.restype = ctypes.c_int
    parent = os.getpid()
    pr_set_pdeathsig = 1

    def preexec():
        prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
        # The worker may have died between fork and prctl.
        if os.getppid() != parent:
            os._exit(1)

    return preexec


def _tail(data: bytes, lines: int = STDERR_TAIL_LINES) -> str:
    text = data.decode("utf-8", "replace").rstrip()
    return "\n".join(text.splitlines()[-lines:])


def _run_cli(cmd: List[str]) -> "tuple[int, str]":
    """Runs ``cmd``, the child bound to this process's life; returns its exit
    status and the tail of its stderr (and stdout)."""
    with tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(
            cmd, stdin=subprocess.DEVNULL, stdout=err, stderr=err, preexec_fn=_die_with_parent()
        )
        try:
            code = proc.wait()
        except BaseException:
            # Cancelled (ray.cancel) or interrupted: stop the child, which
            # keeps what it finished, before this attempt ends.
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            raise
        err.seek(max(0, os.fstat(err.fileno()).st_size - 65536))
        return code, _tail(err.read())


def _pack(folder: str) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w") as tar:
        tar.add(folder, arcname=".")
    return buf.getvalue()


def _unpack(archive: bytes, dest: str) -> None:
    """Unpacks a shard archive into ``dest`` (replacing it) via a sibling
    temporary folder, so ``dest`` is either the old folder or the whole new one."""
    parent = os.path.dirname(dest)
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(dest)}.", dir=parent)
    try:
        with tarfile.open(fileobj=io.BytesIO(archive), mode="r") as tar:
            if hasattr(tarfile, "data_filter"):
                tar.extractall(tmp, filter="data")
            else:  # Python < 3.11.4 / 3.10.12: archives come from our own tasks
                tar.extractall(tmp)
        if os.path.lexists(dest):
            shutil.rmtree(dest)
        os.rename(tmp, dest)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _run_shard(spec: dict, seed: Optional[bytes] = None) -> dict:
    """The Ray task: runs shard ``spec['index']`` of ``spec['shards']``.

    Returns ``{"index", "host", "node", "runs", "resumed", "seconds"}`` and,
    with node storage, ``"archive"`` (the finished shard folder as tar bytes).
    ``seed`` (node storage only) is an archive of the shard as the driver
    already has it, unpacked first when this node has no folder of its own.
    """
    started = time.monotonic()
    index, shards = spec["index"], spec["shards"]
    host = socket.gethostname()
    where = f"shard {index}/{shards} on {host}"
    try:
        import ray

        node = ray.get_runtime_context().get_node_id()
    except Exception:  # pragma: no cover - outside a Ray worker
        node = ""
    for what, path in (("binary", spec["binary"]), ("suite", spec["suite"])):
        if not os.path.isfile(path):
            raise ShardFailed(
                f"{where}: no {what} at {path}; the trafficloop binary and the suite must be "
                "at the same absolute path on every node"
            )
    if spec["storage"] == "node":
        shard_dir = node_shard_dir(spec["out"], shards, index)
        if seed is not None and not os.path.isdir(shard_dir):
            _unpack(seed, shard_dir)
    else:
        shard_dir = spec["shard_dir"]
    resumed = len(_finished_runs(shard_dir))
    cmd = [spec["binary"], "run", spec["suite"], "--shard", f"{index}/{shards}", "--out", shard_dir,
           "--resume", "-q", "-j", str(spec["jobs"])] + list(spec["run_args"])
    deadline = time.monotonic() + LOCK_WAIT_S
    while True:
        code, tail = _run_cli(cmd)
        if code == 0:
            break
        if "another trafficloop" in tail and time.monotonic() < deadline:
            time.sleep(1.0)
            continue
        raise ShardFailed(f"{where}: `trafficloop run --shard {index}/{shards}` exited with status {code}:\n{tail}")
    result = {
        "index": index,
        "host": host,
        "node": node,
        "runs": len(_finished_runs(shard_dir)),
        "resumed": resumed,
        "seconds": time.monotonic() - started,
    }
    if spec["storage"] == "node":
        result["archive"] = _pack(shard_dir)
        shutil.rmtree(shard_dir, ignore_errors=True)
        try:
            os.rmdir(os.path.dirname(shard_dir))  # once the last shard of DIR on this node is gone
        except OSError:
            pass
    return result


# --------------------------------------------------------------------------
# The driver.
# --------------------------------------------------------------------------


def _import_ray():
    try:
        import ray
    except ImportError as e:
        raise RayRunError(
            f"Ray is not installed in this Python ({sys.executable}): {e}; "
            f"pip install ray=={RAY_VERSION}"
        ) from None
    return ray


def resolve_binary(binary: Optional[PathLike] = None) -> str:
    """The absolute path of the trafficloop binary: ``binary``, else
    ``$TRAFFICLOOP_BIN``, else ``trafficloop`` on PATH."""
    given = os.fspath(binary) if binary is not None else os.environ.get("TRAFFICLOOP_BIN") or None
    source = "--binary" if binary is not None else "$TRAFFICLOOP_BIN"
    if given is None:
        found = shutil.which("trafficloop")
        if found is None:
            raise RayRunError(
                "no trafficloop binary: pass --binary PATH, set $TRAFFICLOOP_BIN, or put trafficloop "
                "on PATH (build it with `cargo build --release`)"
            )
        given, source = found, "PATH"
    elif os.sep not in given:
        given = shutil.which(given) or given
    path = os.path.abspath(given)
    if not os.path.isfile(path) or not os.access(path, os.X_OK):
        raise RayRunError(f"{path} ({source}): no such executable; build it with `cargo build --release`")
    return path


class _Progress:
    """The one-line progress on stderr: rewritten in place on a terminal,
    a new line per change otherwise."""

    LOG_EVERY_S = 5.0

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.last = ""
        self.key = ""
        self.next_log = 0.0
        self.shown = False

    def show(self, line: str, key: str) -> None:
        """Shows ``line`` if ``key`` (the line without its clock) changed;
        off a terminal at most every ``LOG_EVERY_S`` seconds."""
        if self.quiet:
            return
        now = time.monotonic()
        if self.tty:
            if line != self.last:
                sys.stderr.write("\r\033[K" + line)
                self.shown = True
        elif key != self.key and now >= self.next_log:
            sys.stderr.write(line + "\n")
            self.key, self.next_log = key, now + self.LOG_EVERY_S
        else:
            return
        self.last = line
        sys.stderr.flush()

    def say(self, line: str) -> None:
        """A line of its own (above the progress line on a terminal)."""
        if self.quiet:
            return
        if self.shown:
            sys.stderr.write("\r\033[K")
        sys.stderr.write(line + "\n")
        if self.shown and self.last:
            sys.stderr.write(self.last)
        self.key = ""
        sys.stderr.flush()

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.shown = False


def _failure(ray, err: Exception, max_retries: int) -> str:
    """What to tell the user about a shard whose task raised ``err``."""
    if isinstance(err, ray.exceptions.RayTaskError):
        cause = getattr(err, "cause", None)
        if cause is not None and type(cause).__name__ == "ShardFailed":
            return str(cause)
        return str(cause if cause is not None else err).strip()
    if isinstance(err, ray.exceptions.TaskCancelledError):
        return "cancelled"
    if isinstance(err, (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError,
                        ray.exceptions.LocalRayletDiedError, ray.exceptions.OutOfMemoryError)):
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        return f"its Ray worker died and {max_retries} retries did not finish it ({type(err).__name__}: {first})"
    return f"{type(err).__name__}: {err}".strip()


def run_suite(
    suite: PathLike,
    shards: int,
    out: PathLike,
    address: Optional[str] = None,
    *,
    binary: Optional[PathLike] = None,
    predictors: Union[None, str, Sequence[str]] = None,
    checkpoint: Optional[PathLike] = None,
    rrd: bool = False,
    cpus_per_shard: float = 1,
    storage: str = "shared",
    max_retries: int = 3,
    overwrite: bool = False,
    run_args: Sequence[str] = (),
    quiet: bool = False,
) -> Path:
    """Runs ``suite`` as ``shards`` Ray tasks and merges them into ``out``;
    returns the path of the merged ``summary.json``.

    ``address``: passed to ``ray.init`` (``"auto"``, ``"ray://host:port"``, a
    GCS ``host:port``); None connects to ``$RAY_ADDRESS`` or the cluster
    started on this machine, else starts a local one. An already initialised
    Ray is used as it is. ``binary``: the trafficloop binary (default
    ``$TRAFFICLOOP_BIN``, else ``trafficloop`` on PATH). ``predictors``,
    ``checkpoint``, ``rrd``: as ``trafficloop run -p/--checkpoint/--rrd``;
    ``run_args``: more ``trafficloop run`` arguments. ``cpus_per_shard``: the
    Ray CPUs of each task, and its ``-j``. ``storage``: ``"shared"`` or
    ``"node"`` (see the module docstring). ``max_retries``: Ray retries of
    a task whose worker died. ``overwrite``: replace merged results already
    in ``out``. Raises :class:`RayRunError` when the run cannot finish.
    """
    if int(shards) != shards or shards < 1:
        raise RayRunError(f"--shards {shards}: must be a positive whole number")
    shards = int(shards)
    if storage not in STORAGE_MODES:
        raise RayRunError(f"--storage {storage!r}: expected one of {', '.join(STORAGE_MODES)}")
    if cpus_per_shard <= 0:
        raise RayRunError(f"--cpus-per-shard {cpus_per_shard}: must be positive")
    if max_retries < 0:
        raise RayRunError(f"--max-retries {max_retries}: must be 0 or more")
    exe = resolve_binary(binary)
    suite_path = os.path.abspath(os.fspath(suite))
    if not os.path.isfile(suite_path):
        raise RayRunError(f"{suite_path}: no such suite file")
    out_dir = os.path.abspath(os.fspath(out))
    if os.path.exists(os.path.join(out_dir, "summary.json")) and not overwrite:
        raise RayRunError(
            f"{out_dir} already holds merged results (summary.json); use --overwrite to run and merge "
            "again, or a new --out"
        )
    args: List[str] = []
    if predictors:
        names = predictors.split(",") if isinstance(predictors, str) else list(predictors)
        args += ["-p", ",".join(n.strip() for n in names if n.strip())]
    if checkpoint is not None:
        ckpt = os.path.abspath(os.fspath(checkpoint))
        if not os.path.isfile(ckpt):
            raise RayRunError(f"{ckpt}: no such checkpoint")
        args += ["--checkpoint", ckpt]
    if rrd:
        args.append("--rrd")
    args += list(run_args)
    ray = _import_ray()
    shards_root = os.path.join(out_dir, "shards")
    shard_dirs = [os.path.join(shards_root, str(i)) for i in range(shards)]
    os.makedirs(shards_root, exist_ok=True)
    started = time.monotonic()
    progress = _Progress(quiet)
    initialised_here = False
    if not ray.is_initialized():
        kwargs: Dict[str, object] = {}
        if not (address or "").startswith("ray://"):
            kwargs = {"log_to_driver": not quiet, "logging_level": "ERROR" if quiet else "WARNING"}
        try:
            ray.init(address=address, **kwargs)
        except Exception as e:  # ConnectionError, ValueError, a missing ray[client], ...
            raise RayRunError(f"cannot connect to Ray at {address or '(default)'}: {e}") from None
        initialised_here = True
    try:
        # The task code travels by value, so the nodes need Ray, not trafficloop.
        module = sys.modules[__name__]
        if __name__ != "__main__":
            ray.cloudpickle.register_pickle_by_value(module)
        task = ray.remote(_run_shard)
        jobs = max(1, int(cpus_per_shard))
        _warn_if_unschedulable(ray, cpus_per_shard, progress)
        pending = {}
        for i in range(shards):
            spec = {"index": i, "shards": shards, "binary": exe, "suite": suite_path, "out": out_dir,
                    "shard_dir": shard_dirs[i], "storage": storage, "jobs": jobs, "run_args": args}
            seed = None
            if storage == "node" and _finished_runs(shard_dirs[i]):
                seed = ray.put(_pack(shard_dirs[i]))
            ref = task.options(
                name=f"trafficloop shard {i}/{shards}",
                num_cpus=cpus_per_shard,
                max_retries=max_retries,
                retry_exceptions=False,
                scheduling_strategy="SPREAD",
            ).remote(spec, seed)
            pending[ref] = i
        results: Dict[int, dict] = {}
        failures: Dict[int, str] = {}
        next_count, count_cost = 0.0, 0.0
        runs = 0
        try:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
                for ref in ready:
                    i = pending.pop(ref)
                    try:
                        res = ray.get(ref)
                    except ray.exceptions.RayError as e:
                        failures[i] = _failure(ray, e, max_retries)
                        progress.say(f"trafficloop.ray: shard {i}/{shards} failed: {failures[i]}")
                        continue
                    if storage == "node":
                        _unpack(res.pop("archive"), shard_dirs[i])
                    results[i] = res
                    progress.say(
                        f"trafficloop.ray: shard {i}/{shards} done on {res['host']} (node {res['node'][:8]}): "
                        f"{res['runs']} scenario runs "
                        f"({res['resumed']} resumed) in {res['seconds']:.1f} s"
                    )
                if not quiet:
                    now = time.monotonic()
                    if storage == "shared" and (ready or now >= next_count):
                        t = time.monotonic()
                        runs = sum(len(_finished_runs(d)) for d in shard_dirs)
                        count_cost = time.monotonic() - t
                        next_count = now + max(1.0, 20 * count_cost)
                    elif storage == "node":
                        runs = sum(r["runs"] for r in results.values())
                    done = len(results) + len(failures)
                    line = f"trafficloop.ray: shards {done}/{shards} done, {runs} scenario runs finished"
                    if failures:
                        line += f", {len(failures)} shards failed"
                    progress.show(line + f" ({time.monotonic() - started:.0f} s)", line)
        except KeyboardInterrupt:
            for ref in pending:
                ray.cancel(ref, force=True)
            progress.close()
            raise RayRunError(
                "interrupted; the finished scenario runs are kept, run the same command again to resume"
            ) from None
        progress.close()
        if failures:
            lines = [f"{len(failures)} of {shards} shards failed:"]
            lines += [f"- {failures[i]}" for i in sorted(failures)]
            lines.append("The finished scenario runs are kept (in " + (
                shards_root if storage == "shared" else "the shards' node-local folders and "
                + shards_root) + "); run the same command again to resume.")
            raise RayRunError("\n".join(lines))
    finally:
        progress.close()
        if initialised_here:
            ray.shutdown()

    cmd = [exe, "merge", out_dir, *shard_dirs, "-q"] + (["--overwrite"] if overwrite else [])
    proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if proc.returncode != 0:
        raise RayRunError(
            f"`trafficloop merge` exited with status {proc.returncode}:\n"
            + _tail(proc.stderr + proc.stdout)
        )
    summary = Path(out_dir) / "summary.json"
    if not summary.is_file():
        raise RayRunError(f"`trafficloop merge` succeeded but wrote no {summary}")
    if not quiet:
        total = sum(r["runs"] for r in results.values())
        resumed = sum(r["resumed"] for r in results.values())
        sys.stderr.write(
            f"trafficloop.ray: {total} scenario runs in {shards} shards ({resumed} resumed) -> {out_dir} "
            f"({time.monotonic() - started:.1f} s)\n"
        )
    return summary


def _warn_if_unschedulable(ray, cpus: float, progress: _Progress) -> None:
    """Says so when no live node has ``cpus`` CPUs (the tasks would wait
    for one, e.g. from an autoscaler)."""
    try:
        most = max((n.get("Resources", {}).get("CPU", 0.0) for n in ray.nodes() if n.get("Alive")), default=0.0)
    except Exception:
        return
    if most < cpus:
        progress.say(
            f"trafficloop.ray: warning: no node of the cluster has {cpus:g} CPUs (the largest has {most:g}); "
            "the shards wait until one joins (--cpus-per-shard)"
        )


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m trafficloop.ray``; returns the exit status."""
    p = argparse.ArgumentParser(
        prog="python -m trafficloop.ray",
        description="Run a trafficloop suite sharded over a Ray cluster, then merge the shards into --out.",
        epilog="Arguments after `--` go to every `trafficloop run`. The binary, the suite and "
        "--checkpoint must be at the same absolute path on every node. See python/README.md.",
    )
    p.add_argument("suite", help="suite file (.toml)")
    p.add_argument("--shards", type=int, required=True, help="number of shards (Ray tasks)")
    p.add_argument("--out", required=True, help="output folder: the merged run; the shards go to OUT/shards/<i>")
    p.add_argument("--address", default=None,
                   help="Ray address: auto, ray://host:port or host:port (default: $RAY_ADDRESS, "
                   "else the cluster started on this machine, else a local one)")
    p.add_argument("--binary", default=None, help="trafficloop binary (default: $TRAFFICLOOP_BIN, else trafficloop on PATH)")
    p.add_argument("-p", "--predictor", default=None, help="predictors, comma-separated (as trafficloop run -p)")
    p.add_argument("--checkpoint", default=None, help="DF-RNN checkpoint (as trafficloop run --checkpoint)")
    p.add_argument("--rrd", action="store_true", help="also write recording.rrd")
    p.add_argument("--cpus-per-shard", type=float, default=1, help="Ray CPUs per shard task, and its -j (default 1)")
    p.add_argument("--storage", choices=STORAGE_MODES, default="shared",
                   help="shared: OUT is on storage all nodes see (default); node: shards write node-local "
                   "folders and are sent back to the driver")
    p.add_argument("--max-retries", type=int, default=3, help="Ray retries of a shard whose worker died (default 3)")
    p.add_argument("--overwrite", action="store_true", help="replace merged results already in OUT")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress")
    argv = list(sys.argv[1:] if argv is None else argv)
    extra: List[str] = []
    if "--" in argv:
        cut = argv.index("--")
        argv, extra = argv[:cut], argv[cut + 1:]
    a = p.parse_args(argv)
    try:
        summary = run_suite(
            a.suite, a.shards, a.out, a.address, binary=a.binary, predictors=a.predictor,
            checkpoint=a.checkpoint, rrd=a.rrd, cpus_per_shard=a.cpus_per_shard, storage=a.storage,
            max_retries=a.max_retries, overwrite=a.overwrite, run_args=extra, quiet=a.quiet,
        )
    except RayRunError as e:
        sys.stderr.write(f"trafficloop.ray: error: {e}\n")
        return 1
    except KeyboardInterrupt:
        sys.stderr.write("trafficloop.ray: interrupted\n")
        return 130
    if not a.quiet:
        print(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
