"""Where the SUMO backend's time goes, measured side by side in one run.

Runs the same generated grid network and random trips (a) with the plain
`sumo` binary and (b) through libsumo in this Python process with an
increasing amount of per-step state reading, and prints the CPU seconds of
each step loop and its ratio to plain SUMO:

- `step only`: `simulationStep` and nothing else (libsumo's own overhead);
- `N vars`: every vehicle subscribed to N variables, results fetched with one
  `getAllSubscriptionResults` per step (what `sim/src/sumo/driver.py` does);
- `N vars + rows`: the same plus building the numeric rows the Rust side reads.

It shows that the cost of our backend is libsumo's subscription results
(about 0.8 us per variable per vehicle-step), not our Python or Rust, and
therefore what the 15% overhead budget of issue 9 allows. Run with the
project venv (`scripts/bootstrap`):

    .venv/bin/python benches/reference/sumo_subscriptions.py [--grid 6 --lanes 2 --period 0.25 --steps 3000]
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

import sumo

os.environ.setdefault("SUMO_HOME", sumo.SUMO_HOME)
import libsumo as ls  # noqa: E402  (needs SUMO_HOME)

POSITION, ANGLE, SPEED, ACCELERATION, LANE_ID = 0x42, 0x43, 0x40, 0x72, 0x51
DEPARTED = 0x74


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", type=int, default=6)
    ap.add_argument("--lanes", type=int, default=2)
    ap.add_argument("--period", type=float, default=0.25)
    ap.add_argument("--steps", type=int, default=3000)
    a = ap.parse_args()
    bindir = os.path.dirname(sys.executable)
    home = os.environ["SUMO_HOME"]
    work = tempfile.mkdtemp(prefix="sumo-subs-")
    net, routes = os.path.join(work, "net.net.xml"), os.path.join(work, "routes.rou.xml")
    subprocess.run(
        [f"{bindir}/netgenerate", "--grid", "--grid.number", str(a.grid), "--grid.length", "150",
         "--default.lanenumber", str(a.lanes), "--tls.guess", "true", "--default.speed", "13.9",
         "-o", net],
        check=True, capture_output=True)
    subprocess.run(
        [sys.executable, f"{home}/tools/randomTrips.py", "-n", net, "-p", str(a.period),
         "-e", str(a.steps / 10), "-r", routes, "--seed", "1", "-o", os.path.join(work, "trips.xml")],
        check=True, capture_output=True)
    args = ["sumo", "-n", net, "-r", routes, "--step-length", "0.1", "--no-step-log", "true",
            "--no-warnings", "true", "--seed", "1"]

    def plain(end_s):
        c = child_cpu()
        subprocess.run([f"{bindir}/sumo"] + args[1:] + ["--end", str(end_s)], check=True)
        return child_cpu() - c

    def through_libsumo(variables, rows):
        ls.start(args)
        ls.simulation.subscribe((DEPARTED,))
        t = time.process_time()
        vehicle_steps = 0
        for _ in range(a.steps):
            ls.simulationStep()
            if not variables:
                continue
            for v in ls.simulation.getSubscriptionResults()[DEPARTED]:
                ls.vehicle.subscribe(v, variables)
            results = ls.vehicle.getAllSubscriptionResults()
            vehicle_steps += len(results)
            if rows:
                out = []
                for k, r in results.items():
                    x, y = r[POSITION]
                    out.append((k, x, y) + tuple(r[v] for v in variables[1:]))
        cpu = time.process_time() - t
        ls.close()
        return cpu, vehicle_steps

    base = min(plain(a.steps / 10) for _ in range(2)) - min(plain(0) for _ in range(2))
    print(f"grid {a.grid}x{a.grid}, {a.lanes} lane(s), a vehicle every {a.period} s, {a.steps} steps")
    print(f"{'plain sumo':<28} {base:7.3f} s CPU  1.00x")
    variants = [
        ("step only", (), False),
        ("3 vars (pos, angle, speed)", (POSITION, ANGLE, SPEED), False),
        ("4 vars (+ lane) + rows", (POSITION, ANGLE, SPEED, LANE_ID), True),
        ("5 vars (+ accel) + rows", (POSITION, ANGLE, SPEED, ACCELERATION, LANE_ID), True),
    ]
    for name, variables, rows in variants:
        cpu, n = through_libsumo(variables, rows)
        per = f"  {(cpu - base) * 1e6 / n:.2f} us extra per vehicle-step" if n else ""
        print(f"{name:<28} {cpu:7.3f} s CPU  {cpu / base:.2f}x{per}")


if __name__ == "__main__":
    main()
