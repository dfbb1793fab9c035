"""Where the SUMO backend's time goes, measured side by side in one run.

Runs the same generated grid network and random trips (a) with the plain
`sumo` binary and (b) through libsumo in this Python process with an
increasing amount of per-step state reading, and prints the CPU seconds of
each step loop and its ratio to plain SUMO:

- `step only`: `simulationStep` and nothing else (libsumo's own overhead);
- `N vars`: every vehicle subscribed to N variables, results fetched with one
  `getAllSubscriptionResults` per step (what `sim/src/sumo/driver.py` does);
- `N vars + rows`: the same plus building the numeric rows the Rust side reads
  (what the backend did before its C++ reader);
- `C++ reader`: every step advanced and read back by our C++ reader
  (`sim/src/sumo/bulk.cpp`, loaded here with ctypes), which is what the
  backend does now; only the Rust bookkeeping is missing from it.

It shows that reading state through libsumo's Python API costs about 0.8 us
per variable per vehicle-step (SUMO's own step costs ~4 us per vehicle), and
what the C++ reader leaves of that. Run with the project venv
(`scripts/bootstrap`) after any SUMO run of trafficloop has compiled the
reader (it is cached in the venv):

    .venv/bin/python benches/reference/sumo_subscriptions.py [--grid 6 --lanes 2 --period 0.25 --steps 3000]
"""

import argparse
import ctypes
import glob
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
    readers = sorted(glob.glob(os.path.join(sys.prefix, "trafficloop", "sumo-bulk-*.so")), key=os.path.getmtime)
    if not readers:
        print("C++ reader: not compiled yet (run any SUMO scenario of trafficloop once)")
        return
    reader = ctypes.CDLL(readers[-1])
    # TlStep: 10 (pointer, length) pairs; only the vehicle count is read here.
    step_out = (ctypes.c_size_t * 20)()
    ls.start(args)
    reader.tl_bulk_reset(None, ctypes.c_size_t(0))
    t = time.process_time()
    n = 0
    for _ in range(a.steps):
        if reader.tl_bulk_step(step_out) != 0:
            raise RuntimeError(ctypes.c_char_p(reader.tl_bulk_error()).value)
        n += step_out[1]
    cpu = time.process_time() - t
    ls.close()
    print(f"{'C++ reader (what we run)':<28} {cpu:7.3f} s CPU  {cpu / base:.2f}x  "
          f"{(cpu - base) * 1e6 / n:.2f} us extra per vehicle-step")


if __name__ == "__main__":
    main()
