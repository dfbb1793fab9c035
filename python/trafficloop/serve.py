"""``python -m trafficloop.serve --predictor FILE.py:Class --options JSON``

The process trafficloop starts for a ``python:`` predictor: it builds the
predictor, then answers ``predict`` messages on stdin with ``prediction``
messages on stdout until stdin closes. The protocol owns the original
stdout; anything the user's code prints goes to stderr.
"""
from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import os
import signal
import sys
import traceback
from typing import Dict

import numpy as np
import pyarrow as pa

from . import __version__
from .protocol import PROTOCOL_VERSION, read_message, write_message
from .views import Batch, MapView, Prediction


def load_class(target: str):
    """The class named by ``FILE.py:Class`` or ``package.module:Class``."""
    location, _, cls = target.rpartition(":")
    if not location or not cls:
        raise ValueError(f"--predictor {target!r}: expected FILE.py:Class or package.module:Class")
    if location.endswith(".py") or os.sep in location:
        path = os.path.abspath(location)
        folder = os.path.dirname(path)
        if folder not in sys.path:
            sys.path.insert(0, folder)
        name = "trafficloop_user_" + os.path.splitext(os.path.basename(path))[0]
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None or spec.loader is None:
            raise ImportError(f"cannot import {path}")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    else:
        module = importlib.import_module(location)
    try:
        return getattr(module, cls)
    except AttributeError:
        raise AttributeError(f"{location} has no class {cls!r}") from None


def to_arrays(pred, batch: Batch):
    """The reply arrays of ``pred`` (one Prediction, or one per scene)."""
    if isinstance(pred, (list, tuple)):
        if len(pred) != len(batch):
            raise ValueError(
                f"predict returned {len(pred)} Predictions for a batch of {len(batch)} scenes; "
                "return one per scene or one for the whole batch"
            )
        if not pred:
            raise ValueError("predict returned an empty list")
        parts = [to_arrays(p, Batch([s])) for p, s in zip(pred, batch)]
        modes = np.concatenate([p[0] for p in parts])
        probs = np.concatenate([p[1] for p in parts])
        std = None if any(p[2] is None for p in parts) else np.concatenate([p[2] for p in parts])
        return modes, probs, std
    if not isinstance(pred, Prediction):
        raise TypeError(f"predict returned {type(pred).__name__}; expected trafficloop.Prediction")
    modes = np.asarray(pred.modes, dtype=np.float64)
    probs = np.asarray(pred.probabilities, dtype=np.float64)
    if modes.ndim != 4 or modes.shape[-1] != 2:
        raise ValueError(f"Prediction.modes has shape {modes.shape}; expected [N, K, T, 2]")
    if probs.shape != modes.shape[:2]:
        raise ValueError(
            f"Prediction.probabilities has shape {probs.shape}; expected [N, K] = {modes.shape[:2]}"
        )
    std = None
    if pred.std is not None:
        std = np.asarray(pred.std, dtype=np.float64)
        if std.shape != modes.shape:
            raise ValueError(f"Prediction.std has shape {std.shape}; expected {modes.shape} like modes")
    return modes, probs, std


def _rows(a: np.ndarray) -> pa.Array:
    """[N, K, T, 2] -> one fixed-size list of 2T floats (x0, y0, x1, ...) per (target, mode)."""
    n, k, t, _ = a.shape
    flat = pa.array(np.ascontiguousarray(a, dtype=np.float64).reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, 2 * t)


def send_prediction(out, modes, probs, std) -> None:
    n, k, t, _ = modes.shape
    cols = {
        "probability": pa.array(np.ascontiguousarray(probs, dtype=np.float64).reshape(-1)),
        "xy": _rows(modes),
    }
    if std is not None:
        cols["std_xy"] = _rows(std)
    table = pa.RecordBatch.from_arrays(list(cols.values()), names=list(cols))
    write_message(out, "prediction", {"n": n, "k": k, "t": t}, [("prediction", table)])


def send_error(out, exc: BaseException) -> None:
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    sys.stderr.write(tb)
    sys.stderr.flush()
    write_message(out, "error", {"exception": type(exc).__name__, "message": str(exc), "traceback": tb})


def tuple_field(value) -> str:
    """A tuple class attribute as its ``ready`` field: the numbers joined by
    commas, empty for None; anything else as written, for trafficloop's
    refusal to name."""
    if value is None:
        return ""
    if isinstance(value, (tuple, list)):
        return ",".join(str(x) for x in value)
    return str(value)


def serve(predictor_target: str, options: Dict[str, str], proto_in, proto_out) -> int:
    hello = read_message(proto_in)
    if hello is None:
        return 0
    theirs = hello.header.get("protocol_version")
    try:
        if theirs != str(PROTOCOL_VERSION):
            raise RuntimeError(
                f"trafficloop speaks protocol {theirs}, this trafficloop package {PROTOCOL_VERSION}: "
                "install the python/ package of the same trafficloop checkout"
            )
        cls = load_class(predictor_target)
        predictor = cls(**options)
        if not hasattr(predictor, "predict"):
            raise TypeError(f"{predictor_target} has no predict(batch) method")
    except BaseException as e:  # the constructor's failure is the user's to read
        send_error(proto_out, e)
        return 1
    frame = getattr(predictor, "frame", "translate")
    projection = tuple_field(getattr(predictor, "lane_projection", None))
    completion = tuple_field(getattr(predictor, "lane_completion", None))
    ranking = tuple_field(getattr(predictor, "mode_ranking", None))
    write_message(proto_out, "ready", {
        "protocol_version": PROTOCOL_VERSION, "frame": frame,
        "lane_projection_max_offset_m": projection,
        "lane_completion": completion,
        "mode_ranking": ranking,
        "name": type(predictor).__name__, "package_version": __version__,
    })
    maps: Dict[int, MapView] = {}
    while True:
        msg = read_message(proto_in)
        if msg is None or msg.kind == "shutdown":
            return 0
        if msg.kind != "predict":
            send_error(proto_out, ValueError(f"unknown message kind {msg.kind!r}"))
            continue
        batch = Batch.from_tables(msg, maps)
        try:
            arrays = to_arrays(predictor.predict(batch), batch)
        except Exception as e:
            send_error(proto_out, e)
            continue
        send_prediction(proto_out, *arrays)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m trafficloop.serve", description=__doc__)
    ap.add_argument("--predictor", required=True, help="FILE.py:Class or package.module:Class")
    ap.add_argument("--options", default="{}", help="constructor keyword arguments as a JSON object")
    args = ap.parse_args(argv)
    options = json.loads(args.options)
    # The protocol keeps the original stdin/stdout; user prints go to stderr.
    proto_in = os.fdopen(os.dup(0), "rb")
    proto_out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    sys.stdout = sys.stderr
    # Ctrl-C is trafficloop's to handle: it finishes or drops the call in
    # flight, and this process ends when its stdin closes.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return serve(args.predictor, options, proto_in, proto_out)


if __name__ == "__main__":
    sys.exit(main())
