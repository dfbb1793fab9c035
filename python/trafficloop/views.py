"""Typed numpy views of a ``predict`` request, and the ``Prediction`` reply.

Everything a :class:`Scene` holds is in its *scene frame*: positions are
``local = R(-rotation) @ (world - origin)``, where ``origin`` is the focal
agent's present position and ``rotation`` is 0 (``frame = "translate"``,
the default) or the focal agent's heading (``frame = "focal-heading"``).
Forecasts are returned in the same frame; trafficloop maps them back.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import numpy as np
import pyarrow as pa

#: Agent kinds, in the order of :attr:`Scene.kind_codes`.
AGENT_KINDS = ("vehicle", "bus", "cyclist", "pedestrian", "motorcyclist")
#: Lane kinds, in the order of :attr:`MapView.lane_kind_codes`.
LANE_KINDS = ("vehicle", "bike", "bus", "sidewalk")
#: Signal states, in the order of :attr:`Scene.signal_codes`.
SIGNAL_STATES = ("green", "amber", "red")
_AGENT_KIND_NAMES = np.array(AGENT_KINDS, dtype=object)


def _np(batch: pa.RecordBatch, name: str) -> np.ndarray:
    return batch.column(name).to_numpy(zero_copy_only=False)


def _pairs(batch: pa.RecordBatch, name: str) -> np.ndarray:
    """A column of (x, y) pairs as ``[rows, 2]``."""
    return batch.column(name).values.to_numpy(zero_copy_only=False).reshape(-1, 2)


def _lists(batch: pa.RecordBatch, name: str):
    """(flat values, offsets) of a list column."""
    col = batch.column(name)
    offsets = col.offsets.to_numpy()
    values = col.values.to_numpy(zero_copy_only=False)
    # A sliced list array's offsets index its whole child array.
    if len(offsets) and offsets[0]:
        values = values[offsets[0] : offsets[-1]]
        offsets = offsets - offsets[0]
    return values, offsets


def _split(values: np.ndarray, offsets: np.ndarray) -> List[np.ndarray]:
    return [values[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]


def _codes(strings: np.ndarray, names: Sequence[str]) -> np.ndarray:
    lookup = {n: i for i, n in enumerate(names)}
    return np.fromiter((lookup.get(s, -1) for s in strings), dtype=np.int8, count=len(strings))


class MapView:
    """A lane map: lanes with their graph, drivable areas and crosswalks.

    Point arrays are ``[P, 2]`` float64. A map straight from the wire is in
    world coordinates; :attr:`Scene.map` gives it in the scene frame.
    """

    def __init__(self, name: str, lanes: pa.RecordBatch, polygons: pa.RecordBatch):
        self.name = name
        n = lanes.num_rows
        #: Lane kind per lane (``"vehicle"``, ``"bike"``, ``"bus"``, ``"sidewalk"``).
        self.lane_kinds = _np(lanes, "kind") if n else np.empty(0, dtype=object)
        self.lane_kind_codes = _codes(self.lane_kinds, LANE_KINDS)
        self.lane_widths = _np(lanes, "width")
        self.lane_speed_limits = _np(lanes, "speed_limit")
        self.lane_is_intersection = _np(lanes, "is_intersection").astype(bool)
        #: Left / right neighbour lane index in the same direction, -1 if none.
        self.lane_left = _np(lanes, "left")
        self.lane_right = _np(lanes, "right")
        #: Successor / predecessor lane indices, one int32 array per lane.
        self.lane_successors = _split(*_lists(lanes, "successors"))
        self.lane_predecessors = _split(*_lists(lanes, "predecessors"))
        self._lines = {}
        for part in ("centerline", "left_boundary", "right_boundary"):
            x, off = _lists(lanes, part + "_x")
            y, _ = _lists(lanes, part + "_y")
            self._lines[part] = (np.stack([x, y], axis=-1), off)
        kinds = _np(polygons, "kind") if polygons.num_rows else np.empty(0, dtype=object)
        px, poff = _lists(polygons, "x")
        py, _ = _lists(polygons, "y")
        self._polygons = (np.stack([px, py], axis=-1), poff, kinds)

    @property
    def num_lanes(self) -> int:
        return len(self.lane_widths)

    @property
    def lane_centerlines(self) -> List[np.ndarray]:
        """Centerline of each lane in driving direction, ``[P, 2]``."""
        return _split(*self._lines["centerline"])

    @property
    def lane_left_boundaries(self) -> List[np.ndarray]:
        return _split(*self._lines["left_boundary"])

    @property
    def lane_right_boundaries(self) -> List[np.ndarray]:
        return _split(*self._lines["right_boundary"])

    def lane_points(self, part: str = "centerline"):
        """All points of ``part`` (``centerline``, ``left_boundary``,
        ``right_boundary``) as one ``[P, 2]`` array and lane offsets ``[L+1]``:
        lane ``i`` is ``points[offsets[i]:offsets[i+1]]``."""
        return self._lines[part]

    @property
    def drivable_areas(self) -> List[np.ndarray]:
        """Drivable-area polygons, ``[P, 2]`` each."""
        pts, off, kinds = self._polygons
        return [p for p, k in zip(_split(pts, off), kinds) if k == "drivable"]

    @property
    def crosswalks(self) -> List[np.ndarray]:
        """Pedestrian crossings, 4 corners each (``[4, 2]``)."""
        pts, off, kinds = self._polygons
        return [p for p, k in zip(_split(pts, off), kinds) if k == "crosswalk"]

    def transformed(self, origin: np.ndarray, rotation: float) -> "MapView":
        """This map in the frame ``local = R(-rotation) @ (world - origin)``."""
        out = object.__new__(MapView)
        out.__dict__.update(self.__dict__)
        c, s = np.cos(rotation), np.sin(rotation)
        rot = np.array([[c, -s], [s, c]])  # world = rot @ local + origin

        def move(p):
            return (p - origin) @ rot if rotation else p - origin

        out._lines = {k: (move(p), off) for k, (p, off) in self._lines.items()}
        pts, off, kinds = self._polygons
        out._polygons = (move(pts), off, kinds)
        return out


@dataclass
class Prediction:
    """Forecasts for targets: ``modes [N, K, T, 2]`` positions (metres, scene
    frame) at future steps 1..T, ``probabilities [N, K]`` summing to 1 per
    target, optionally ``std [N, K, T, 2]`` per-axis standard deviations."""

    modes: np.ndarray
    probabilities: np.ndarray
    std: Optional[np.ndarray] = None


class Scene:
    """One scene of a request, as numpy arrays in its scene frame.

    ``A`` agents, ``T = obs_steps`` observed steps (the last is the present),
    ``N`` targets. History rows of invalid steps hold whatever the harness
    had (zeros for padding); use :attr:`valid`.
    """

    id: str
    index: int
    origin: np.ndarray
    rotation: float
    dt: float
    time_s: float
    obs_steps: int
    horizon: int
    num_modes: int
    track_ids: np.ndarray
    kind_codes: np.ndarray
    sizes: np.ndarray
    is_ego: np.ndarray
    focal: int
    ego: int
    valid: np.ndarray
    positions: np.ndarray
    headings: np.ndarray
    velocities: np.ndarray
    lanes: np.ndarray
    has_smoothed: np.ndarray
    smoothed_positions: np.ndarray
    smoothed_velocities: np.ndarray
    smoothed_accelerations: np.ndarray
    targets: np.ndarray
    signal_lanes: np.ndarray
    signal_states: np.ndarray

    def __init__(self, world_map: MapView):
        self._world_map = world_map
        self._map: Optional[MapView] = None

    @property
    def map(self) -> MapView:
        """The lane map in this scene's frame (computed on first use)."""
        if self._map is None:
            self._map = self._world_map.transformed(self.origin, self.rotation)
        return self._map

    @property
    def world_map(self) -> MapView:
        """The lane map in world coordinates (shared by scenes of one map)."""
        return self._world_map

    @property
    def kinds(self) -> np.ndarray:
        """Agent kind names ``[A]`` (from :attr:`kind_codes`)."""
        return _AGENT_KIND_NAMES[self.kind_codes]

    @property
    def num_agents(self) -> int:
        return len(self.track_ids)

    @property
    def num_targets(self) -> int:
        return len(self.targets)

    @property
    def signal_codes(self) -> np.ndarray:
        return _codes(self.signal_states, SIGNAL_STATES)

    def to_world(self, xy: np.ndarray) -> np.ndarray:
        """Scene-frame points ``[..., 2]`` in world coordinates."""
        xy = np.asarray(xy, dtype=np.float64)
        if self.rotation:
            c, s = np.cos(self.rotation), np.sin(self.rotation)
            xy = xy @ np.array([[c, s], [-s, c]])
        return xy + self.origin

    def __repr__(self) -> str:
        return (
            f"Scene({self.id!r}, agents={self.num_agents}, targets={self.num_targets}, "
            f"obs_steps={self.obs_steps}, horizon={self.horizon}, K={self.num_modes})"
        )


class Batch:
    """The scenes of one ``predict`` request (one or more; all share
    ``horizon`` and ``num_modes``). Iterate it for its :class:`Scene` s."""

    def __init__(self, scenes: List[Scene], smoother: Optional[Dict[str, float]] = None):
        self.scenes = scenes
        #: Settings of the harness's smoother that made the ``smoothed_*``
        #: arrays (``measurement_std``, ``jerk_psd``, ``initial_velocity_std``,
        #: ``initial_acceleration_std``), so a model can smooth its own way
        #: and compare.
        self.smoother = smoother or {}

    def __len__(self) -> int:
        return len(self.scenes)

    def __iter__(self):
        return iter(self.scenes)

    def __getitem__(self, i: int) -> Scene:
        return self.scenes[i]

    @property
    def num_targets(self) -> int:
        """Targets of all scenes: the ``N`` of the batch's :class:`Prediction`."""
        return sum(s.num_targets for s in self.scenes)

    @property
    def horizon(self) -> int:
        return self.scenes[0].horizon if self.scenes else 0

    @property
    def num_modes(self) -> int:
        return self.scenes[0].num_modes if self.scenes else 0

    @classmethod
    def from_tables(cls, msg, maps: Dict[int, MapView]) -> "Batch":
        """Decodes a ``predict`` message, updating the map cache ``maps``."""
        evicted = msg.get("evicted_maps")
        if evicted is not None:
            for map_id in _np(evicted, "map_id").tolist():
                maps.pop(int(map_id), None)
        _add_maps(msg, maps)
        sc, ag, hi = msg["scenes"], msg["agents"], msg["history"]
        n_agents = _np(sc, "num_agents").astype(np.int64)
        obs = _np(sc, "obs_steps").astype(np.int64)
        a_off = np.concatenate([[0], np.cumsum(n_agents)])
        h_off = np.concatenate([[0], np.cumsum(n_agents * obs)])
        col = {name: _np(hi, name) for name in ("valid", "heading", "lane")}
        pos, vel, spos, svel, sacc = (
            _pairs(hi, n)
            for n in ("position", "velocity", "smoothed_position", "smoothed_velocity", "smoothed_acceleration")
        )
        valid = col["valid"]
        kind_codes = _np(ag, "kind")
        sizes = np.stack([_np(ag, "length"), _np(ag, "width")], -1)
        track_ids = _np(ag, "track_id")
        target = _np(ag, "target")
        is_ego = _np(ag, "is_ego")
        has_sm = _np(ag, "has_smoothed")
        sig = msg.get("signals")
        if sig is not None:
            sig_scene, sig_lane, sig_state = _np(sig, "scene"), _np(sig, "lane"), _np(sig, "state")
        sc_cols = sc.to_pydict()
        scenes = []
        for i in range(sc.num_rows):
            s = Scene(maps[int(sc_cols["map_id"][i])])
            a, b = a_off[i], a_off[i + 1]
            h0, h1 = h_off[i], h_off[i + 1]
            na, T = int(n_agents[i]), int(obs[i])
            s.id = sc_cols["scene_id"][i]
            s.index = i
            s.origin = np.array([sc_cols["origin_x"][i], sc_cols["origin_y"][i]])
            s.rotation = float(sc_cols["rotation"][i])
            s.dt = float(sc_cols["dt"][i])
            s.time_s = float(sc_cols["time_s"][i])
            s.obs_steps = T
            s.horizon = int(sc_cols["horizon"][i])
            s.num_modes = int(sc_cols["modes"][i])
            s.focal = int(sc_cols["focal"][i])
            s.ego = int(sc_cols["ego"][i])
            s.track_ids = track_ids[a:b]
            s.kind_codes = kind_codes[a:b]
            s.sizes = sizes[a:b]
            s.is_ego = is_ego[a:b]
            s.has_smoothed = has_sm[a:b]
            s.valid = valid[h0:h1].reshape(na, T)
            s.positions = pos[h0:h1].reshape(na, T, 2)
            s.headings = col["heading"][h0:h1].reshape(na, T)
            s.velocities = vel[h0:h1].reshape(na, T, 2)
            s.lanes = col["lane"][h0:h1].reshape(na, T)
            s.smoothed_positions = spos[h0:h1].reshape(na, T, 2)
            s.smoothed_velocities = svel[h0:h1].reshape(na, T, 2)
            s.smoothed_accelerations = sacc[h0:h1].reshape(na, T, 2)
            order = target[a:b]
            chosen = np.flatnonzero(order >= 0)
            s.targets = chosen[np.argsort(order[chosen], kind="stable")]
            if sig is not None:
                mask = sig_scene == i
                s.signal_lanes, s.signal_states = sig_lane[mask], sig_state[mask]
            else:
                s.signal_lanes, s.signal_states = _NO_LANES, _NO_STATES
            scenes.append(s)
        smoother = {
            k[len("smoother_"):]: float(v) for k, v in msg.header.items() if k.startswith("smoother_")
        }
        return cls(scenes, smoother)


_NO_LANES = np.empty(0, dtype=np.int32)
_NO_STATES = np.empty(0, dtype=object)


def _add_maps(msg, maps: Dict[int, MapView]) -> None:
    info = msg.get("maps")
    if info is None or info.num_rows == 0:
        return
    lanes, polys = msg["map_lanes"], msg["map_polygons"]
    lane_map = _np(lanes, "map_id")
    poly_map = _np(polys, "map_id")
    for map_id, name in zip(info.column("map_id").to_pylist(), info.column("name").to_pylist()):
        li = np.flatnonzero(lane_map == map_id)
        pi = np.flatnonzero(poly_map == map_id)
        maps[int(map_id)] = MapView(name, _rows(lanes, li), _rows(polys, pi))


def _rows(batch: pa.RecordBatch, idx: np.ndarray) -> pa.RecordBatch:
    if len(idx) == batch.num_rows:
        return batch
    if len(idx) == 0:
        return batch.slice(0, 0)
    # Rows of one map are contiguous (maps are written one after another).
    return batch.slice(int(idx[0]), len(idx))
