"""trafficloop's DF-RNN in PyTorch, as a ``python:`` predictor.

    trafficloop export-weights --out dfrnn.safetensors
    trafficloop run scenarios/suites/smoke.toml --python .venv-torch/bin/python \\
        -p 'dfrnn,python:examples/python/dfrnn_torch.py:DfRnn?weights=dfrnn.safetensors'

gives the forecasts of the built-in ``dfrnn`` with the same weights: on
the smoke suite at most ~2e-5 m apart, f32 rounding
(``benches/reference/dfrnn_python.sh`` measures it). It is the inference
computation of ``predictor/src/dfrnn`` step for step:

- ``forecaster.rs``: the targets of a scene are grouped greedily (every
  target within 15 m of a group's first one joins it); each group is one
  input scene centred on its first target;
- ``features.rs``: that input scene's frame (origin at the anchor's present
  position, x along its smoothed velocity with ``rotate_to_anchor``), its
  agents (the anchor, the group, then the nearest others up to
  ``max_agents``), their Kalman-smoothed histories over the model's
  ``obs_steps``, and the lane centerlines near the anchor resampled every
  ``polyline_spacing_m`` and cut into segments of ``polyline_points``;
- ``model.rs`` and its modules: encoder (temporal convolutions + LSTM),
  social attention, polyline encoder, lane-to-lane attention, and the
  interactive decoder (map fusion with the distance/heading discount every
  ``map_every`` steps, Triple Recurrent Cell, decoder social attention,
  mixture head, velocity integration);
- ``forecaster.rs`` again: probabilities are the softmax of the
  time-averaged mode logits, the most probable ``K`` modes are kept and
  renormalised;
- ``lane_projection.rs``: with ``model.lane_projection`` on (the shipped
  checkpoint), trafficloop itself redraws the modes that follow a lane on
  its centerline, as it does for its own DF-RNN: the class sets its
  ``lane_projection`` attribute from the weights' config, so the port
  returns the network's modes and the projection is the same code;
- ``lane_completion.rs``: with ``model.lane_completion`` on, likewise: the
  class sets its ``lane_completion`` attribute from the config.
- ``mode_ranking.rs``: with ``model.mode_ranking`` on, likewise
  (``mode_ranking``).

All input scenes of a request (every group of every scene) go through one
forward pass. Only torch and numpy are needed: the weights file is parsed
here (safetensors is an 8-byte header length, a JSON header, raw data).

Options (``?key=value``): ``weights`` (the file ``trafficloop
export-weights`` wrote; required), ``device`` (``cpu``, ``cuda``, ...),
``threads`` (torch CPU threads, default 1: the model's matrices are small
and more threads cost more than they give), ``smoother``: ``auto``
(default: the request's smoothed state where it is the one the model
reads, i.e. the scene has exactly the model's ``obs_steps`` and the
checkpoint's smoother has trafficloop's default settings, which the
harness uses; otherwise :func:`kalman_smooth` over the model's window),
``request`` or ``own``.

The shipped checkpoint has no agent-to-lane relation features
(``model.lane_relation``); they were checked against the Rust model with
a checkpoint fine-tuned with them on (they moved its forecasts by ~1 cm;
the two models stayed 1.1e-5 m apart).
"""
from __future__ import annotations

import json
import math
from typing import Dict, List, Optional, Tuple

import numpy as np
import torch
import torch.nn.functional as F

import trafficloop

# trafficloop's KalmanConfig::default(), the smoother the harness runs for
# the request's smoothed_* arrays.
HARNESS_SMOOTHER = {
    "measurement_std": 0.1,
    "jerk_psd": 2.0,
    "initial_velocity_std": 50.0,
    "initial_acceleration_std": 10.0,
}
ROAD, BIKE, SIDEWALK = 0, 1, 2
KIND_ONE_HOT = {"vehicle": ROAD, "bus": ROAD, "bike": BIKE, "sidewalk": SIDEWALK}


# ---------------------------------------------------------------- weights


def read_safetensors(path: str) -> Tuple[Dict[str, np.ndarray], Dict[str, str]]:
    """(tensors by name, ``__metadata__``) of a safetensors file of f32 tensors."""
    with open(path, "rb") as f:
        buf = f.read()
    if len(buf) < 8:
        raise ValueError(f"{path}: not a safetensors file (shorter than its 8-byte header length)")
    n = int.from_bytes(buf[:8], "little")
    if n > len(buf) - 8:
        raise ValueError(f"{path}: header length {n} runs past the end of the file; re-export it")
    header = json.loads(buf[8 : 8 + n])
    meta = header.pop("__metadata__", {}) or {}
    tensors = {}
    for name, info in header.items():
        if info["dtype"] != "F32":
            raise ValueError(f"{path}: tensor {name} is {info['dtype']}; expected F32")
        start, end = info["data_offsets"]
        count = (end - start) // 4
        a = np.frombuffer(buf, dtype="<f4", count=count, offset=8 + n + start)
        tensors[name] = a.reshape(info["shape"]).astype(np.float32)
    return tensors, meta


# --------------------------------------------------------------- features


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """sim::geom::wrap_angle: to (-pi, pi]."""
    a = np.fmod(a, 2 * math.pi)
    a = np.where(a > math.pi, a - 2 * math.pi, a)
    return np.where(a <= -math.pi, a + 2 * math.pi, a)


def norm2(dx, dy):
    """nalgebra's norm of a 2-vector (sqrt of the sum of squares, not hypot)."""
    return np.sqrt(dx * dx + dy * dy)


def resampled(points: np.ndarray, step: float) -> np.ndarray:
    """sim::geom::Polyline::resampled: ``ceil(len / step)`` equal arcs, ends kept."""
    d = np.diff(points, axis=0)
    cum = np.concatenate([[0.0], np.cumsum(norm2(d[:, 0], d[:, 1]))])
    length = cum[-1]
    n = max(int(math.ceil(length / step)), 1)
    s = np.clip(length * np.arange(n + 1, dtype=np.float64) / n, 0.0, length)
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(points) - 2)
    seg = cum[i + 1] - cum[i]
    t = np.where(seg > 0, (s - cum[i]) / np.where(seg > 0, seg, 1.0), 0.0)
    return points[i] + (points[i + 1] - points[i]) * t[:, None]


class LaneSegments:
    """Every lane of a map resampled and cut into the model's segments
    (world coordinates), computed once per map."""

    def __init__(self, world_map: trafficloop.MapView, cfg: dict):
        L = cfg["polyline_points"]
        stride = L - 1
        pts, lens, lane, chunk, inter, kind = [], [], [], [], [], []
        for li, (c, k, x) in enumerate(
            zip(world_map.lane_centerlines, world_map.lane_kinds, world_map.lane_is_intersection)
        ):
            r = resampled(np.asarray(c, dtype=np.float64), cfg["polyline_spacing_m"])
            start, ch = 0, 0
            while start + 1 < len(r):
                end = min(start + L, len(r))
                seg = np.full((L, 2), np.nan)
                seg[: end - start] = r[start:end]
                pts.append(seg)
                lens.append(end - start)
                lane.append(li)
                chunk.append(ch)
                inter.append(bool(x))
                kind.append(KIND_ONE_HOT[str(k)])
                start += stride
                ch += 1
        self.points = np.array(pts).reshape(-1, L, 2)
        self.lengths = np.array(lens, dtype=np.int64)
        self.lane = np.array(lane, dtype=np.int64)
        self.chunk = np.array(chunk, dtype=np.int64)
        self.inter = np.array(inter, dtype=bool)
        self.kind = np.array(kind, dtype=np.int64)

    def near(self, origin: np.ndarray, radius: float, max_polylines: int):
        """Indices of the segments within ``radius`` of ``origin`` (nearest
        first, then by lane and chunk), at most ``max_polylines``."""
        if len(self.lane) == 0:
            return np.zeros(0, dtype=np.int64)
        d = norm2(self.points[..., 0] - origin[0], self.points[..., 1] - origin[1])
        near = np.nanmin(d, axis=1)
        sel = np.flatnonzero(near <= radius)
        order = np.lexsort((self.chunk[sel], self.lane[sel], near[sel]))
        return sel[order][:max_polylines]


def kalman_smooth(pos: np.ndarray, valid: np.ndarray, dt: float, cfg: dict):
    """predictor/src/kalman.rs ``smooth_states`` for many tracks at once:
    constant-acceleration Kalman filter + RTS smoother over ``T`` steps.
    ``pos`` ``[A, T, 2]``, ``valid`` ``[A, T]`` (each track has a valid
    step) -> smoothed state ``[A, T, 6]`` (x, y, vx, vy, ax, ay)."""
    A, T = valid.shape
    times = np.arange(T, dtype=np.float64) * dt
    eye = np.eye(6)
    H = np.zeros((2, 6))
    H[0, 0] = H[1, 1] = 1.0
    R = np.eye(2) * cfg["measurement_std"] ** 2
    q = cfg["jerk_psd"]

    def transition(h):
        f = np.eye(6)
        for ax in range(2):
            f[ax, 2 + ax] = h
            f[ax, 4 + ax] = 0.5 * h * h
            f[2 + ax, 4 + ax] = h
        return f

    def noise(h):
        d2, d3, d4, d5 = h * h, h**3, h**4, h**5
        block = [[d5 / 20.0, d4 / 8.0, d3 / 6.0], [d4 / 8.0, d3 / 3.0, d2 / 2.0], [d3 / 6.0, d2 / 2.0, h]]
        m = np.zeros((6, 6))
        for i in range(3):
            for j in range(3):
                for ax in range(2):
                    m[2 * i + ax, 2 * j + ax] = q * block[i][j]
        return m

    first = np.argmax(valid, axis=1)
    x = np.zeros((A, 6))
    x[:, :2] = pos[np.arange(A), first]
    pos_var = (cfg["initial_velocity_std"] * max(times[-1] - times[0], 1.0)) ** 2
    vs, acs = cfg["initial_velocity_std"] ** 2, cfg["initial_acceleration_std"] ** 2
    P = np.broadcast_to(np.diag([pos_var, pos_var, vs, vs, acs, acs]), (A, 6, 6)).copy()
    pred, filt, trans = [], [], []
    for i in range(T):
        if i > 0:
            h = times[i] - times[i - 1]
            f = transition(h)
            x = x @ f.T
            P = f @ P @ f.T + noise(h)
            trans.append(f)
        pred.append((x.copy(), P.copy()))
        m = valid[:, i]
        if m.any():
            xm, Pm = x[m], P[m]
            innov = pos[m, i] - xm[:, :2]
            S = Pm[:, :2, :2] + R
            K = np.swapaxes(np.linalg.solve(S, Pm[:, :2, :]), 1, 2)  # [a, 6, 2]
            xm = xm + np.einsum("aij,aj->ai", K, innov)
            ikh = eye - K @ H
            Pm = ikh @ Pm @ np.swapaxes(ikh, 1, 2) + K @ R @ np.swapaxes(K, 1, 2)
            x, P = x.copy(), P.copy()
            x[m], P[m] = xm, Pm
        filt.append((x.copy(), P.copy()))
    xs, Ps = filt[-1]
    out = np.zeros((A, T, 6))
    out[:, -1] = xs
    for i in range(T - 2, -1, -1):
        f = trans[i]
        xf, pf = filt[i]
        xp, pp = pred[i + 1]
        C = np.swapaxes(np.linalg.solve(pp, f @ pf), 1, 2)
        xs_new = xf + np.einsum("aij,aj->ai", C, xs - xp)
        Ps = pf + C @ (Ps - pp) @ np.swapaxes(C, 1, 2)
        Ps = 0.5 * (Ps + np.swapaxes(Ps, 1, 2))
        xs = xs_new
        out[:, i] = xs
    return out


class Frame:
    """features.rs ``Frame``: local = R(-rotation) (p - origin), in f64 then f32."""

    def __init__(self, origin: np.ndarray, rotation: float):
        self.origin, self.rotation = origin, rotation
        self.s, self.c = math.sin(rotation), math.cos(rotation)

    def vector(self, v: np.ndarray) -> np.ndarray:
        x, y = v[..., 0], v[..., 1]
        return np.stack([self.c * x + self.s * y, -self.s * x + self.c * y], -1).astype(np.float32)

    def point(self, p: np.ndarray) -> np.ndarray:
        return self.vector(p - self.origin)


class Inputs:
    """One input scene (features.rs ``SceneInputs``), unscaled f32."""

    scene_index: int
    offset: np.ndarray  # anchor's present position in the request's scene frame
    rotation: float
    agents: List[int]  # indices into the request scene's agents
    history: np.ndarray  # [A, T, 8]
    poly_points: np.ndarray  # [P, L, 2] f32 polyline points, NaN past each one's length
    poly_lengths: np.ndarray  # [P] points of each polyline
    point_features: np.ndarray  # [P, L, 9] f32, zero past each polyline's length


def target_groups(scene: trafficloop.Scene, radius: float) -> List[List[int]]:
    """forecaster.rs ``target_groups``."""
    if (scene.targets < 0).any():
        raise ValueError(f"scene {scene.id}: a target is not among the scene's agents")
    present_ok = scene.valid[:, -1]
    pos = scene.positions[:, -1]
    targets = [int(t) for t in scene.targets]
    left = [scene.focal] if scene.focal in targets else []
    left += [t for t in targets if t != scene.focal]
    groups = []
    while left:
        anchor = left[0]
        members, rest = [], []
        for i in left:
            if i == anchor:
                members.append(i)
            elif present_ok[anchor] and present_ok[i]:
                d = pos[i] - pos[anchor]
                (members if norm2(d[0], d[1]) <= radius else rest).append(i)
            else:
                rest.append(i)
        groups.append(members)
        left = rest
    return groups


# ------------------------------------------------------------------ network


class Net:
    """The DF-RNN forward pass (``DfRnnModel::forward`` with ``Net::Full``)
    on the exported weights."""

    def __init__(self, tensors: Dict[str, np.ndarray], cfg: dict, device: str):
        self.cfg = cfg
        self.dev = torch.device(device)
        self.w = {k: torch.from_numpy(v).to(self.dev) for k, v in tensors.items()}
        # Linear weights: burn stores [d_in, d_out]; F.linear takes [d_out, d_in].
        self.lin = {}
        for name, t in self.w.items():
            if name.endswith(".weight") and t.dim() == 2:
                self.lin[name[: -len(".weight")]] = (t.t().contiguous(), self.w.get(name[: -len("weight")] + "bias"))
        # Convolution kernels [C_out, C_in, k] as [k * C_in, C_out].
        self.convs = {}
        for name, t in self.w.items():
            if name.endswith(".weight") and t.dim() == 3:
                base = name[: -len(".weight")]
                self.convs[base] = (t.permute(2, 1, 0).reshape(-1, t.shape[0]).contiguous(), self.w.get(base + ".bias"))
        # The TRC's projections as one [H + S + P, 5H] matrix: h feeds all
        # five gate blocks, s the first three (i, c~, f), p the last two (o, u).
        wh, ws, wp = (self.w[f"decoder.trc.{n}_proj.weight"] for n in "hsp")
        hid = wh.shape[0]
        ws_full = torch.cat([ws, ws.new_zeros(ws.shape[0], 2 * hid)], 1)
        wp_full = torch.cat([wp.new_zeros(wp.shape[0], 3 * hid), wp], 1)
        self.trc_hsp = torch.cat([wh, ws_full, wp_full], 0).contiguous()
        self.trc_hp = torch.cat([wh, wp_full], 0).contiguous()
        self.trc_bias = self.w["decoder.trc.h_proj.bias"]
        ab = cfg["ablation"]
        self.social = ab["social"] and "enc_social.qkv.weight" in self.w
        self.map = ab["map"] and "polyline.conv1.weight" in self.w
        self.decoder_map = ab["decoder_map"]
        self.relation = "decoder.agent_lane.relation.weight" in self.w
        self.masked = -1e9

    def linear(self, name, x):
        w, b = self.lin[name]
        return F.linear(x, w, b)

    def conv(self, name, x):  # x [N, T, C] -> [N, T, C_out], same padding
        # As fused/conv.rs does it: the k windows of every step side by side
        # times the kernel as a [k * C_in, C_out] matrix (MKL-DNN's
        # convolution takes ~1 ms for these tiny shapes).
        w, b = self.convs[name]
        k = w.shape[0] // x.shape[2]
        t = x.shape[1]
        xp = F.pad(x, (0, 0, k // 2, k // 2))
        windows = torch.cat([xp[:, j : j + t] for j in range(k)], -1)
        return torch.matmul(windows, w) + b if b is not None else torch.matmul(windows, w)

    def key_bias(self, mask):  # [B, N] -> [B, 1, 1, N]
        return ((mask - 1.0) * -self.masked)[:, None, None, :]

    def block(self, name, x, bias, heads):
        b, n, d = x.shape
        dh = d // heads
        q, k, v = (t.reshape(b, n, heads, dh).transpose(1, 2) for t in self.linear(name + ".qkv", x).chunk(3, -1))
        scale = np.float32(1.0) / np.sqrt(np.float32(dh))
        att = torch.softmax(q @ k.transpose(2, 3) * float(scale) + bias, -1) @ v
        return x + self.linear(name + ".fuse", att.transpose(1, 2).reshape(b, n, d))

    def encoder(self, hist):  # [N, T, F] -> [N, H]
        x = F.relu(self.conv("encoder.conv1", hist))
        x = F.relu(self.conv("encoder.conv2", x))
        gx = self.linear("encoder.lstm_x", x)
        n, t, g = gx.shape
        hidden = g // 4
        wh = self.lin["encoder.lstm_h"][0]
        h = gx.new_zeros(n, hidden)
        c = gx.new_zeros(n, hidden)
        for k in range(t):
            i, f, cand, o = (gx[:, k] + F.linear(h, wh)).chunk(4, 1)
            c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(cand)
            h = torch.sigmoid(o) * torch.tanh(c)
        return h

    def polylines(self, pts, mask):  # [N, L, F], [N, L] -> [N, M]
        x = F.relu(self.conv("polyline.conv1", pts))
        x = F.relu(self.conv("polyline.conv2", x))
        score = self.linear("polyline.score", x)[..., 0] + (mask - 1.0) * -self.masked
        w = torch.softmax(score, 1)
        return (x * w[..., None]).sum(1)

    def discount(self, pos, vel, geo):
        """decoder.rs ``discount_bias``: ``[B, A, P]`` discounts (f32) of
        agents at ``pos``/``vel`` (``[B, A, 2]`` f32) to the polylines,
        MASKED on padding, and the relation features ``[B, A, P, 6]``."""
        # Padding (NaN points, no segments) is masked at the end; its
        # arithmetic would only warn.
        with np.errstate(invalid="ignore", divide="ignore"):
            return self._discount(pos, vel, geo)

    def _discount(self, pos, vel, geo):
        cfg = self.cfg
        pts, seg_ok, last_heading = geo  # [B, P, L, 2] f64, [B, P, L-1] bool, [B, P]
        p = pos.astype(np.float64)[:, :, None, None, :]  # [B, A, 1, 1, 2]
        a = pts[:, None, :, :-1, :]  # [B, 1, P, L-1, 2]
        d = pts[:, None, :, 1:, :] - pts[:, None, :, :-1, :]
        ax, ay, dx, dy = a[..., 0], a[..., 1], d[..., 0], d[..., 1]
        px, py = p[..., 0], p[..., 1]
        len2 = dx * dx + dy * dy
        t = np.where(len2 > 0, np.clip(((px - ax) * dx + (py - ay) * dy) / np.where(len2 > 0, len2, 1.0), 0.0, 1.0), 0.0)
        cx, cy = ax + t * dx, ay + t * dy
        d2 = (cx - px) * (cx - px) + (cy - py) * (cy - py)
        d2 = np.where(seg_ok[:, None], d2, np.inf)
        d2 = np.where(np.isnan(d2), np.inf, d2)
        best = np.argmin(d2, axis=-1)[..., None]  # first minimum, as the Rust loop keeps
        dist = np.sqrt(np.take_along_axis(d2, best, -1)[..., 0])  # [B, A, P]
        bdx = np.take_along_axis(np.broadcast_to(dx, d2.shape), best, -1)[..., 0]
        bdy = np.take_along_axis(np.broadcast_to(dy, d2.shape), best, -1)[..., 0]
        heading = np.arctan2(bdy, bdx)
        v = vel.astype(np.float64)
        vx, vy = v[..., 0], v[..., 1]
        moving = (np.hypot(vx, vy) > cfg["discount_min_speed"])[:, :, None]
        h = np.arctan2(vy, vx)[:, :, None]
        term = np.where(moving, cfg["discount_beta"] * (1.0 - np.cos(wrap_angle(heading - h))), 0.0)
        disc = (-dist / cfg["discount_lambda_m"] - term).astype(np.float32)
        real = seg_ok.any(-1)[:, None, :]  # [B, 1, P]
        bias = np.where(real, disc, np.float32(self.masked)).astype(np.float32)
        rel = None
        if self.relation:
            hh = np.where(moving, h, 0.0)
            s, c = np.sin(hh), np.cos(hh)
            ox = np.take_along_axis(np.broadcast_to(cx, d2.shape), best, -1)[..., 0] - px[..., 0, 0][..., None]
            oy = np.take_along_axis(np.broadcast_to(cy, d2.shape), best, -1)[..., 0] - py[..., 0, 0][..., None]
            along, end = heading - hh, last_heading[:, None, :] - hh
            sc = cfg["position_scale_m"]
            rel = np.stack(
                [(c * ox + s * oy) / sc, (-s * ox + c * oy) / sc, np.cos(along), np.sin(along), np.cos(end), np.sin(end)],
                -1,
            ).astype(np.float32)
            rel = np.where(real[..., None], rel, np.float32(0.0))
        return bias, rel

    def fuse_map(self, h, pos, vel, lanes, geo, shape):
        b, a = shape
        d = h.shape[1]
        keys, values, has_lane = lanes
        bias, rel = self.discount(pos.reshape(b, a, 2), vel.reshape(b, a, 2), geo)
        bias = torch.from_numpy(bias).to(self.dev)
        hb = h.reshape(b, a, d)
        q = self.linear("decoder.agent_lane.query", hb)
        scale = float(np.float32(1.0 / math.sqrt(d)))
        w = torch.softmax(q @ keys.transpose(1, 2) * scale + bias, 2)
        ctx = w @ values
        if rel is not None:
            rel = torch.from_numpy(rel).to(self.dev)
            weighted = (rel * w[..., None]).sum(2)
            ctx = ctx + self.linear("decoder.agent_lane.relation", weighted)
        return (hb + self.linear("decoder.agent_lane.out", ctx) * has_lane).reshape(b * a, d)

    def forward(self, batch: dict, horizon: int):
        cfg = self.cfg
        b, a = batch["shape"]
        n = b * a
        modes = cfg["modes"]
        ps, vs = np.float32(cfg["position_scale_m"]), np.float32(cfg["velocity_scale"])
        dt, limit = np.float32(cfg["dt"]), np.float32(cfg["log_std_limit"])
        t = lambda x: torch.from_numpy(np.ascontiguousarray(x)).to(self.dev)
        agent_mask = t(batch["agent_mask"])
        agent_bias = self.key_bias(agent_mask)
        heads = cfg["social_heads"]
        e = self.encoder(t(batch["history"]))
        s = None
        if self.social:
            e = self.block("enc_social", e.reshape(b, a, -1), agent_bias, heads).reshape(n, -1)
            s = e
        h, c = e, e
        lanes = None
        if self.map:
            p = batch["polys"]
            m = self.polylines(t(batch["points"]), t(batch["point_mask"])).reshape(b, p, -1)
            poly_mask = t(batch["poly_mask"])
            m = self.block("lane_attn.block", m, self.key_bias(poly_mask), cfg["lane_heads"])
            keys, values = self.linear("decoder.agent_lane.key_value", m).chunk(2, 2)
            has_lane = poly_mask.sum(1).clamp(max=1.0).reshape(b, 1, 1)
            lanes = (keys, values, has_lane)
        last_pos, last_vel = batch["last_pos"], batch["last_vel"]  # [N, 2] f32 numpy
        if lanes is not None and not self.decoder_map:
            h = self.fuse_map(h, last_pos, last_vel, lanes, batch["geo"], (b, a))
            lanes = None
        pos = t(np.repeat(last_pos[:, None, :], modes, 1))  # [N, I, 2]
        vel0 = np.repeat(last_vel[:, None, :], modes, 1)
        p = torch.cat(
            [
                pos.reshape(n, 2 * modes) / float(ps),
                t(vel0.reshape(n, 2 * modes) / vs),
                pos.new_zeros(n, 4 * modes),
                pos.new_full((n, modes), float(np.float32(1.0) / np.float32(modes))),
            ],
            1,
        )
        mean_pos, mean_vel = last_pos, last_vel
        hid = cfg["hidden"]
        out_pos, out_pls, out_logits = [], [], []
        every = cfg["map_every"]
        for step in range(horizon):
            if lanes is not None and step % every == 0:
                h = self.fuse_map(h, mean_pos, mean_vel, lanes, batch["geo"], (b, a))
            # Triple Recurrent Cell: [h s p] times [H; S; P] in one product.
            if s is not None:
                gates = torch.addmm(self.trc_bias, torch.cat([h, s, p], 1), self.trc_hsp)
            else:
                gates = torch.addmm(self.trc_bias, torch.cat([h, p], 1), self.trc_hp)
            i, cand, f, o, u = gates.chunk(5, 1)
            c = c * torch.sigmoid(f) + torch.sigmoid(i) * torch.tanh(cand)
            h = torch.tanh(c) * torch.sigmoid(o) + torch.tanh(u)
            q = h
            if self.social:
                q = self.block("decoder.social", h.reshape(b, a, hid), agent_bias, heads).reshape(n, hid)
                s = q
            x = F.relu(self.linear("decoder.head.fc1", q))
            x = F.relu(self.linear("decoder.head.fc2", x))
            raw = self.linear("decoder.head.fc3", x).reshape(n, modes, 7)
            vel = raw[..., 0:2] * float(vs)
            vls = torch.tanh(raw[..., 2:4] / float(limit)) * float(limit)
            pls = torch.tanh(raw[..., 4:6] / float(limit)) * float(limit)
            logits = raw[..., 6]
            pos = pos + vel * float(dt)
            w = torch.softmax(logits, 1)
            if lanes is not None and (step + 1) % every == 0 and step + 1 < horizon:
                wk = w[..., None]
                mean_pos = (pos * wk).sum(1).cpu().numpy()
                mean_vel = (vel * wk).sum(1).cpu().numpy()
            p = torch.cat(
                [
                    pos.reshape(n, 2 * modes) / float(ps),
                    vel.reshape(n, 2 * modes) / float(vs),
                    vls.reshape(n, 2 * modes),
                    pls.reshape(n, 2 * modes),
                    w,
                ],
                1,
            )
            out_pos.append(pos)
            out_pls.append(pls)
            out_logits.append(logits)
        pos_mean = torch.stack(out_pos, 1)  # [N, T, I, 2]
        pos_log_std = torch.stack(out_pls, 1)
        probs = torch.softmax(torch.stack(out_logits, 1).mean(1), 1)  # [N, I]
        return pos_mean, pos_log_std, probs


# ---------------------------------------------------------------- predictor


class DfRnn(trafficloop.Predictor):
    """DF-RNN with weights from ``trafficloop export-weights``."""

    frame = "translate"

    def __init__(self, weights: Optional[str] = None, device: str = "cpu", threads: str = "1", smoother: str = "auto"):
        if not weights:
            raise ValueError(
                "DfRnn needs ?weights=FILE.safetensors (write it with `trafficloop export-weights --out FILE.safetensors`)"
            )
        tensors, meta = read_safetensors(weights)
        if meta.get("trafficloop.format") != "trafficloop-dfrnn-weights":
            raise ValueError(f"{weights}: not written by `trafficloop export-weights` (no trafficloop.format metadata)")
        self.cfg = json.loads(meta["trafficloop.config"])
        self.consts = json.loads(meta["trafficloop.features"])
        # model.lane_projection: trafficloop redraws the modes on the lanes
        # they follow, as it does for its own DF-RNN (Predictor.lane_projection).
        projection = self.cfg.get("lane_projection", {})
        self.lane_projection = (
            (projection["max_offset_m"], projection.get("offroad_offset_m", 0.0)) if projection.get("enabled") else None
        )
        # model.lane_completion: the same for the least likely modes
        # (Predictor.lane_completion).
        completion = self.cfg.get("lane_completion", {})
        self.lane_completion = (
            (
                completion["modes"],
                completion["min_separation_m"],
                completion.get("max_acceleration_mps2", 0.0),
                completion.get("max_deceleration_mps2", 0.0),
                completion.get("lane_change_s", 0.0),
                completion.get("stop_deceleration_mps2", 0.0),
                completion.get("road_speed_mps2", 0.0),
                completion.get("lane_change_drift_mps", 0.0),
            )
            if completion.get("enabled")
            else None
        )
        # model.mode_ranking: the probabilities re-weighed last (Predictor.mode_ranking).
        ranking = self.cfg.get("mode_ranking", {})
        self.mode_ranking = (
            (
                ranking["spread_m"],
                ranking["lane_follow_m"],
                ranking["lane_follow_weight"],
                ranking.get("standing_weight", 1.0),
            )
            if ranking.get("enabled")
            else None
        )
        if smoother not in ("auto", "request", "own"):
            raise ValueError(f"smoother={smoother!r}: expected auto, request or own")
        self.smoother = smoother
        if threads:
            torch.set_num_threads(int(threads))
        self.net = Net(tensors, self.cfg, device)
        self._segments: Dict[int, Tuple[trafficloop.MapView, LaneSegments]] = {}

    # -- features.rs ------------------------------------------------------

    def segments(self, world_map: trafficloop.MapView) -> LaneSegments:
        key = id(world_map)
        hit = self._segments.get(key)
        if hit is None or hit[0] is not world_map:
            hit = (world_map, LaneSegments(world_map, self.cfg))
            self._segments[key] = hit
            if len(self._segments) > 64:
                self._segments.pop(next(iter(self._segments)))
        return hit[1]

    def smoothed(self, scene: trafficloop.Scene) -> np.ndarray:
        """``[A, T_model, 6]`` smoothed state over the model's window (scene
        frame), NaN for agents with no valid step in it."""
        cfg = self.cfg
        T = cfg["obs_steps"]
        first = scene.obs_steps - T
        use_request = self.smoother == "request" or (
            self.smoother == "auto" and first == 0 and cfg["smoother"] == HARNESS_SMOOTHER
        )
        if use_request:
            sl = slice(first, None)
            return np.concatenate(
                [scene.smoothed_positions[:, sl], scene.smoothed_velocities[:, sl], scene.smoothed_accelerations[:, sl]], -1
            )
        valid = scene.valid[:, first:]
        out = np.full((scene.num_agents, T, 6), np.nan)
        ok = valid.any(1)
        if ok.any():
            out[ok] = kalman_smooth(scene.positions[ok, first:], valid[ok], scene.dt, cfg["smoother"])
        return out

    def inputs(self, scene: trafficloop.Scene, group: List[int], sm: np.ndarray) -> Inputs:
        """features.rs ``scene_inputs_around(scene, group[0], cfg, group)``."""
        cfg = self.cfg
        T = cfg["obs_steps"]
        if scene.obs_steps < T:
            raise ValueError(f"scene {scene.id}: {scene.obs_steps} observed steps, the model needs {T} (model.obs_steps)")
        first = scene.obs_steps - T
        present = scene.valid[:, -1]
        anchor = group[0]
        for i in group:
            if i < 0 or not present[i]:
                raise ValueError(f"scene {scene.id}: agent {scene.track_ids[i]} is not observed at the present step, so it cannot be forecast")
        here = scene.positions[:, -1]  # raw present positions, scene frame
        offset = here[anchor].copy()
        cand = [i for i in range(scene.num_agents) if i != anchor and i not in group and present[i]]
        dist = [float(norm2(*(here[i] - offset))) for i in cand]
        cand = [i for _, _, i in sorted(zip(dist, [int(scene.track_ids[i]) for i in cand], cand))]
        agents = [anchor] + [i for i in group if i != anchor]
        room = max(cfg["max_agents"] - len(agents), 0)
        agents += cand[:room]

        rotation = 0.0
        if cfg["rotate_to_anchor"]:
            v = sm[anchor, T - 1, 2:4]
            rotation = math.atan2(v[1], v[0]) if norm2(v[0], v[1]) > cfg["discount_min_speed"] else float(scene.headings[anchor, -1])
        frame = Frame(offset, rotation)

        idx = np.array(agents)
        valid = scene.valid[idx, first:]  # [A, T]
        first_obs = np.where(valid.any(1), np.argmax(valid, 1), 0)
        s = sm[idx]
        hist = np.zeros((len(agents), T, 8), dtype=np.float32)
        hist[..., 0:2] = frame.point(s[..., 0:2])
        hist[..., 2:4] = frame.vector(s[..., 2:4])
        hist[..., 4:6] = frame.vector(s[..., 4:6])
        hist[..., 6] = ((np.arange(T, dtype=np.float64) - (T - 1)) * scene.dt).astype(np.float32)[None, :]
        hist[..., 7] = valid.astype(np.float32)
        hist[np.arange(T)[None, :] < first_obs[:, None]] = 0.0

        # Lane segments in the map window (around the anchor, or
        # map_lookahead_s ahead of it), nearest to its centre first, in the
        # anchor's frame.
        segs = self.segments(scene.world_map)
        origin_world = scene.origin + offset
        center = origin_world
        lookahead = cfg.get("map_lookahead_s", 0.0)
        if lookahead > 0.0:
            center = origin_world + sm[anchor, T - 1, 2:4] * lookahead
        chosen = segs.near(center, cfg["map_radius_m"], cfg["max_polylines"])
        world_frame = Frame(origin_world, rotation)
        L = cfg["polyline_points"]
        n = segs.lengths[chosen]  # points per segment, >= 2
        pts = world_frame.point(segs.points[chosen])  # f32 [P, L, 2], NaN past n
        real = np.arange(L)[None, :] < n[:, None]  # [P, L]
        a = np.minimum(np.arange(L)[None, :], n[:, None] - 2)  # [P, L]: each point's segment
        d = np.take_along_axis(pts, (a + 1)[..., None], 1) - np.take_along_axis(pts, a[..., None], 1)
        length = np.maximum(np.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]), np.float32(1e-6))
        ps = np.float32(cfg["position_scale_m"])
        f = np.zeros((len(chosen), L, 9), dtype=np.float32)
        f[..., 0:2] = pts / ps
        f[..., 2] = d[..., 0] / length
        f[..., 3] = d[..., 1] / length
        f[..., 4] = segs.inter[chosen, None]
        f[np.arange(len(chosen))[:, None], np.arange(L)[None, :], 5 + segs.kind[chosen, None]] = 1.0
        f[..., 8] = 1.0
        f[~real] = 0.0
        pts[~real] = np.nan

        out = Inputs()
        out.scene_index = scene.index
        out.offset, out.rotation, out.agents = offset, rotation, agents
        out.history, out.poly_points, out.poly_lengths, out.point_features = hist, pts, n, f
        return out

    def collate(self, inputs: List[Inputs]) -> dict:
        """batch.rs ``Batch::collate`` (without targets)."""
        cfg = self.cfg
        T, L = cfg["obs_steps"], cfg["polyline_points"]
        b = len(inputs)
        a = max(max(len(x.agents) for x in inputs), 1)
        p = max(max((len(x.poly_lengths) for x in inputs), default=1), 1)
        ps, vs = np.float32(cfg["position_scale_m"]), np.float32(cfg["velocity_scale"])
        hist = np.zeros((b, a, T, 8), dtype=np.float32)
        agent_mask = np.zeros((b, a), dtype=np.float32)
        last_pos = np.zeros((b, a, 2), dtype=np.float32)
        last_vel = np.zeros((b, a, 2), dtype=np.float32)
        points = np.zeros((b, p, L, 9), dtype=np.float32)
        point_mask = np.zeros((b, p, L), dtype=np.float32)
        poly_mask = np.zeros((b, p), dtype=np.float32)
        geo_pts = np.full((b, p, L, 2), np.nan)
        seg_ok = np.zeros((b, p, L - 1), dtype=bool)
        last_heading = np.zeros((b, p))
        for si, x in enumerate(inputs):
            na = len(x.agents)
            h = x.history
            hist[si, :na] = h
            hist[si, :na, :, 0:2] = h[..., 0:2] / ps
            hist[si, :na, :, 2:6] = h[..., 2:6] / vs
            agent_mask[si, :na] = 1.0
            last_pos[si, :na] = h[:, T - 1, 0:2]
            last_vel[si, :na] = h[:, T - 1, 2:4]
            npl = len(x.poly_lengths)
            if npl:
                real = ~np.isnan(x.poly_points[..., 0])  # [P, L]
                points[si, :npl] = x.point_features
                point_mask[si, :npl] = real
                poly_mask[si, :npl] = 1.0
                geo_pts[si, :npl] = x.poly_points.astype(np.float64)
                seg_ok[si, :npl] = real[:, 1:]
                ends = x.poly_lengths - 1
                q1 = x.poly_points[np.arange(npl), ends].astype(np.float64)
                q0 = x.poly_points[np.arange(npl), ends - 1].astype(np.float64)
                last_heading[si, :npl] = np.arctan2(q1[:, 1] - q0[:, 1], q1[:, 0] - q0[:, 0])
        return {
            "shape": (b, a),
            "polys": p,
            "history": hist.reshape(b * a, T, 8),
            "agent_mask": agent_mask,
            "last_pos": last_pos.reshape(b * a, 2),
            "last_vel": last_vel.reshape(b * a, 2),
            "points": points.reshape(b * p, L, 9),
            "point_mask": point_mask.reshape(b * p, L),
            "poly_mask": poly_mask,
            "geo": (geo_pts, seg_ok, last_heading),
        }

    # -- forecaster.rs ----------------------------------------------------

    def predict(self, batch: trafficloop.Batch) -> trafficloop.Prediction:
        horizon, k_req = batch.horizon, batch.num_modes
        modes = self.cfg["modes"]
        keep = min(k_req, modes)
        if keep == 0 or horizon == 0:
            raise ValueError(f"dfrnn: asked for {k_req} modes and {horizon} steps; both must be >= 1")
        if horizon > self.cfg["fut_steps"]:
            raise ValueError(
                f"dfrnn: the weights were trained to forecast {self.cfg['fut_steps']} future steps, "
                f"not the {horizon} steps asked: ask for at most {self.cfg['fut_steps']}"
            )
        radius = self.consts["group_radius_m"]
        inputs: List[Inputs] = []
        slot = []  # per target of every scene: (input index, agent row)
        for scene in batch:
            if scene.num_targets == 0:
                continue
            sm = self.smoothed(scene)
            where = {}
            for g in target_groups(scene, radius):
                gi = len(inputs)
                inp = self.inputs(scene, g, sm)
                inputs.append(inp)
                for i in g:
                    where[i] = (gi, inp.agents.index(i))
            slot += [where[int(t)] for t in scene.targets]
        n_out = len(slot)
        out_modes = np.zeros((n_out, keep, horizon, 2))
        out_probs = np.zeros((n_out, keep))
        out_std = np.zeros((n_out, keep, horizon, 2))
        if not inputs:
            return trafficloop.Prediction(out_modes, out_probs, out_std)
        col = self.collate(inputs)
        with torch.inference_mode():
            pos, pls, probs = self.net.forward(col, horizon)
        pos = pos.cpu().numpy()
        std = torch.exp(pls).cpu().numpy()
        probs = probs.cpu().numpy()
        a = col["shape"][1]
        for r, (gi, agent) in enumerate(slot):
            row = gi * a + agent
            pr = probs[row]
            order = np.argsort(-pr, kind="stable")[:keep]
            total = float(sum(float(pr[k]) for k in order))
            inp = inputs[gi]
            c, s = math.cos(inp.rotation), math.sin(inp.rotation)
            xy = pos[row][:, order].astype(np.float64)  # [T, K, 2]
            x, y = xy[..., 0], xy[..., 1]
            world = np.stack([c * x - s * y, s * x + c * y], -1) + inp.offset
            out_modes[r] = np.transpose(world, (1, 0, 2))
            out_probs[r] = pr[order].astype(np.float64) / total
            # Diagonal std devs along the group's rotated axes -> world-axis marginals.
            var = std[row][:, order].astype(np.float64) ** 2  # [T, K, 2]
            wx = np.sqrt(c * c * var[..., 0] + s * s * var[..., 1])
            wy = np.sqrt(s * s * var[..., 0] + c * c * var[..., 1])
            out_std[r] = np.transpose(np.stack([wx, wy], -1), (1, 0, 2))
        return trafficloop.Prediction(modes=out_modes, probabilities=out_probs, std=out_std)
