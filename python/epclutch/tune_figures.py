# SPDX-License-Identifier: Apache-2.0
"""Figures of a tuning folder (``epclutch tune --out DIR``; ``python3 -m epclutch.plot DIR`` draws them):

- ``convergence``: each candidate's objective in the optimiser's order, feasible and not, with the
  best feasible so far and the default configuration's figure on the tuning fleet;
- ``pareto`` (several objectives): every candidate in the plane of the first two objectives, the
  Pareto front, the default, and the front's points on the holdout fleet;
- ``parameters``: the objective against each tuned parameter, candidate by candidate, the best marked.
"""
from __future__ import annotations

import json
import os
import pathlib
from typing import Any, Optional

import matplotlib

if "MPLBACKEND" not in os.environ:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .tuning import _history  # noqa: E402


def _read(tune_dir: os.PathLike | str) -> tuple[pathlib.Path, dict, dict]:
    d = pathlib.Path(tune_dir)
    return d, json.loads((d / "summary.json").read_text()), _history((d / "history.csv").read_text())


def _objectives(summary: dict) -> list[tuple[str, str]]:
    """(objective, sense) of each objective of a tuning."""
    if "objectives" in summary:
        return [(o["objective"], o["sense"]) for o in summary["objectives"]]
    return [(summary["objective"], summary["sense"])]


def _default(summary: dict, fleet: str, objective: str) -> Optional[float]:
    d = summary.get("default") or {}
    f = d.get(fleet) or {}
    if "objectives" in f:
        return f["objectives"].get(objective)
    return f.get("objective") if objective == summary["objective"] else None


def _title(summary: dict) -> str:
    t = f"{pathlib.Path(summary['tune']).name}: {summary['configuration']} on {summary['runs']} runs, {summary['method']}, " \
        f"{summary['evaluations']} of {summary['budget']} candidates"
    return t + ("" if summary["complete"] else " (stopped)")


def convergence(tune_dir: os.PathLike | str, ax=None) -> plt.Figure:
    """Each candidate's first objective in order, the best feasible so far, the default's figure."""
    d, summary, h = _read(tune_dir)
    objective, sense = _objectives(summary)[0]
    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 4.5))
    else:
        fig = ax.figure
    n = h["evaluation"]
    y = h[objective]
    feasible = h["feasible"] == 1
    ax.plot(n[feasible], y[feasible], "o", markersize=4, label="feasible candidate")
    if np.any(~feasible):
        ax.plot(n[~feasible], y[~feasible], "x", color="tab:red", markersize=5, label="infeasible (a constraint missed or a run failed)")
    best, line = None, []
    for k in range(len(n)):
        if feasible[k] and np.isfinite(y[k]) and (best is None or (y[k] > best if sense == "maximize" else y[k] < best)):
            best = y[k]
        line.append(np.nan if best is None else best)
    ax.step(n, line, where="post", color="k", linewidth=1.4, label="best feasible so far")
    default = _default(summary, "tuning", objective)
    if default is not None:
        ax.axhline(default, color="tab:gray", linestyle="--", linewidth=1.0, label=f"default ({default:.4g})")
    ax.set_xlabel("candidate (the optimiser's order)")
    ax.set_ylabel(f"{objective} ({sense})")
    ax.set_title(_title(summary), fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def pareto(tune_dir: os.PathLike | str, ax=None) -> plt.Figure:
    """The first two objectives of every candidate, the Pareto front (tuning and holdout fleets), the default."""
    d, summary, h = _read(tune_dir)
    obs = _objectives(summary)
    if len(obs) < 2:
        raise ValueError(f"{d}: a tuning of one objective has no Pareto front")
    (ox, sx), (oy, sy) = obs[0], obs[1]
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 6))
    else:
        fig = ax.figure
    feasible = h["feasible"] == 1
    ax.plot(h[ox][feasible], h[oy][feasible], ".", color="tab:blue", alpha=0.5, label="feasible candidate")
    if np.any(~feasible):
        ax.plot(h[ox][~feasible], h[oy][~feasible], "x", color="tab:red", alpha=0.5, label="infeasible")
    front = summary.get("pareto") or []
    fx = [p["tuning"]["objectives"][ox] for p in front]
    fy = [p["tuning"]["objectives"][oy] for p in front]
    ax.plot(fx, fy, "o-", color="k", linewidth=1.2, markersize=5, label=f"Pareto front ({len(front)}), tuning fleet")
    held = [p for p in front if p.get("holdout")]
    if held:
        ax.plot([p["holdout"]["objectives"][ox] for p in held], [p["holdout"]["objectives"][oy] for p in held], "s", mfc="none",
                color="tab:green", markersize=6, label="the front on the holdout fleet")
    dx, dy = _default(summary, "tuning", ox), _default(summary, "tuning", oy)
    if dx is not None and dy is not None:
        ax.plot([dx], [dy], "*", color="tab:orange", markersize=12, label="default")
    # the axes end near the front: a few far candidates do not flatten it
    beyond = 0
    for axis, name, shown in ((ax.set_xlim, ox, fx + ([dx] if dx is not None else [])), (ax.set_ylim, oy, fy + ([dy] if dy is not None else []))):
        v = h[name][feasible & np.isfinite(h[name])]
        if v.size == 0 or not shown:
            continue
        lo, hi = min(float(v.min()), min(shown)), max(float(np.percentile(v, 80)), max(shown))
        pad = 0.08 * (hi - lo) if hi > lo else 0.05 * abs(hi) + 1e-12
        axis(lo - pad, hi + pad)
        beyond = max(beyond, int(np.sum(v > hi + pad)))
    if beyond:
        ax.text(0.99, 0.01, f"{beyond} candidates beyond the axes", transform=ax.transAxes, ha="right", va="bottom", fontsize=8)
    ax.set_xlabel(f"{ox} ({sx})")
    ax.set_ylabel(f"{oy} ({sy})")
    ax.set_title(_title(summary), fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def parameters(tune_dir: os.PathLike | str) -> plt.Figure:
    """The first objective against each tuned parameter, candidate by candidate; the best marked."""
    d, summary, h = _read(tune_dir)
    objective, sense = _objectives(summary)[0]
    names = [k for k in h if k not in ("evaluation", "failed_runs", "feasible", "cached") and "(" not in k]
    fig, axes = plt.subplots(1, len(names), figsize=(min(4.5 * len(names), 16), 4.2), squeeze=False)
    feasible = h["feasible"] == 1
    best = (summary.get("best") or {}).get("evaluation")
    scales = _scales(d)
    for name, ax in zip(names, axes[0]):
        x = h[name]
        if x.dtype == object:  # choices that are names: their positions
            labels = sorted(set(x))
            ax.set_xticks(range(len(labels)), labels, fontsize=7)
            x = np.array([labels.index(v) for v in x], dtype=float)
        ax.plot(x[feasible], h[objective][feasible], "o", markersize=4, label="feasible")
        if np.any(~feasible):
            ax.plot(x[~feasible], h[objective][~feasible], "x", color="tab:red", markersize=5, label="infeasible")
        if best is not None:
            ax.plot([x[best]], [h[objective][best]], "*", color="k", markersize=12, label="best")
        if scales.get(name) == "log":
            ax.set_xscale("log")
        ax.set_xlabel(name, fontsize=8)
        ax.set_ylabel(f"{objective} ({sense})", fontsize=8)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(_title(summary), fontsize=9)
    fig.tight_layout()
    return fig


def _scales(d: pathlib.Path) -> dict[str, Any]:
    """Each parameter's scale, from the tune file the folder keeps (tune.toml)."""
    import tomllib
    try:
        spec = tomllib.loads((d / "tune.toml").read_text())
    except (OSError, tomllib.TOMLDecodeError):
        return {}
    return {k: v.get("scale") for k, v in spec.get("parameters", {}).items() if isinstance(v, dict)}


def plot_tune(tune_dir: os.PathLike | str) -> list[pathlib.Path]:
    """Writes convergence.png, parameters.png and (several objectives) pareto.png into a tuning folder."""
    from .plot import DPI, register

    d, summary, _ = _read(tune_dir)
    figs = {"convergence": convergence(d), "parameters": parameters(d)}
    if len(_objectives(summary)) > 1:
        figs["pareto"] = pareto(d)
    written = []
    for name, fig in figs.items():
        p = d / f"{name}.png"
        fig.savefig(p, dpi=DPI)
        plt.close(fig)
        written.append(p)
    register(d, written)
    return written
