# SPDX-License-Identifier: Apache-2.0
"""Campaigns from Python: a population of clutches, run here on threads or on any executor.

    import epclutch
    result = epclutch.campaign("scenarios/campaigns/worn-cold-low-supply.toml", overrides=["runs=50"])
    result.runs["floor_ratio"], result.summary["configurations"][0]["share_meeting_2_2_1_on_every_engagement_step"]

    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(4) as pool:
        result = epclutch.campaign("c.toml", executor=pool, out="out/c")

    from dask.distributed import Client          # Debian's python3-distributed
    with Client("tcp://scheduler:8786") as client:  # `dask scheduler`, then `dask worker tcp://scheduler:8786` per machine
        result = epclutch.campaign("c.toml", executor=client)

A task is one (run, configuration); its row depends only on the campaign and the task, so
every executor gives the same runs.csv, byte for byte. The campaign object travels to the
workers as its texts (the campaign and base scenarios) and the calibration made here; files a
base scenario refers to (a reference CSV, open-loop commands) must be readable on the workers
at the same path.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Optional, Union

import numpy as np

from . import _core

PathLike = Union[str, "os.PathLike[str]"]

#: Columns of runs.csv that hold text, not numbers.
TEXT_COLUMNS = ("configuration", "status", "reason")


@dataclass
class CampaignResult:
    """A finished (or stopped) campaign: ``runs`` (runs.csv as numpy arrays by column), ``summary``
    (summary.json as a dict), ``runs_csv`` (the text), ``out`` (the folder written, if any)."""

    runs: dict[str, np.ndarray]
    summary: dict[str, Any]
    runs_csv: str
    out: Optional[str] = None
    rows: list = field(default_factory=list, repr=False)

    def __repr__(self) -> str:
        confs = ", ".join(c["name"] for c in self.summary.get("configurations", []))
        return f"CampaignResult({self.summary.get('tasks_done')} of {self.summary.get('tasks')} tasks; {confs}; out={self.out!r})"

    def configuration(self, name: str) -> dict[str, np.ndarray]:
        """The runs of one configuration, column by column."""
        keep = self.runs["configuration"] == name
        return {k: v[keep] for k, v in self.runs.items()}


def _toml_value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(float(v)):
            raise _core.InputError(f"{where}: {v!r}: must be finite")
        return repr(float(v))
    if isinstance(v, (str, os.PathLike)):
        return json.dumps(os.fspath(v))
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x, f'{where}.{k}')}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x, where) for x in v) + "]"
    raise _core.InputError(f"{where}: {v!r}: not a value a campaign file can hold")


def toml_file(spec: Mapping[str, Any], table: str, array: str, what: str, entry_what: str) -> str:
    """A TOML file of a dict: its plain keys, then `table` (key -> value) as [table], then each dict
    of the list `array` as [[array]]."""
    lines = []
    for k, v in spec.items():
        if k not in (table, array):
            lines.append(f"{json.dumps(str(k))} = {_toml_value(v, k)}")
    if table in spec:
        if not isinstance(spec[table], Mapping):
            raise _core.InputError(f"{table}: {spec[table]!r}: {what}")
        lines.append(f"[{table}]")
        for k, v in spec[table].items():
            lines.append(f"{json.dumps(str(k))} = {_toml_value(v, f'{table}.{k}')}")
    for entry in spec.get(array, []) or []:
        if not isinstance(entry, Mapping):
            raise _core.InputError(f"{array}: {entry!r}: {entry_what}")
        lines.append(f"[[{array}]]")
        lines.extend(f"{json.dumps(str(k))} = {_toml_value(v, f'{array}.{k}')}" for k, v in entry.items())
    return "\n".join(lines) + "\n"


def campaign_toml(spec: Mapping[str, Any]) -> str:
    """The campaign file of a dict with the file's keys: base, runs, seed, vary (key -> dict), compare (list of dicts)."""
    return toml_file(spec, "vary", "compare", "a dict of scenario key -> distribution or list",
                     "each configuration is a dict with name and set")


def load(path_or_dict: Union[PathLike, Mapping[str, Any]], overrides: Iterable[str] = ()) -> _core.Campaign:
    """Reads and checks a campaign (a file, or a dict with the file's keys; its base relative to the current folder)."""
    if isinstance(overrides, str):
        raise TypeError("overrides: a list of 'KEY=VALUE' strings, not one string")
    overrides = [str(o) for o in overrides]
    if isinstance(path_or_dict, Mapping):
        return _core.Campaign.parse(campaign_toml(path_or_dict), "<dict>", overrides)
    return _core.Campaign.load(os.fspath(path_or_dict), overrides)


def _run_tasks(campaign: _core.Campaign, tasks: list[int]) -> list:
    """One executor task: some of the campaign's tasks, run one after the other (module level: picklable)."""
    return campaign.run(tasks)


def _is_dask_client(executor: Any) -> bool:
    return type(executor).__module__.startswith("distributed") and hasattr(executor, "scatter") and hasattr(executor, "gather")


def _chunks(n: int, parts: int) -> list[list[int]]:
    size = max(1, math.ceil(n / max(1, parts)))
    return [list(range(i, min(n, i + size))) for i in range(0, n, size)]


def run_on(executor: Any, c: _core.Campaign, progress: Optional[Callable[[int, int], None]] = None,
           chunks_per_worker: int = 4) -> list:
    """Every task of ``c`` on a ``concurrent.futures`` executor or a ``dask.distributed.Client``,
    in chunks: the rows, in the order they finished."""
    n = c.tasks
    if _is_dask_client(executor):
        workers = max(1, len(executor.scheduler_info().get("workers", {})))
        shared = executor.scatter(c, broadcast=True)
        parts = _chunks(n, workers * chunks_per_worker)
        futures = [executor.submit(_run_tasks, shared, p, pure=False) for p in parts]
        from distributed import as_completed
    else:
        workers = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
        parts = _chunks(n, workers * chunks_per_worker)
        futures = [executor.submit(_run_tasks, c, p) for p in parts]
        from concurrent.futures import as_completed
    rows: list = []
    for f in as_completed(futures):
        part = f.result()
        rows.extend(part)
        if progress is not None:
            progress(len(rows), n)
    return rows


def _columns(text: str) -> dict[str, np.ndarray]:
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    rows = list(reader)
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in rows]
        if name in TEXT_COLUMNS:
            out[name] = np.array(cells, dtype=object)
        elif name in ("run", "seed"):
            out[name] = np.array([int(c) for c in cells], dtype=np.uint64 if name == "seed" else np.int64)
        else:
            out[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=float)
    return out


def campaign(path_or_dict: Union[PathLike, Mapping[str, Any]], overrides: Iterable[str] = (), executor: Any = None,
             out: Optional[PathLike] = None, force: bool = False, jobs: Optional[int] = None, keep_traces: int = 0,
             progress: Optional[Callable[[int, int], None]] = None, chunks_per_worker: int = 4, batch: int = 1) -> CampaignResult:
    """``epclutch campaign``: every run of every configuration, metrics only.

    ``overrides`` are ``--set`` (``runs=N``, ``seed=N`` or scenario keys). ``executor``: None
    runs on ``jobs`` threads here (default: the machine's cores); a ``concurrent.futures``
    executor or a ``dask.distributed.Client`` takes the tasks in chunks. ``out`` writes
    runs.csv, summary.json and campaign.toml as the command does (``keep_traces``: the worst runs
    again with their trace). ``progress(done, total)`` is called as tasks finish. ``batch``: runs
    of one configuration stepped together on the threads here (1 to 8, ``--batch``; the same rows).
    """
    if not isinstance(batch, int) or not 1 <= batch <= 8:
        raise ValueError(f"batch: 1 to 8 runs stepped together, not {batch!r}")
    c = load(path_or_dict, overrides)
    start = time.monotonic()
    n = c.tasks
    if executor is None:
        rows = c.run_all(jobs if jobs is not None else (os.cpu_count() or 1), [], progress, batch)
    else:
        rows = run_on(executor, c, progress, chunks_per_worker)
    wall = time.monotonic() - start
    text = c.runs_csv(rows)
    complete = len(rows) == n
    summary = json.loads(c.summary_json(rows, complete, max(5, keep_traces), wall))
    if out is not None:
        c.write(rows, os.fspath(out), force, keep_traces, wall)
    return CampaignResult(runs=_columns(text), summary=summary, runs_csv=text, out=None if out is None else os.fspath(out), rows=rows)
