#!/usr/bin/env bash
# The cost of Python predictors in the loop, in one run: the protocol's
# per-scene latency (built-in `cv` against the numpy constant-velocity
# example at about 20, 150 and 500 agents, predictor/benches/python_predictor.rs),
# then, when .venv-torch exists, the PyTorch DF-RNN against the built-in
# `dfrnn` with the same weights: the largest forecast difference and both
# latencies (benches/reference/dfrnn_python.sh).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$("$root/scripts/target-dir")}"
echo "== protocol cost: built-in cv vs python cv =="
cargo bench -q -p trafficloop-predictor --bench python_predictor
echo
echo "== PyTorch DF-RNN vs built-in dfrnn (needs .venv-torch) =="
benches/reference/dfrnn_python.sh
