# SPDX-License-Identifier: Apache-2.0
"""Figures of an ``epclutch identify`` folder beyond a run's: the fitted load with its 95 % band
(load.csv), the profile of the cost (profile.csv), and the logs of a fit of several
(trace-1.csv, trace-2.csv, ...) as runs to overlay."""

from __future__ import annotations

import json
import os
import pathlib
import re
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

#: chi-square(1) at 0.95: the profile interval's rise of 2 dC / sigma^2
CHI2_95 = 3.841458820694124


def _fit(d: pathlib.Path) -> dict[str, Any]:
    p = d / "fit.json"
    return json.loads(p.read_text()) if p.exists() else {}


def log_traces(d: os.PathLike | str) -> list[pathlib.Path]:
    """The trace-K.csv of a fit of several logs, in K's order ([] for a folder with one trace.csv)."""
    d = pathlib.Path(d)
    found = [(int(m.group(1)), p) for p in d.glob("trace-*.csv") if (m := re.fullmatch(r"trace-(\d+)\.csv", p.name))]
    return [p for _, p in sorted(found)]


def log_runs(d: os.PathLike | str) -> list[tuple[str, dict, dict, dict]]:
    """Each log of a fit of several: its name (fit.json's ``logs``), trace, the fit's model (the
    tables of model.toml) and the metrics (fit.json with the log's own rms)."""
    import tomllib

    from . import read_csv

    d = pathlib.Path(d)
    fit = _fit(d)
    model = tomllib.loads((d / "model.toml").read_text()) if (d / "model.toml").exists() else {}
    names = ["/".join(pathlib.Path(entry.get("log", "")).parts[-2:]) for entry in fit.get("logs", [])]
    runs = []
    for k, path in enumerate(log_traces(d)):
        name = f"log {k + 1}: {names[k]}" if k < len(names) and names[k] else f"log {k + 1}"
        metrics = dict(fit)
        if k < len(fit.get("logs", [])):
            metrics["position_rms_m"] = fit["logs"][k].get("position_rms_m")
        runs.append((name, read_csv(path), model, metrics))
    return runs


def load_band(d: os.PathLike | str, title: str = "Fitted clutch load with its 95 % band") -> plt.Figure:
    """load.csv: the fitted load over the stroke, its 95 % band from the weights' covariance (the
    intervals fit.json trusts), and the model the fit started from."""
    from . import read_csv

    d = pathlib.Path(d)
    c = read_csv(d / "load.csv")
    fig, (ax, dx) = plt.subplots(2, 1, figsize=(8, 6), dpi=100, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    y = 1e3 * c["y_m"]
    ax.fill_between(y, 1e-3 * c["f_low_n"], 1e-3 * c["f_high_n"], color="tab:blue", alpha=0.25, lw=0, label="95 % band")
    ax.plot(y, 1e-3 * c["f_fit_n"], color="tab:blue", lw=1.5, label="fitted")
    ax.plot(y, 1e-3 * c["f_start_n"], "--", color="0.4", lw=1.0, label="the model the fit started from")
    # the band is a few newtons on kilonewtons: drawn again around the change from the start
    change = c["f_fit_n"] - c["f_start_n"]
    dx.fill_between(y, c["f_low_n"] - c["f_start_n"], c["f_high_n"] - c["f_start_n"], color="tab:blue", alpha=0.25, lw=0, label="95 % band")
    dx.plot(y, change, color="tab:blue", lw=1.2, label="fitted - start")
    dx.axhline(0.0, color="0.4", lw=0.8, ls="--")
    fit = _fit(d)
    widest = float(np.max(c["f_high_n"] - c["f_low_n"])) / 2
    ax.set_title(f"{title}\nwidest half-band {widest:.3g} N ({fit.get('intervals', 'jacobian')} intervals)", fontsize=10)
    dx.set_xlabel("position [mm]")
    ax.set_ylabel("f_l [kN]")
    dx.set_ylabel("change from the start [N]")
    ax.set_xlim(y[0], y[-1])
    ax.legend(fontsize=8)
    dx.legend(fontsize=8)
    fig.tight_layout()
    return fig


def profile(d: os.PathLike | str, title: str = "Profile of the cost") -> plt.Figure:
    """profile.csv: per key, 2 dC / sigma^2 of the cost refitted with the key held, against the
    key; the profile interval where it crosses chi-square(1, 0.95), beside the Jacobian's."""
    import csv

    d = pathlib.Path(d)
    with open(d / "profile.csv", newline="") as f:
        table = list(csv.DictReader(f))
    c = {name: [row[name] for row in table] for name in ("key", "value", "cost_rise", "threshold", "ok")}
    for name in ("value", "cost_rise", "threshold", "ok"):
        c[name] = np.array([float(x) for x in c[name]])
    keys = list(dict.fromkeys(c["key"]))
    params = {p["key"]: p for p in _fit(d).get("parameters", [])}
    fig, axes = plt.subplots(1, len(keys), figsize=(5 * len(keys), 4), dpi=100, squeeze=False)
    for ax, key in zip(axes[0], keys):
        rows = np.asarray(c["key"]) == key
        v, rise, thr = np.asarray(c["value"])[rows], np.asarray(c["cost_rise"])[rows], np.asarray(c["threshold"])[rows]
        ok = np.asarray(c["ok"])[rows] > 0
        chi = CHI2_95 * rise / thr
        ax.plot(v[ok], chi[ok], "o-", color="tab:blue", ms=4, label="profile (others refitted)")
        p = params.get(key, {})
        if p:
            se = p["std_error"]
            grid = np.linspace(v.min(), v.max(), 200)
            ax.plot(grid, ((grid - p["value"]) / se) ** 2 if se > 0 else 0 * grid, "--", color="0.5", lw=1.0,
                    label="the Jacobian's quadratic")
            ax.axvspan(p["value"] - 1.96 * se, p["value"] + 1.96 * se, color="0.85", label="the Jacobian's 95 %")
            if p.get("profile_low") is not None:
                for x in (p["profile_low"], p["profile_high"]):
                    ax.axvline(x, color="tab:blue", lw=0.8)
        ax.axhline(CHI2_95, color="tab:red", lw=0.8, label="chi-square(1), 95 %")
        ax.set_xlabel(key)
        ax.set_ylabel("2 dC / sigma^2")
        ax.set_title(key + (": agrees with the Jacobian's" if p.get("profile_agrees") else ": not the Jacobian's interval"), fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def identify_figures(d: os.PathLike | str) -> dict[str, plt.Figure]:
    """The identify folder's own figures that apply: load_band (load.csv), profile (profile.csv)."""
    d = pathlib.Path(d)
    out = {}
    if (d / "load.csv").exists():
        out["load_band"] = load_band(d)
    if (d / "profile.csv").exists():
        out["profile"] = profile(d)
    return out
