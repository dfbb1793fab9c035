#!/usr/bin/env bash
# DF-RNN side-by-side benchmark: the burn (Flex CPU) implementation
# (predictor/benches/dfrnn.rs) and the PyTorch eager reference of the same
# architecture and sizes (benches/reference/dfrnn_torch.py), one thread and
# all threads, in one session; prints the ratios.
#
# PyTorch goes into its own venv, .venv-torch (PyPI torch is a multi-GB
# install, so nothing else installs it). Environment: DFRNN_BENCH_INFER_ITERS,
# DFRNN_BENCH_TRAIN_ITERS (iterations per measurement), SKIP_TORCH=1 (Rust only).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/root/.cache/trafficloop/target}"
infer="${DFRNN_BENCH_INFER_ITERS:-30}"
train="${DFRNN_BENCH_TRAIN_ITERS:-5}"
threads="$(nproc)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

echo "== burn (Flex CPU) =="
DFRNN_BENCH_INFER_ITERS="$infer" DFRNN_BENCH_TRAIN_ITERS="$train" \
  cargo bench -q -p trafficloop-predictor --bench dfrnn | tee "$out/rust.txt"

if [ "${SKIP_TORCH:-0}" = 1 ]; then
  echo "SKIP_TORCH=1: no PyTorch run, no ratios"
  exit 0
fi
venv="$root/.venv-torch"
if ! "$venv/bin/python" -c "import torch, numpy" 2>/dev/null; then
  echo "== installing torch + numpy into $venv (PyPI, several GB, once) =="
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet torch numpy
fi
echo "== PyTorch eager (same architecture) =="
# The same number of polylines as the scene the Rust bench built.
polylines="$(sed -n 's/^RESULT .*"polylines":\([0-9]*\).*/\1/p' "$out/rust.txt" | head -1)"
"$venv/bin/python" benches/reference/dfrnn_torch.py --threads 1 "$threads" \
  --infer-iters "$infer" --train-iters "$train" --polylines "${polylines:-128}" | tee "$out/torch.txt"

echo "== ratios (PyTorch time / burn time; > 1 means burn is faster) =="
python3 - "$out/rust.txt" "$out/torch.txt" <<'PY'
import json, sys
def results(path):
    return {r["threads"]: r for r in (json.loads(l[7:]) for l in open(path) if l.startswith("RESULT "))}
rust, torch = results(sys.argv[1]), results(sys.argv[2])
for t in sorted(set(rust) & set(torch)):
    r, p = rust[t], torch[t]
    print(f"{t:>2} thread(s): inference forward {p['forward_ms']:.2f} ms (torch) / {r['forward_ms']:.2f} ms (burn) = {p['forward_ms'] / r['forward_ms']:.2f}x"
          f" | training {r['train_scenes_per_s']:.1f} (burn) / {p['train_scenes_per_s']:.1f} (torch) scenes/s = {r['train_scenes_per_s'] / p['train_scenes_per_s']:.2f}x")
PY
