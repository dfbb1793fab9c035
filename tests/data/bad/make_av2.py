"""Writes the bad Argoverse 2 scenario files of tests/data/bad/av2/.

Run from the repository root with the reference environment:

    .venv-ref/bin/python tests/data/bad/make_av2.py

Each case is a folder holding one `scenario_<case>.parquet`: a small valid
scenario (two vehicle tracks, five timestamps) with one thing broken, the
way a foreign tool, a hostile user or a bad disk could break it (or, for
`map_*`, a valid scenario beside a bad map). The
expected error of each is in manifest.json.
"""

import json
import os
import shutil

import pyarrow as pa
import pyarrow.parquet as pq

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "av2")
STEPS = 5
OBS = 3
STEP_NS = 100_000_000
START = 315_986_559_400_000_000


def base_columns():
    """The columns of a valid scenario, in av2's order and types."""
    rows = []
    for track, cat in (("1", 3), ("AV", 1)):
        for k in range(STEPS):
            rows.append((track, cat, k))
    n = len(rows)
    return {
        "observed": pa.array([k < OBS for _, _, k in rows], pa.bool_()),
        "track_id": pa.array([t for t, _, _ in rows], pa.string()),
        "object_type": pa.array(["vehicle"] * n, pa.string()),
        "object_category": pa.array([c for _, c, _ in rows], pa.int64()),
        "timestep": pa.array([k for _, _, k in rows], pa.int64()),
        "position_x": pa.array([1.0 + k for _, _, k in rows], pa.float64()),
        "position_y": pa.array([2.0 if t == "1" else 6.0 for t, _, _ in rows], pa.float64()),
        "heading": pa.array([0.0] * n, pa.float64()),
        "velocity_x": pa.array([10.0] * n, pa.float64()),
        "velocity_y": pa.array([0.0] * n, pa.float64()),
        "scenario_id": pa.array(["bad"] * n, pa.string()),
        "start_timestamp": pa.array([START] * n, pa.int64()),
        "end_timestamp": pa.array([START + (STEPS - 1) * STEP_NS] * n, pa.int64()),
        "num_timestamps": pa.array([STEPS] * n, pa.int64()),
        "focal_track_id": pa.array(["1"] * n, pa.string()),
        "city": pa.array(["nowhere"] * n, pa.string()),
    }


def constant(cols, name, value, ty=None):
    n = len(cols["observed"])
    cols[name] = pa.array([value] * n, ty or cols[name].type)


def folder(case):
    d = os.path.join(ROOT, case)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return os.path.join(d, f"scenario_{case}.parquet")


def write(case, cols, **kw):
    path = folder(case)
    pq.write_table(pa.table(cols), path, **kw)
    return path


def flip_tail_of_column(path, column, n):
    """Flips (xor 0xff) the last n bytes of a column chunk: its values."""
    meta = pq.ParquetFile(path).metadata.row_group(0)
    names = [meta.column(i).path_in_schema for i in range(meta.num_columns)]
    chunk = meta.column(names.index(column))
    end = chunk.data_page_offset + chunk.total_compressed_size
    with open(path, "r+b") as f:
        f.seek(end - n)
        data = bytearray(f.read(n))
        f.seek(end - n)
        f.write(bytes(b ^ 0xFF for b in data))


def main():
    shutil.rmtree(ROOT, ignore_errors=True)
    os.makedirs(ROOT)

    c = base_columns()
    constant(c, "end_timestamp", START + 50)
    write("span_below_step", c)

    c = base_columns()
    constant(c, "start_timestamp", -(2**63))
    constant(c, "end_timestamp", 2**63 - 1)
    write("timestamps_int64_extremes", c)

    c = base_columns()
    constant(c, "num_timestamps", 10**12)
    write("num_timestamps_1e12", c)

    c = base_columns()
    constant(c, "num_timestamps", 1)
    write("num_timestamps_1", c)

    # 100000 timestamps (the most allowed) x 25 tracks: 2.5 M states.
    c = base_columns()
    n = 25
    c = {
        "observed": pa.array([True] * n),
        "track_id": pa.array([str(i) for i in range(n)]),
        "object_type": pa.array(["vehicle"] * n),
        "object_category": pa.array([3] + [1] * (n - 1), pa.int64()),
        "timestep": pa.array([0] * n, pa.int64()),
        "position_x": pa.array([float(i) for i in range(n)]),
        "position_y": pa.array([0.0] * n),
        "heading": pa.array([0.0] * n),
        "velocity_x": pa.array([0.0] * n),
        "velocity_y": pa.array([0.0] * n),
        "scenario_id": pa.array(["bad"] * n),
        "start_timestamp": pa.array([START] * n, pa.int64()),
        "end_timestamp": pa.array([START + 99_999 * STEP_NS] * n, pa.int64()),
        "num_timestamps": pa.array([100_000] * n, pa.int64()),
        "focal_track_id": pa.array(["0"] * n),
        "city": pa.array(["nowhere"] * n),
    }
    write("states_over_budget", c)

    c = base_columns()
    c["position_x"] = pa.array([str(v) for v in c["position_x"].to_pylist()], pa.string())
    write("position_x_strings", c)

    c = base_columns()
    c["observed"] = pa.array([int(v) for v in c["observed"].to_pylist()], pa.int64())
    write("observed_int64", c)

    c = base_columns()
    c["timestep"] = pa.array([float(v) for v in c["timestep"].to_pylist()], pa.float64())
    ys = c["timestep"].to_pylist()
    ys[3] = 2.5
    c["timestep"] = pa.array(ys, pa.float64())
    write("timestep_fraction", c)

    c = base_columns()
    ys = c["position_y"].to_pylist()
    ys[4] = float("nan")
    c["position_y"] = pa.array(ys, pa.float64())
    write("position_y_nan", c)

    c = base_columns()
    vs = c["velocity_x"].to_pylist()
    vs[2] = 1e300
    c["velocity_x"] = pa.array(vs, pa.float64())
    write("velocity_x_huge", c)

    c = base_columns()
    hs = c["heading"].to_pylist()
    hs[1] = None
    c["heading"] = pa.array(hs, pa.float64())
    write("heading_null", c)

    c = base_columns()
    cats = c["object_category"].to_pylist()
    cats[6] = 7
    c["object_category"] = pa.array(cats, pa.int64())
    write("category_7", c)

    c = base_columns()
    ks = c["timestep"].to_pylist()
    ks[4] = 200
    c["timestep"] = pa.array(ks, pa.int64())
    write("timestep_past_num", c)

    c = base_columns()
    ks = c["timestep"].to_pylist()
    ks[4] = 3
    c["timestep"] = pa.array(ks, pa.int64())
    write("duplicate_row", c)

    c = base_columns()
    obs = c["observed"].to_pylist()
    obs[1] = False
    c["observed"] = pa.array(obs, pa.bool_())
    write("observed_gap", c)

    c = base_columns()
    ns = c["num_timestamps"].to_pylist()
    ns[7] = 6
    c["num_timestamps"] = pa.array(ns, pa.int64())
    write("num_timestamps_varies", c)

    c = base_columns()
    constant(c, "scenario_id", "../../escaped")
    write("scenario_id_traversal", c)

    c = base_columns()
    ids = ["4294967295" if t == "1" else t for t in c["track_id"].to_pylist()]
    c["track_id"] = pa.array(ids, pa.string())
    constant(c, "focal_track_id", "4294967295")
    write("track_id_u32_max", c)

    c = base_columns()
    del c["heading"]
    write("missing_heading", c)

    # A flipped page with a page checksum (pyarrow's write_page_checksum).
    path = write(
        "page_checksum_mismatch",
        base_columns(),
        write_page_checksum=True,
        use_dictionary=False,
        compression="NONE",
    )
    flip_tail_of_column(path, "position_x", 64)

    # A valid scenario whose map has a lane reaching 1e12 m: DF-RNN
    # resampled it into 5e11 points (an 8 TB allocation).
    path = write("map_coordinate_1e12", base_columns())
    lane = {
        "id": 1,
        "is_intersection": False,
        "lane_type": "VEHICLE",
        "left_lane_boundary": [{"x": 0.0, "y": 4.0, "z": 0.0}, {"x": 1e12, "y": 4.0, "z": 0.0}],
        "left_lane_mark_type": "SOLID_WHITE",
        "left_neighbor_id": None,
        "predecessors": [],
        "right_lane_boundary": [{"x": 0.0, "y": 0.0, "z": 0.0}, {"x": 1e12, "y": 0.0, "z": 0.0}],
        "right_lane_mark_type": "SOLID_WHITE",
        "right_neighbor_id": None,
        "successors": [],
    }
    doc = {"drivable_areas": {}, "lane_segments": {"1": lane}, "pedestrian_crossings": {}}
    with open(os.path.join(os.path.dirname(path), "log_map_archive_map_coordinate_1e12.json"), "w") as f:
        json.dump(doc, f, indent=1)

    path = folder("not_parquet")
    with open(path, "w") as f:
        f.write("observed,track_id\nTrue,1\n")

    path = write("truncated", base_columns())
    with open(path, "r+b") as f:
        f.truncate(os.path.getsize(path) // 2)


if __name__ == "__main__":
    main()
