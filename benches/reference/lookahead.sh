#!/usr/bin/env bash
# What the simulator snapshot buys the closed loop, in one run: the
# closed-loop suite with `-p oracle` (whose ego plans with the future it
# would meet, looked ahead at every forecast), once looking ahead on a copy
# of the simulation (`Simulator::fork`, the default) and once re-simulating
# from step 0 at every forecast (TRAFFICLOOP_LOOKAHEAD=replay, the way it
# was done before). Prints both wall times, their ratio, and whether the two
# runs wrote the same forecasts and tracks (they must).
#
# Usage: benches/reference/lookahead.sh [ROUNDS] (default 3; the median of
# each side is reported).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$("$root/scripts/target-dir")}"
rounds="${1:-3}"
cargo build -q --release
bin="$CARGO_TARGET_DIR/release/trafficloop"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
suite=scenarios/suites/closed-loop.toml

one() { # mode out -> seconds
    local start end
    start=$(date +%s.%N)
    TRAFFICLOOP_LOOKAHEAD="$1" "$bin" run "$suite" -p oracle -q --overwrite -o "$2" >/dev/null
    end=$(date +%s.%N)
    awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

fork_t=(); replay_t=()
for _ in $(seq "$rounds"); do
    fork_t+=("$(one fork "$work/fork")")
    replay_t+=("$(one replay "$work/replay")")
done
f=$(printf '%s\n' "${fork_t[@]}" | median)
r=$(printf '%s\n' "${replay_t[@]}" | median)
printf 'closed-loop suite, -p oracle, median of %d rounds\n' "$rounds"
printf '  look-ahead on a fork:        %8.2f s  (%s)\n' "$f" "${fork_t[*]}"
printf '  re-simulation from step 0:   %8.2f s  (%s)\n' "$r" "${replay_t[*]}"
printf '  speed-up (replay / fork):    %8.2fx\n' "$(awk -v r="$r" -v f="$f" 'BEGIN { print r / f }')"
for file in forecasts.parquet tracks.parquet; do
    if cmp -s "$work/fork/$file" "$work/replay/$file"; then
        echo "  $file: identical"
    else
        echo "  $file: DIFFERS"; exit 1
    fi
done
