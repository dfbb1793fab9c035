"""trafficloop's Python side: your own predictors in trafficloop's closed
loop (``trafficloop run -p python:my_model.py:MyPredictor``), and readers
for the outputs of a run. See python/README.md."""
from __future__ import annotations

__version__ = "0.1.0"

from .predictor import Predictor
from .protocol import PROTOCOL_VERSION
from .runs import Run, RunFolderError, load_forecasts, load_run, load_summary, load_tracks
from .views import AGENT_KINDS, LANE_KINDS, SIGNAL_STATES, Batch, MapView, Prediction, Scene

__all__ = [
    "AGENT_KINDS",
    "Batch",
    "LANE_KINDS",
    "MapView",
    "PROTOCOL_VERSION",
    "Prediction",
    "Predictor",
    "Run",
    "RunFolderError",
    "SIGNAL_STATES",
    "Scene",
    "load_forecasts",
    "load_run",
    "load_summary",
    "load_tracks",
]
