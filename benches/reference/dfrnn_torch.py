#!/usr/bin/env python3
"""PyTorch eager implementation of trafficloop's DF-RNN, same architecture
and sizes as predictor/src/dfrnn (defaults of ModelConfig), for side-by-side
timing with predictor/benches/dfrnn.rs. Inputs are random tensors of the
shapes the Rust benchmark feeds (32 agents, 128 polylines of 10 points,
20 observed steps, K = 6 modes, 30 future steps); timing does not depend
on their values.

Prints one `RESULT {json}` line per thread count, like the Rust bench.
"""
import argparse
import json
import math
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

H, C, M, HEADS, LHEADS, I, HH = 128, 64, 64, 8, 8, 6, 128
TOBS, TFUT, L, AF, PF, NMAP, DT = 20, 30, 10, 8, 9, 10, 0.1
PS, VS, LIM, LAMBDA, BETA, MINSPD, MASKED = 20.0, 10.0, 6.0, 10.0, 2.0, 0.5, -1e9
A, P = 32, 128


def key_bias(mask):  # [B, N] -> [B, 1, 1, N]
    return ((mask - 1.0) * -MASKED)[:, None, None, :]


class Block(nn.Module):
    """x + fuse(MHA(x)), the social / lane-to-lane interaction block."""

    def __init__(self, d, heads):
        super().__init__()
        self.qkv, self.fuse, self.heads = nn.Linear(d, 3 * d), nn.Linear(d, d), heads

    def forward(self, x, bias):
        b, n, d = x.shape
        q, k, v = (t.view(b, n, self.heads, d // self.heads).transpose(1, 2) for t in self.qkv(x).chunk(3, -1))
        att = torch.softmax(q @ k.transpose(2, 3) / math.sqrt(d // self.heads) + bias, -1) @ v
        return x + self.fuse(att.transpose(1, 2).reshape(b, n, d))


class Encoder(nn.Module):
    def __init__(self):
        super().__init__()
        self.conv1, self.conv2 = nn.Conv1d(AF, C, 3, padding=1), nn.Conv1d(C, C, 3, padding=1)
        self.lstm_x, self.lstm_h = nn.Linear(C, 4 * H), nn.Linear(H, 4 * H, bias=False)

    def forward(self, hist):  # [N, T, F]
        n, t, _ = hist.shape
        x = F.relu(self.conv2(F.relu(self.conv1(hist.transpose(1, 2))))).transpose(1, 2)
        gx = self.lstm_x(x)
        h = hist.new_zeros(n, H)
        c = hist.new_zeros(n, H)
        for k in range(t):
            i, f, g, o = (gx[:, k] + self.lstm_h(h)).chunk(4, 1)
            c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
            h = torch.sigmoid(o) * torch.tanh(c)
        return h


class PolylineEncoder(nn.Module):
    def __init__(self):
        super().__init__()
        self.conv1, self.conv2 = nn.Conv1d(PF, M, 3, padding=1), nn.Conv1d(M, M, 3, padding=1)
        self.score = nn.Linear(M, 1)

    def forward(self, pts, mask):  # [N, L, F], [N, L]
        x = F.relu(self.conv2(F.relu(self.conv1(pts.transpose(1, 2))))).transpose(1, 2)
        w = torch.softmax(self.score(x)[..., 0] + (mask - 1.0) * -MASKED, 1)
        return (x * w[..., None]).sum(1)


class AgentLane(nn.Module):
    def __init__(self):
        super().__init__()
        self.query, self.key_value, self.out = nn.Linear(H, H), nn.Linear(M, 2 * H), nn.Linear(H, H)

    def keys(self, lanes, poly_mask):
        k, v = self.key_value(lanes).chunk(2, -1)
        return k, v, poly_mask.sum(1).clamp(max=1.0)[:, None, None]

    def forward(self, h, keys, bias):
        k, v, has = keys
        q = self.query(h)
        ctx = torch.softmax(q @ k.transpose(1, 2) / math.sqrt(H) + bias, -1) @ v
        return h + self.out(ctx) * has


class Trc(nn.Module):
    def __init__(self):
        super().__init__()
        self.h_proj = nn.Linear(H, 5 * H)
        self.s_proj = nn.Linear(H, 3 * H, bias=False)
        self.p_proj = nn.Linear(9 * I, 2 * H, bias=False)

    def forward(self, h, s, p, c_prev):
        hh = self.h_proj(h)
        cell = hh[:, : 3 * H]
        if s is not None:
            cell = cell + self.s_proj(s)
        i, cand, f = cell.chunk(3, 1)
        o, u = (hh[:, 3 * H:] + self.p_proj(p)).chunk(2, 1)
        c = c_prev * torch.sigmoid(f) + torch.sigmoid(i) * torch.tanh(cand)
        return torch.tanh(c) * torch.sigmoid(o) + torch.tanh(u), c


class Head(nn.Module):
    def __init__(self):
        super().__init__()
        self.fc1, self.fc2, self.fc3 = nn.Linear(H, HH), nn.Linear(HH, HH), nn.Linear(HH, 7 * I)

    def forward(self, x):
        out = self.fc3(F.relu(self.fc2(F.relu(self.fc1(x))))).view(-1, I, 7)
        sq = lambda t: LIM * torch.tanh(t / LIM)
        return out[..., 0:2] * VS, sq(out[..., 2:4]), sq(out[..., 4:6]), out[..., 6]


def discount_bias(pos, vel, pts, pmask, a):
    """-d/lambda - beta (1 - cos dpsi) for every agent and polyline, numpy, no gradient."""
    pos, vel = pos.detach().numpy(), vel.detach().numpy()
    n = pos.shape[0]
    scene = np.arange(n) // a
    sa, sb = pts[scene, :, :-1], pts[scene, :, 1:]  # [N, P, L-1, 2]
    seg_ok = (pmask[scene, :, :-1] * pmask[scene, :, 1:]) > 0
    d = sb - sa
    rel = pos[:, None, None, :] - sa
    len2 = (d ** 2).sum(-1)
    t = np.clip((rel * d).sum(-1) / np.maximum(len2, 1e-12), 0.0, 1.0)
    dist = np.linalg.norm(sa + t[..., None] * d - pos[:, None, None, :], axis=-1)
    dist = np.where(seg_ok, dist, np.inf)
    best = dist.argmin(-1)
    dmin = np.take_along_axis(dist, best[..., None], -1)[..., 0]
    seg_h = np.arctan2(d[..., 1], d[..., 0])
    h = np.take_along_axis(seg_h, best[..., None], -1)[..., 0]
    speed = np.linalg.norm(vel, axis=-1)
    ah = np.arctan2(vel[:, 1], vel[:, 0])
    head = np.where(speed[:, None] > MINSPD, BETA * (1.0 - np.cos(h - ah[:, None])), 0.0)
    out = -dmin / LAMBDA - head
    valid = np.isfinite(dmin)
    return torch.from_numpy(np.where(valid, out, MASKED).astype(np.float32))


class DfRnn(nn.Module):
    def __init__(self):
        super().__init__()
        self.encoder, self.enc_social = Encoder(), Block(H, HEADS)
        self.polyline, self.lane_attn = PolylineEncoder(), Block(M, LHEADS)
        self.init_fc = nn.Linear(2, H)
        self.trc, self.dec_social, self.agent_lane, self.head = Trc(), Block(H, HEADS), AgentLane(), Head()

    def fuse(self, h, pos, vel, keys, batch, b, a):
        bias = discount_bias(pos, vel, batch["pts_m"], batch["point_mask_np"], a).view(b, a, -1)
        return self.agent_lane(h.view(b, a, H), keys, bias).view(b * a, H)

    def forward(self, batch, net, horizon):
        b, a = batch["agent_mask"].shape
        n = b * a
        social, use_map = net != "map", net != "social"
        abias = key_bias(batch["agent_mask"])
        if net == "map":
            h, s = self.init_fc(batch["last_pos"] / PS), None
        else:
            e = self.enc_social(self.encoder(batch["history"]).view(b, a, H), abias).view(n, H)
            h, s = e, e
        keys = None
        if use_map:
            m = self.polyline(batch["points"], batch["point_mask"]).view(b, P, M)
            keys = self.agent_lane.keys(self.lane_attn(m, key_bias(batch["poly_mask"])), batch["poly_mask"])
        c = h
        pos = batch["last_pos"][:, None, :].repeat(1, I, 1)
        vel0 = batch["last_vel"][:, None, :].repeat(1, I, 1)
        z = torch.zeros(n, 2 * I)
        p = torch.cat([pos.reshape(n, -1) / PS, vel0.reshape(n, -1) / VS, z, z, torch.full((n, I), 1.0 / I)], 1)
        mpos, mvel = batch["last_pos"], batch["last_vel"]
        outs = []
        for t in range(horizon):
            if keys is not None and t % NMAP == 0:
                h = self.fuse(h, mpos, mvel, keys, batch, b, a)
            h, c = self.trc(h, s, p, c)
            q = self.dec_social(h.view(b, a, H), abias).view(n, H) if social else h
            if social:
                s = q
            vm, vls, pls, logit = self.head(q)
            pos = pos + vm * DT
            w = torch.softmax(logit, 1)
            if keys is not None and (t + 1) % NMAP == 0 and t + 1 < horizon:
                mpos = (pos * w[..., None]).sum(1)
                mvel = (vm * w[..., None]).sum(1)
            p = torch.cat([pos.reshape(n, -1) / PS, vm.reshape(n, -1) / VS, vls.reshape(n, -1), pls.reshape(n, -1), w], 1)
            outs.append((pos, vm, pls, vls, logit))
        return [torch.stack(x, 1) for x in zip(*outs)]


def loss_fn(pred, batch, alpha, m=20.0, d_hat=2.0):
    pos, vm, pls, vls, logit = pred
    z, smask, fstep, amask = batch["z"], batch["step_mask"], batch["final_step"], batch["target_mask"]
    n, t = smask.shape

    def gauss(mean, ls, x):
        r = (x[:, :, None, :] - mean) * torch.exp(-ls)
        return (-0.5 * r ** 2 - ls - 0.5 * math.log(2 * math.pi)).sum(-1)

    lp = torch.log_softmax(logit, 2) + gauss(pos, pls, z[..., :2]) + gauss(vm, vls, z[..., 2:])
    gt = z[..., :2]
    fde = (((pos.detach() - gt[:, :, None]) * fstep[:, :, None, None]).sum(1) ** 2).sum(-1).sqrt()
    log_a = (m * (1 - alpha) * (d_hat - fde)).detach()
    mask = smask * amask[:, None]
    return (-torch.logsumexp(lp + log_a[:, None, :], 2) * mask).sum() / mask.sum().clamp(min=1.0)


def random_batch(b, rng):
    n = b * A
    pts_m = rng.uniform(-50, 50, (b, P, L, 2)).astype(np.float32)
    pmask = np.ones((b, P, L), np.float32)
    feats = np.concatenate([pts_m / PS, rng.normal(size=(b, P, L, PF - 2))], -1).astype(np.float32)
    f = lambda x: torch.from_numpy(np.ascontiguousarray(x, np.float32))
    last_pos = rng.uniform(-40, 40, (n, 2))
    return {
        "history": f(rng.normal(size=(n, TOBS, AF))),
        "agent_mask": torch.ones(b, A),
        "last_pos": f(last_pos),
        "last_vel": f(rng.normal(0, 5, (n, 2))),
        "points": f(feats.reshape(b * P, L, PF)),
        "point_mask": torch.ones(b * P, L),
        "poly_mask": torch.ones(b, P),
        "pts_m": pts_m,
        "point_mask_np": pmask,
        "z": f(np.concatenate([last_pos[:, None] + rng.normal(0, 3, (n, TFUT, 2)), rng.normal(0, 5, (n, TFUT, 2))], -1)),
        "step_mask": torch.ones(n, TFUT),
        "final_step": torch.nn.functional.one_hot(torch.full((n,), TFUT - 1), TFUT).float(),
        "target_mask": torch.ones(n),
    }


def median(xs):
    return sorted(xs)[len(xs) // 2]


def bench(thread_counts, infer_iters, train_iters):
    """Times each thread count in turns, iteration by iteration, as the Rust
    bench does; each count trains its own copy of the model."""
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    models = {}
    for t in thread_counts:
        torch.manual_seed(0)
        models[t] = DfRnn()
    one = random_batch(1, rng)
    big = random_batch(32, rng)
    fwd = {t: [] for t in thread_counts}
    with torch.no_grad():
        for i in range(infer_iters + 3):
            for t in thread_counts:
                torch.set_num_threads(t)
                t0 = time.perf_counter()
                models[t](one, "full", TFUT)
                if i >= 3:
                    fwd[t].append((time.perf_counter() - t0) * 1e3)
    opts = {t: torch.optim.Adam(models[t].parameters(), lr=1e-3) for t in thread_counts}
    steps = {t: [] for t in thread_counts}
    for i in range(train_iters + 1):
        for t in thread_counts:
            torch.set_num_threads(t)
            model, opt = models[t], opts[t]
            t0 = time.perf_counter()
            opt.zero_grad()
            loss = sum(loss_fn(model(big, net, TFUT), big, 0.5) for net in ("full", "social", "map"))
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
            opt.step()
            assert math.isfinite(loss.item())
            if i >= 1:
                steps[t].append(time.perf_counter() - t0)
    for t in thread_counts:
        f, s = median(fwd[t]), median(steps[t])
        params = sum(p.numel() for p in models[t].parameters())
        print(f"torch-eager ({t} thr): forward {f:8.2f} ms/scene | train step {s * 1e3:8.1f} ms/batch32 = {32 / s:7.1f} scenes/s  [{params} params, torch {torch.__version__}]")
        print("RESULT " + json.dumps({"impl": "torch-eager", "threads": t, "forward_ms": f, "train_step_ms": s * 1e3,
                                      "train_scenes_per_s": 32 / s, "agents": A, "polylines": P, "params": params}))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, torch.get_num_threads()])
    ap.add_argument("--infer-iters", type=int, default=30)
    ap.add_argument("--train-iters", type=int, default=5)
    ap.add_argument("--polylines", type=int, default=P,
                    help="polylines per scene (bench.sh passes the count the Rust bench's scene has)")
    args = ap.parse_args()
    P = args.polylines
    bench(args.threads, args.infer_iters, args.train_iters)
