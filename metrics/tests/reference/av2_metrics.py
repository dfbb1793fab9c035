"""Reference scoring with the real av2 package, for trafficloop's cross-check
test and benchmark (metrics/tests/av2_crosscheck.rs, metrics/benches/score.rs).

Input: a directory holding `meta.json` ({"forecasts": [[num_modes, steps], ...],
"ks": [..], "horizon_steps": [..], "reps": n}) and raw little-endian float64 files
`modes.f64` (all modes, all steps, x y), `probs.f64`, `gt.f64`, and `valid.u8`
(one byte per ground-truth step). Output: `out.f64`, per forecast and K, the
row [best_mode (submitted index), min_ade, min_fde, missed, brier_min_fde,
p_best, p_min_ade, p_min_fde] then per horizon [available, best_mode, ade, fde].

Semantics (README, Metrics): prune with a stable descending sort on
probability, keep the top K; scored steps are the valid ones; best mode =
np.argmin of the av2 FDE (first minimum); p_best comes from av2's
normalize=True rule.

Usage: av2_metrics.py crosscheck DIR | av2_metrics.py bench DIR (prints the
fastest and median seconds of the av2 scoring loop alone, `av2_seconds=`,
`av2_median_seconds=`; repetitions: meta.json `reps`).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np
from av2.datasets.motion_forecasting.eval.metrics import (
    compute_ade,
    compute_brier_fde,
    compute_fde,
    compute_is_missed_prediction,
)

LOW_PROB = 0.05


def load(d: Path):
    meta = json.loads((d / "meta.json").read_text())
    modes = np.fromfile(d / "modes.f64", dtype="<f8")
    probs = np.fromfile(d / "probs.f64", dtype="<f8")
    gt = np.fromfile(d / "gt.f64", dtype="<f8")
    valid = np.fromfile(d / "valid.u8", dtype=np.uint8).astype(bool)
    out = []
    mo = po = go = 0
    for n, t in meta["forecasts"]:
        m = modes[mo : mo + n * t * 2].reshape(n, t, 2)
        mo += n * t * 2
        p = probs[po : po + n]
        po += n
        g = gt[go : go + t * 2].reshape(t, 2)
        v = valid[go // 2 : go // 2 + t]
        go += t * 2
        out.append((m, p, g, v))
    return meta, out


def score(m, p, g, v, k):
    """One forecast, one K, through the av2 functions."""
    order = np.argsort(-p, kind="stable")[:k]
    traj = m[order][:, v]
    gtv = g[v]
    pk = p[order]
    ade = compute_ade(traj, gtv)
    fde = compute_fde(traj, gtv)
    missed = compute_is_missed_prediction(traj, gtv)
    brier = compute_brier_fde(traj, gtv, pk, normalize=True)
    best = int(np.argmin(fde))
    p_best = pk[best] / np.sum(pk)
    penalty = min(-np.log(p_best), -np.log(LOW_PROB)) if p_best > 0 else -np.log(LOW_PROB)
    return order, best, ade, fde, missed, brier, p_best, penalty


def crosscheck(d: Path):
    meta, data = load(d)
    rows = []
    for m, p, g, v in data:
        t = g.shape[0]
        for k in meta["ks"]:
            order, best, ade, fde, missed, brier, p_best, pen = score(m, p, g, v, k)
            rows += [order[best], ade[best], fde[best], float(missed[best]), brier[best], p_best,
                     ade[best] + pen, fde[best] + pen]
            for h in meta["horizon_steps"]:
                if h == 0 or h > t or not v[h - 1]:
                    rows += [0.0, 0.0, 0.0, 0.0]
                    continue
                vh = v.copy()
                vh[h:] = False
                o2, b2, a2, f2, *_ = score(m, p, g, vh, k)
                rows += [1.0, o2[b2], a2[b2], f2[b2]]
    np.asarray(rows, dtype="<f8").tofile(d / "out.f64")


def bench(d: Path):
    """Times the av2 scoring loop `reps` times (from meta.json)."""
    meta, data = load(d)
    k = meta["ks"][0]
    reps = meta["reps"]
    best_fde = np.empty(len(data))
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        for i, (m, p, g, v) in enumerate(data):
            order = np.argsort(-p, kind="stable")[:k]
            traj = m[order]
            pk = p[order]
            ade = compute_ade(traj, g)
            fde = compute_fde(traj, g)
            missed = compute_is_missed_prediction(traj, g)
            brier = compute_brier_fde(traj, g, pk, normalize=True)
            best = int(np.argmin(fde))
            best_fde[i] = fde[best]
            del ade, missed, brier  # computed as a real evaluation would, not needed here
        times.append(time.perf_counter() - start)
    times.sort()
    print(f"av2_seconds={times[0]:.6f}")
    print(f"av2_median_seconds={times[len(times) // 2]:.6f}")
    print(f"av2_mean_min_fde={best_fde.mean():.12f}")


if __name__ == "__main__":
    {"crosscheck": crosscheck, "bench": bench}[sys.argv[1]](Path(sys.argv[2]))
