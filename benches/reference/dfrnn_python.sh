#!/usr/bin/env bash
# The PyTorch DF-RNN (examples/python/dfrnn_torch.py) in trafficloop's loop
# beside the built-in `dfrnn`, with the same weights (exported from the
# checkpoint by `trafficloop export-weights`), on the same traffic: compares
# the two predictors' forecasts in forecasts.parquet row by row (same
# scenario, seed, made_at_step, agent_id) and prints the largest difference
# of the mode positions (m) and probabilities, and both latencies
# (summary.json latency_ms_per_scene). Exits 1 when a difference exceeds
# DFRNN_PYTHON_TOL (default 1e-4) or rows do not pair up.
#
# Needs .venv-torch (benches/reference/bench.sh creates it; here:
# python3 -m venv .venv-torch && .venv-torch/bin/pip install torch numpy pyarrow
# && .venv-torch/bin/pip install --no-deps -e python); without it the
# script says so and exits 0.
#
# Environment: SUITE (default scenarios/suites/smoke.toml), CHECKPOINT
# (default: the shipped one), TRAFFICLOOP_BIN (a built binary; default:
# `cargo build --release`), DFRNN_PYTHON_TOL, DFRNN_PYTHON_OPTIONS (extra
# `&key=value` options of the Python predictor, e.g. `&threads=2`),
# JOBS (worker threads of the run, default 1: one Python process serves
# every worker, so with more the Python latency includes waiting for the
# other workers' calls), KEEP=DIR (keep the run there).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
venv="$root/.venv-torch"
if ! "$venv/bin/python" -c "import torch, numpy, pyarrow, trafficloop" 2>/dev/null; then
  echo "skip: $venv lacks torch, numpy, pyarrow or trafficloop;" \
    "create it with: python3 -m venv .venv-torch && .venv-torch/bin/pip install torch numpy pyarrow" \
    "&& .venv-torch/bin/pip install --no-deps -e python"
  exit 0
fi
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$("$root/scripts/target-dir")}"
bin="${TRAFFICLOOP_BIN:-}"
if [ -z "$bin" ]; then
  cargo build --release --locked -q --bin trafficloop
  bin="$CARGO_TARGET_DIR/release/trafficloop"
fi
suite="${SUITE:-scenarios/suites/smoke.toml}"
tol="${DFRNN_PYTHON_TOL:-1e-4}"
if [ -n "${KEEP:-}" ]; then
  out="$KEEP"
  mkdir -p "$out"
else
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
fi

ckpt=()
[ -n "${CHECKPOINT:-}" ] && ckpt=(--checkpoint "$CHECKPOINT")
"$bin" export-weights "${ckpt[@]}" --out "$out/dfrnn.safetensors"
torch_p="python:examples/python/dfrnn_torch.py:DfRnn?weights=$out/dfrnn.safetensors${DFRNN_PYTHON_OPTIONS:-}"
echo "== trafficloop run $suite -p dfrnn,$torch_p =="
"$bin" run "$suite" -p "dfrnn,$torch_p" "${ckpt[@]}" --python "$venv/bin/python" \
  --out "$out/run" --overwrite --quiet --jobs "${JOBS:-1}"

"$venv/bin/python" - "$out/run" "dfrnn" "$torch_p" "$tol" <<'PY'
import json, sys
import numpy as np
import pyarrow.parquet as pq

run, ours, theirs, tol = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
t = pq.read_table(f"{run}/forecasts.parquet").to_pydict()
rows = {}
for i, p in enumerate(t["predictor"]):
    key = (t["scenario"][i], t["seed"][i], t["made_at_step"][i], t["agent_id"][i])
    rows.setdefault(p, {})[key] = i
a, b = rows.get(ours, {}), rows.get(theirs, {})
if not a or not b:
    sys.exit(f"forecasts.parquet has {len(a)} rows of {ours} and {len(b)} of {theirs}; predictors: {sorted(rows)}")
common = sorted(set(a) & set(b))
per = {}  # scenario -> [max |dpos|, max |dprob|, rows]
worst = (0.0, None)
for key in common:
    i, j = a[key], b[key]
    pos_a = np.array(t["modes_x"][i] + t["modes_y"][i])
    pos_b = np.array(t["modes_x"][j] + t["modes_y"][j])
    pr_a, pr_b = np.array(t["probabilities"][i]), np.array(t["probabilities"][j])
    if pos_a.shape != pos_b.shape or pr_a.shape != pr_b.shape:
        dpos = dprob = float("inf")
    else:
        dpos = float(np.max(np.abs(pos_a - pos_b))) if pos_a.size else 0.0
        dprob = float(np.max(np.abs(pr_a - pr_b))) if pr_a.size else 0.0
    s = per.setdefault(key[0], [0.0, 0.0, 0])
    s[0], s[1], s[2] = max(s[0], dpos), max(s[1], dprob), s[2] + 1
    if dpos > worst[0]:
        worst = (dpos, key)
summary = json.load(open(f"{run}/summary.json"))
lat = {p: summary["predictors"][p]["latency_ms_per_scene"] for p in (ours, theirs)}
print(f"{'scenario':<28} {'rows':>6} {'max |d pos| m':>14} {'max |d prob|':>13}")
for name, (dp, dq, n) in sorted(per.items()):
    print(f"{name:<28} {n:>6} {dp:>14.3e} {dq:>13.3e}")
max_pos = max(v[0] for v in per.values())
max_prob = max(v[1] for v in per.values())
only = len(set(a) ^ set(b))
print(f"paired rows: {len(common)} (unpaired: {only})")
print(f"max difference: positions {max_pos:.3e} m, probabilities {max_prob:.3e} (tolerance {tol:g})")
if worst[1] is not None:
    print(f"largest position difference at scenario {worst[1][0]} seed {worst[1][1]} step {worst[1][2]} agent {worst[1][3]}")
print(f"latency per scene: {ours} {lat[ours]:.2f} ms, PyTorch DF-RNN {lat[theirs]:.2f} ms")
ok = max_pos <= tol and max_prob <= tol and only == 0 and not summary["failed"]
if summary["failed"]:
    print("failed runs:", json.dumps(summary["failed"], indent=1)[:4000])
print("OK" if ok else "MISMATCH")
sys.exit(0 if ok else 1)
PY
