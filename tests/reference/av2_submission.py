"""Writes an Argoverse 2 submission with av2's own ChallengeSubmission for
the scenarios of a folder, scores it with av2's metric functions, and writes
broken variants of it, for tests/cli_submission.rs.

Usage: av2_submission.py DATA_DIR OUT_DIR

DATA_DIR holds Argoverse 2 scenario folders (scenario_<id>.parquet). Each
scenario's focal and scored tracks (av2's FOCAL_TRACK and SCORED_TRACK) get
six modes: constant velocity from the last observed state, and five
perturbed ones (slower, faster, turned left and right, offset sideways),
with one probability vector per scenario (av2's submission layout).
Written to OUT_DIR:

- `preds.parquet`: `ChallengeSubmission(predictions).to_parquet`.
- `expected.json`: per horizon (60 and 30 steps), av2's compute_ade,
  compute_fde, compute_is_missed_prediction and compute_brier_fde
  (normalize=True) on the best-FDE mode among the top K (K = 1, 6) by
  probability, averaged over the tracks with a complete future
  ("complete") and over those with some valid future step ("partial", on
  their valid steps): the conventions of metrics/tests/reference/av2_metrics.py,
  whose `score` does the per-track part.
- broken variants (`missing_track.parquet`, `short_horizon.parquet`,
  `unnormalised.parquet`, `nan.parquet`, `null.parquet`, `extra_scenario.parquet`,
  `missing_scenario.parquet`, `string_probability.parquet`), and in
  expected.json what each broke.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from av2.datasets.motion_forecasting import scenario_serialization as ss
from av2.datasets.motion_forecasting.data_schema import TrackCategory
from av2.datasets.motion_forecasting.eval.submission import ChallengeSubmission

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "metrics/tests/reference"))
from av2_metrics import score  # noqa: E402  (the cross-check's per-forecast rule)

OBS, FUT, DT = 50, 60, 0.1
SCORED = (TrackCategory.FOCAL_TRACK, TrackCategory.SCORED_TRACK)


def modes_for(track):
    """Six (60, 2) trajectories from the last observed state."""
    obs = [s for s in track.object_states if s.observed]
    last = obs[-1]
    p = np.asarray(last.position, dtype=float)
    v = np.asarray(last.velocity, dtype=float)
    t = (np.arange(FUT) + 1 + (OBS - 1 - last.timestep))[:, None] * DT

    def rot(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s], [s, c]]) @ v

    speed = np.linalg.norm(v)
    side = np.array([-v[1], v[0]]) / speed if speed > 1e-6 else np.array([0.0, 1.0])
    return np.stack(
        [
            p + v * t,
            p + 0.7 * v * t,
            p + 1.3 * v * t,
            p + rot(0.15) * t,
            p + rot(-0.15) * t,
            p + v * t + 1.5 * side * (t / t[-1]),
        ]
    )


def truth(track):
    """(60, 2) future positions and their validity."""
    gt = np.zeros((FUT, 2))
    valid = np.zeros(FUT, dtype=bool)
    for s in track.object_states:
        if OBS <= s.timestep < OBS + FUT:
            gt[s.timestep - OBS] = s.position
            valid[s.timestep - OBS] = True
    return gt, valid


def main(data: Path, out: Path):
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(7)
    predictions = {}
    scored = []  # (scenario, track, modes, probs, gt, valid)
    roles = {}
    for f in sorted(data.glob("*/scenario_*.parquet")):
        sc = ss.load_argoverse_scenario_parquet(f)
        probs = rng.dirichlet(np.ones(6))
        trajectories = {}
        for track in sc.tracks:
            if track.category not in SCORED:
                continue
            m = modes_for(track)
            trajectories[track.track_id] = m
            gt, valid = truth(track)
            scored.append((sc.scenario_id, track.track_id, m, probs, gt, valid))
            roles.setdefault(sc.scenario_id, []).append(
                [track.track_id, track.category == TrackCategory.FOCAL_TRACK]
            )
        predictions[sc.scenario_id] = (probs, trajectories)
    ChallengeSubmission(predictions).to_parquet(out / "preds.parquet")

    expected = {}
    for horizon in (FUT, 30):
        blocks = {}
        for name in ("complete", "partial"):
            rows = []
            for _, _, m, p, gt, valid in scored:
                v = valid[:horizon]
                if not v.any() or v.all() != (name == "complete"):
                    continue
                row = {}
                for k in (1, 6):
                    _, best, ade, fde, missed, brier, *_ = score(
                        m[:, :horizon], p, gt[:horizon], v, k
                    )
                    row[f"min_ade_k{k}"] = ade[best]
                    row[f"min_fde_k{k}"] = fde[best]
                    row[f"miss_rate_k{k}"] = float(missed[best])
                    row[f"brier_min_fde_k{k}"] = brier[best]
                rows.append(row)
            block = {"forecasts": len(rows)}
            for key in (rows[0] if rows else {}):
                block[key] = float(np.mean([r[key] for r in rows]))
            blocks[name] = block
        expected[str(horizon)] = blocks

    # Broken variants, each from the valid file.
    df = pd.read_parquet(out / "preds.parquet")
    # The first scenario with a scored track beside the focal one.
    first = next((s for s in sorted(roles) if len(roles[s]) > 1), None)
    assert first is not None, "no scenario has a scored track beside its focal track"
    first_tracks = roles[first]
    gone = next(t for t, focal in first_tracks if not focal)
    df[~((df.scenario_id == first) & (df.track_id == gone))].to_parquet(out / "missing_track.parquet")
    short = df.copy()
    pick = (short.scenario_id == first) & (short.track_id == first_tracks[0][0])
    short.loc[pick, "predicted_trajectory_x"] = short.loc[pick, "predicted_trajectory_x"].map(lambda a: a[:59])
    short.loc[pick, "predicted_trajectory_y"] = short.loc[pick, "predicted_trajectory_y"].map(lambda a: a[:59])
    short.to_parquet(out / "short_horizon.parquet")
    unnorm = df.copy()
    unnorm.loc[pick, "probability"] *= 0.9
    unnorm.to_parquet(out / "unnormalised.parquet")
    # A real NaN (pandas would write a NaN in a list as null), then a null.
    row = int(np.flatnonzero(pick.to_numpy())[0])
    table = pa.Table.from_pandas(df, preserve_index=False)
    xs = [np.array(a, dtype=float) for a in df.predicted_trajectory_x]
    xs[row][7] = np.nan
    col = table.schema.get_field_index("predicted_trajectory_x")
    nan_x = pa.array(xs, type=pa.list_(pa.float64()), from_pandas=False)
    pq.write_table(table.set_column(col, "predicted_trajectory_x", nan_x), out / "nan.parquet")
    null_x = pa.array(xs, type=pa.list_(pa.float64()), from_pandas=True)
    pq.write_table(table.set_column(col, "predicted_trajectory_x", null_x), out / "null.parquet")
    extra = pd.concat([df, df[df.scenario_id == first].assign(scenario_id="not-a-scenario")])
    extra.reset_index(drop=True).to_parquet(out / "extra_scenario.parquet")
    df[df.scenario_id != first].to_parquet(out / "missing_scenario.parquet")
    df.assign(probability=df.probability.map(str)).to_parquet(out / "string_probability.parquet")
    expected["broken"] = {
        "scenario": first,
        "missing_track": gone,
        "changed_track": first_tracks[0][0],
        "scenarios": len(roles),
        "tracks": len(scored),
    }
    (out / "expected.json").write_text(json.dumps(expected, indent=1))


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
