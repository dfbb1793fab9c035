"""The lane completion's settings scored on run folders (scripts/completion-grid).

Each folder holds a closed-loop run of `dfrnn` (completion off) and
`lane-follow` on the same traffic; a forecast is scored where both made it,
it is complete, and its agent's position at the horizon is in tracks.parquet
(runs with an ego give each predictor its own world and are left out). The
completion is the one of predictor/src/lane_completion.rs, redone here on the
stored modes: the k least likely modes give way to lane-follow's modes whose
ends are more than `sep` m from every kept mode's end.
"""
import sys
from collections import defaultdict

import numpy as np
import pyarrow.parquet as pq


def load(folder):
    """(dfrnn modes, probabilities, lane-follow modes, probabilities, truth end) per forecast."""
    rows = pq.read_table(f"{folder}/forecasts.parquet").to_pylist()
    tracks = pq.read_table(f"{folder}/tracks.parquet", columns=["scenario", "step", "agent_id", "x", "y"])
    t = tracks.to_pydict()
    at = {(s, st, a): (x, y) for s, st, a, x, y in zip(t["scenario"], t["step"], t["agent_id"], t["x"], t["y"])}
    by_key = defaultdict(dict)
    for r in rows:
        if not r["complete"]:
            continue
        n = r["num_modes"]
        steps = len(r["modes_x"]) // n
        modes = np.stack([np.reshape(r["modes_x"], (n, steps)), np.reshape(r["modes_y"], (n, steps))], -1)
        key = (f"{r['scenario']}__seed{r['seed']}", r["made_at_step"] + steps, r["agent_id"])
        by_key[key][r["predictor"]] = (modes, np.array(r["probabilities"]))
    out = []
    for key, p in by_key.items():
        if "dfrnn" in p and "lane-follow" in p and key in at:
            out.append((*p["dfrnn"], *p["lane-follow"], np.array(at[key])))
    return out


def complete(md, pd, ml, pl, k, sep):
    """The completed modes and probabilities (lane_completion.rs)."""
    n = len(pd)
    k = min(k, n - 1)
    order = np.argsort(-pd, kind="stable")
    ends = [md[i, -1] for i in order[: n - k]]
    taken = []
    for j in range(len(pl)):  # lane-follow's modes come most likely first
        if len(taken) == k:
            break
        if np.linalg.norm(np.array(ends) - ml[j, -1], axis=1).min() > sep:
            ends.append(ml[j, -1])
            taken.append(j)
    if not taken:
        return md, pd
    kept, slots = order[: n - len(taken)], order[n - len(taken):]
    w = pl[taken]
    w = w / w.sum() if w.sum() > 0 else np.full(len(taken), 1 / len(taken))
    return np.concatenate([md[kept], ml[taken]]), np.concatenate([pd[kept], pd[slots].sum() * w])


def score(rows, k, sep):
    fde6, fde1, brier = [], [], []
    for md, pd, ml, pl, truth in rows:
        modes, probs = (md, pd) if k == 0 else complete(md, pd, ml, pl, k, sep)
        e = np.linalg.norm(modes[:, -1] - truth, axis=1)
        best = e.argmin()
        fde6.append(e[best])
        fde1.append(e[probs.argmax()])
        brier.append(e[best] + (1 - probs[best]) ** 2)
    fde6 = np.array(fde6)
    return fde6.mean(), (fde6 > 2.0).mean(), np.mean(fde1), np.mean(brier)


def main(folders):
    sets = {f.rstrip("/").split("/")[-1]: load(f) for f in folders}
    print("| k | sep (m) | " + " | ".join(f"{s} minFDE6 / MR6 / minFDE1 / brier" for s in sets) + " | mean minFDE6 ratio |")
    print("|---|---|" + "---|" * len(sets) + "---|")
    base = {s: score(r, 0, 0)[0] for s, r in sets.items()}
    for k, sep in [(0, 0.0)] + [(k, sep) for k in (1, 2, 3) for sep in (1.0, 2.0, 3.0, 4.0)]:
        cells, ratio = [], 0.0
        for s, r in sets.items():
            m = score(r, k, sep)
            ratio += m[0] / base[s] / len(sets)
            cells.append(" / ".join(f"{x:.3f}" for x in m))
        label = "off" if k == 0 else str(k)
        print(f"| {label} | {sep:g} | " + " | ".join(cells) + f" | {ratio:.4f} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
