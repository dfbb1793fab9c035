"""The forecast refinements' settings scored on run folders (scripts/refinement-grid).

usage: refinement_grid.py completion|ranking FOLDER...

Each folder holds a closed-loop run of `dfrnn` (the refinement off) and
`lane-follow` on the same traffic; a forecast is scored where both made it,
it is complete, and its agent's position at the horizon is in tracks.parquet
(runs with an ego give each predictor its own world and are left out). Each
refinement is redone here on the stored modes:

- completion (predictor/src/lane_completion.rs): the k least likely modes
  give way to lane-follow's modes whose ends are more than `sep` m from
  every kept mode's end (lane-follow's constant-speed modes only: the
  speeding-up and slowing-down branches are not in the stored runs, and
  scripts/validation-row chooses them closed loop);
- ranking (predictor/src/mode_ranking.rs): each mode's probability becomes
  the probability of the modes ending near it (a Gaussian kernel of
  `spread` m) times 1 + `weight` times its nearness to lane-follow's ends
  (a kernel of `lane` m, by lane-follow's weights), normalised; an agent
  whose lane-follow mode moves less than 0.5 m (it stands) has
  `standing` in place of `weight`. The grid chooses spread, lane and weight
  first (standing = weight), then the standing weight with those.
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


def score_completion(rows, k, sep):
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


def completion_grid(folders):
    sets = {f.rstrip("/").split("/")[-1]: load(f) for f in folders}
    print("| k | sep (m) | " + " | ".join(f"{s} minFDE6 / MR6 / minFDE1 / brier" for s in sets) + " | mean minFDE6 ratio |")
    print("|---|---|" + "---|" * len(sets) + "---|")
    base = {s: score_completion(r, 0, 0)[0] for s, r in sets.items()}
    for k, sep in [(0, 0.0)] + [(k, sep) for k in (1, 2, 3) for sep in (1.0, 2.0, 3.0, 4.0)]:
        cells, ratio = [], 0.0
        for s, r in sets.items():
            m = score_completion(r, k, sep)
            ratio += m[0] / base[s] / len(sets)
            cells.append(" / ".join(f"{x:.3f}" for x in m))
        label = "off" if k == 0 else str(k)
        print(f"| {label} | {sep:g} | " + " | ".join(cells) + f" | {ratio:.4f} |", flush=True)


def packed(rows):
    """The rows' mode ends, probabilities, lane-follow's ends and weights and
    the truth as arrays (modes a forecast lacks padded with probability 0)."""
    n, k, m = len(rows), max(len(r[1]) for r in rows), max(len(r[3]) for r in rows)
    ends, probs = np.zeros((n, k, 2)), np.zeros((n, k))
    lane_ends, lane_probs, truth = np.zeros((n, m, 2)), np.zeros((n, m)), np.zeros((n, 2))
    standing = np.zeros(n, dtype=bool)
    for i, (md, pd, ml, pl, t) in enumerate(rows):
        ends[i, : len(pd)], probs[i, : len(pd)] = md[:, -1], pd
        lane_ends[i, : len(pl)], lane_probs[i, : len(pl)] = ml[:, -1], pl
        truth[i] = t
        # lane-follow's modes come most likely first (mode_ranking.rs `stands`)
        standing[i] = np.linalg.norm(ml[0, -1] - ml[0, 0]) < STANDING_M
    return ends, probs, lane_ends, lane_probs, truth, standing


STANDING_M = 0.5  # ModeRankingConfig::STANDING_M


def nearness(at, points, weights, width):
    """sum_j weights[j] exp(-|at - points[j]|^2 / 2 width^2), per row and mode."""
    d2 = ((at[:, :, None] - points[:, None]) ** 2).sum(-1)
    return (np.exp(-d2 / (2 * width**2)) * weights[:, None, :]).sum(-1)


def score_ranking(packed_rows, spread, lane, weight, standing_weight=None):
    """minFDE1 and brier-minFDE6 with the ranking (spread None: off;
    standing_weight None: the same as weight)."""
    ends, probs, lane_ends, lane_probs, truth, standing = packed_rows
    err = np.linalg.norm(ends - truth[:, None], axis=-1)
    p = probs
    if spread is not None:
        w = np.where(standing, weight if standing_weight is None else standing_weight, weight)[:, None]
        p = nearness(ends, ends, probs, spread) * (1 + w * nearness(ends, lane_ends, lane_probs, lane))
        p = np.where(probs > 0, p, 0.0)
        p = p / p.sum(1, keepdims=True)
    rows = np.arange(len(err))
    # The most likely mode; ties go to the first, as the stable sort in Rust.
    top, best = p.argmax(1), err.argmin(1)
    return err[rows, top].mean(), (err[rows, best] + (1 - p[rows, best]) ** 2).mean()


def ranking_grid(folders):
    sets = {f.rstrip("/").split("/")[-1]: packed(load(f)) for f in folders}
    base = {s: score_ranking(r, None, 0, 0) for s, r in sets.items()}

    def row(label, setting):
        """Prints one setting's cells; returns (mean minFDE1 ratio, brier no worse)."""
        cells, ratio, no_worse = [], 0.0, True
        for s, r in sets.items():
            m = base[s] if setting is None else score_ranking(r, *setting)
            ratio += m[0] / base[s][0] / len(sets)
            no_worse &= bool(m[1] <= base[s][1])
            cells.append(f"{m[0]:.3f} / {m[1]:.3f}")
        print(f"| {label} | " + " | ".join(cells) + f" | {ratio:.4f} | {'yes' if no_worse else 'no'} |", flush=True)
        return ratio, no_worse

    def best(scored):
        """The first setting of lowest ratio among those with brier no worse."""
        ok = [(ratio, k) for k, (ratio, no_worse) in enumerate(scored) if no_worse]
        return min(ok)[1]

    header = " | ".join(f"{s} minFDE1 / brier" for s in sets) + " | mean minFDE1 ratio | brier no worse |"
    print("| spread (m) | lane-follow (m) | weight | " + header)
    print("|---|---|---|" + "---|" * len(sets) + "---|---|")
    row("off | - | -", None)
    grid = [(s, l, w) for s in (0.25, 0.5, 0.75, 1.0)
            for l, w in [(0.25, 0.0)] + [(l, w) for l in (0.25, 0.5, 1.0) for w in (1 / 3, 1.0, 3.0, 10.0)]]
    scored = [row(f"{s:g} | {l:g} | {w:.3g}", (s, l, w)) for s, l, w in grid]
    spread, lane, weight = grid[best(scored)]
    print(f"\nchosen: spread {spread:g} m, lane-follow {lane:g} m, weight {weight:.3g}; then the standing weight:\n")
    print("| standing weight | " + header)
    print("|---|" + "---|" * len(sets) + "---|---|")
    weights = (weight, 3.0, 10.0, 30.0, 100.0)
    scored = [row(f"{w:.3g}", (spread, lane, weight, w)) for w in weights]
    print(f"\nchosen: standing weight {weights[best(scored)]:.3g}")


if __name__ == "__main__":
    grids = {"completion": completion_grid, "ranking": ranking_grid}
    if len(sys.argv) < 3 or sys.argv[1] not in grids:
        sys.exit("usage: refinement_grid.py completion|ranking FOLDER...")
    grids[sys.argv[1]](sys.argv[2:])
