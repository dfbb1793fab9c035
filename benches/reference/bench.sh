#!/usr/bin/env bash
# DF-RNN side-by-side benchmark: the burn (Flex CPU) implementation
# (predictor/benches/dfrnn.rs) and the PyTorch eager reference of the same
# architecture and sizes (benches/reference/dfrnn_torch.py), one thread and
# all threads, in one session; prints the ratios.
#
# PyTorch goes into its own venv, .venv-torch (PyPI torch is a multi-GB
# install, so nothing else installs it). Environment: DFRNN_BENCH_INFER_ITERS,
# DFRNN_BENCH_TRAIN_ITERS (iterations per measurement), DFRNN_BENCH_ROUNDS
# (runs of both, alternating; ratios are the median over rounds, default 1),
# SKIP_TORCH=1 (Rust only).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$("$root/scripts/target-dir")}"
infer="${DFRNN_BENCH_INFER_ITERS:-30}"
train="${DFRNN_BENCH_TRAIN_ITERS:-5}"
threads="$(nproc)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

rounds="${DFRNN_BENCH_ROUNDS:-1}"
venv="$root/.venv-torch"
if [ "${SKIP_TORCH:-0}" != 1 ] && ! "$venv/bin/python" -c "import torch, numpy" 2>/dev/null; then
  echo "== installing torch + numpy into $venv (PyPI, several GB, once) =="
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet torch==2.15.0 numpy==2.4.6
fi
# Each round runs both implementations, one after the other; each
# implementation times its thread counts in turns, iteration by iteration.
for round in $(seq 1 "$rounds"); do
  echo "== round $round/$rounds: burn (Flex CPU) =="
  DFRNN_BENCH_INFER_ITERS="$infer" DFRNN_BENCH_TRAIN_ITERS="$train" \
    cargo bench -q -p trafficloop-predictor --bench dfrnn | tee "$out/rust.$round.txt"
  if [ "${SKIP_TORCH:-0}" = 1 ]; then
    continue
  fi
  echo "== round $round/$rounds: PyTorch eager (same architecture) =="
  # The same number of polylines as the scene the Rust bench built.
  polylines="$(sed -n 's/^RESULT .*"polylines":\([0-9]*\).*/\1/p' "$out/rust.$round.txt" | head -1)"
  "$venv/bin/python" benches/reference/dfrnn_torch.py --threads 1 "$threads" \
    --infer-iters "$infer" --train-iters "$train" --polylines "${polylines:-128}" | tee "$out/torch.$round.txt"
done
if [ "${SKIP_TORCH:-0}" = 1 ]; then
  echo "SKIP_TORCH=1: no PyTorch run, no ratios"
  exit 0
fi

echo "== ratios (PyTorch time / burn time; > 1 means burn is faster; median over rounds) =="
python3 - "$out" "$rounds" <<'PY'
import json, os, sys
def results(path):
    return {r["threads"]: r for r in (json.loads(l[7:]) for l in open(path) if l.startswith("RESULT "))}
out, rounds = sys.argv[1], int(sys.argv[2])
def median(xs):
    xs = sorted(xs)
    return xs[len(xs) // 2]
per = [(results(f"{out}/rust.{k}.txt"), results(f"{out}/torch.{k}.txt")) for k in range(1, rounds + 1)]
for t in sorted(set(per[0][0]) & set(per[0][1])):
    fwd = median([p[t]["forward_ms"] / r[t]["forward_ms"] for r, p in per])
    train = median([r[t]["train_scenes_per_s"] / p[t]["train_scenes_per_s"] for r, p in per])
    r, p = per[-1]
    print(f"{t:>2} thread(s): inference forward {p[t]['forward_ms']:.2f} ms (torch) / {r[t]['forward_ms']:.2f} ms (burn) = {fwd:.2f}x"
          f" | training {r[t]['train_scenes_per_s']:.1f} (burn) / {p[t]['train_scenes_per_s']:.1f} (torch) scenes/s = {train:.2f}x"
          + (f"  (times: last round; ratios: median of {rounds})" if rounds > 1 else ""))
PY
