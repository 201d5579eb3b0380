# SPDX-License-Identifier: Apache-2.0
"""A design tuned on a fleet (docs/tuning.md), as ``epclutch tune`` does::

    res = epclutch.tune("scenarios/tuning/recommended-on-the-fleet.toml", overrides=["budget=10"], out="out/tune")
    res.summary["best"]["parameters"], res.history["feasible"]

or from a dict with the tune file's keys (its campaign relative to the current folder), each
candidate's fleet on a ``concurrent.futures`` executor or a ``dask.distributed.Client`` (the same
history as the threads here, byte for byte)::

    epclutch.tune({"campaign": "fleet.toml", "objective": "mean(floor_ratio)", "budget": 20,
                   "parameters": {"controller.kp": {"low": 200.0, "high": 5000.0, "scale": "log"}},
                   "constraint": [{"expr": "p50(valve_openings_per_step) <= 30"}]}, executor=client)
"""
from __future__ import annotations

import csv
import io
import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Optional, Union

import numpy as np

from . import _core
from .campaigns import run_on, toml_file

PathLike = Union[str, os.PathLike]


@dataclass
class TuneResult:
    """summary.json as a dict, history.csv as columns (numbers as arrays), best.toml's text ("" where
    none was feasible), pareto.csv as columns (several objectives; else empty)."""
    summary: dict
    history: dict
    best_scenario: str
    pareto: dict


def tune_toml(spec: Mapping[str, Any]) -> str:
    """The tune file of a dict with the file's keys: campaign, objective, ..., parameters (key -> dict), constraint (list of dicts)."""
    return toml_file(spec, "parameters", "constraint", "a dict of scenario key -> {low, high} or {choices}",
                     "each constraint is a dict with expr")


def _history(text: str) -> dict:
    if not text:
        return {}
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        try:
            out[name] = np.array([float(c) if c != "" else np.nan for c in cells])
        except ValueError:
            out[name] = np.array(cells, dtype=object)  # a choice that is a name
    return out


def tune(path_or_dict: Union[PathLike, Mapping[str, Any]], overrides: Iterable[str] = (), executor: Any = None,
         jobs: Optional[int] = None, out: Optional[PathLike] = None, force: bool = False, resume: bool = False,
         progress: Optional[Callable[[int, int, float], None]] = None, batch: int = 1) -> TuneResult:
    """Tunes as ``epclutch tune`` does: a tune file (or a dict with its keys), ``overrides`` as --set
    (runs=N, seed=N, budget=N or scenario keys of the tuned configuration). Each candidate's fleet
    runs on ``jobs`` threads here (default: the machine's cores) or, given ``executor`` (a
    ``concurrent.futures`` executor or a ``dask.distributed.Client``), there in chunks; the history
    is the same. With ``out`` writes history.csv, summary.json, best.toml (and pareto.csv) there;
    ``resume`` continues the stopped tuning in ``out``. ``progress(done, budget, best)`` after each
    candidate. Ctrl-C stops after the running candidate, writes what is done to ``out`` and raises
    KeyboardInterrupt. Bad input raises InputError naming the file, line and key. ``batch``: runs of
    a fleet stepped together on the threads here (1 to 8, ``--batch``; the same history)."""
    if not isinstance(batch, int) or not 1 <= batch <= 8:
        raise ValueError(f"batch: 1 to 8 runs stepped together, not {batch!r}")
    if isinstance(overrides, str):
        raise TypeError("overrides: a list of 'KEY=VALUE' strings, not one string")
    if isinstance(path_or_dict, Mapping):
        text, file = tune_toml(path_or_dict), os.path.join(os.getcwd(), "<dict>")
    else:
        file = _core.find_input_file(os.fspath(path_or_dict))  # a path, or a name under the scenarios ("tuning/NAME")
        try:
            with open(file, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise _core.InputError(f"{file}: {e.strerror}") from None
    run_fleet = None if executor is None else (lambda c: run_on(executor, c))
    summary, history, best, pareto = _core.tune(text, file, [str(o) for o in overrides], int(jobs or os.cpu_count() or 1),
                                                None if out is None else os.fspath(out), force, resume, run_fleet, progress, batch)
    return TuneResult(json.loads(summary), _history(history), best, _history(pareto))
