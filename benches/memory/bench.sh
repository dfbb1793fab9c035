#!/usr/bin/env bash
# Peak memory of one dense run at a duration D and at 2D, side by side in
# one invocation (issue: within 10% of each other):
#
#   benches/memory/bench.sh [D_SECONDS]        (default 60)
#
# The scenario is dense_town.toml beside this script (a 5 x 5 town grid at
# ten times town_grid's demand, whose 100 s warm-up fills the grid to its
# steady ~1,900 agents), run with `-p cv,lane-follow` so that forecasts
# are scored and written too. Each run is one `trafficloop run` process;
# its peak resident memory (ru_maxrss) is read from wait4. Binary:
# $TRAFFICLOOP_BIN, else the release build (`cargo build --release`).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
target="${CARGO_TARGET_DIR:-$("$root/scripts/target-dir")}"
bin="${TRAFFICLOOP_BIN:-$target/release/trafficloop}"
[ -x "$bin" ] || { echo "bench: no trafficloop binary at $bin (cargo build --release, or set TRAFFICLOOP_BIN)" >&2; exit 1; }
d="${1:-60}"
[[ $d =~ ^[0-9]+$ && $d -gt 0 ]] || { echo "bench: D must be a whole number of seconds > 0, got '$d'" >&2; exit 1; }
work="$(mktemp -d /tmp/tlmembench.XXXXXX)"
trap 'rm -rf "$work"' EXIT
python3 - "$bin" "$work" "$root/benches/memory/dense_town.toml" "$d" <<'PY'
import json, os, subprocess, sys, time

binary, work, scenario, d = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
rows = []
for duration in (d, 2 * d):
    suite = os.path.join(work, f"dense_{duration}.toml")
    with open(suite, "w") as f:
        f.write(f'name = "dense_{duration}"\nscenario_files = ["{scenario}"]\nduration_s = {duration}\n')
    out = os.path.join(work, f"out_{duration}")
    t0 = time.monotonic()
    p = subprocess.Popen([binary, "run", suite, "-p", "cv,lane-follow", "-o", out, "-j", "1", "-q"])
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"bench: the run of {duration} s failed")
    summary = json.load(open(os.path.join(out, "summary.json")))
    agent_steps = summary["agent_steps"]
    rows.append((duration, usage.ru_maxrss / 1024.0, wall, agent_steps))

print(f"{'duration (s)':>12} {'peak RSS (MiB)':>15} {'wall (s)':>9} {'agent-steps':>12}")
for duration, mib, wall, steps in rows:
    print(f"{duration:>12} {mib:>15.1f} {wall:>9.1f} {steps:>12}")
ratio = rows[1][1] / rows[0][1]
print(f"peak RSS at 2D / at D: {ratio:.3f} (target: at most 1.10)")
PY
