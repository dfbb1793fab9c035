"""Readers for what ``trafficloop run`` wrote into its ``--out`` folder.

``<out>/summary.json`` (the metrics), ``<out>/forecasts.parquet`` (one row
per scored forecast: keys, errors, the modes), ``<out>/tracks.parquet``
(every simulated agent state), and per scenario run
``<out>/scenarios/<run>/`` with the same tables for that run alone
(``forecasts.parquet``, ``tracks.parquet``: ``load_forecasts`` and
``load_tracks`` read a run folder too) and its ``map.json``,
``modes.parquet``, ``events.json`` and ``scenario.json``.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import pyarrow as pa
import pyarrow.parquet as pq


class RunFolderError(FileNotFoundError):
    """A path that is not a finished ``trafficloop run`` output folder."""


def _require(path: str, what: str) -> str:
    if not os.path.exists(path):
        raise RunFolderError(
            f"{path}: no {what}; is this the --out folder of a finished `trafficloop run`?"
        )
    return path


def _frame(table: pa.Table, pandas: bool):
    return table.to_pandas() if pandas else table


def load_forecasts(run_dir: str, pandas: bool = False):
    """``<run_dir>/forecasts.parquet``: one row per scored forecast, as a
    pyarrow Table (or a pandas DataFrame with ``pandas=True``)."""
    return _frame(pq.read_table(_require(os.path.join(run_dir, "forecasts.parquet"), "forecasts.parquet")), pandas)


def load_tracks(run_dir: str, pandas: bool = False):
    """``<run_dir>/tracks.parquet``: every agent state of every scenario run."""
    return _frame(pq.read_table(_require(os.path.join(run_dir, "tracks.parquet"), "tracks.parquet")), pandas)


def load_summary(run_dir: str) -> dict:
    """``<run_dir>/summary.json`` as a dict."""
    with open(_require(os.path.join(run_dir, "summary.json"), "summary.json")) as f:
        return json.load(f)


@dataclass
class Run:
    """A finished ``trafficloop run`` output folder."""

    path: str
    summary: dict
    pandas: bool = False
    _cache: Dict[str, object] = field(default_factory=dict, repr=False)

    @property
    def predictors(self) -> List[str]:
        return list(self.summary.get("predictors", {}))

    def metrics(self, predictor: str) -> dict:
        """The suite metrics of one predictor (summary.json's ``metrics``)."""
        try:
            return self.summary["predictors"][predictor]["metrics"]
        except KeyError:
            raise KeyError(f"{self.path}: no predictor {predictor!r}; it has {self.predictors}") from None

    @property
    def failed(self) -> list:
        """Runs that failed, with their errors."""
        return self.summary.get("failed", [])

    @property
    def forecasts(self):
        if "forecasts" not in self._cache:
            self._cache["forecasts"] = load_forecasts(self.path, self.pandas)
        return self._cache["forecasts"]

    @property
    def tracks(self):
        if "tracks" not in self._cache:
            self._cache["tracks"] = load_tracks(self.path, self.pandas)
        return self._cache["tracks"]

    @property
    def scenario_runs(self) -> List[str]:
        """Names of the scenario runs (folders under ``scenarios/``)."""
        d = os.path.join(self.path, "scenarios")
        return sorted(n for n in os.listdir(d) if not n.startswith(".")) if os.path.isdir(d) else []

    def scenario_map(self, run: str) -> dict:
        """The map (``map.json``) of one scenario run."""
        with open(_require(os.path.join(self.path, "scenarios", run, "map.json"), "map.json")) as f:
            return json.load(f)


def load_run(run_dir: str, pandas: bool = False) -> Run:
    """The outputs of ``trafficloop run --out run_dir``; tables load on first use."""
    return Run(path=run_dir, summary=load_summary(run_dir), pandas=pandas)
