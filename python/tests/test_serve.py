"""The package on its own: framing, request views, the serve loop and the
reply checks, with requests built here the way trafficloop builds them."""
import io
import json
import os
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import trafficloop
from trafficloop.protocol import ProtocolError, encode_message, read_message
from trafficloop.serve import serve, to_arrays
from trafficloop.views import Batch

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python")


def lists(rows, typ):
    return pa.array(rows, type=pa.list_(typ))


def request(origin=(100.0, 50.0), obs=3, horizon=4, modes=6):
    """A predict message: one scene, two agents (both targets), a 2-lane map."""
    scenes = pa.RecordBatch.from_pydict({
        "scene_id": ["s__seed1__step30"], "map_id": pa.array([0], pa.uint32()),
        "origin_x": [origin[0]], "origin_y": [origin[1]], "rotation": [0.0], "dt": [0.1],
        "time_s": [3.0], "obs_steps": pa.array([obs], pa.uint32()),
        "horizon": pa.array([horizon], pa.uint32()), "modes": pa.array([modes], pa.uint32()),
        "num_agents": pa.array([2], pa.uint32()), "num_targets": pa.array([2], pa.uint32()),
        "focal": pa.array([0], pa.int32()), "ego": pa.array([-1], pa.int32()),
    })
    agents = pa.RecordBatch.from_pydict({
        "scene": pa.array([0, 0], pa.uint32()), "track_id": pa.array([7, 9], pa.uint32()),
        "kind": pa.array([0, 3], pa.int8()), "target": pa.array([1, 0], pa.int32()),
        "length": [4.6, 0.5], "width": [1.9, 0.5],
        "is_ego": [False, False], "has_smoothed": [True, True],
    })
    n = 2 * obs
    steps = np.tile(np.arange(obs, dtype=float), 2)
    def pairs(x, y):
        flat = np.stack([np.asarray(x, float), np.asarray(y, float)], -1).ravel()
        return pa.FixedSizeListArray.from_arrays(pa.array(flat), 2)

    zeros = np.zeros(n)
    hist = {
        "valid": [True] * n, "position": pairs(steps, np.repeat([0.0, 5.0], obs)),
        "velocity": pairs(zeros + 10.0, zeros), "heading": [0.0] * n, "lane": pa.array([0] * n, pa.int32()),
        "smoothed_position": pairs(steps, np.repeat([0.0, 5.0], obs)),
        "smoothed_velocity": pairs(np.repeat([10.0, 1.0], obs), np.repeat([0.0, -1.0], obs)),
        "smoothed_acceleration": pairs(zeros, zeros),
    }
    signals = pa.RecordBatch.from_pydict({"scene": pa.array([0], pa.uint32()), "lane": pa.array([1], pa.int32()), "state": ["red"]})
    maps = pa.RecordBatch.from_pydict({"map_id": pa.array([0], pa.uint32()), "name": ["road"]})
    lanes = pa.RecordBatch.from_pydict({
        "map_id": pa.array([0, 0], pa.uint32()), "kind": ["vehicle", "bike"], "width": [3.5, 1.5],
        "speed_limit": [13.9, 6.0], "is_intersection": [False, True],
        "left": pa.array([1, -1], pa.int32()), "right": pa.array([-1, 0], pa.int32()),
        "successors": lists([[1], []], pa.int32()), "predecessors": lists([[], [0]], pa.int32()),
        "centerline_x": lists([[100.0, 150.0], [150.0, 160.0, 170.0]], pa.float64()),
        "centerline_y": lists([[50.0, 50.0], [50.0, 52.0, 55.0]], pa.float64()),
        "left_boundary_x": lists([[100.0, 150.0], [150.0, 170.0]], pa.float64()),
        "left_boundary_y": lists([[51.75, 51.75], [51.0, 56.0]], pa.float64()),
        "right_boundary_x": lists([[100.0, 150.0], [150.0, 170.0]], pa.float64()),
        "right_boundary_y": lists([[48.25, 48.25], [49.0, 54.0]], pa.float64()),
    })
    polys = pa.RecordBatch.from_pydict({
        "map_id": pa.array([0, 0], pa.uint32()), "kind": ["drivable", "crosswalk"],
        "x": lists([[100.0, 150.0, 150.0, 100.0], [120.0, 122.0, 122.0, 120.0]], pa.float64()),
        "y": lists([[48.0, 48.0, 52.0, 52.0], [48.0, 48.0, 52.0, 52.0]], pa.float64()),
    })
    tables = [
        ("scenes", scenes), ("agents", agents), ("history", pa.RecordBatch.from_pydict(hist)),
        ("signals", signals), ("maps", maps), ("map_lanes", lanes), ("map_polygons", polys),
    ]
    header = {"protocol_version": trafficloop.PROTOCOL_VERSION, "num_scenes": 1, "smoother_jerk_psd": 2.0}
    return encode_message("predict", header, tables)


def hello(version=trafficloop.PROTOCOL_VERSION):
    return encode_message("hello", {"protocol_version": version})


def converse(target, messages, options=None):
    inp = io.BytesIO(b"".join(messages))
    out = io.BytesIO()
    code = serve(target, options or {}, inp, out)
    out.seek(0)
    replies = []
    while True:
        m = read_message(out)
        if m is None:
            return code, replies
        replies.append(m)


def kind(m):
    return m.kind


def test_framing_round_trips_and_rejects_garbage():
    back = read_message(io.BytesIO(request()))
    assert back.kind == "predict" and back.header["num_scenes"] == "1"
    assert list(back.tables) == ["scenes", "agents", "history", "signals", "maps", "map_lanes", "map_polygons"]
    assert back["history"].num_rows == 6
    bare = read_message(io.BytesIO(hello()))
    assert bare.kind == "hello" and bare.tables == {}
    assert read_message(io.BytesIO(b"")) is None
    with pytest.raises(ProtocolError):
        read_message(io.BytesIO(b"\xff\xff\xff\xff"))
    with pytest.raises(ProtocolError):
        read_message(io.BytesIO(request()[:-7]))
    with pytest.raises(ProtocolError):
        read_message(io.BytesIO(b"\x01\x00\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00hello"))


def test_views_hold_the_request_in_the_scene_frame():
    maps = {}
    batch = Batch.from_tables(read_message(io.BytesIO(request())), maps)
    (s,) = batch.scenes
    assert batch.smoother == {"jerk_psd": 2.0}
    assert (s.num_agents, s.num_targets, s.obs_steps, s.horizon, s.num_modes) == (2, 2, 3, 4, 6)
    assert s.positions.shape == (2, 3, 2) and s.valid.shape == (2, 3)
    np.testing.assert_array_equal(s.positions[1, :, 1], [5.0, 5.0, 5.0])
    assert list(s.kinds) == ["vehicle", "pedestrian"] and list(s.kind_codes) == [0, 3]
    # Targets come in the order the request lists them, not agent order.
    assert list(s.targets) == [1, 0]
    np.testing.assert_array_equal(s.sizes[0], [4.6, 1.9])
    assert list(s.signal_states) == ["red"] and list(s.signal_lanes) == [1]
    # Maps travel in world coordinates and are cached; the view moves them.
    assert 0 in maps and maps[0].num_lanes == 2
    np.testing.assert_array_equal(s.world_map.lane_centerlines[1][-1], [170.0, 55.0])
    np.testing.assert_array_equal(s.map.lane_centerlines[1][-1], [70.0, 5.0])
    assert [list(x) for x in s.map.lane_successors] == [[1], []]
    assert len(s.map.drivable_areas) == 1 and len(s.map.crosswalks) == 1
    np.testing.assert_array_equal(s.to_world([[0.0, 0.0]]), [[100.0, 50.0]])
    pts, off = s.map.lane_points("left_boundary")
    assert list(off) == [0, 2, 4] and pts.shape == (4, 2)


def test_the_constant_velocity_example_answers_through_serve():
    target = os.path.join(EXAMPLES, "constant_velocity.py") + ":ConstantVelocity"
    code, replies = converse(target, [hello(), request()])
    assert code == 0
    assert [kind(r) for r in replies] == ["ready", "prediction"]
    h = replies[1].header
    assert (h["n"], h["k"], h["t"]) == ("2", "1", "4")
    table = replies[1]["prediction"]
    xy = table.column("xy").values.to_numpy().reshape(2, 1, 4, 2)
    x, y = xy[..., 0], xy[..., 1]
    # Target 0 is agent 1 (at y=5 moving (1, -1) m/s); target 1 is agent 0 (x=2, 10 m/s).
    np.testing.assert_allclose(x[1, 0], 2.0 + 10.0 * 0.1 * np.arange(1, 5))
    np.testing.assert_allclose([x[0, 0, -1], y[0, 0, -1]], [2.0 + 0.4, 5.0 - 0.4])
    np.testing.assert_array_equal(table.column("probability").to_numpy(), [1.0, 1.0])


def test_exceptions_become_error_replies_and_serving_goes_on(tmp_path):
    f = tmp_path / "flaky.py"
    f.write_text(
        "import trafficloop, numpy as np\n"
        "class F(trafficloop.Predictor):\n"
        "    calls = 0\n"
        "    def predict(self, batch):\n"
        "        F.calls += 1\n"
        "        if F.calls == 1:\n"
        "            raise KeyError('first call')\n"
        "        n, t = batch.num_targets, batch.horizon\n"
        "        return trafficloop.Prediction(np.zeros((n, 1, t, 2)), np.ones((n, 1)))\n"
    )
    code, replies = converse(f"{f}:F", [hello(), request(), request()])
    assert [kind(r) for r in replies] == ["ready", "error", "prediction"]
    tb = replies[1].header["traceback"]
    assert "KeyError: 'first call'" in tb and "flaky.py" in tb


def test_constructor_failures_and_version_mismatch_are_error_replies(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("class M:\n    def __init__(self, weights):\n        self.w = weights\n    def predict(self, b):\n        pass\n")
    code, replies = converse(f"{f}:M", [hello()], {"weights": "a.pt"})
    assert code == 0 and kind(replies[0]) == "ready"
    code, replies = converse(f"{f}:M", [hello()], {"nope": "1"})
    assert code == 1 and "unexpected keyword argument" in replies[0].header["message"]
    code, replies = converse(f"{f}:Missing", [hello()])
    assert code == 1 and "has no class 'Missing'" in replies[0].header["message"]
    code, replies = converse(f"{f}:M", [hello(version=999)], {"weights": "a"})
    assert code == 1 and "protocol 999" in replies[0].header["message"]


def test_reply_shapes_are_checked_before_sending():
    batch = Batch.from_tables(read_message(io.BytesIO(request())), {})
    good = trafficloop.Prediction(np.zeros((2, 3, 4, 2)), np.full((2, 3), 1 / 3))
    modes, probs, std = to_arrays(good, batch)
    assert modes.shape == (2, 3, 4, 2) and std is None
    per_scene = to_arrays([good], batch)
    assert per_scene[0].shape == (2, 3, 4, 2)
    for bad, msg in [
        (trafficloop.Prediction(np.zeros((2, 3, 4)), np.ones((2, 3))), "expected [N, K, T, 2]"),
        (trafficloop.Prediction(np.zeros((2, 3, 4, 2)), np.ones((2, 2))), "probabilities has shape"),
        (trafficloop.Prediction(np.zeros((2, 3, 4, 2)), np.ones((2, 3)), np.ones((2, 3, 4))), "std has shape"),
        ([good, good], "for a batch of 1 scenes"),
        ({"modes": 1}, "expected trafficloop.Prediction"),
    ]:
        with pytest.raises((ValueError, TypeError), match=msg.replace("[", r"\[").replace("]", r"\]")):
            to_arrays(bad, batch)


def test_load_run_reads_a_run_folder(tmp_path):
    (tmp_path / "scenarios" / "road__seed0").mkdir(parents=True)
    summary = {"suite": "x", "predictors": {"cv": {"metrics": {"forecasts": 2, "min_fde_k6": 1.5}}}, "failed": []}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    (tmp_path / "scenarios" / "road__seed0" / "map.json").write_text('{"name": "road"}')
    pq.write_table(pa.table({"predictor": ["cv", "cv"], "min_fde_k6": [1.0, 2.0]}), tmp_path / "forecasts.parquet")
    pq.write_table(pa.table({"agent_id": [1]}), tmp_path / "tracks.parquet")
    run = trafficloop.load_run(str(tmp_path))
    assert run.predictors == ["cv"] and run.metrics("cv")["forecasts"] == 2
    assert run.forecasts.num_rows == 2 and run.tracks.num_rows == 1
    assert run.scenario_runs == ["road__seed0"] and run.scenario_map("road__seed0")["name"] == "road"
    df = trafficloop.load_forecasts(str(tmp_path), pandas=True)
    assert df["min_fde_k6"].mean() == 1.5
    with pytest.raises(KeyError, match="no predictor 'dfrnn'"):
        run.metrics("dfrnn")
    with pytest.raises(trafficloop.RunFolderError, match="summary.json"):
        trafficloop.load_run(str(tmp_path / "scenarios"))
